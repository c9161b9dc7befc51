// SPDX-License-Identifier: MIT
// Coulomb friction against an unstable oscillation (sim-host/study/stability.hpp,
// FrictionAgainstOscillation): the describing function's limits, and on a mass-spring with
// negative damping the closed form of harmonic balance, V* = 4 F / (pi c), and the start's modal
// amplitude.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "stability.hpp"

namespace {

using Eigen::MatrixXd;
using exo::study::JointFriction;
constexpr double kT = 1e-3;
constexpr double kPi = 3.14159265358979323846;

// Five uncoupled joints m q'' = tau - k q - b q', state (q, q'): joint 1 with `damping1`, the
// others well damped at other frequencies, so that the least damped mode is joint 1's alone.
exo::study::DiscretePlant FiveMasses(double damping1) {
  const double mass[5] = {0.5, 0.4, 0.6, 0.3, 0.2};
  const double stiffness[5] = {200, 500, 900, 1500, 3000};
  const double damping[5] = {damping1, 5, 6, 7, 8};
  MatrixXd a = MatrixXd::Zero(10, 10), b = MatrixXd::Zero(10, 5);
  for (int j = 0; j < 5; ++j) {
    a(j, 5 + j) = 1;
    a(5 + j, j) = -stiffness[j] / mass[j];
    a(5 + j, 5 + j) = -damping[j] / mass[j];
    b(5 + j, j) = 1 / mass[j];
  }
  return exo::study::DiscretiseZoh(a, b, MatrixXd::Identity(10, 10), kT);
}

struct Case {
  exo::study::StabilityResult modes;
  exo::study::FrictionVerdict verdict;
};

Case Evaluate(double damping1, double coulomb1, double compensation1, double start_speed1 = 0,
              double push1_nm = 0) {
  const exo::study::DiscretePlant plant = FiveMasses(damping1);
  Case c;
  c.modes = exo::study::Analyse(plant.a, kT);
  exo::study::FrictionInputs inputs;
  inputs.plant.resize(5);
  inputs.compensation.resize(5);
  inputs.plant[0] = {coulomb1, 1e-4};  // nearly a relay
  inputs.compensation[0] = {compensation1, 1e-4};
  inputs.initial_state = Eigen::VectorXd::Zero(10);
  inputs.initial_state[5] = start_speed1;
  inputs.step_per_tick = plant.b.col(0) * push1_nm;  // a torque step on joint 1
  c.verdict = exo::study::FrictionAgainstOscillation(plant.a, plant.b, c.modes, inputs);
  return c;
}

}  // namespace

TEST_CASE("Coulomb friction's describing function: F / w at rest, 4 F / (pi V) far above w",
          "[stability]") {
  const double f = 0.3, w = 0.02;
  CHECK(exo::study::CoulombEquivalentDamping(f, w, 0) == Approx(f / w));
  CHECK(exo::study::CoulombEquivalentDamping(f, w, 1e-5) == Approx(f / w).epsilon(1e-6));
  CHECK(exo::study::CoulombEquivalentDamping(f, w, 20) == Approx(4 * f / (kPi * 20)).epsilon(1e-3));
  // Between the two, against Simpson's rule on 20 000 intervals.
  const double v = w;
  double sum = 0;
  constexpr int kIntervals = 20000;
  for (int k = 0; k <= kIntervals; ++k) {
    const double t = kPi * k / kIntervals;
    const double weight = k == 0 || k == kIntervals ? 1 : (k % 2 == 1 ? 4 : 2);
    sum += weight * std::tanh(v * std::sin(t) / w) * std::sin(t);
  }
  const double simpson = 2 * f / (kPi * v) * sum * kPi / (3 * kIntervals);
  CHECK(exo::study::CoulombEquivalentDamping(f, w, v) == Approx(simpson).epsilon(1e-3));
  CHECK(exo::study::CoulombEquivalentDamping(0, w, v) == 0);
}

TEST_CASE(
    "negative damping against Coulomb friction: the threshold is harmonic balance's "
    "4 F / (pi c)",
    "[stability]") {
  const double c = 0.05, f = 0.2;  // negative damping [N m s/rad], friction [N m]
  const Case held = Evaluate(-c, f, 0, 3.0);
  REQUIRE(held.modes.oscillation);
  REQUIRE(held.modes.oscillation_frequency_hz ==
          Approx(std::sqrt(200 / 0.5) / (2 * kPi)).epsilon(1e-3));
  CHECK(held.verdict.threshold_rad_s == Approx(4 * f / (kPi * c)).epsilon(0.02));
  // The start's 3 rad/s on joint 1 is the mode's amplitude (its damping is nearly zero).
  CHECK(held.verdict.initial_rad_s == Approx(3.0).epsilon(0.02));
  // A torque step P on a mass-spring starts an oscillation about P / k of speed amplitude
  // omega P / k: 2 N m on 200 N m/rad at 20 rad/s is 0.2 rad/s.
  CHECK(Evaluate(-c, f, 0, 0, 2.0).verdict.initial_rad_s == Approx(0.2).epsilon(0.02));
  // Twice the friction, twice the threshold; twice the negative damping, half.
  CHECK(Evaluate(-c, 2 * f, 0).verdict.threshold_rad_s == Approx(8 * f / (kPi * c)).epsilon(0.02));
  CHECK(Evaluate(-2 * c, f, 0).verdict.threshold_rad_s == Approx(2 * f / (kPi * c)).epsilon(0.02));
  // A law's compensation of that friction is taken from it: 0.15 of 0.2 N m leaves a quarter.
  CHECK(Evaluate(-c, f, 0.15).verdict.threshold_rad_s == Approx(f / (kPi * c)).epsilon(0.02));
}

TEST_CASE("friction that cannot hold a mode, and one that holds it everywhere", "[stability]") {
  // Over-compensated: the net friction pushes, at every amplitude.
  CHECK(Evaluate(-0.05, 0.2, 0.3).verdict.threshold_rad_s == 0);
  CHECK(Evaluate(-0.05, 0, 0).verdict.threshold_rad_s == 0);
  // 4 F / (pi c) = 255 rad/s: beyond the search's 100 rad/s.
  CHECK(Evaluate(-0.05, 10, 0).verdict.threshold_rad_s == exo::study::kHeldEverywhere);
}
