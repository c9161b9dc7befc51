// SPDX-License-Identifier: MIT
// The study with the device's full limits (docs/safety.md): the shipped zero-force controllers run
// the paper's scenarios and the tuning scenario without a trip, and no command the actuators
// decode leaves its motor's range or moves faster than the torque-rate limit. The paper's SMC
// gains, which the study's tables run with the limits off, trip them at once.
#include <catch2/catch.hpp>
#include <cstdio>
#include <string>

#include "closed_loop.hpp"
#include "exo/scenario/scenario.hpp"

namespace {

exo::study::RunResult RunWithDeviceLimits(const std::string& scenario_name,
                                          exo::control::ControllerKind kind) {
  exo::study::RunOptions options;
  options.controller = kind;
  options.keep_samples = false;
  return exo::study::RunInProcess(
      exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/" + scenario_name + ".toml"),
      options);
}

}  // namespace

TEST_CASE("with the device's limits the shipped controllers trip nothing on s1-s3 and tune",
          "[unit][study][device][long]") {
  const exo::app::DeviceDescription device;
  // The rate limit over a 1 ms tick, plus one step of the MIT torque field (12 bits over +-18 N m):
  // the actuators decode the command from the wire.
  const double max_step_nm =
      static_cast<double>(device.torque_rate_limit_nm_s) * 1e-3 + 36.0 / 4095.0;
  for (const auto kind :
       {exo::control::ControllerKind::kAfitsmc, exo::control::ControllerKind::kPassivity,
        exo::control::ControllerKind::kAdmittance, exo::control::ControllerKind::kGravity}) {
    for (const char* scenario : {"s1", "s2", "s3", "tune"}) {
      const exo::study::RunResult r = RunWithDeviceLimits(scenario, kind);
      std::printf("device limits: %-10s %-4s fault %s at %ld, ISE %.4f, largest step %.3f N m\n",
                  exo::control::ControllerName(kind), scenario,
                  exo::app::FaultCauseName(r.fault_cause), r.fault_tick, r.metrics.ise,
                  r.max_command_step_nm);
      INFO(exo::control::ControllerName(kind) << " on " << scenario);
      CHECK(r.fault_tick < 0);
      CHECK(r.max_command_nm <= 18.0);
      CHECK(r.max_command_step_nm <= max_step_nm);
    }
  }
}

TEST_CASE("with the device's limits the paper's SMC gains trip at once",
          "[unit][study][device][long]") {
  const exo::study::RunResult r = RunWithDeviceLimits("s1", exo::control::ControllerKind::kSmc);
  CHECK(r.fault_tick >= 0);
  CHECK(r.fault_tick < 100);
}
