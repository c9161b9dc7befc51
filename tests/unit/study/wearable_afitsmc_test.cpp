// SPDX-License-Identifier: MIT
// The wearable AFITSMC against the paper's on the paper's scenarios (docs/control.md): at most a
// tenth of its chattering and at most 1.5 times its ISE, in the in-process closed loop; the
// wearable one with the device's own limits and no trip, the paper's without them, as in the
// paper's tables.
#include <catch2/catch.hpp>
#include <cstdio>
#include <string>

#include "closed_loop.hpp"
#include "exo/scenario/scenario.hpp"

namespace {

exo::study::RunResult RunOn(const exo::study::Scenario& scenario, exo::control::ControllerKind kind,
                            bool device_limits) {
  exo::study::RunOptions options;
  options.controller = kind;
  if (!device_limits) {
    options.limits = exo::study::StudyLimits();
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
