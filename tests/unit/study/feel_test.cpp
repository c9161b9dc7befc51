// SPDX-License-Identifier: MIT
// The apparent mass where a user compares controllers (feel.hpp): the cheap excitation of
// `exo-study paper` and `exo-study sweep` agrees with the full transparency benchmark measured on a
// record of its own (afitsmc, admittance and the unpowered device on s1's pose, afitsmc on s3's);
// the paper's section and apparent_mass.json, with the retry under the study's limits; a sweep
// file's apparent_mass key parses and is refused
// when malformed; a two-case sweep writes the figure in its shard lines and the merge summarises
// it.
#include "feel.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "scratch_dir.hpp"
#include "sweep.hpp"

namespace fs = std::filesystem;
using exo::study::ApparentMass;
using exo::study::SweepError;

namespace {

struct Scratch : exo::testing::Scratch {
  Scratch() : exo::testing::Scratch("exo-feel-test-") {}
};

std::string Head(const std::string& more, const std::string& count = "2") {
  return std::string("[sweep]\nname = \"t\"\nscenarios = [\"") + EXO_SCENARIO_DIR +
         "/s1.toml\", \"" + EXO_SCENARIO_DIR +
         "/s2.toml\"]\ncontrollers = [\"gravity\"]\ncount = " + count +
         "\nseed = 5\nduration_s = 0.05\n" + more;
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The reference: the full benchmark (3 periods averaged) on a record that shares no sample with
// the cheap one. Its periods start after 7 s of settling, where the cheap period ends; the
// multisine is the same (seed 32). Not another seed: at 0.1 N a line the laws and the gearbox
// friction are not linear, so the figures belong to the excitation's phases, and another seed
// moves them by far more than 5 % while the cheap and full figures of one seed agree
// (docs/results.md has both). The linearity check and the breakaway do not enter the fitted mass
// or |Z| at 1 Hz.
exo::study::TransparencyOptions Reference() {
  exo::study::TransparencyOptions o;
  o.check_linearity = false;
  o.breakaway = false;
  o.settle_s = 7;
  return o;
}

// A figure the test knows to miss 5 %, with why (docs/results.md has the numbers).
struct KnownMiss {
  int axis;
  bool at_1hz;  // else the fitted mass
  double tolerance;
};

// Tolerance: 5 % of the reference, per axis, for the mass at 1 Hz and the fitted mass.
void CheckCheapAgainstFull(const char* scenario, const char* subject,
                           const std::vector<KnownMiss>& misses = {}) {
  const exo::study::Scenario s =
      exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/" + scenario + ".toml");
  const exo::study::TransparencySubject who = exo::study::ParseSubject(subject);
  const ApparentMass full = exo::study::MeasureApparentMass(s, who, Reference());
  const ApparentMass cheap = exo::study::MeasureApparentMass(s, who);
  REQUIRE_FALSE(full.faulted);
  REQUIRE_FALSE(cheap.faulted);
  const auto tolerance = [&](int axis, bool at_1hz) {
    for (const KnownMiss& m : misses) {
      if (m.axis == axis && m.at_1hz == at_1hz) return m.tolerance;
    }
    return 0.05;
  };
  for (int a = 0; a < 3; ++a) {
    std::printf(
        "feel %s %s axis %d: at 1 Hz full %.4g cheap %.4g kg (%+.1f %%); fitted full %.4g cheap "
        "%.4g kg (%+.1f %%)\n",
        scenario, subject, a, full.at_1hz_kg[a], cheap.at_1hz_kg[a],
        100 * (cheap.at_1hz_kg[a] / full.at_1hz_kg[a] - 1), full.fitted_kg[a], cheap.fitted_kg[a],
        100 * (cheap.fitted_kg[a] / full.fitted_kg[a] - 1));
    INFO(scenario << " " << subject << " axis " << a);
    CHECK(cheap.at_1hz_kg[a] == Approx(full.at_1hz_kg[a]).epsilon(tolerance(a, true)));
    CHECK(cheap.fitted_kg[a] == Approx(full.fitted_kg[a]).epsilon(tolerance(a, false)));
  }
}

}  // namespace

TEST_CASE("feel: the cheap apparent mass of afitsmc agrees with the full benchmark on s1",
          "[unit][study]") {
  CheckCheapAgainstFull("s1", "afitsmc");
}

// s3's y is the axis docs/results.md reports as missing the 25 % target. Its z at 1 Hz is the one
// known miss: 2 s of settling leave afitsmc's state short of where it stays from 7 s on, and the
// cheap period reads 7 % high (4.25 kg against 3.96-3.98 kg in each later period).
TEST_CASE("feel: the cheap apparent mass of afitsmc agrees with the full benchmark on s3",
          "[unit][study]") {
  CheckCheapAgainstFull("s3", "afitsmc", {{2, true, 0.10}});
}

TEST_CASE("feel: the cheap apparent mass of admittance agrees with the full benchmark on s1",
          "[unit][study]") {
  CheckCheapAgainstFull("s1", "admittance");
}

TEST_CASE("feel: the cheap apparent mass of the unpowered device agrees with the full one on s1",
          "[unit][study]") {
  CheckCheapAgainstFull("s1", "unpowered");
}

// The cells of the markdown table's row of `subject` (its name cell cut at the first space).
std::vector<std::string> RowOf(const std::string& md, const std::string& subject) {
  std::istringstream lines(md);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("| " + subject + " ", 0) != 0) continue;
    std::vector<std::string> cells;
    for (std::size_t at = 2; at < line.size();) {
      const std::size_t end = line.find(" |", at);
      if (end == std::string::npos) break;
      cells.push_back(line.substr(at, end - at));
      at = end + 3;
    }
    return cells;
  }
  return {};
}

// exo-study paper's section on s1 with three of its subjects: smc, whose default gains trip on the
// velocity limit with the device's limits at this excitation and are measured again with the
// study's (so do fitsmc's and afitsmc-paper's), gravity, which does not trip, and the unpowered
// device every row is a share of.
TEST_CASE("feel: the paper's apparent-mass section and apparent_mass.json", "[unit][study]") {
  using nlohmann::json;
  Scratch scratch;
  const std::vector<exo::study::Scenario> s1 = {
      exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/s1.toml")};
  const std::vector<std::string> names = {"smc", "gravity", "unpowered"};
  std::vector<exo::study::TransparencySubject> subjects;
  for (const std::string& name : names) subjects.push_back(exo::study::ParseSubject(name));
  const std::string out = scratch.dir.string();
  const std::string md = exo::study::RunPaperFeel(s1, subjects, out, 1, false);
  INFO(md);

  const json j = json::parse(Read(out + "/apparent_mass.json"));
  CHECK(j["excitation"]["periods"] == 1);
  CHECK(j["excitation"]["settle_s"] == 2.0);
  REQUIRE(j["scenarios"]["s1"].size() == names.size());
  const json& unpowered = j["scenarios"]["s1"]["unpowered"];
  REQUIRE(unpowered["at_1hz_kg"].size() == 3);
  CHECK(md.find("### s1\n\n| controller | fitted x [kg] |") != std::string::npos);
  for (const std::string& name : names) {
    INFO(name);
    REQUIRE(j["scenarios"]["s1"].contains(name));
    const json& entry = j["scenarios"]["s1"][name];
    CHECK_FALSE(entry.contains("fault"));
    const bool retried = name == "smc";
    CHECK(entry["limits"] == (retried ? "study" : "device"));
    CHECK(entry.contains("device_trip") == retried);
    const std::vector<std::string> row = RowOf(md, name);
    REQUIRE(row.size() == 10);
    if (retried) {
      REQUIRE(entry.contains("device_trip"));
      REQUIRE(entry["device_trip"].is_string());
      CHECK_FALSE(entry["device_trip"].get<std::string>().empty());
      CHECK(row[0] == name + " (study limits; " + entry["device_trip"].get<std::string>() +
                          " with the device's)");
    } else {
      CHECK(row[0] == name);
    }
    for (int a = 0; a < 3; ++a) {
      INFO("axis " << a);
      for (const char* key : {"fitted_kg", "at_1hz_kg"}) {
        REQUIRE(entry.contains(key));
        REQUIRE(entry[key][a].is_number());
        const double kg = entry[key][a].get<double>();
        CHECK(std::isfinite(kg));
        CHECK(kg > 0);
      }
      // The table's 3 significant digits against the JSON's 6.
      const double fitted = entry["fitted_kg"][a].get<double>();
      const double at_1hz = entry["at_1hz_kg"][a].get<double>();
      CHECK(std::stod(row[1 + a]) == Approx(fitted).epsilon(0.006));
      CHECK(std::stod(row[4 + a]) == Approx(at_1hz).epsilon(0.006));
      const std::string& share = row[7 + a];
      REQUIRE(share.size() > 2);
      CHECK(share.substr(share.size() - 2) == " %");
      CHECK(std::stod(share) ==
            Approx(100 * at_1hz / unpowered["at_1hz_kg"][a].get<double>()).epsilon(0.006));
    }
    CHECK(fs::exists(out + "/bode-s1-" + name + ".dat"));
  }
  CHECK_FALSE(fs::exists(out + "/bode-s1.png"));

  // Without the unpowered device there is nothing to take the share of.
  CHECK_THROWS_AS(exo::study::RunPaperFeel(s1, {subjects[1]}, out, 1, false),
                  std::invalid_argument);
}

TEST_CASE("feel: a sweep file's apparent_mass key", "[unit][study]") {
  Scratch scratch;
  CHECK_FALSE(exo::study::LoadSweep(scratch.Write("off.toml", Head(""))).apparent_mass);
  CHECK(exo::study::LoadSweep(scratch.Write("on.toml", Head("apparent_mass = true\n")))
            .apparent_mass);
  CHECK_FALSE(exo::study::LoadSweep(scratch.Write("no.toml", Head("apparent_mass = false\n")))
                  .apparent_mass);
  for (const char* bad :
       {"apparent_mass = 1\n", "apparent_mass = \"true\"\n", "apparent_mass = [true]\n"}) {
    const std::string file = scratch.Write("bad.toml", Head(bad));
    INFO(bad);
    CHECK_THROWS_WITH(exo::study::LoadSweep(file),
                      file + ":8: 'sweep.apparent_mass' must be true or false");
  }
}

TEST_CASE("feel: a two-case sweep writes the apparent mass and the merge summarises it",
          "[unit][study]") {
  Scratch scratch;
  const std::string sweep = scratch.Write("s.toml", Head("apparent_mass = true\n"));
  const std::string out = (scratch.dir / "out").string();
  const std::string shard = exo::study::RunShard({sweep, out, 0, 1, 1, {}});
  std::ifstream in(shard);
  std::string line;
  std::getline(in, line);  // the header
  int cases = 0;
  for (; std::getline(in, line); ++cases) {
    // The controller's figure in its run, then the unpowered device's after the runs.
    std::size_t at = 0;
    for (const char* key : {"\"apparent_mass\": {\"fitted_kg\": [",
                            "\"unpowered_apparent_mass\": {\"fitted_kg\": ["}) {
      at = line.find(key, at);
      INFO(line);
      REQUIRE(at != std::string::npos);
      const std::size_t mass = line.find("\"at_1hz_kg\": [", at);
      REQUIRE(mass != std::string::npos);
      double x = 0, y = 0, z = 0;
      REQUIRE(std::sscanf(line.c_str() + mass + 14, "%lf, %lf, %lf", &x, &y, &z) == 3);
      CHECK(x > 0);
      CHECK(y > 0);
      CHECK(z > 0);
    }
  }
  CHECK(cases == 2);
  exo::study::MergeShards({out, {shard}, false});
  const std::string summary = Read(out + "/summary.md");
  CHECK(summary.find("## Apparent mass at the cuff") != std::string::npos);
  CHECK(summary.find("| gravity | 2 of 2 | ") != std::string::npos);
  CHECK(summary.find("| unpowered | 2 of 2 | ") != std::string::npos);

  // Without the key: no figure in the lines, no section.
  const std::string plain = scratch.Write("p.toml", Head(""));
  const std::string plain_out = (scratch.dir / "plain").string();
  const std::string plain_shard = exo::study::RunShard({plain, plain_out, 0, 1, 1, {}});
  CHECK(Read(plain_shard).find("apparent_mass") == std::string::npos);
  exo::study::MergeShards({plain_out, {plain_shard}, false});
  CHECK(Read(plain_out + "/summary.md").find("Apparent mass") == std::string::npos);
}
