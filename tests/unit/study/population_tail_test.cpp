// SPDX-License-Identifier: MIT
// The wearable AFITSMC where the population's peak cuff force comes from: the first tens of
// milliseconds of s1 and s2, which start with the arm moving (up to 1.5 rad/s a joint). There the
// error is far outside the boundary layer, the switching term is K1 + K2 |s|^0.5 plus the
// exponential term, and the exponential limit decides how hard the law answers (docs/control.md,
// "The wearable law, re-derived", item 5). The cases are two of the population's p95 tail of
// peak force at the 1 N m limit (docs/results.md); 5 N is issue 31's p95 target.
#include <catch2/catch.hpp>
#include <cstdio>

#include "sweep.hpp"

namespace {

constexpr double kPeakTargetN = 5.0;

exo::study::CaseRun RunPopulationCase(std::size_t index, double exponential_limit_nm) {
  static const exo::study::Sweep sweep = exo::study::LoadSweep(EXO_SWEEP_DIR "/population.toml");
  exo::control::ControllerParams<double, 5> params;
  params.sliding.exponential_limit_nm = exponential_limit_nm;
  return exo::study::RunCase(exo::study::MakeCase(sweep, index).scenario,
                             exo::control::ControllerKind::kAfitsmc, params);
}

}  // namespace

TEST_CASE("wearable AFITSMC: the start of a motion stays under 5 N on the population's tail",
          "[unit][study][wearable][long]") {
  const double shipped_limit_nm = exo::control::SlidingModeParams<double>{}.exponential_limit_nm;
  for (const std::size_t index : {81U, 1680U}) {
    const auto shipped = RunPopulationCase(index, shipped_limit_nm);
    // The previous limit: a bounded 1 N m push, so a 3 N m error got K1 + K2 |s|^0.5 + 1.
    const auto capped = RunPopulationCase(index, 1.0);
    std::printf("case %zu: peak |f_c| %.2f N (limit %.0f N m), %.2f N (limit 1 N m)\n", index,
                shipped.metrics.peak_force, shipped_limit_nm, capped.metrics.peak_force);
    INFO("case " << index);
    CHECK(shipped.trip_tick < 0);
    CHECK(shipped.metrics.peak_force < kPeakTargetN);
    CHECK(capped.metrics.peak_force > kPeakTargetN);
    CHECK(shipped.metrics.ise < capped.metrics.ise);
    // Outside the layer only: the small-signal law, and so the sensor noise's vibration, stays.
    CHECK(shipped.metrics.vibration_nm < 1.05 * capped.metrics.vibration_nm);
  }
}
