// SPDX-License-Identifier: MIT
// The wearable AFITSMC against the paper's on the paper's scenarios (docs/control.md): at most a
// tenth of its chattering and at most 1.5 times its ISE, in the in-process closed loop; the
// wearable one with the device's own limits and no trip, the paper's without them, as in the
// paper's tables.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <string>
#include <utility>

#include "closed_loop.hpp"
#include "exo/scenario/scenario.hpp"

namespace {

exo::study::RunResult RunOn(const exo::study::Scenario& scenario, exo::control::ControllerKind kind,
                            bool device_limits) {
  exo::study::RunOptions options;
  options.controller = kind;
  if (!device_limits) {
    options.study_limits = true;
  }
  options.keep_samples = false;
  return exo::study::RunInProcess(scenario, options);
}

}  // namespace

TEST_CASE("wearable AFITSMC: a tenth of the paper's chattering at no more than 1.5x its ISE",
          "[unit][study][wearable][long]") {
  for (const char* name : {"s1", "s2", "s3"}) {
    const exo::study::Scenario scenario =
        exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/" + name + ".toml");
    const auto wearable = RunOn(scenario, exo::control::ControllerKind::kAfitsmc, true);
    // As the paper's tables: with the device's limits, the paper's law trips a joint limit on s2.
    const auto paper = RunOn(scenario, exo::control::ControllerKind::kAfitsmcPaper, false);
    std::printf(
        "%s: afitsmc ISE %.4f chatter %.0f N m/s; afitsmc-paper ISE %.4f chatter %.0f N m/s\n",
        name, wearable.metrics.ise, wearable.metrics.chatter, paper.metrics.ise,
        paper.metrics.chatter);
    INFO(name);
    CHECK(wearable.fault_tick < 0);  // the device's limits stayed on
    CHECK(wearable.metrics.chatter <= 0.1 * paper.metrics.chatter);
    CHECK(wearable.metrics.ise <= 1.5 * paper.metrics.ise);
  }
}

// The goal of transparency: the wearable law leaves at most a fifth of the cuff force that
// gravity compensation alone leaves. On s1 and s3 much of that force is a push along the nearly
// straight arm, which J^T f_c hardly shows; without the force weighting (mu = 0) s1 misses the
// goal, which is what the weighting is for (docs/control.md).
TEST_CASE("wearable AFITSMC: at most a fifth of gravity compensation's RMS cuff force",
          "[unit][study][wearable][long]") {
  for (const char* name : {"s1", "s2", "s3"}) {
    const exo::study::Scenario scenario =
        exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/" + name + ".toml");
    const auto wearable = RunOn(scenario, exo::control::ControllerKind::kAfitsmc, true);
    const auto gravity = RunOn(scenario, exo::control::ControllerKind::kGravity, true);
    std::printf("%s: RMS cuff force afitsmc %.4f N, gravity %.4f N (%.1f %%)\n", name,
                wearable.metrics.rms_force, gravity.metrics.rms_force,
                100 * wearable.metrics.rms_force / gravity.metrics.rms_force);
    INFO(name);
    CHECK(wearable.fault_tick < 0);
    CHECK(wearable.metrics.rms_force <= 0.2 * gravity.metrics.rms_force);
  }
  exo::study::RunOptions unweighted;
  unweighted.controller = exo::control::ControllerKind::kAfitsmc;
  unweighted.params.sliding.force_weighting_m = 0;
  unweighted.keep_samples = false;
  const exo::study::Scenario s1 =
      exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/s1.toml");
  const auto without = exo::study::RunInProcess(s1, unweighted);
  const auto gravity = RunOn(s1, exo::control::ControllerKind::kGravity, true);
  std::printf("s1 without the force weighting: %.4f N (%.1f %%)\n", without.metrics.rms_force,
              100 * without.metrics.rms_force / gravity.metrics.rms_force);
  CHECK(without.metrics.rms_force > 0.2 * gravity.metrics.rms_force);
}

// The CI-sized part of endurance.toml (the full 30 minutes: `exo-study endurance`,
// docs/results.md): its first 300 s hold pushes on all three axes, rests, and the 20 s lean on
// joint 2's end stop with its release at 240 s. With the device's own limits the wearable law
// runs through without a trip, its gains stay below 80 % of their limits and 1 s after each push
// ends it pushes with less than 1 N m on every joint. The paper's law fails the same checks.
TEST_CASE("wearable AFITSMC: the first 300 s of the endurance scenario with the device's limits",
          "[unit][study][wearable][long]") {
  exo::study::Scenario scenario =
      exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/endurance.toml");
  scenario.duration_s = 300;
  const auto gain_peaks = [](const exo::study::RunResult& r) {
    double k1 = 0, k2 = 0;
    for (const auto& w : r.metrics.windows) {
      k1 = std::max(k1, w.k1_max);
      k2 = std::max(k2, w.k2_max);
    }
    return std::make_pair(k1, k2);
  };
  const auto wearable = RunOn(scenario, exo::control::ControllerKind::kAfitsmc, true);
  const auto [k1, k2] = gain_peaks(wearable);
  std::printf(
      "endurance 300 s, afitsmc: fault tick %ld, K1 %.3g / %.3g, K2 %.3g / %.3g, "
      "feedback 1 s after a push %.3g N m, ISE %.4g\n",
      wearable.fault_tick, k1, wearable.k1_limit, k2, wearable.k2_limit,
      wearable.metrics.release_feedback_nm, wearable.metrics.ise);
  CHECK(wearable.fault_tick < 0);
  CHECK(wearable.finite);
  CHECK(wearable.metrics.windows.size() == 5);
  REQUIRE(wearable.metrics.blocks.size() == 1);  // one (partial) 600 s block
  CHECK(wearable.metrics.blocks[0].t1_s == Approx(300.0));
  CHECK(wearable.metrics.blocks[0].ise == Approx(wearable.metrics.ise));
  CHECK(k1 < 0.8 * wearable.k1_limit);
  CHECK(k2 < 0.8 * wearable.k2_limit);
  REQUIRE(wearable.metrics.release_feedback_nm >= 0);  // there was a rest to measure
  CHECK(wearable.metrics.release_feedback_nm < 1.0);
  // The decoded commands: inside the motors' ranges, and within the torque-rate limit per tick
  // plus one step of the 12-bit torque field.
  CHECK(wearable.max_command_nm <= 18.0);
  CHECK(wearable.max_command_step_nm <=
        static_cast<double>(exo::app::DeviceDescription{}.torque_rate_limit_nm_s) * 1e-3 +
            36.0 / 4095.0);

  const auto paper = RunOn(scenario, exo::control::ControllerKind::kAfitsmcPaper, true);
  const auto [paper_k1, paper_k2] = gain_peaks(paper);
  std::printf("endurance 300 s, afitsmc-paper: fault tick %ld, K1 %.3g, K2 %.3g\n",
              paper.fault_tick, paper_k1, paper_k2);
  CHECK((paper.fault_tick >= 0 || paper_k1 >= 0.8 * paper.k1_limit));
}
