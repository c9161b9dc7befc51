// SPDX-License-Identifier: MIT
// The passivity layer's tank (firmware/control/port_tank.hpp) against an exhaustive oracle of its
// promise: while it lets the law act at all, the energy the port has given the wearer beyond what
// it took, over any stretch of ticks, is below the tank's capacity.
#include "exo/control/port_tank.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "exo/core/fixed.hpp"

namespace {

using exo::Q20;
using exo::control::JointVector;
using exo::control::PortTank;
using exo::control::PortTankParams;

constexpr int kJoints = 5;
constexpr double kDt = 1e-3;

PortTankParams<double> Params() {
  PortTankParams<double> p;
  p.enabled = true;
  p.capacity_j = 0.05;
  p.fade_j = 0.01;
  p.hold_time_constant_s = 0.2;
  p.velocity_deadband_rad_s = 0;  // the oracle counts every share
  return p;
}

// A port that alternates between taking energy in and giving it out, in bursts of random length
// and strength: the power (J^T f_c) . q' of each tick [W].
std::vector<std::pair<JointVector<double, kJoints>, JointVector<double, kJoints>>> Bursts(
    unsigned seed, int ticks) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<std::pair<JointVector<double, kJoints>, JointVector<double, kJoints>>> ticks_out;
  double sign = 1;
  int left = 0;
  for (int k = 0; k < ticks; ++k) {
    if (left-- <= 0) {
      left = static_cast<int>(50 + 200 * (unit(rng) + 1));
      sign = unit(rng) < 0.2 ? 1.0 : -1.0;  // mostly giving out: the layer has work to do
    }
    JointVector<double, kJoints> torque, velocity;
    for (int i = 0; i < kJoints; ++i) {
      velocity[i] = unit(rng);
      torque[i] = sign * 2.0 * (0.5 + 0.5 * unit(rng)) * (velocity[i] >= 0 ? 1 : -1);
    }
    ticks_out.emplace_back(torque, velocity);
  }
  return ticks_out;
}

}  // namespace

TEST_CASE("port tank: while the law acts, no stretch of ticks gave out more than the capacity") {
  const PortTankParams<double> params = Params();
  for (unsigned seed = 1; seed <= 5; ++seed) {
    PortTank<double, kJoints> tank;
    tank.Configure(params);
    const auto ticks = Bursts(seed, 3000);
    std::vector<double> given_j;  // prefix sums of the energy the wearer gave [J]
    given_j.push_back(0);
    int acted = 0, faded_out = 0;
    for (const auto& [torque, velocity] : ticks) {
      const double scale = tank.Update(torque, velocity, kDt);
      given_j.push_back(given_j.back() + torque.dot(velocity) * kDt);
      REQUIRE(scale >= 0.0);
      REQUIRE(scale <= 1.0);
      if (scale > 0) {
        ++acted;
        // Every stretch ending here: what went out beyond what came in stays below capacity.
        for (std::size_t j = 0; j + 1 < given_j.size(); ++j) {
          REQUIRE(given_j[j] - given_j.back() < params.capacity_j + 1e-12);
        }
      } else {
        ++faded_out;
      }
    }
    CHECK(acted > 100);      // the law did act ...
    CHECK(faded_out > 100);  // ... and the layer did stop it: both branches were exercised
  }
}

TEST_CASE("port tank: the scale fades linearly over the last fade_j of the tank") {
  PortTank<double, kJoints> tank;
  tank.Configure(Params());
  JointVector<double, kJoints> torque = JointVector<double, kJoints>::Zero();
  JointVector<double, kJoints> velocity = JointVector<double, kJoints>::Zero();
  torque[1] = -1.0;
  velocity[1] = 1.0;  // 1 W out of the port
  double scale = 1;
  for (int k = 0; k < 40; ++k) {  // 0.04 J out: 0.01 J left
    scale = tank.Update(torque, velocity, kDt);
  }
  CHECK(std::abs((tank.level_j()) - (0.01)) < 1e-9);
  CHECK(std::abs((scale) - (1.0)) < 1e-9);
  for (int k = 0; k < 5; ++k) {
    scale = tank.Update(torque, velocity, kDt);
  }
  CHECK(std::abs((scale) - (0.5)) < 1e-9);
  for (int k = 0; k < 10; ++k) {
    scale = tank.Update(torque, velocity, kDt);
  }
  CHECK(scale == 0.0);
  // Energy given far beyond the capacity is not kept.
  for (int k = 0; k < 1000; ++k) {
    scale = tank.Update(-torque, velocity, kDt);
  }
  CHECK(std::abs((tank.level_j()) - (Params().capacity_j)) < 1e-12);
}

TEST_CASE("port tank: faded out, only the held slow part passes; full, everything passes") {
  PortTank<double, kJoints> tank;
  tank.Configure(Params());
  const JointVector<double, kJoints> zero = JointVector<double, kJoints>::Zero();
  JointVector<double, kJoints> active = JointVector<double, kJoints>::Constant(0.3);
  // Full tank: the output is the input, and the held part follows the input's slow part.
  for (int k = 0; k < 2000; ++k) {
    (void)tank.Update(zero, zero, kDt);
    const JointVector<double, kJoints> out = tank.Limit(active, kDt);
    REQUIRE((out - active).cwiseAbs().maxCoeff() < 1e-12);
  }
  // Empty the tank, then offer a fast burst: what passes stays at the held 0.3 N m.
  JointVector<double, kJoints> torque = zero, velocity = zero;
  torque[0] = -10;
  velocity[0] = 1;
  for (int k = 0; k < 10; ++k) {
    (void)tank.Update(torque, velocity, kDt);
  }
  REQUIRE(tank.scale() == 0.0);
  active.setConstant(5.0);
  for (int k = 0; k < 100; ++k) {
    (void)tank.Update(zero, zero, kDt);
    const JointVector<double, kJoints> out = tank.Limit(active, kDt);
    REQUIRE((out - JointVector<double, kJoints>::Constant(0.3)).cwiseAbs().maxCoeff() < 0.03);
  }
}

TEST_CASE("port tank: off, it passes everything; refused parameters are refused") {
  PortTank<double, kJoints> tank;
  PortTankParams<double> off;
  tank.Configure(off);
  JointVector<double, kJoints> torque = JointVector<double, kJoints>::Constant(-10);
  JointVector<double, kJoints> velocity = JointVector<double, kJoints>::Ones();
  for (int k = 0; k < 100; ++k) {
    REQUIRE(tank.Update(torque, velocity, kDt) == 1.0);
  }
  REQUIRE((tank.Limit(torque, kDt) - torque).cwiseAbs().maxCoeff() == 0.0);
  PortTankParams<double> bad = Params();
  bad.fade_j = 0;
  CHECK_FALSE(PortTank<double, kJoints>::Valid(bad));
  bad = Params();
  bad.fade_j = bad.capacity_j * 2;
  CHECK_FALSE(PortTank<double, kJoints>::Valid(bad));
  CHECK(PortTank<double, kJoints>::Valid(Params()));
}

TEST_CASE("port tank: Q11.20 follows double within its resolution") {
  PortTank<double, kJoints> reference;
  reference.Configure(Params());
  const PortTankParams<double> p = Params();
  PortTank<Q20, kJoints> fixed;
  fixed.Configure(PortTankParams<Q20>{true, Q20(p.capacity_j), Q20(p.fade_j),
                                      Q20(p.hold_time_constant_s), Q20(0)});
  double worst_level = 0, worst_scale = 0;
  for (const auto& [torque, velocity] : Bursts(7, 3000)) {
    const double scale = reference.Update(torque, velocity, kDt);
    const Q20 fixed_scale = fixed.Update(torque.cast<Q20>(), velocity.cast<Q20>(), Q20(kDt));
    worst_level =
        std::max(worst_level, std::abs(reference.level_j() - static_cast<double>(fixed.level_j())));
    worst_scale = std::max(worst_scale, std::abs(scale - static_cast<double>(fixed_scale)));
  }
  // 1 ms is 1048.576 LSB in Q11.20: each tick's energy is off by 0.04 %, a few percent of the
  // capacity over 3 s of bursts that move about 3 J through the port.
  CHECK(worst_level < 0.05 * Params().capacity_j);
  CHECK(worst_scale < 0.2);
}

// The MIT reply's velocity is truncated: at rest it reads half an LSB (0.0122 rad/s) off zero.
// Against a steady 5 N m push on every joint that alone would drain 0.3 W from the port; below
// the deadband it drains nothing, and a real motion above it still counts.
TEST_CASE("port tank: a velocity bias at rest neither drains nor fills the tank") {
  PortTankParams<double> p = Params();
  p.velocity_deadband_rad_s = 0.025;
  PortTank<double, kJoints> tank;
  tank.Configure(p);
  const JointVector<double, kJoints> push = JointVector<double, kJoints>::Constant(5.0);
  const JointVector<double, kJoints> bias = JointVector<double, kJoints>::Constant(-0.0122);
  for (int k = 0; k < 10000; ++k) {
    REQUIRE(tank.Update(push, bias, kDt) == 1.0);
  }
  CHECK(tank.level_j() == p.capacity_j);
  const JointVector<double, kJoints> moving = JointVector<double, kJoints>::Constant(-0.5);
  for (int k = 0; k < 10; ++k) {
    (void)tank.Update(push, moving, kDt);
  }
  CHECK(std::abs(tank.level_j() - (p.capacity_j - 10 * 12.5 * kDt)) < 1e-9);
}
