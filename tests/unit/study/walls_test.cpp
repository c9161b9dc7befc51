// SPDX-License-Identifier: MIT
// The virtual walls each controller renders (sim-host/study/walls.hpp, issue 32 point 4): the
// oscillation detector on synthetic signals, the log bisection on a 1-DOF toy with a closed-form
// threshold, and the closed loop: a wall far stiffer than the measured limit is detected as
// oscillating, and the shipped controllers render the device's wall on every joint.
#include "walls.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "exo/scenario/scenario.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 1e-3;

// 2 s of a signal at 1 kHz: the criterion's four windows of 0.5 s.
template <typename F>
std::vector<double> Signal(F f) {
  std::vector<double> x;
  for (int k = 0; k < 2000; ++k) x.push_back(f(k * kDt));
  return x;
}

exo::study::Scenario S1() {
  return exo::study::LoadScenario(std::string(EXO_SCENARIO_DIR) + "/s1.toml");
}

void Print(const char* what, const exo::study::WallRun& r) {
  std::printf(
      "%s: k %.4g, oscillating %d, p-p last %.4g rad/s, ratio %.3f, depth %.4g rad, "
      "fault %s\n",
      what, r.stiffness_nm_rad, r.oscillating ? 1 : 0,
      r.figures.peak_to_peak_rad_s.empty() ? 0.0 : r.figures.peak_to_peak_rad_s.back(),
      r.figures.ratio, r.depth_rad, r.fault.c_str());
}

}  // namespace

TEST_CASE(
    "walls: the oscillation detector passes a decaying ringing and a noisy push, fails a "
    "limit cycle and a growing oscillation",
    "[unit][study][walls]") {
  const exo::study::OscillationCriterion criterion;
  // A lightly damped ringing (damping ratio 0.02 at 5 Hz) still 10x above the threshold in the
  // last window: a threshold alone would call it oscillating; its decay clears it.
  const double w = 2 * kPi * 5, zeta = 0.02;
  const auto ringing = exo::study::DetectOscillation(
      Signal([&](double t) { return 2.0 * std::exp(-zeta * w * t) * std::sin(w * t); }), kDt,
      criterion);
  CHECK(ringing.peak_to_peak_rad_s.back() > 10 * criterion.threshold_rad_s);
  CHECK(ringing.ratio < criterion.decay_ratio);
  CHECK_FALSE(ringing.oscillating);
  // A large transient ringing out into a limit cycle (what admittance does on joint 1 of s1 at 1
  // 000 N m/rad): the first window is dominated by the transient, the last two keep their level.
  const auto outlived = exo::study::DetectOscillation(
      Signal([&](double t) {
        return 3.0 * std::exp(-6.0 * t) * std::sin(w * t) + 0.3 * std::sin(2 * kPi * 11 * t);
      }),
      kDt, criterion);
  CHECK(outlived.peak_to_peak_rad_s.back() < 0.5 * outlived.peak_to_peak_rad_s.front());
  CHECK(outlived.oscillating);
  // A limit cycle at 8 Hz, 0.1 rad/s amplitude.
  const auto cycle = exo::study::DetectOscillation(
      Signal([](double t) { return 0.1 * std::sin(2 * kPi * 8 * t); }), kDt, criterion);
  CHECK(cycle.ratio == Approx(1).margin(0.02));
  CHECK(cycle.oscillating);
  // Growing from below the threshold to above it.
  const auto growing = exo::study::DetectOscillation(
      Signal([](double t) { return 0.01 * std::exp(1.0 * t) * std::sin(2 * kPi * 12 * t); }), kDt,
      criterion);
  CHECK(growing.peak_to_peak_rad_s.front() < criterion.threshold_rad_s);
  CHECK(growing.oscillating);
  // A steady push: a slow creep with the velocity reply's quantisation noise (+-2 steps of 12 bits
  // over +-8 rad/s, 0.0039 rad/s each): noise keeps its level window after window, so only the
  // threshold clears it.
  std::mt19937_64 random(7);
  std::uniform_int_distribution<int> steps(-2, 2);
  const auto noisy = exo::study::DetectOscillation(
      Signal([&](double t) { return 0.002 * t + steps(random) * 16.0 / 4095.0; }), kDt, criterion);
  CHECK(noisy.ratio > criterion.decay_ratio);
  CHECK_FALSE(noisy.oscillating);
  // A non-finite signal (a run that diverged) oscillates.
  std::vector<double> diverged = Signal([](double) { return 0.0; });
  diverged.back() = std::nan("");
  CHECK(exo::study::DetectOscillation(diverged, kDt, criterion).oscillating);
}

TEST_CASE("walls: the log bisection finds a 1-DOF toy's closed-form stability limit within 5 %",
          "[unit][study][walls]") {
  // A mass on a rendered spring k with damping b, integrated by semi-implicit Euler at h: the
  // update matrix [[1 - a, h (1 - c)], [-a / h, 1 - c]] (a = k h^2 / m, c = b h / m) has trace
  // 2 - a - c and determinant 1 - c; by Jury's test it is stable iff a < 4 - 2 c, i.e.
  // k < k* = (4 m - 2 b h) / h^2.
  const double m = 1e-3, b = 0.1, h = 1e-3;
  const double k_star = (4 * m - 2 * b * h) / (h * h);  // 3 800 N m/rad
  int calls = 0;
  const auto stable = [&](double k) {
    ++calls;
    double x = 1e-3, v = 0;
    std::vector<double> velocity;
    for (int n = 0; n < 2000; ++n) {
      v += h * (-k * x - b * v) / m;
      x += h * v;
      velocity.push_back(v);
    }
    return !exo::study::DetectOscillation(velocity, h, exo::study::OscillationCriterion{})
                .oscillating;
  };
  const exo::study::BisectionResult r = exo::study::BisectLog(stable, {});
  std::printf("toy: k* %.6g, found %.6g, %d iterations, %d evaluations\n", k_star, r.value,
              r.iterations, r.evaluations);
  CHECK(r.stable_at_low);
  CHECK_FALSE(r.stable_at_high);
  CHECK(r.value <= k_star);
  CHECK(r.value >= k_star / 1.05);
  // ceil(log2(ln(1e4) / ln(1.05))) midpoints, and the two ends.
  CHECK(r.iterations == 8);
  CHECK(r.evaluations == calls);
  CHECK(calls == 10);
  // The ends: stable everywhere is the top of the bracket; unstable at the bottom is 0.
  CHECK(exo::study::BisectLog([](double) { return true; }, {}).value == 1e4);
  CHECK(exo::study::BisectLog([](double) { return false; }, {}).value == 0);
}

TEST_CASE("walls: a wall far stiffer than its measured limit is detected as oscillating",
          "[unit][study][walls]") {
  // On s1 the bisection finds 698 N m/rad for gravity compensation on joint 1 and 294 for the
  // admittance controller on joint 2 (docs/results.md); about ten times that rings on.
  const exo::study::WallOptions options;
  const exo::study::Scenario s1 = S1();
  const exo::study::WallRun gravity =
      exo::study::RunWall(s1, exo::control::ControllerKind::kGravity, 0, 7000, options);
  const exo::study::WallRun admittance =
      exo::study::RunWall(s1, exo::control::ControllerKind::kAdmittance, 1, 3200, options);
  Print("gravity joint 1", gravity);
  Print("admittance joint 2", admittance);
  CHECK((gravity.oscillating || admittance.oscillating));
  CHECK(gravity.oscillating);
  CHECK(admittance.oscillating);
}

TEST_CASE(
    "walls: the shipped controllers render the device's wall on every joint without a "
    "sustained oscillation",
    "[unit][study][walls]") {
  const exo::study::WallOptions options;
  const double k = options.device.walls.stiffness_nm_rad;
  const exo::study::Scenario s1 = S1();
  for (const auto kind :
       {exo::control::ControllerKind::kAfitsmc, exo::control::ControllerKind::kPassivity,
        exo::control::ControllerKind::kAdmittance, exo::control::ControllerKind::kGravity}) {
    for (int joint = 0; joint < 5; ++joint) {
      const exo::study::WallRun r = exo::study::RunWall(s1, kind, joint, k, options);
      const std::string name =
          std::string(exo::control::ControllerName(kind)) + " joint " + std::to_string(joint + 1);
      Print(name.c_str(), r);
      INFO(name);
      CHECK_FALSE(r.oscillating);
      CHECK_FALSE(r.tripped);
      // The push did load the wall (joint 5 the hand cannot push: it starts in the wall).
      CHECK(r.max_depth_rad > 0.02);
      if (joint < 4) CHECK(r.depth_rad > 0.01);
    }
  }
}
