// SPDX-License-Identifier: MIT
// The wearable AFITSMC where the population's peak cuff force came from: the first tens of
// milliseconds of s1 and s2, which start with the arm moving (up to 1.7 rad/s a joint). There the
// error is far outside the boundary layer, the switching term is K1 + K2 |s|^0.5 plus the
// exponential term, and the exponential limit decides how hard the law answers (docs/control.md,
// "The wearable law, re-derived", item 5). The cases are the seven of the population's tail of
// peak force examined with the previous limit of 1 N m (docs/results.md); each must be answered
// harder than with that limit by a margin far outside run-to-run rounding, with less ISE and the
// same sensor-noise vibration.
#include <catch2/catch.hpp>

#include "sweep.hpp"

namespace {

exo::study::CaseRun RunPopulationCase(std::size_t index, double exponential_limit_nm) {
  static const exo::study::Sweep sweep = exo::study::LoadSweep(EXO_SWEEP_DIR "/population.toml");
  exo::control::ControllerParams<double, 5> params;
  params.sliding.exponential_limit_nm = exponential_limit_nm;
  return exo::study::RunCase(exo::study::MakeCase(sweep, index).scenario,
                             exo::control::ControllerKind::kAfitsmc, params);
}

}  // namespace

TEST_CASE("wearable AFITSMC: the start of a motion answered harder than at the old 1 N m limit",
          "[unit][study][wearable][long]") {
  const double shipped_limit_nm = exo::control::SlidingModeParams<double>{}.exponential_limit_nm;
  for (const std::size_t index : {81U, 625U, 657U, 1041U, 1105U, 1153U, 1680U}) {
    const auto shipped = RunPopulationCase(index, shipped_limit_nm);
    const auto capped = RunPopulationCase(index, 1.0);
    INFO("case " << index << ": peak |f_c| " << shipped.metrics.peak_force << " N (limit "
                 << shipped_limit_nm << " N m), " << capped.metrics.peak_force
                 << " N (limit 1 N m)");
    CHECK(shipped.trip_tick < 0);
    // 17-30 % lower on these seven when measured; 10 % is the margin asked.
    CHECK(shipped.metrics.peak_force < 0.9 * capped.metrics.peak_force);
    CHECK(shipped.metrics.ise < capped.metrics.ise);
    // The cap binds far outside the boundary layer: the sensor noise's vibration stays.
    CHECK(shipped.metrics.vibration_nm < 1.05 * capped.metrics.vibration_nm);
  }
}
