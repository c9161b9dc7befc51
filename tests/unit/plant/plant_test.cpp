// SPDX-License-Identifier: MIT
// The plant's integrator: energy of the unforced, frictionless exoskeleton over 10 s, and the
// fourth-order convergence of RK4 shown by halving the step.
#include "exo/plant/plant.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "exo/model/exo_model.hpp"

namespace {

exo::plant::PlantParams<5> FreeExoskeleton() {
  exo::plant::PlantParams<5> p;
  p.chain = exo::model::MakeExoChain<double>();
  p.armature_kgm2 << 9.06e-3, 9.06e-3, 9.06e-3, 9.06e-3, 8.8e-4;
  p.human_attached = false;  // no cuff, no hand, no friction: a conservative system
  // and no end stops: a swing through them is not smooth, and these tests need smooth dynamics.
  p.stop_low_rad.setConstant(-1e9);
  p.stop_high_rad.setConstant(1e9);
  return p;
}

Eigen::Matrix<double, 5, 1> Q0() {
  return (Eigen::Matrix<double, 5, 1>() << 0.4, 0.4, -0.1, -0.1, 0.1).finished();
}
Eigen::Matrix<double, 5, 1> Qd0() {
  return (Eigen::Matrix<double, 5, 1>() << -0.4, 0.6, -1.5, -1.5, 1).finished();
}

exo::plant::PlantState<5> Simulate(double seconds, int substeps_per_ms) {
  exo::plant::Plant<5> plant(FreeExoskeleton());
  plant.Reset(Q0(), Qd0());
  const auto zero = Eigen::Matrix<double, 5, 1>::Zero().eval();
  for (int k = 0; k < static_cast<int>(seconds * 1000); ++k) {
    plant.Advance(zero, nullptr, 1e-3, substeps_per_ms);
  }
  return plant.state();
}

}  // namespace

TEST_CASE("energy of the free exoskeleton drifts less than 1e-7 relative over 10 s at 10 kHz",
          "[unit][plant][long]") {
  exo::plant::Plant<5> plant(FreeExoskeleton());
  plant.Reset(Q0(), Qd0());
  const double e0 = plant.ExoskeletonEnergy();
  const auto zero = Eigen::Matrix<double, 5, 1>::Zero().eval();
  double worst = 0;
  for (int k = 0; k < 10000; ++k) {
    plant.Advance(zero, nullptr, 1e-3, 10);
    worst = std::max(worst, std::fabs(plant.ExoskeletonEnergy() - e0));
  }
  // The motion is vigorous (1.5 rad/s at the start), so the check is not trivial.
  const double kinetic_scale = std::fabs(e0) + 0.1;
  INFO("energy " << e0 << " J, worst drift " << worst << " J");
  CHECK(worst / kinetic_scale < 1e-7);
}

TEST_CASE("RK4 converges with order 4: halving the step divides the error by about 16",
          "[unit][plant][long]") {
  const auto reference = Simulate(1.0, 64);  // h = 15.6 us
  double errors[3];
  const int substeps[3] = {1, 2, 4};  // h = 1000, 500, 250 us
  for (int i = 0; i < 3; ++i) {
    const auto s = Simulate(1.0, substeps[i]);
    errors[i] = (s.q - reference.q).norm() + (s.qd - reference.qd).norm();
  }
  const double order_1 = std::log2(errors[0] / errors[1]);
  const double order_2 = std::log2(errors[1] / errors[2]);
  INFO("errors " << errors[0] << " " << errors[1] << " " << errors[2] << " orders " << order_1
                 << " " << order_2);
  CHECK(order_1 > 3.5);
  CHECK(order_1 < 4.5);
  CHECK(order_2 > 3.5);
  CHECK(order_2 < 4.5);
}

TEST_CASE("the cuff starts relaxed and transmits the hand's push", "[unit][plant]") {
  auto params = FreeExoskeleton();
  params.human_attached = true;
  exo::plant::Plant<5> plant(params);
  plant.Reset(Eigen::Matrix<double, 5, 1>::Zero(), Eigen::Matrix<double, 5, 1>::Zero());
  CHECK(plant.CuffForce().norm() == 0.0);
  // Hold the joints (huge torque limit, gravity compensated by a PD-free trick: the plant alone
  // under gravity falls, so only check the sign of the first response to a push along +x).
  const auto g = exo::model::EvaluateModel(params.chain, plant.state().q, plant.state().qd).gravity;
  plant.Advance(
      g, [](double) { return Eigen::Vector3d(5, 0, 0); }, 1e-3, 10);
  plant.Advance(
      g, [](double) { return Eigen::Vector3d(5, 0, 0); }, 1e-3, 10);
  CHECK(plant.CuffForce()[0] > 0.0);
  CHECK(plant.InteractionTorque().allFinite());
}

TEST_CASE("an end stop pushes the joint back: a constant torque into it settles at tau / k",
          "[unit][plant]") {
  exo::plant::PlantParams<5> p = FreeExoskeleton();
  p.chain.gravity.setZero();
  p.stop_high_rad.setConstant(0.1);
  exo::plant::Plant<5> plant(p);
  plant.Reset(Eigen::Matrix<double, 5, 1>::Zero(), Eigen::Matrix<double, 5, 1>::Zero());
  Eigen::Matrix<double, 5, 1> torque = Eigen::Matrix<double, 5, 1>::Zero();
  torque[3] = 3.0;  // N m, into joint 4's stop
  for (int k = 0; k < 3000; ++k) {
    plant.Advance(torque, {}, 1e-3, 10);
  }
  const double expected = 0.1 + 3.0 / p.stop_stiffness_nm_rad;
  CHECK(std::fabs(plant.state().q[3] - expected) < 0.1 * (expected - 0.1));
  CHECK(std::fabs(plant.state().qd[3]) < 1e-3);
}
