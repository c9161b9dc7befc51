// SPDX-License-Identifier: MIT
// The passivity layer on the interaction port (firmware/control/port_tank.hpp) in the closed loop:
// a deliberately active law, the wearable AFITSMC with the inertia fed forward (kappa = 1, the
// positive acceleration feedback that made the cuff's mode unstable) on s1 with a lightly damped
// cuff (5 N s/m), trips the device without the layer and runs without a trip behind it.
#include <catch2/catch.hpp>
#include <cstdio>
#include <string>

#include "closed_loop.hpp"
#include "exo/scenario/scenario.hpp"

namespace {

exo::study::RunResult RunActiveLaw(bool layer) {
  exo::study::Scenario scenario =
      exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/s1.toml");
  scenario.cuff_damping_nsm = 5.0;
  exo::study::RunOptions options;
  options.controller = exo::control::ControllerKind::kAfitsmc;
  options.params.sliding.wearable_inertia_factor = 1.0;
  options.params.sliding.port.enabled = layer;
  options.keep_samples = false;
  return exo::study::RunInProcess(scenario, options);
}

}  // namespace

TEST_CASE("port layer: an active law trips the device without the layer and not behind it",
          "[unit][study][port][long]") {
  const auto without = RunActiveLaw(false);
  const auto with = RunActiveLaw(true);
  std::printf(
      "kappa = 1, cuff 5 N s/m: without the layer fault at tick %ld (%s); with it fault tick %ld, "
      "peak cuff force %.2f N, port tank min %.4f J, acted in %u ticks from %.3f s\n",
      without.fault_tick, exo::app::FaultCauseName(without.fault_cause), with.fault_tick,
      with.metrics.peak_force, with.port_energy_min_j, with.port_acted_ticks,
      with.port_first_acted_s);
  CHECK(without.fault_tick >= 0);
  CHECK(with.fault_tick < 0);
  CHECK(with.ticks == 10000U);
  REQUIRE(with.port_layer);
  CHECK(with.port_acted_ticks > 0);  // it was the layer that held the loop
  CHECK(with.metrics.peak_force < 50.0);
}

TEST_CASE("port layer: the wearable law runs s1-s3 without the layer acting",
          "[unit][study][port][long]") {
  for (const char* name : {"s1", "s2", "s3"}) {
    const exo::study::Scenario scenario =
        exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/" + name + ".toml");
    exo::study::RunOptions options;
    options.controller = exo::control::ControllerKind::kAfitsmc;
    options.keep_samples = false;
    const auto run = exo::study::RunInProcess(scenario, options);
    INFO(name);
    REQUIRE(run.port_layer);
    CHECK(run.fault_tick < 0);
    CHECK(run.port_acted_ticks == 0U);
    CHECK(run.port_energy_min_j > 0.5 * options.params.sliding.port.capacity_j);
  }
}
