// SPDX-License-Identifier: MIT
// Scenario files: the shipped ones load with the paper's values; malformed, incomplete or unknown
// content is rejected with the file, the line and the key.
#include "exo/scenario/scenario.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "closed_loop.hpp"

using exo::study::ParseScenario;
using exo::study::ScenarioError;

namespace {

const char* kMinimal = R"(name = "t"
[initial]
q = [0, 0, 0, 0, 0]
qd = [0, 0, 0, 0, 0]
[[force]]
axis = "x"
kind = "sin"
amplitude_n = 1.0
)";

std::string ErrorOf(const std::string& text) {
  try {
    ParseScenario(text, "bad.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("the paper's scenarios load with the paper's values", "[unit][study]") {
  const auto s1 = exo::study::LoadScenario(EXO_SCENARIO_DIR "/s1.toml");
  CHECK(s1.name == "s1");
  CHECK(s1.duration_s == 10.0);
  CHECK(s1.q0[0] == 0.4);
  CHECK(s1.qd0[2] == -1.5);
  // f_h = [sin(t) u(t-2), -0.2 sin(t) u(t-1), 0.2 sin(t) u(t)]
  for (const double t : {0.5, 1.5, 2.5, 7.0}) {
    const Eigen::Vector3d f = s1.VoluntaryForce(t);
    CHECK(f[0] == Approx(t >= 2 ? std::sin(t) : 0.0));
    CHECK(f[1] == Approx(t >= 1 ? -0.2 * std::sin(t) : 0.0));
    CHECK(f[2] == Approx(0.2 * std::sin(t)));
  }
  const auto s2 = exo::study::LoadScenario(EXO_SCENARIO_DIR "/s2.toml");
  CHECK(s2.q0 == s2.qd0);  // the paper gives the same vector for both
  CHECK(s2.VoluntaryForce(4.5)[2] == Approx(-1.5 * std::sin(4.5)));
  CHECK(s2.VoluntaryForce(4.5)[1] == 0.0);
  const auto s3 = exo::study::LoadScenario(EXO_SCENARIO_DIR "/s3.toml");
  CHECK(s3.length_scale == 1.1);
  CHECK(s3.VoluntaryForce(3.0)[2] == 1.0);
  CHECK(s3.q0.isZero());
  const auto tune = exo::study::LoadScenario(EXO_SCENARIO_DIR "/tune.toml");
  CHECK(tune.name == "tune");
  CHECK(ParseScenario(kMinimal, "minimal.toml").force.size() == 1);
}

TEST_CASE("bad scenario files are rejected with file, line and key", "[unit][study]") {
  struct Case {
    std::string text;
    std::string expected;
  };
  const std::string base = kMinimal;
  // Top-level keys must come before the first table header (TOML): insert after line 1.
  auto top = [&](const std::string& line) {
    return "name = \"t\"\n" + line + base.substr(base.find('\n') + 1);
  };
  const Case cases[] = {
      {"name = \"t\"\n", "bad.toml:1: missing required key 'initial'"},
      {top("colour = 3\n"), "bad.toml:2: unknown key 'colour'"},
      {base + "colour = 3\n", "bad.toml:9: unknown key 'force[0].colour'"},
      {base + "[plant]\nlength_scale = -1\n", "bad.toml:10: 'plant.length_scale' must be positive"},
      {base + "[plant]\nlenght_scale = 1.1\n", "bad.toml:10: unknown key 'plant.lenght_scale'"},
      {top("duration_s = \"ten\"\n"), "bad.toml:2: 'duration_s' must be a number"},
      {top("duration_s = 0\n"), "bad.toml:2: 'duration_s' must be positive"},
      {base + "[[force]]\naxis = \"w\"\nkind = \"sin\"\namplitude_n = 1\n",
       "bad.toml:10: 'force[1].axis' must be"},
      {base + "[[force]]\naxis = \"x\"\nkind = \"sin\"\n",
       "bad.toml:9: missing required key 'force[1].amplitude_n'"},
      {"name = \"t\"\n[initial]\nq = [0, 0, 0]\nqd = [0, 0, 0, 0, "
       "0]\n[[force]]\naxis=\"x\"\nkind=\"sin\"\namplitude_n=1\n",
       "bad.toml:3: 'initial.q' must be an array of 5 numbers"},
      {"name = \"t\"\n[initial\n", "bad.toml:2:"},
      {base + "[sensor]\nseed = -4\n", "bad.toml:10: 'sensor.seed' must be a non-negative integer"},
      // A float where an integer belongs is refused, however large (a fuzz finding: 1e100).
      {base + "[sensor]\nseed = 2.0\n",
       "bad.toml:10: 'sensor.seed' must be a non-negative integer"},
      {base + "[faults]\nsilent_motor = 8.9e109\n",
       "bad.toml:10: 'faults.silent_motor' must be a joint, 1 to 5"},
      {base + "[faults]\ngarbage_per_tick = 1e300\n",
       "bad.toml:10: 'faults.garbage_per_tick' must be an integer, 0 to 50"},
      {base + "[faults]\nsensor_offset_z_n = 900\n",
       "bad.toml:10: 'faults.sensor_offset_z_n' must be in [-500, 500] N"},
      {base + "[faults]\nsensor_offset_x_n = \"20\"\n",
       "bad.toml:10: 'faults.sensor_offset_x_n' must be a number"},
      {base + "start_s = 5.0\nend_s = 4.0\n", "bad.toml:10: 'force[0].end_s' must be after"},
      {top("force_period_s = -600\n"), "bad.toml:2: 'force_period_s' must be positive"},
      {base + "[plant]\nstop_low_rad = [0, 0, 0, 0, 1]\nstop_high_rad = [1, 1, 1, 1, 1]\n",
       "bad.toml:9: every plant.stop_low_rad must be below"},
  };
  for (const Case& c : cases) {
    const std::string error = ErrorOf(c.text);
    INFO("input:\n" << c.text << "\nerror: " << error);
    CHECK(error.rfind(c.expected, 0) == 0);
  }
  CHECK_THROWS_AS(exo::study::LoadScenario("/nonexistent/s9.toml"), ScenarioError);
}

TEST_CASE("force terms end, and a force period repeats the block exactly", "[unit][study]") {
  const std::string text = std::string("name = \"t\"\nforce_period_s = 10.0\n") +
                           std::string(kMinimal).substr(std::string(kMinimal).find('\n') + 1) +
                           "frequency_rad_s = 1.0\nstart_s = 2.0\nend_s = 4.0\n";
  const exo::study::Scenario s = ParseScenario(text, "blocks.toml");
  CHECK(s.VoluntaryForce(1.0).norm() == 0.0);
  CHECK(s.VoluntaryForce(3.0)[0] == Approx(std::sin(3.0)));
  CHECK(s.VoluntaryForce(5.0).norm() == 0.0);
  for (const double t : {2.5, 3.0, 3.9}) {
    CHECK(s.VoluntaryForce(t + 10.0)[0] == Approx(s.VoluntaryForce(t)[0]).margin(1e-12));
    CHECK(s.VoluntaryForce(t + 20.0)[0] == Approx(s.VoluntaryForce(t)[0]).margin(1e-12));
  }
  const exo::study::Scenario endurance =
      exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/endurance.toml");
  CHECK(endurance.duration_s == 1800.0);
  CHECK(endurance.force_period_s == 600.0);
  CHECK(endurance.stop_high_rad[1] < 0.5);
}

TEST_CASE("the in-process closed loop is deterministic and sees every frame", "[unit][study]") {
  auto s1 = exo::study::LoadScenario(EXO_SCENARIO_DIR "/s1.toml");
  s1.duration_s = 2.0;
  exo::study::RunOptions options;
  options.controller = exo::control::ControllerKind::kAfitsmc;
  const auto a = exo::study::RunInProcess(s1, options);
  const auto b = exo::study::RunInProcess(s1, options);
  REQUIRE(a.finite);
  CHECK(a.ticks == 2000);
  CHECK(a.incomplete_ticks == 0);
  CHECK(a.ticks_over_budget == 0);
  // Bus 0: SYNC + 3 commands + 3 replies; bus 1 adds the two sensor frames (worst-case bits).
  CHECK(a.max_bus_bits == 65 + 2 * 2 * 135 + 2 * 135);
  CHECK(a.metrics.ise == b.metrics.ise);
  CHECK(a.samples.back().q == b.samples.back().q);
  // Gravity compensation alone is worse than the paper's controller on this scenario.
  options.controller = exo::control::ControllerKind::kGravity;
  const auto floor = exo::study::RunInProcess(s1, options);
  CHECK(floor.metrics.ise > a.metrics.ise);
}
