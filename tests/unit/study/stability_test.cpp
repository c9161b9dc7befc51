// SPDX-License-Identifier: MIT
// The stability analysis (sim-host/study/stability.hpp, issue 31): on a 1-DOF mass with a PD law
// and one tick of delay its eigenvalues are the roots of the characteristic polynomial written by
// hand; negative damping and acceleration feedback above the mass are found unstable; and on the
// 5-DOF coupled system the inertia feed-forward's bound shows.
#include "stability.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "exo/control/controller.hpp"
#include "exo/model/exo_model.hpp"
#include "exo/scenario/scenario.hpp"
#include "sweep.hpp"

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
  params.sliding.wearable_inertia_factor = 0;
  const exo::study::StabilityResult without =
      exo::study::AnalyseStability(s1, exo::control::ControllerKind::kAfitsmc, params);
  CHECK(without.linearised == "full");
  CHECK(without.stable);
  CHECK(without.min_damping_ratio > 0.05);
  // Plant (16) + delay (5) + estimator (10) + the first operator's sections (5 x 21) + the cuff
  // force's mean and low-pass (3 + 3).
  CHECK(without.modes.size() == 142);
  params.sliding.wearable_inertia_factor = 2;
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
  // Trips made up for the test, afitsmc's in every case but case 2, written into the analysis's
  // own case lines (a sweep's cases.jsonl has the same case, scenario, parameters and per-run
  // stability: the join checks them).
  const std::string trips = (dir / "cases.jsonl").string();
  std::vector<std::string> trip_lines(4);
  for (const std::string& shard : shards) {
    std::ifstream in(shard);
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) {
      const int c = std::stoi(line.substr(line.find(':') + 1));
      const std::string key = "\"stability\": ";
      int run = 0;
      for (std::size_t at = line.find(key); at != std::string::npos;
           at = line.find(key, at + key.size()), ++run) {
        const std::string trip = run == 0 && c != 2 ? "{\"cause\": \"velocity\"}" : "null";
        line.insert(at, "\"trip\": " + trip + ", ");
        at += 10 + trip.size();
      }
      REQUIRE(run == 2);  // afitsmc, afsmc
      trip_lines[static_cast<std::size_t>(c)] = line;
    }
  }
  {
    std::ofstream out(trips);
    for (const std::string& line : trip_lines) out << line << "\n";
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
    ++counts[stable ? 0 : 1][n != 2 ? 1 : 0];
  }
  CHECK(n == 4);
  std::stringstream summary;
  summary << std::ifstream(dir / "merged" / "summary.md").rdbuf();
  const std::string expected = "| afitsmc | unstable | " + std::to_string(counts[1][1]) + " | " +
                               std::to_string(counts[1][0]) + " | " + std::to_string(counts[0][1]) +
                               " | " + std::to_string(counts[0][0]) + " |";
  CHECK(summary.str().find(expected) != std::string::npos);
  // Then the agreement, the trips predicted and the runs without a trip predicted, in percent.
  const auto percent = [](std::size_t part, std::size_t whole) {
    if (whole == 0) return std::string("-");
    char text[32];
    std::snprintf(text, sizeof text, "%.1f %%",
                  100.0 * static_cast<double>(part) / static_cast<double>(whole));
    return std::string(text);
  };
  const std::string shares = expected + " " + percent(counts[1][1] + counts[0][0], 4) + " | " +
                             percent(counts[1][1], counts[1][1] + counts[0][1]) + " | " +
                             percent(counts[0][0], counts[0][0] + counts[1][0]) + " |\n";
  CHECK(summary.str().find(shares) != std::string::npos);
  CHECK(summary.str().find("| afsmc | none | not linearised") != std::string::npos);
  // Trips of another law (the sweep's own analysis of the run differs) or of another sweep (the
  // case's parameters differ) are refused, naming what differs.
  const auto merge_error = [&](const std::string& case_line) {
    const std::string other = (dir / "other.jsonl").string();
    std::ofstream(other) << case_line << "\n";
    exo::study::StabilityMergeOptions bad = merge;
    bad.trips_path = other;
    try {
      exo::study::MergeStability(bad);
    } catch (const exo::study::SweepError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string& case0 = trip_lines[0];
  const std::size_t runs_at = case0.find(", \"runs\": ");
  const std::string case0_head = case0.substr(0, runs_at);  // case, scenario, parameters
  CHECK(merge_error(case0_head + ", \"runs\": [{\"controller\": \"afitsmc\", \"trip\": null, "
                                 "\"stability\": {\"oscillation_damping_ratio\": 5}}]}")
            .find("the trips are of another law") != std::string::npos);
  CHECK(merge_error("{\"case\": 0, \"scenario\": \"s1\", \"parameters\": {\"cuff_damping_nsm\": "
                    "999}, \"runs\": []}")
            .find("case 0's scenario or parameters differ") != std::string::npos);
  // A line without what the join checks, or a trips file short of cases, is refused too.
  CHECK(merge_error("{\"case\": 0, \"runs\": []}").find("a case line needs") != std::string::npos);
  CHECK(merge_error(case0_head + "}").find("a case line needs") != std::string::npos);
  for (const std::string run :
       {"{\"controller\": \"afitsmc\", \"trip\": null}",
        "{\"controller\": \"afitsmc\", \"trip\": {}, \"stability\": {}}",
        "{\"controller\": 3, \"trip\": null, \"stability\": {}}",
        "{\"controller\": \"afitsmc\", \"trip\": null, \"stability\": null}"}) {
    CHECK(merge_error(case0_head + ", \"runs\": [" + run + "]}").find("a run needs") !=
          std::string::npos);
  }
  CHECK(merge_error(case0 + "\n" + case0).find("case 0 given twice") != std::string::npos);
  CHECK(merge_error(case0).find("6 analysed runs have no trip record") != std::string::npos);
  // Analysis shards of another force cutoff are another analysis: they do not merge.
  exo::study::StabilityShardOptions filtered;
  filtered.sweep_path = sweep_path;
  filtered.out_dir = (dir / "filtered").string();
  filtered.shard = 1;
  filtered.shards = 2;
  filtered.params.feedforward.force_cutoff_hz = 60;
  exo::study::StabilityMergeOptions mixed = merge;
  mixed.trips_path.clear();
  mixed.shard_paths = {shards[0], exo::study::RunStabilityShard(filtered)};
  std::string mixed_error;
  try {
    exo::study::MergeStability(mixed);
  } catch (const exo::study::SweepError& e) {
    mixed_error = e.what();
  }
  CHECK(mixed_error.find("'force_cutoff_hz' differs") != std::string::npos);
  fs::remove_all(dir);
}

// The linear part written from the parameter structs against the firmware's own controller: both
// driven by the same small random measurements about the pose at rest, the firmware's torque
// minus its torque at rest is the linear model's output, to the second-order terms (the Coulomb
// compensation, which the analysis leaves out, set to zero).
TEST_CASE("each controller's linear part is the firmware controller's small-signal response",
          "[stability]") {
  using Vec5 = Eigen::Matrix<double, 5, 1>;
  const exo::study::Scenario s1 = exo::study::LoadScenario(EXO_SCENARIO_DIR "/s1.toml");
  const auto chain = exo::model::MakeExoChain<double>();
  const Eigen::Matrix3d sensor = exo::model::ComputeKinematics(chain, s1.q0).rotation[5];
  struct Case {
    exo::control::ControllerKind kind;
    double inertia_factor;
    double force_cutoff_hz;  // the cuff force's low-pass (measurement_filters.hpp), 0 = off
    bool two_sample_mean;    // the cuff force's mean with its last sample
  };
  using Kind = exo::control::ControllerKind;
  for (const Case c :
       {Case{Kind::kAfitsmc, 1.0, 0.0, false}, Case{Kind::kAfitsmc, 0.0, 0.0, false},
        Case{Kind::kAfitsmc, 0.0, 0.0, true}, Case{Kind::kAfitsmc, 0.0, 60.0, false},
        Case{Kind::kAfitsmc, 0.0, 60.0, true}, Case{Kind::kPassivity, 1.0, 0.0, false},
        Case{Kind::kPassivity, 1.0, 60.0, false}, Case{Kind::kPassivity, 1.0, 0.0, true},
        Case{Kind::kAdmittance, 1.0, 0.0, false}, Case{Kind::kAdmittance, 1.0, 60.0, true},
        Case{Kind::kGravity, 1.0, 0.0, false}}) {
    CAPTURE(exo::control::ControllerName(c.kind), c.inertia_factor, c.force_cutoff_hz,
            c.two_sample_mean);
    exo::control::ControllerParams<double, 5> params;
    params.feedforward.inertia_factor = c.inertia_factor;
    params.sliding.wearable_inertia_factor = c.inertia_factor;
    // The wearable law sets its own force filter and ignores the shared one, the others the
    // reverse: each gets the other's set differently, so that a swap in the analysis shows.
    const bool wearable = c.kind == Kind::kAfitsmc;
    params.feedforward.force_cutoff_hz = wearable ? 150.0 : c.force_cutoff_hz;
    params.sliding.wearable_force_cutoff_hz = wearable ? c.force_cutoff_hz : 150.0;
    params.feedforward.force_two_sample_mean = wearable != c.two_sample_mean;
    params.sliding.wearable_force_two_sample_mean = wearable == c.two_sample_mean;
    // The linearisation leaves the Coulomb compensation out with the plant's Coulomb friction
    // (its tanh reads as 4 N m s/rad of negative damping about q' = 0): the firmware's is set to
    // zero here so that the rest of the law is compared.
    params.feedforward.coulomb_nm.setZero();
    std::string linearised, note;
    const LinearController lin =
        exo::study::LineariseController(c.kind, params, s1.q0, kT, &linearised, &note);
    REQUIRE(linearised == "full");
    auto perturbed = std::make_unique<exo::control::Controller<double, 5>>();
    auto rest = std::make_unique<exo::control::Controller<double, 5>>();
    REQUIRE(perturbed->Configure(c.kind, chain, params) == exo::Status::kOk);
    REQUIRE(rest->Configure(c.kind, chain, params) == exo::Status::kOk);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(lin.a.rows());
    std::uint64_t state = 12345;
    const auto noise = [&state]() {  // uniform in [-1, 1), deterministic
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      return static_cast<double>(state >> 11) / 4503599627370496.0 - 1.0;
    };
    double largest = 0, worst = 0;
    for (int k = 0; k < 400; ++k) {
      Eigen::Matrix<double, 13, 1> y = Eigen::Matrix<double, 13, 1>::Zero();
      if (k > 0) {  // the first tick at rest: the estimator's first call has no difference yet
        for (int i = 0; i < 5; ++i) y[i] = 1e-8 * noise();
        for (int i = 5; i < 10; ++i) y[i] = 1e-7 * noise();
        for (int i = 10; i < 13; ++i) y[i] = 1e-6 * noise();
      }
      exo::control::Measurements<double, 5> m, m0;
      m.q = s1.q0 + y.head<5>();
      m.qd = y.segment<5>(5);
      m.cuff_force = sensor.transpose() * Eigen::Vector3d(y.tail<3>());
      m0.q = s1.q0;
      const Vec5 du = perturbed->Step(m, kT).torque - rest->Step(m0, kT).torque;
      const Eigen::VectorXd u = lin.c * x + lin.d * y;
      x = lin.a * x + lin.b * y;
      largest = std::max(largest, u.cwiseAbs().maxCoeff());
      worst = std::max(worst, (du - u).cwiseAbs().maxCoeff());
    }
    CHECK(largest > 0);
    CHECK(worst < 1e-3 * largest);
  }
}

TEST_CASE("the trip margin is chosen on one half of the cases and judged on the other",
          "[stability]") {
  std::vector<exo::study::MarginSample> samples;
  // Even cases: trips at zeta -0.30 to -0.12, quiet runs at -0.055 to 0.3: every margin in
  // (-0.12, -0.055] separates them, and -0.06 is the one nearest zero.
  for (std::size_t i = 0; i < 20; ++i) {
    samples.push_back({2 * i, -0.30 + 0.18 * static_cast<double>(i) / 19, true});
    samples.push_back({2 * i + 40, -0.055 + 0.355 * static_cast<double>(i) / 19, false});
  }
  // Odd cases: the same trips, and ten quiet runs of which two sit at -0.08.
  for (std::size_t i = 0; i < 10; ++i) {
    samples.push_back({2 * i + 1, -0.2, true});
    samples.push_back({2 * i + 81, i < 2 ? -0.08 : 0.1, false});
  }
  const exo::study::MarginChoice even = exo::study::ChooseTripMargin(samples, 0);
  CHECK(even.margin == Approx(-0.06));
  CHECK(even.chosen.trips_predicted == 20);
  CHECK(even.chosen.trips == 20);
  CHECK(even.chosen.quiet_predicted == 20);
  CHECK(even.held_out.trips_predicted == 10);
  CHECK(even.held_out.trips == 10);
  CHECK(even.held_out.quiet_predicted == 8);  // the two at -0.08 are called trips
  CHECK(even.held_out.quiet == 10);
  // On the odd half -0.08 is not below -0.08: the margin nearest zero that keeps every trip and
  // every quiet run is -0.08 itself.
  const exo::study::MarginChoice odd = exo::study::ChooseTripMargin(samples, 1);
  CHECK(odd.margin == Approx(-0.08));
  CHECK(odd.chosen.quiet_predicted == 10);
  CHECK(odd.held_out.trips_predicted == 20);
  CHECK(odd.held_out.quiet_predicted == 20);
}

TEST_CASE("the margin's rule is the worse class's, not the overall agreement", "[stability]") {
  // Even cases that no margin separates: 8 trips at -0.15 and 2 at -0.05; 80 quiet runs at 0.1
  // and 10 at -0.07. The worse class is best (80 of the 90 quiet runs) at the margins 0 to -0.04,
  // which keep all ten trips, and the one nearest zero is chosen; overall agreement would pick
  // -0.07 (98 of 100), with 8 of the 10 trips.
  std::vector<exo::study::MarginSample> samples;
  std::size_t index = 0;
  const auto add = [&](int count, double damping_ratio, bool tripped) {
    for (int k = 0; k < count; ++k, index += 2) samples.push_back({index, damping_ratio, tripped});
  };
  add(8, -0.15, true);
  add(2, -0.05, true);
  add(80, 0.1, false);
  add(10, -0.07, false);
  const exo::study::MarginChoice choice = exo::study::ChooseTripMargin(samples, 0);
  CHECK(choice.margin == 0.0);
  CHECK(choice.chosen.trips_predicted == 10);
  CHECK(choice.chosen.quiet_predicted == 80);
  // The search reaches -0.30: trips only below it are found there.
  std::vector<exo::study::MarginSample> deep = {{0, -0.35, true}, {2, -0.295, false}};
  CHECK(exo::study::ChooseTripMargin(deep, 0).margin == Approx(-0.3));
}

TEST_CASE("the Wilson interval of a share", "[stability]") {
  // 5 of 10 and 0 of 10: [0.2366, 0.7634] and [0, 0.2775] (Wilson 1927, z = 1.96).
  const auto half = exo::study::WilsonInterval(5, 10);
  CHECK(half.first == Approx(0.2366).margin(1e-4));
  CHECK(half.second == Approx(0.7634).margin(1e-4));
  const auto none = exo::study::WilsonInterval(0, 10);
  CHECK(none.first >= 0);  // not -3e-17 from rounding: it prints as a share
  CHECK(none.first == Approx(0).margin(1e-12));
  CHECK(none.second == Approx(0.2775).margin(1e-4));
  CHECK(exo::study::WilsonInterval(5, 5).second <= 1);
}
