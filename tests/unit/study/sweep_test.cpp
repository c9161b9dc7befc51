// SPDX-License-Identifier: MIT
// Population sweeps: the shipped sweep loads; a case is a pure function of (file, index) whose
// values follow the file's distributions and grids; bad sweep files are rejected with the file
// and the line; merge refuses missing, duplicated, foreign and malformed shards and otherwise
// gives the same bytes whatever the sharding; the sweep tuner runs its budget.
#include "sweep.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scratch_dir.hpp"

namespace fs = std::filesystem;
using exo::study::LoadSweep;
using exo::study::SweepError;

namespace {

struct Scratch : exo::testing::Scratch {
  Scratch() : exo::testing::Scratch("exo-sweep-test-") {}
};

std::string Head(const std::string& more = "", const std::string& count = "8") {
  return std::string("[sweep]\nname = \"t\"\nscenarios = [\"") + EXO_SCENARIO_DIR +
         "/s1.toml\", \"" + EXO_SCENARIO_DIR +
         "/s2.toml\"]\ncontrollers = [\"gravity\"]\ncount = " + count +
         "\nseed = 5\nduration_s = 0.05\n" + more;
}

std::string ErrorOf(const Scratch& scratch, const std::string& text) {
  try {
    LoadSweep(scratch.Write("bad.toml", text));
  } catch (const SweepError& e) {
    return e.what();
  }
  return "";
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string MergeError(const std::string& out, const std::vector<std::string>& shards) {
  try {
    exo::study::MergeShards({out, shards, false});
  } catch (const SweepError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("the population sweep loads: 2000 cases of every controller", "[unit][study]") {
  const exo::study::Sweep sweep = LoadSweep(EXO_SWEEP_DIR "/population.toml");
  CHECK(sweep.name == "population");
  CHECK(sweep.count == 2000);
  CHECK(sweep.scenarios.size() == 3);
  CHECK(sweep.controllers.size() == 8);
  CHECK(sweep.parameters.size() == exo::study::SweepParameterNames().size());
  CHECK(sweep.fingerprint.size() == 16);
}

TEST_CASE("a sweep case is a pure function of the file and its index", "[unit][study]") {
  Scratch scratch;
  const std::string text = Head(
      "[parameters]\nmass_scale = { uniform = [0.7, 1.4] }\n"
      "hand_stiffness_nm = { log_uniform = [100.0, 1000.0] }\n"
      "sensor_bias_x_n = { normal = [0.0, 0.1], min = -0.3, max = 0.3 }\n"
      "cuff_damping_nsm = { grid = [10.0, 20.0, 40.0] }\n"
      "force_amplitude_scale = { value = 2.0 }\n",
      "3000");
  const exo::study::Sweep sweep = LoadSweep(scratch.Write("a.toml", text));
  // Parameters are kept in SweepParameterNames() order, whatever the file's order.
  REQUIRE(sweep.parameters.size() == 5);
  CHECK(exo::study::SweepParameterNames()[static_cast<std::size_t>(sweep.parameters[2].id)] ==
        "cuff_damping_nsm");
  const exo::study::Scenario s1 = exo::study::LoadScenario(EXO_SCENARIO_DIR "/s1.toml");
  const exo::study::Scenario s2 = exo::study::LoadScenario(EXO_SCENARIO_DIR "/s2.toml");
  double mass_sum = 0, log_stiffness_sum = 0, bias_squares = 0;
  const double grid[] = {10, 20, 40};
  for (std::size_t i = 0; i < sweep.count; ++i) {
    const exo::study::SweepCase c = exo::study::MakeCase(sweep, i);
    // Scenarios, then the grid, walked in mixed radix by the index.
    REQUIRE(c.base == static_cast<int>(i % 2));
    REQUIRE(c.scenario.cuff_damping_nsm == grid[(i / 2) % 3]);
    const exo::study::Scenario& base = c.base == 0 ? s1 : s2;
    // Values land in the scenario: _scale multiplies, the others replace.
    REQUIRE(c.scenario.mass_scale == base.mass_scale * c.values[0]);
    REQUIRE(c.scenario.hand_stiffness_nm == c.values[1]);
    REQUIRE(c.scenario.force[0].amplitude_n == 2.0 * base.force[0].amplitude_n);
    REQUIRE(c.scenario.duration_s == 0.05);
    REQUIRE(c.values[0] >= 0.7);
    REQUIRE(c.values[0] <= 1.4);
    REQUIRE(c.values[1] >= 100.0);
    REQUIRE(c.values[1] <= 1000.0);
    REQUIRE(c.values[2] == c.scenario.cuff_damping_nsm);
    REQUIRE(std::abs(c.values[3]) <= 0.3);
    REQUIRE(c.scenario.sensor_bias_n.x() == c.values[3]);
    mass_sum += c.values[0];
    log_stiffness_sum += std::log(c.values[1]);
    bias_squares += c.values[3] * c.values[3];
  }
  // The distributions' moments within about four standard errors at 3000 cases.
  const double n = static_cast<double>(sweep.count);
  CHECK(mass_sum / n == Approx(1.05).margin(0.015));                      // (0.7 + 1.4) / 2
  CHECK(log_stiffness_sum / n == Approx(std::log(316.23)).margin(0.05));  // log-uniform: mean log
  CHECK(std::sqrt(bias_squares / n) == Approx(0.1).margin(0.006));        // clamping at 3 sigma

  // The same index gives the same case, also from a second load; each case has its own noise.
  const exo::study::Sweep again = LoadSweep(scratch.Write("b.toml", text));
  CHECK(exo::study::MakeCase(again, 17).values == exo::study::MakeCase(sweep, 17).values);
  CHECK(exo::study::MakeCase(again, 17).scenario.seed ==
        exo::study::MakeCase(sweep, 17).scenario.seed);
  CHECK(exo::study::MakeCase(sweep, 17).scenario.seed !=
        exo::study::MakeCase(sweep, 18).scenario.seed);
  CHECK(sweep.fingerprint == again.fingerprint);
  // A parameter's value does not depend on which other parameters the file has.
  const exo::study::Sweep fewer = LoadSweep(scratch.Write(
      "c.toml", Head("[parameters]\nhand_stiffness_nm = { log_uniform = [100.0, 1000.0] }\n")));
  CHECK(exo::study::MakeCase(fewer, 17).values[0] == exo::study::MakeCase(sweep, 17).values[1]);
  CHECK(fewer.fingerprint != sweep.fingerprint);
}

TEST_CASE("a bad sweep file is rejected with its file and line", "[unit][study]") {
  Scratch scratch;
  const std::string file = (scratch.dir / "bad.toml").string();
  struct Row {
    std::string text, message;
  };
  const Row rows[] = {
      {"[sweep]\nname = \"t\"\n", ":1: missing required key 'sweep.scenarios'"},
      {Head("colour = 3\n"), ":8: unknown key 'sweep.colour'"},
      {Head() + "[parameters]\nheight = { value = 1.0 }\n", ":9: unknown key 'parameters.height'"},
      {Head("", "0"), ":5: 'sweep.count' must be an integer from 1 to 10000000"},
      {Head("", "2.0"), ":5: 'sweep.count' must be an integer from 1 to 10000000"},
      {Head("", "1e300"), ":5: 'sweep.count' must be an integer from 1 to 10000000"},
      {Head() + "[parameters]\nmass_scale = { uniform = [1.4, 0.7] }\n",
       ":9: 'parameters.mass_scale.uniform' must be [low, high]"},
      {Head() + "[parameters]\nmass_scale = { uniform = [0.7] }\n",
       ":9: 'parameters.mass_scale.uniform' must be an array of 2 numbers"},
      {Head() + "[parameters]\nmass_scale = { uniform = [0.7, 9.0] }\n",
       ":9: 'parameters.mass_scale.uniform[1]' must lie in [0.2, 5]"},
      {Head() + "[parameters]\nhand_damping_nsm = { log_uniform = [0.0, 9.0] }\n",
       ":9: 'parameters.hand_damping_nsm.log_uniform' must be positive"},
      {Head() + "[parameters]\nmass_scale = { uniform = [0.7, 1.0], grid = [1.0] }\n",
       ":9: 'parameters.mass_scale' must have exactly one of"},
      {Head() + "[parameters]\nmass_scale = { grid = [] }\n",
       ":9: 'parameters.mass_scale.grid' must hold 1 to 1000 numbers"},
      {Head() + "[parameters]\nmass_scale = { uniform = [0.7, 1.0], min = 0.8 }\n",
       ":9: 'parameters.mass_scale': min and max belong to a normal distribution"},
      {Head() + "[parameters]\nsensor_noise_n = { normal = [0.05, -1.0] }\n",
       ":9: 'parameters.sensor_noise_n.normal[1]' (deviation) must not be negative"},
      {Head() + "[parameters]\nmass_scale = 1.2\n", ":9: 'parameters.mass_scale' must be a table"},
      {"[sweep]\nname = \"t\"\nscenarios = [\"missing.toml\"]\ncontrollers = [\"gravity\"]\n"
       "count = 1\nseed = 1\n",
       ":3: scenario 'missing.toml': "},
      {std::string("[sweep]\nname = \"t\"\nscenarios = [\"") + EXO_SCENARIO_DIR +
           "/s1.toml\"]\ncontrollers = [\"gravity\", \"magic\"]\ncount = 1\nseed = 1\n",
       ":4: unknown controller 'magic'"},
      {std::string("[sweep]\nname = \"t\"\nscenarios = [\"") + EXO_SCENARIO_DIR +
           "/s1.toml\"]\ncontrollers = [\"smc\", \"smc\"]\ncount = 1\nseed = 1\n",
       ":4: controller 'smc' is named twice"},
      {"[sweep\n", ":1: "},
  };
  for (const Row& row : rows) {
    INFO(row.text);
    const std::string error = ErrorOf(scratch, row.text);
    CHECK(error.rfind(file + row.message, 0) == 0);
  }
  CHECK_THROWS_WITH(LoadSweep((scratch.dir / "nothing.toml").string()),
                    Catch::Contains("cannot open sweep file"));
}

TEST_CASE("merge gives the same bytes for any sharding and refuses bad shards", "[unit][study]") {
  Scratch scratch;
  const std::string sweep_path =
      scratch.Write("s.toml", Head("[parameters]\nmass_scale = { uniform = [0.7, 1.4] }\n", "6"));
  const std::string one = (scratch.dir / "one").string();
  const std::string two = (scratch.dir / "two").string();
  const std::string single = exo::study::RunShard({sweep_path, one, 0, 1, 1, {}});
  const std::string first = exo::study::RunShard({sweep_path, two, 0, 2, 2, {}});
  const std::string second = exo::study::RunShard({sweep_path, two, 1, 2, 1, {}});
  CHECK(fs::path(second).filename() == "shard-1-of-2.jsonl");
  CHECK_FALSE(fs::exists(second + ".partial"));
  exo::study::MergeShards({one, {single}, false});
  exo::study::MergeShards({two, {second, first}, false});
  CHECK(Read(one + "/cases.jsonl") == Read(two + "/cases.jsonl"));
  CHECK(Read(one + "/summary.md") == Read(two + "/summary.md"));
  CHECK(Read(one + "/summary.md").find("| gravity | ") != std::string::npos);

  const std::string out = (scratch.dir / "bad").string();
  CHECK(MergeError(out, {first}) ==
        "missing 3 of 6 cases (1, 3, 5); shard 1 of 2 (shard-1-of-2.jsonl) lacks 3: rerun those "
        "shards (scripts/sweep-local or sweep-slurm resume)");
  CHECK(MergeError(out, {first, first}) == first + ":1: shard 0 of 2 is given twice");
  // A case line copied into another file of the same shard.
  const std::vector<std::string> lines = Lines(first);
  REQUIRE(lines.size() == 4);  // the header and cases 0, 2, 4
  const std::string copy = scratch.Write("copy.jsonl", Read(first) + lines[1] + "\n");
  CHECK(MergeError(out, {copy, second}) ==
        "case 0 appears twice: " + copy + ":5 and " + copy + ":2");
  // A line that is not JSON, and a case in the wrong shard.
  const std::string header = lines[0] + "\n";
  const std::string garbage = scratch.Write("garbage.jsonl", header + "{\"case\": 0,\n");
  CHECK(MergeError(out, {garbage, second}).rfind(garbage + ":2: not JSON", 0) == 0);
  const std::string wrong = scratch.Write("wrong.jsonl", header + Lines(second)[1] + "\n");
  CHECK(MergeError(out, {wrong}) == wrong + ":2: case 1 does not belong to shard 0 of 2");
  // A shard of another sweep (its file differs, so its fingerprint does).
  const std::string other_sweep =
      scratch.Write("o.toml", Head("[parameters]\nmass_scale = { uniform = [0.7, 1.5] }\n", "6"));
  const std::string foreign =
      exo::study::RunShard({other_sweep, (scratch.dir / "other").string(), 1, 2, 1, {}});
  CHECK(MergeError(out, {first, foreign}).rfind(foreign + ":1: the fingerprint", 0) == 0);
  // Shards of another law: a changed inertia_factor, the passivity layer or the oscillation
  // monitor off.
  exo::study::ShardOptions inertia{sweep_path, (scratch.dir / "inertia").string(), 1, 2, 1, {}};
  inertia.law.inertia_factor = 1;
  const std::string inertia_shard = exo::study::RunShard(inertia);
  CHECK(
      MergeError(out, {first, inertia_shard}).rfind(inertia_shard + ":1: the inertia_factor", 0) ==
      0);
  // ... and its runs are of that law (afitsmc's: gravity compensation feeds no inertia forward):
  // the same case, other metrics.
  std::string afitsmc_text = Head("", "2");
  afitsmc_text.replace(afitsmc_text.find("\"gravity\""), 9, "\"afitsmc\"");
  const std::string afitsmc_sweep = scratch.Write("a.toml", afitsmc_text);
  exo::study::ShardOptions afitsmc_shard{
      afitsmc_sweep, (scratch.dir / "law0").string(), 0, 1, 1, {}};
  const std::string law0 = exo::study::RunShard(afitsmc_shard);
  afitsmc_shard.out_dir = (scratch.dir / "law1").string();
  afitsmc_shard.law.inertia_factor = 1;
  const std::string law1 = exo::study::RunShard(afitsmc_shard);
  REQUIRE(Lines(law0).size() == 3);
  REQUIRE(Lines(law1).size() == 3);
  // The runs' metrics, not only their analysis (which the factor changes too).
  const auto field = [](const std::string& line, const std::string& key) {
    const std::size_t at = line.find("\"" + key + "\": ");
    REQUIRE(at != std::string::npos);
    return line.substr(at, line.find(',', at) - at);
  };
  CHECK(field(Lines(law0)[1], "ise") != field(Lines(law1)[1], "ise"));
  CHECK(field(Lines(law0)[1], "vibration_nm") != field(Lines(law1)[1], "vibration_nm"));
  // The force cutoff reaches the runs too: the low-pass changes what the motors buzz with.
  afitsmc_shard.out_dir = (scratch.dir / "law2").string();
  afitsmc_shard.law.inertia_factor = -1;
  afitsmc_shard.law.force_cutoff_hz = 60;
  const std::string law2 = exo::study::RunShard(afitsmc_shard);
  REQUIRE(Lines(law2).size() == 3);
  CHECK(field(Lines(law0)[1], "vibration_nm") != field(Lines(law2)[1], "vibration_nm"));
  CHECK(Lines(law2)[0].find("\"force_cutoff_hz\": 60") != std::string::npos);
  exo::study::ShardOptions layer{sweep_path, (scratch.dir / "layer").string(), 1, 2, 1, {}};
  layer.law.passivity_layer = false;
  const std::string layer_shard = exo::study::RunShard(layer);
  CHECK(MergeError(out, {first, layer_shard}).rfind(layer_shard + ":1: the passivity layer", 0) ==
        0);
  exo::study::ShardOptions monitor{sweep_path, (scratch.dir / "monitor").string(), 1, 2, 1, {}};
  monitor.law.oscillation_monitor = false;
  const std::string monitor_shard = exo::study::RunShard(monitor);
  CHECK(Lines(monitor_shard)[0].find("\"oscillation_monitor\": false") != std::string::npos);
  CHECK(MergeError(out, {first, monitor_shard})
            .rfind(monitor_shard + ":1: the oscillation monitor", 0) == 0);
  exo::study::ShardOptions cutoff{sweep_path, (scratch.dir / "cutoff").string(), 1, 2, 1, {}};
  cutoff.law.force_cutoff_hz = 60;
  const std::string cutoff_shard = exo::study::RunShard(cutoff);
  CHECK(MergeError(out, {first, cutoff_shard}).rfind(cutoff_shard + ":1: the force_cutoff_hz", 0) ==
        0);
  // A law option that differs past the ninth digit is written exactly: such shards are another
  // law, and the header reads back as the option given.
  exo::study::ShardOptions coarse{sweep_path, (scratch.dir / "coarse").string(), 0, 2, 1, {}};
  coarse.law.inertia_factor = 0.1;
  const std::string coarse_shard = exo::study::RunShard(coarse);
  exo::study::ShardOptions fine{sweep_path, (scratch.dir / "fine").string(), 1, 2, 1, {}};
  fine.law.inertia_factor = 0.1 + 1e-12;
  const std::string fine_shard = exo::study::RunShard(fine);
  CHECK(Lines(coarse_shard)[0].find("\"inertia_factor\": 0.1,") != std::string::npos);
  CHECK(Lines(fine_shard)[0].find("\"inertia_factor\": 0.10000000000100001,") != std::string::npos);
  CHECK(
      MergeError(out, {coarse_shard, fine_shard}).rfind(fine_shard + ":1: the inertia_factor", 0) ==
      0);
  inertia.shard = 0;
  inertia.law.passivity_layer = false;
  const std::string both_first = exo::study::RunShard(inertia);
  inertia.shard = 1;
  const std::string both_second = exo::study::RunShard(inertia);
  REQUIRE(MergeError((scratch.dir / "both").string(), {both_first, both_second}).empty());
  CHECK(Read((scratch.dir / "both/summary.md").string())
            .find(", every law's inertia_factor 1 by `--inertia-factor`, afitsmc without its "
                  "passivity layer).") != std::string::npos);
  // Names come from files: a quote in the sweep's name is escaped in the shard's JSON.
  std::string quoted_text = Head("", "2");
  quoted_text.replace(quoted_text.find("\"t\""), 3, "'a \"quoted\" \\ name'");
  const std::string quoted = scratch.Write("q.toml", quoted_text);
  const std::string quoted_shard =
      exo::study::RunShard({quoted, (scratch.dir / "q").string(), 0, 1, 1, {}});
  CHECK(MergeError((scratch.dir / "q").string(), {quoted_shard}).empty());
  CHECK(Read((scratch.dir / "q/summary.md").string()).find("# Sweep a \"quoted\" \\ name:") == 0);
  CHECK(MergeError(out, {(scratch.dir / "none.jsonl").string()}) ==
        (scratch.dir / "none.jsonl").string() + ": cannot open shard file");
}

TEST_CASE("sweep statistics: quantiles, objectives and the tuner's budget", "[unit][study]") {
  using exo::study::Quantile;
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(Quantile({1, 2, 3, 4}, 0.5) == Approx(2.5));
  CHECK(Quantile({1, 2, 3, 4}, 0.95) == Approx(3.85));  // 3 + 0.85 (4 - 3)
  CHECK(Quantile({1, 2, 3, inf}, 0.95) == inf);
  CHECK(Quantile({1, 2, 3, inf}, 0.5) == Approx(2.5));
  CHECK(exo::study::Statistic({4, 1, 3, 2}, exo::study::SweepObjective::Stat::kWorst) == 4);
  CHECK(exo::study::Statistic({4, 1, 3, 2}, exo::study::SweepObjective::Stat::kMean) == 2.5);
  CHECK(exo::study::ParseSweepObjective("worst:peak_force").stat ==
        exo::study::SweepObjective::Stat::kWorst);
  CHECK_THROWS_WITH(exo::study::ParseSweepObjective("p50:ise"), Catch::Contains("STAT must be"));
  CHECK_THROWS_WITH(exo::study::ParseSweepObjective("p95:speed"),
                    Catch::Contains("METRIC must be"));

  Scratch scratch;
  const exo::study::Sweep sweep = LoadSweep(scratch.Write("t.toml", Head("", "3")));
  const exo::study::TuneResult result =
      exo::study::TuneOnSweep(sweep, exo::control::ControllerKind::kPassivity,
                              exo::study::ParseSweepObjective("p95:ise"), 3, 1, 1);
  CHECK(result.evaluations == 3);
  CHECK(std::isfinite(result.default_objective));
  CHECK(result.objective <= result.default_objective);
  CHECK(result.gains.size() == 3);
}
