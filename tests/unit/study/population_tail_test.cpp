// SPDX-License-Identifier: MIT
// The wearable AFITSMC on the population's hardest cases (docs/control.md, "The wearable law,
// re-derived", items 5, 10 and 11), each run with the shipped law and with one of its parts off:
// - the start of a motion: s1 and s2 start with the arm moving (up to 1.7 rad/s a joint), and the
//   error is far outside the boundary layer, where without the outside-layer gain the switching's
//   secant gain falls as K1 / |s|. The cases are the seven of the tail of peak force examined
//   with the exponential term's old 1 N m limit and the four of the tail of ISE after it;
// - a lightly damped cuff (5-6 N s/m), whose exoskeleton-cuff mode the linearisation finds
//   unstable at 14-16 Hz: without the oscillation monitor it grows to tens of newtons at the
//   cuff (or trips), with it the layer widens and the mode stops where its level is about the
//   threshold;
// - the same cuffs with the cuff force's filter (item 11: a two-sample mean and a 120 Hz
//   low-pass): its delay is phase the growing mode cannot spare, and the monitor fades it out.
//   Kept in, cases 1017 and 1215 (the stiffest cuff) burst to 57 N.
// Each comparison must hold by a margin far outside run-to-run rounding.
#include <catch2/catch.hpp>
#include <functional>
#include <utility>

#include "sweep.hpp"

namespace {

using Params = exo::control::ControllerParams<double, 5>;

exo::study::CaseRun RunPopulationCase(std::size_t index,
                                      const std::function<void(Params*)>& change = {}) {
  static const exo::study::Sweep sweep = exo::study::LoadSweep(EXO_SWEEP_DIR "/population.toml");
  Params params;
  if (change) change(&params);
  return exo::study::RunCase(exo::study::MakeCase(sweep, index).scenario,
                             exo::control::ControllerKind::kAfitsmc, params);
}

}  // namespace

TEST_CASE("wearable AFITSMC: the start of a motion answered harder with the outside-layer gain",
          "[unit][study][wearable][long]") {
  for (const std::size_t index :
       {81U, 625U, 657U, 1041U, 1105U, 1153U, 1680U, 30U, 610U, 1830U, 1920U}) {
    const auto shipped = RunPopulationCase(index);
    const auto without =
        RunPopulationCase(index, [](Params* p) { p->sliding.outside_layer_gain = 0.0; });
    INFO("case " << index << ": peak |f_c| " << shipped.metrics.peak_force << " N, ISE "
                 << shipped.metrics.ise << " (without the gain: " << without.metrics.peak_force
                 << " N, " << without.metrics.ise << ")");
    CHECK(shipped.trip_tick < 0);
    CHECK(shipped.metrics.peak_force < 0.85 * without.metrics.peak_force);
    CHECK(shipped.metrics.ise < 0.8 * without.metrics.ise);
    // The gain acts only outside the layer, so the sensor noise's path inside it is unchanged;
    // what it adds is in the start's transient (0-14 % on these cases when measured, 2 % on the
    // population's median).
    CHECK(shipped.metrics.vibration_nm < 1.2 * without.metrics.vibration_nm);
  }
}

TEST_CASE("wearable AFITSMC: the oscillation monitor holds a lightly damped cuff's mode",
          "[unit][study][wearable][long]") {
  for (const std::size_t index : {476U, 768U, 1017U, 1348U, 1513U}) {
    const auto shipped = RunPopulationCase(index);
    const auto without =
        RunPopulationCase(index, [](Params* p) { p->sliding.oscillation_monitor = false; });
    INFO("case " << index << ": peak |f_c| " << shipped.metrics.peak_force << " N, ISE "
                 << shipped.metrics.ise << " (without the monitor: " << without.metrics.peak_force
                 << " N, " << without.metrics.ise << ", trip tick " << without.trip_tick << ")");
    CHECK(shipped.trip_tick < 0);
    // 2.1-6.2 N and ISE 0.5-16 (1017 the largest) when measured; 35-93 without the monitor.
    CHECK(shipped.metrics.peak_force < 10.0);
    CHECK(shipped.metrics.ise < 25.0);
    // Without the monitor the mode grows to tens of newtons at the cuff or trips the device.
    CHECK((without.trip_tick >= 0 || without.metrics.peak_force > 30.0));
  }
}

TEST_CASE("wearable AFITSMC: the oscillation monitor fades the cuff force's filter out",
          "[unit][study][wearable][long]") {
  const auto run = [](std::size_t index) {
    const auto shipped = RunPopulationCase(index);
    const auto kept = RunPopulationCase(
        index, [](Params* p) { p->sliding.oscillation_fades_force_filter = false; });
    INFO("case " << index << ": peak |f_c| " << shipped.metrics.peak_force << " N, ISE "
                 << shipped.metrics.ise << " (the filter kept in: " << kept.metrics.peak_force
                 << " N, " << kept.metrics.ise << ", trip tick " << kept.trip_tick << ")");
    CHECK(shipped.trip_tick < 0);
    return std::make_pair(shipped, kept);
  };
  // Case 1017: held at 6.2 N with the fade; kept in, the filter's lag lets it burst (57 N).
  const auto [held, burst] = run(1017);
  CHECK(held.metrics.peak_force < 10.0);
  CHECK((burst.trip_tick >= 0 || burst.metrics.peak_force > 30.0));
  // Case 1215, the stiffest cuff, is not settled either way (33 N with the fade, as with item 10
  // alone), but the fade takes its bursts down by a third at least (from 57 N when measured).
  const auto [faded, kept] = run(1215);
  CHECK((kept.trip_tick >= 0 || faded.metrics.peak_force < 0.7 * kept.metrics.peak_force));
}
