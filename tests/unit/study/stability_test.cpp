// SPDX-License-Identifier: MIT
// The stability analysis (sim-host/study/stability.hpp, issue 31): on a 1-DOF mass with a PD law
// and one tick of delay its eigenvalues are the roots of the characteristic polynomial written by
// hand; negative damping and acceleration feedback above the mass are found unstable; and on the
// 5-DOF coupled system the inertia feed-forward's bound shows.
#include "stability.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "exo/scenario/scenario.hpp"

namespace {

using Eigen::MatrixXd;
using exo::study::ClosedLoopMatrix;
using exo::study::DiscretePlant;
using exo::study::LinearController;
constexpr double kT = 1e-3;
constexpr double kPi = 3.14159265358979323846;

// m x'' = u - k x - b x', y = (x, x').
DiscretePlant MassSpringDamper(double m, double k, double b) {
  MatrixXd a(2, 2), bu(2, 1);
  a << 0, 1, -k / m, -b / m;
  bu << 0, 1 / m;
  return exo::study::DiscretiseZoh(a, bu, MatrixXd::Identity(2, 2), kT);
}

// u = -kp x - kd x', no state.
LinearController Pd(double kp, double kd) {
  LinearController c{MatrixXd::Zero(0, 0), MatrixXd::Zero(0, 2), MatrixXd::Zero(1, 0),
                     MatrixXd(1, 2)};
  c.d << -kp, -kd;
  return c;
}

// u = kappa m a^, a^ the firmware's estimator: a+ = (1 - alpha) a + alpha (v - v_prev) / T,
// states (v_prev, a), the updated estimate used in the tick.
LinearController AccelerationFeedback(double kappa, double m, double cutoff_hz) {
  const double alpha = 1 - std::exp(-2 * kPi * cutoff_hz * kT);
  LinearController c;
  c.a = MatrixXd(2, 2);
  c.a << 0, 0, -alpha / kT, 1 - alpha;
  c.b = MatrixXd(2, 2);
  c.b << 0, 1, 0, alpha / kT;
  c.c = kappa * m * c.a.row(1);
  c.d = kappa * m * c.b.row(1);
  return c;
}

exo::study::StabilityResult Analyse(const DiscretePlant& p, const LinearController& c) {
  return exo::study::Analyse(ClosedLoopMatrix(p, c, 1), kT);
}

}  // namespace

TEST_CASE("a mass with a PD law one tick late: the eigenvalues are the hand-derived cubic's roots",
          "[stability]") {
  const double m = 0.8, kp = 300, kd = 4;
  const DiscretePlant plant = MassSpringDamper(m, 0, 0);
  // The exact hold of a double integrator.
  const double a = kT * kT / (2 * m), c = kT / m;
  CHECK(plant.a(0, 0) == Approx(1).margin(1e-14));
  CHECK(plant.a(0, 1) == Approx(kT).epsilon(1e-12));
  CHECK(plant.a(1, 1) == Approx(1).margin(1e-14));
  CHECK(plant.b(0, 0) == Approx(a).epsilon(1e-12));
  CHECK(plant.b(1, 0) == Approx(c).epsilon(1e-12));
  // State (x, v, u(k-1)): det(zI - A) = z^3 - 2 z^2 + (1 + c kd + a kp) z + (T c kp - c kd - a kp).
  const double p2 = -2, p1 = 1 + c * kd + a * kp, p0 = kT * c * kp - c * kd - a * kp;
  const exo::study::StabilityResult r = Analyse(plant, Pd(kp, kd));
  REQUIRE(r.modes.size() == 3);
  std::complex<double> sum = 0, pairs = 0, product = 1;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::complex<double> z = r.modes[i].z;
    CHECK(std::abs(z * z * z + p2 * z * z + p1 * z + p0) < 1e-12);
    sum += z;
    product *= z;
    for (std::size_t j = i + 1; j < 3; ++j) pairs += z * r.modes[j].z;
  }
  CHECK(std::abs(sum + p2) < 1e-12);
  CHECK(std::abs(pairs - p1) < 1e-12);
  CHECK(std::abs(product + p0) < 1e-12);
  CHECK(r.stable);
}

TEST_CASE("a damping ratio and frequency are read back from a discrete eigenvalue", "[stability]") {
  const double zeta = 0.07, f = 14.0, w = 2 * kPi * f / std::sqrt(1 - zeta * zeta);
  const std::complex<double> s(-zeta * w, w * std::sqrt(1 - zeta * zeta));
  const exo::study::Mode mode = exo::study::ModeOf(std::exp(s * kT), kT);
  CHECK(mode.damping_ratio == Approx(zeta).epsilon(1e-9));
  CHECK(mode.frequency_hz == Approx(f).epsilon(1e-9));
}

TEST_CASE("negative damping is unstable, positive damping stable", "[stability]") {
  const DiscretePlant plant = MassSpringDamper(0.8, 200, 0);
  const exo::study::StabilityResult damped = Analyse(plant, Pd(0, 2));
  const exo::study::StabilityResult negative = Analyse(plant, Pd(0, -2));
  CHECK(damped.stable);
  CHECK(damped.min_damping_ratio > 0);
  CHECK_FALSE(negative.stable);
  CHECK(negative.min_damping_ratio < 0);
  CHECK(negative.spectral_radius > 1);
}

TEST_CASE("acceleration feedback through the estimator: stable below the mass, unstable above",
          "[stability]") {
  const double m = 0.8;
  const DiscretePlant plant = MassSpringDamper(m, 2000, 20);
  CHECK(Analyse(plant, AccelerationFeedback(0.5, m, 20)).stable);
  // More than the mass cancelled: the apparent mass is negative.
  CHECK_FALSE(Analyse(plant, AccelerationFeedback(1.5, m, 20)).stable);
}

TEST_CASE("the coupled 5-DOF system: afitsmc's inertia feed-forward bounds its stability",
          "[stability]") {
  const exo::study::Scenario s1 = exo::study::LoadScenario(EXO_SCENARIO_DIR "/s1.toml");
  exo::control::ControllerParams<double, 5> params;
  params.feedforward.inertia_factor = 0;
  const exo::study::StabilityResult without =
      exo::study::AnalyseStability(s1, exo::control::ControllerKind::kAfitsmc, params);
  CHECK(without.linearised == "full");
  CHECK(without.stable);
  CHECK(without.min_damping_ratio > 0.05);
  // Plant (16) + delay (5) + estimator (10) + the first operator's sections (5 x 21).
  CHECK(without.modes.size() == 136);
  params.feedforward.inertia_factor = 2;
  const exo::study::StabilityResult twice =
      exo::study::AnalyseStability(s1, exo::control::ControllerKind::kAfitsmc, params);
  CHECK_FALSE(twice.stable);
  CHECK(twice.spectral_radius > 1);
  // A controller with no linear part here says so and reports no modes.
  const exo::study::StabilityResult afsmc =
      exo::study::AnalyseStability(s1, exo::control::ControllerKind::kAfsmc);
  CHECK(afsmc.linearised == "none");
  CHECK(afsmc.modes.empty());
  CHECK_FALSE(afsmc.note.empty());
}

TEST_CASE("a sweep's analysis: shards merge into every case once, counted against the trips",
          "[stability]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "exo-stability-test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string sweep_path = (dir / "sweep.toml").string();
  std::ofstream(sweep_path) << "[sweep]\nname = \"t\"\nscenarios = [\"" EXO_SCENARIO_DIR
                               "/s1.toml\", \"" EXO_SCENARIO_DIR
                               "/s3.toml\"]\ncontrollers = [\"afitsmc\", \"afsmc\"]\ncount = "
                               "4\nseed = 5\n[parameters]\ncuff_damping_nsm = { grid = [5.0, "
                               "60.0] }\n";
  std::vector<std::string> shards;
  for (std::size_t k = 0; k < 2; ++k) {
    exo::study::StabilityShardOptions options;
    options.sweep_path = sweep_path;
    options.out_dir = (dir / "shards").string();
    options.shard = k;
    options.shards = 2;
    shards.push_back(exo::study::RunStabilityShard(options));
  }
  // Trips made up for the test: cases 0 and 3 tripped.
  const std::string trips = (dir / "cases.jsonl").string();
  {
    std::ofstream out(trips);
    for (int c = 0; c < 4; ++c) {
      out << "{\"case\": " << c << ", \"runs\": [{\"controller\": \"afitsmc\", \"trip\": "
          << (c == 0 || c == 3 ? "{\"cause\": \"velocity\"}" : "null") << "}]}\n";
    }
  }
  exo::study::StabilityMergeOptions merge;
  merge.out_dir = (dir / "merged").string();
  merge.shard_paths = shards;
  merge.trips_path = trips;
  merge.plots = false;
  exo::study::MergeStability(merge);
  std::ifstream in(dir / "merged" / "stability.jsonl");
  std::size_t counts[2][2] = {{0, 0}, {0, 0}};
  std::string line;
  int n = 0;
  for (; std::getline(in, line); ++n) {
    CHECK(line.rfind("{\"case\":" + std::to_string(n) + ",", 0) == 0);
    const std::size_t afitsmc = line.find("\"stable\":");
    REQUIRE(afitsmc != std::string::npos);
    CHECK(line.find("\"linearised\":\"none\"") != std::string::npos);  // afsmc
    const bool stable = line.compare(afitsmc + 9, 4, "true") == 0;
    ++counts[stable ? 0 : 1][n == 0 || n == 3 ? 1 : 0];
  }
  CHECK(n == 4);
  std::stringstream summary;
  summary << std::ifstream(dir / "merged" / "summary.md").rdbuf();
  const std::string expected = "| afitsmc | unstable | " + std::to_string(counts[1][1]) + " | " +
                               std::to_string(counts[1][0]) + " | " + std::to_string(counts[0][1]) +
                               " | " + std::to_string(counts[0][0]) + " |";
  CHECK(summary.str().find(expected) != std::string::npos);
  CHECK(summary.str().find("| afsmc | none | not linearised") != std::string::npos);
  fs::remove_all(dir);
}
