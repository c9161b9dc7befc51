// SPDX-License-Identifier: MIT
// The wearable AFITSMC where the population's peak cuff force and ISE came from: the first tens of
// milliseconds of s1 and s2, which start with the arm moving (up to 1.7 rad/s a joint). With the
// earlier boundary layer (phi = 0.115 N m, K1 and K2 from 0.5) that error was far outside the
// layer, where the switching's secant gain falls as (K1 + K2 |s|^0.5 + K3^|s| - 1) / |s|; the
// shipped layer is four times wider with K1 four times larger, so the small-signal gain K1 / phi
// is the same and stays linear over the start (docs/control.md, "The wearable law, re-derived",
// item 5). The cases are the seven of the population's tail of peak force examined before
// (docs/results.md); each must be answered with a lower peak than with the narrow layer, by a
// margin far outside run-to-run rounding, with less ISE; the vibration over the seven together may
// not rise by more than 5 % (case 1153 alone rises 12 %: the population's median falls, 0.376 to
// 0.313 N m).
#include <catch2/catch.hpp>

#include "sweep.hpp"

namespace {

exo::study::CaseRun RunPopulationCase(std::size_t index,
                                      const exo::control::ControllerParams<double, 5>& params) {
  static const exo::study::Sweep sweep = exo::study::LoadSweep(EXO_SWEEP_DIR "/population.toml");
  return exo::study::RunCase(exo::study::MakeCase(sweep, index).scenario,
                             exo::control::ControllerKind::kAfitsmc, params);
}

}  // namespace

TEST_CASE("wearable AFITSMC: the start of a motion answered inside the wide boundary layer",
          "[unit][study][wearable][long]") {
  const exo::control::ControllerParams<double, 5> shipped_params;
  exo::control::ControllerParams<double, 5> narrow_params;
  narrow_params.sliding.boundary_layer_nm = 0.115;
  narrow_params.sliding.wearable_k1_initial = 0.5;
  narrow_params.sliding.wearable_k2_initial = 0.5;
  // The same small-signal gain, so the comparison is of the large-signal answer alone.
  REQUIRE(shipped_params.sliding.wearable_k1_initial / shipped_params.sliding.boundary_layer_nm ==
          Approx(0.5 / 0.115).epsilon(0.01));
  double shipped_vibration_nm = 0, narrow_vibration_nm = 0;
  for (const std::size_t index : {81U, 625U, 657U, 1041U, 1105U, 1153U, 1680U}) {
    const auto shipped = RunPopulationCase(index, shipped_params);
    const auto narrow = RunPopulationCase(index, narrow_params);
    INFO("case " << index << ": peak |f_c| " << shipped.metrics.peak_force << " N (shipped), "
                 << narrow.metrics.peak_force << " N (narrow layer); ISE " << shipped.metrics.ise
                 << " against " << narrow.metrics.ise);
    CHECK(shipped.trip_tick < 0);
    // 26-51 % lower on these seven when measured; 20 % is the margin asked.
    CHECK(shipped.metrics.peak_force < 0.8 * narrow.metrics.peak_force);
    CHECK(shipped.metrics.ise < narrow.metrics.ise);
    shipped_vibration_nm += shipped.metrics.vibration_nm;
    narrow_vibration_nm += narrow.metrics.vibration_nm;
  }
  INFO("vibration summed over the seven: " << shipped_vibration_nm << " N m (shipped), "
                                           << narrow_vibration_nm << " N m (narrow layer)");
  CHECK(shipped_vibration_nm < 1.05 * narrow_vibration_nm);
}
