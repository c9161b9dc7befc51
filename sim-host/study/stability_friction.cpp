// SPDX-License-Identifier: MIT
// Coulomb friction against an unstable oscillation of the linearised closed loop, as a describing
// function (stability.hpp, FrictionAgainstOscillation).
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "stability.hpp"

namespace exo::study {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kJoints = 5;
constexpr int kVelocityStates = 5;  // the plant's q' follows its q in the closed-loop state

// The left eigenvector w (w^T A = z w^T) by two steps of inverse iteration on A^T.
Eigen::VectorXcd LeftEigenvector(const Eigen::MatrixXd& a, std::complex<double> z) {
  const auto n = a.rows();
  // A shift a hair off z keeps the factorisation finite; the solve then amplifies w's direction.
  const std::complex<double> shift = z * (1.0 + 1e-10);
  const Eigen::MatrixXcd m =
      a.transpose().cast<std::complex<double>>() - shift * Eigen::MatrixXcd::Identity(n, n);
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(m);
  Eigen::VectorXcd w = Eigen::VectorXcd::Ones(n);
  for (int step = 0; step < 2; ++step) {
    w = lu.solve(w);
    w /= w.norm();
  }
  return w;
}

}  // namespace

double CoulombEquivalentDamping(double coulomb_nm, double width_rad_s, double amplitude_rad_s) {
  if (coulomb_nm <= 0) return 0;
  if (amplitude_rad_s <= 0) return coulomb_nm / width_rad_s;  // the slope at rest
  // b = (2 / (pi V)) int_0^pi F tanh(V sin t / w) sin t dt, by the midpoint rule: the integrand
  // is smooth, 64 points give it to well below a percent for every V / w.
  constexpr int kPoints = 64;
  double sum = 0;
  for (int k = 0; k < kPoints; ++k) {
    const double t = kPi * (k + 0.5) / kPoints;
    sum += std::tanh(amplitude_rad_s * std::sin(t) / width_rad_s) * std::sin(t);
  }
  return 2.0 * coulomb_nm * sum / (kPoints * amplitude_rad_s);
}

FrictionVerdict FrictionAgainstOscillation(const Eigen::MatrixXd& closed_loop,
                                           const Eigen::MatrixXd& plant_b,
                                           const StabilityResult& modes,
                                           const FrictionInputs& inputs) {
  const std::complex<double> z = modes.oscillation_z;
  const Eigen::VectorXcd& right = modes.oscillation_vector;
  FrictionVerdict verdict;
  const Eigen::VectorXcd w = LeftEigenvector(closed_loop, z);
  const std::complex<double> projection = w.transpose() * right;
  const auto np = plant_b.rows();
  // The speeds' share of the mode, scaled to the fastest joint's 1.
  double fastest = 0;
  for (int j = 0; j < kJoints; ++j) {
    fastest = std::max(fastest, std::abs(right[kVelocityStates + j]));
  }
  if (fastest == 0 || std::abs(projection) == 0) {
    verdict.threshold_rad_s = 0;
    return verdict;
  }
  // The start's modal coordinate: x(0) = sum of c_k v_k, c = w^T x(0) / (w^T v). A step input d
  // per tick adds c(k) = d (1 - z^k) / (1 - z): an offset and an oscillation of -d / (1 - z) at
  // the start. The fastest joint's speed amplitude, a complex pair's two conjugate parts together.
  const std::complex<double> step =
      (w.transpose() * inputs.step_per_tick.cast<std::complex<double>>())(0) / projection;
  const std::complex<double> start =
      (w.transpose() * inputs.initial_state.cast<std::complex<double>>())(0) / projection -
      step / (1.0 - z);
  verdict.initial_rad_s = 2 * std::abs(start) * fastest;
  // d ln|z| / d b_j: damping b_j adds -b_j q'_j to joint j's torque over the tick.
  double sensitivity[kJoints];
  double speed[kJoints];
  for (int j = 0; j < kJoints; ++j) {
    const std::complex<double> input = w.head(np).transpose() * plant_b.col(j);
    const std::complex<double> dz = -input * right[kVelocityStates + j] / projection;
    sensitivity[j] = (dz / z).real();
    speed[j] = std::abs(right[kVelocityStates + j]) / fastest;
  }
  const double growth = std::log(std::abs(z));  // > 0: the mode is unstable
  // ln|z| with the friction's equivalent damping at the fastest joint's amplitude V.
  const auto net_growth = [&](double amplitude_rad_s) {
    double g = growth;
    for (int j = 0; j < kJoints; ++j) {
      const double v = amplitude_rad_s * speed[j];
      const JointFriction& plant = inputs.plant[j];
      const JointFriction& law = inputs.compensation[j];
      const double b = CoulombEquivalentDamping(plant.coulomb_nm, plant.width_rad_s, v) -
                       CoulombEquivalentDamping(law.coulomb_nm, law.width_rad_s, v);
      g += sensitivity[j] * b;
    }
    return g;
  };
  // The largest amplitude on a log grid (1e-4 to 100 rad/s, 8 points a decade) still held, then
  // bisection between it and the next.
  constexpr double kLeast = 1e-4;
  if (net_growth(kHeldEverywhere) < 0) {
    verdict.threshold_rad_s = kHeldEverywhere;
    return verdict;
  }
  double high = kHeldEverywhere;
  double low = high;
  for (int k = 1; k <= 48; ++k) {
    low = kHeldEverywhere * std::pow(10.0, -k / 8.0);
    if (net_growth(low) < 0) break;
    high = low;
    if (low <= kLeast) {
      verdict.threshold_rad_s = 0;
      return verdict;
    }
  }
  for (int k = 0; k < 40; ++k) {
    const double middle = std::sqrt(low * high);
    (net_growth(middle) < 0 ? low : high) = middle;
  }
  verdict.threshold_rad_s = std::sqrt(low * high);
  return verdict;
}

}  // namespace exo::study
