// SPDX-License-Identifier: MIT
// The supervisor's state machine, condition by condition (supervisor.hpp), and the virtual walls'
// law (soft_limits.hpp).
#include "exo/app/supervisor.hpp"

#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "exo/app/soft_limits.hpp"

using exo::app::FaultCause;
using exo::app::Supervisor;
using exo::app::SupervisorLimits;
using exo::app::SupervisorState;
using exo::app::TickHealth;

namespace {

TickHealth Healthy() {
  TickHealth h;
  h.replied.fill(true);
  h.sensor_fresh = true;
  return h;
}

Supervisor Running(const SupervisorLimits& limits = {}) {
  Supervisor s;
  s.Configure(limits);
  s.Boot();
  s.DevicesChecked(true);
  return s;
}

// The healthy ticks a recovery asks for, every joint at rest.
void HealthyTicks(Supervisor* s) {
  for (int k = 0; k < SupervisorLimits{}.recovery_healthy_ticks; ++k) s->CheckInputs(Healthy());
}

}  // namespace

TEST_CASE("supervisor: boot, wait for the devices, run", "[unit][app]") {
  Supervisor s;
  s.Configure({});
  CHECK(s.state() == SupervisorState::kBoot);
  CHECK_FALSE(s.CheckInputs(Healthy()));  // not running yet: no control
  s.Boot();
  CHECK(s.state() == SupervisorState::kWaitDevices);
  s.DevicesChecked(false);
  CHECK(s.state() == SupervisorState::kWaitDevices);
  s.DevicesChecked(true);
  CHECK(s.state() == SupervisorState::kRun);
  CHECK(s.CheckInputs(Healthy()));
  CHECK(s.CheckOutputs(true, false));
}

TEST_CASE("supervisor: devices that never answer are a fault", "[unit][app]") {
  SupervisorLimits limits;
  limits.wait_devices_ticks = 5;
  Supervisor s;
  s.Configure(limits);
  s.Boot();
  for (int k = 0; k < 4; ++k) s.DevicesChecked(false);
  CHECK(s.state() == SupervisorState::kWaitDevices);
  s.DevicesChecked(false);
  CHECK(s.state() == SupervisorState::kFault);
  CHECK(s.cause() == FaultCause::kDevicesTimeout);
}

TEST_CASE("supervisor: a reply missing rides through until N in a row", "[unit][app]") {
  Supervisor s = Running();
  TickHealth h = Healthy();
  h.replied[2] = false;
  CHECK(s.CheckInputs(h));
  CHECK(s.CheckInputs(h));
  CHECK(s.CheckInputs(Healthy()));  // the count starts again
  CHECK(s.CheckInputs(h));
  CHECK(s.CheckInputs(h));
  CHECK_FALSE(s.CheckInputs(h));
  CHECK(s.state() == SupervisorState::kFault);
  CHECK(s.cause() == FaultCause::kReplyMissing);
  CHECK(s.fault_joint() == 2);
}

TEST_CASE("supervisor: limits, NaN, overload and bus-off trip at once", "[unit][app]") {
  SECTION("position") {
    Supervisor s = Running();
    TickHealth h = Healthy();
    h.position_rad[4] = -3.2F;
    CHECK_FALSE(s.CheckInputs(h));
    CHECK(s.cause() == FaultCause::kPositionLimit);
    CHECK(s.fault_joint() == 4);
  }
  SECTION("position: the hard range is not symmetric") {
    const SupervisorLimits limits;
    Supervisor s = Running();
    TickHealth h = Healthy();
    h.position_rad[3] = limits.position_high_rad[3] - 0.01F;  // the elbow just inside extension
    CHECK(s.CheckInputs(h));
    h.position_rad[3] = limits.position_high_rad[3] + 0.01F;  // just past it
    CHECK_FALSE(s.CheckInputs(h));
    CHECK(s.cause() == FaultCause::kPositionLimit);
    CHECK(s.fault_joint() == 3);
    Supervisor t = Running();
    h = Healthy();
    h.position_rad[3] = limits.position_low_rad[3] - 0.01F;  // past full flexion
    CHECK_FALSE(t.CheckInputs(h));
  }
  SECTION("velocity") {
    Supervisor s = Running();
    TickHealth h = Healthy();
    h.velocity_rad_s[0] = SupervisorLimits{}.velocity_limit_rad_s[0] + 0.5F;
    CHECK_FALSE(s.CheckInputs(h));
    CHECK(s.cause() == FaultCause::kVelocityLimit);
  }
  SECTION("NaN measurement") {
    Supervisor s = Running();
    TickHealth h = Healthy();
    h.velocity_rad_s[1] = std::numeric_limits<float>::quiet_NaN();
    CHECK_FALSE(s.CheckInputs(h));
    CHECK(s.cause() == FaultCause::kNonFinite);
  }
  SECTION("NaN output") {
    Supervisor s = Running();
    CHECK(s.CheckInputs(Healthy()));
    CHECK_FALSE(s.CheckOutputs(false, false));
    CHECK(s.cause() == FaultCause::kNonFinite);
  }
  SECTION("sensor overload") {
    Supervisor s = Running();
    TickHealth h = Healthy();
    h.sensor_overload = true;
    CHECK_FALSE(s.CheckInputs(h));
    CHECK(s.cause() == FaultCause::kSensorOverload);
  }
  SECTION("bus-off") {
    Supervisor s = Running();
    TickHealth h = Healthy();
    h.bus_off = true;
    CHECK_FALSE(s.CheckInputs(h));
    CHECK(s.cause() == FaultCause::kBusOff);
  }
}

TEST_CASE("supervisor: saturation and overruns trip when they last", "[unit][app]") {
  SupervisorLimits limits;
  limits.saturation_ticks = 4;
  limits.overrun_ticks = 2;
  Supervisor s = Running(limits);
  for (int k = 0; k < 3; ++k) CHECK(s.CheckOutputs(true, true));
  CHECK(s.CheckOutputs(true, false));
  for (int k = 0; k < 3; ++k) CHECK(s.CheckOutputs(true, true));
  CHECK_FALSE(s.CheckOutputs(true, true));
  CHECK(s.cause() == FaultCause::kTorqueSaturated);

  limits.rate_limited_ticks = 3;
  Supervisor r = Running(limits);
  for (int k = 0; k < 2; ++k) CHECK(r.CheckOutputs(true, false, true));
  CHECK(r.CheckOutputs(true, false, false));  // a tick at the limit's inside resets the count
  for (int k = 0; k < 2; ++k) CHECK(r.CheckOutputs(true, false, true));
  CHECK_FALSE(r.CheckOutputs(true, false, true));
  CHECK(r.cause() == FaultCause::kTorqueRate);

  Supervisor t = Running(limits);
  TickHealth late = Healthy();
  late.overrun = true;
  CHECK(t.CheckInputs(late));
  CHECK_FALSE(t.CheckInputs(late));
  CHECK(t.cause() == FaultCause::kOverrun);

  limits.overrun_ticks = 0;  // lockstep: not checked
  Supervisor u = Running(limits);
  for (int k = 0; k < 100; ++k) CHECK(u.CheckInputs(late));
}

TEST_CASE("supervisor: a fault is latched; recovery only by command, only when healthy",
          "[unit][app]") {
  Supervisor s = Running();
  TickHealth h = Healthy();
  h.position_rad[0] = 4.0F;
  CHECK_FALSE(s.CheckInputs(h));
  CHECK_FALSE(s.CheckInputs(Healthy()));  // healthy again, still in fault
  CHECK(s.state() == SupervisorState::kFault);
  CHECK_FALSE(s.CheckInputs(h));     // the last tick was not healthy ...
  CHECK_FALSE(s.RequestRecovery());  // ... so recovery is refused
  CHECK(s.state() == SupervisorState::kFault);
  HealthyTicks(&s);
  CHECK(s.RequestRecovery());
  CHECK(s.state() == SupervisorState::kWaitDevices);
  s.DevicesChecked(true);
  CHECK(s.state() == SupervisorState::kRun);
  CHECK_FALSE(s.RequestRecovery());  // nothing to recover from
}

TEST_CASE("supervisor: replies lost two in every three trip within the window", "[unit][app]") {
  Supervisor s = Running();
  int tick = 0;
  for (; tick < 100 && s.state() == SupervisorState::kRun; ++tick) {
    TickHealth h = Healthy();
    h.replied[2] = tick % 3 == 0;  // never three misses in a row
    s.CheckInputs(h);
  }
  CHECK(s.state() == SupervisorState::kFault);
  CHECK(s.cause() == FaultCause::kReplyMissing);
  CHECK(s.fault_joint() == 2);
  CHECK(tick <= 16);  // the tenth miss
  // Consecutive counting alone (the windows off) never trips on that pattern.
  SupervisorLimits consecutive_only;
  consecutive_only.reply_window_misses = 0;
  consecutive_only.incomplete_window_misses = 0;
  Supervisor c = Running(consecutive_only);
  for (int k = 0; k < 1000; ++k) {
    TickHealth h = Healthy();
    h.replied[2] = k % 3 == 0;
    c.CheckInputs(h);
  }
  CHECK(c.state() == SupervisorState::kRun);
  // Nine misses spread over any 50 ticks ride through, for as long as they last.
  Supervisor spread = Running();
  for (int k = 0; k < 5000; ++k) {
    TickHealth h = Healthy();
    h.replied[4] = k % 6 != 0;  // 9 misses in every 50 ticks at most
    spread.CheckInputs(h);
  }
  CHECK(spread.state() == SupervisorState::kRun);
}

TEST_CASE("supervisor: an actuator error, a hot motor and a cuff force over its limit trip at once",
          "[unit][app]") {
  {
    Supervisor s = Running();
    TickHealth h = Healthy();
    h.actuator_error[1] = 2;  // over-current
    CHECK_FALSE(s.CheckInputs(h));
    CHECK(s.cause() == FaultCause::kActuatorError);
    CHECK(s.fault_joint() == 1);
  }
  {
    Supervisor s = Running();
    TickHealth h = Healthy();
    h.temperature_known.fill(true);
    h.temperature_c.fill(40.0F);
    CHECK(s.CheckInputs(h));
    CHECK_FALSE(s.temperature_warning());
    h.temperature_c[3] = 70.0F;  // above the warning, below the limit: runs on, warned
    CHECK(s.CheckInputs(h));
    CHECK(s.temperature_warning());
    h.temperature_c[3] = 80.0F;
    CHECK_FALSE(s.CheckInputs(h));
    CHECK(s.cause() == FaultCause::kOverTemperature);
    CHECK(s.fault_joint() == 3);
  }
  {
    Supervisor s = Running();
    TickHealth h = Healthy();
    h.temperature_c.fill(200.0F);  // not reported (Katz firmware: byte 6 is the bus voltage)
    CHECK(s.CheckInputs(h));
    h.cuff_force_n = 49.0F;
    CHECK(s.CheckInputs(h));
    h.cuff_force_n = 51.0F;
    CHECK_FALSE(s.CheckInputs(h));
    CHECK(s.cause() == FaultCause::kCuffForce);
  }
  {
    Supervisor s = Running();
    TickHealth h = Healthy();
    h.cuff_force_n = std::numeric_limits<float>::quiet_NaN();
    CHECK_FALSE(s.CheckInputs(h));
  }
}

TEST_CASE("supervisor: recovery is refused while the sensor is silent or frozen, accepted after",
          "[unit][app]") {
  Supervisor s = Running();
  TickHealth silent = Healthy();
  silent.sensor_fresh = false;
  for (int k = 0; k < 3; ++k) s.CheckInputs(silent);
  REQUIRE(s.cause() == FaultCause::kSensorMissing);
  s.CheckInputs(silent);  // every actuator answers, the sensor does not
  CHECK_FALSE(s.RequestRecovery());
  TickHealth frozen = Healthy();
  frozen.sensor_repeats = 10;
  s.CheckInputs(frozen);
  CHECK_FALSE(s.RequestRecovery());
  TickHealth hot = Healthy();
  hot.temperature_known[0] = true;
  hot.temperature_c[0] = 90.0F;
  s.CheckInputs(hot);
  CHECK_FALSE(s.RequestRecovery());
  HealthyTicks(&s);  // the sensor is back and sane
  CHECK(s.RequestRecovery());
  CHECK(s.state() == SupervisorState::kWaitDevices);
}

// One healthy tick is not a recovered device: the measurements must stay healthy for a stated
// number of ticks, with every joint below a speed bound (an arm still falling or swinging is not
// handed back to the controller).
TEST_CASE("supervisor: recovery needs consecutive healthy ticks with every joint slow",
          "[unit][app]") {
  for (int j = 0; j < exo::app::kSupervisedJoints; ++j) {
    INFO("moving joint " << j + 1);
    Supervisor s = Running();
    TickHealth bad = Healthy();
    bad.replied[j] = false;
    for (int k = 0; k < 3; ++k) s.CheckInputs(bad);
    REQUIRE(s.state() == SupervisorState::kFault);
    s.CheckInputs(Healthy());
    CHECK_FALSE(s.RequestRecovery());  // a single healthy tick
    TickHealth moving = Healthy();
    moving.velocity_rad_s[j] = 1.0F;  // inside the speed limit, yet not at rest
    for (int k = 0; k < 500; ++k) s.CheckInputs(moving);
    CHECK_FALSE(s.RequestRecovery());
    // Healthy and slow, but one tick short; then one unhealthy tick starts the count again.
    for (int k = 0; k + 1 < SupervisorLimits{}.recovery_healthy_ticks; ++k)
      s.CheckInputs(Healthy());
    CHECK_FALSE(s.RequestRecovery());
    s.CheckInputs(bad);
    s.CheckInputs(Healthy());
    CHECK_FALSE(s.RequestRecovery());
    HealthyTicks(&s);
    CHECK(s.RequestRecovery());
  }
}

// Each joint's misses stay under its own budget (one in six ticks), yet five ticks in six are
// incomplete and the controller steps once in six periods: the budget of incomplete ticks per
// window, across joints, trips it.
TEST_CASE("supervisor: misses rotating over the joints trip the incomplete-tick budget",
          "[unit][app]") {
  Supervisor s = Running();
  int tick = 0;
  for (; tick < 1000 && s.state() == SupervisorState::kRun; ++tick) {
    TickHealth h = Healthy();
    if (tick % 6 < exo::app::kSupervisedJoints) h.replied[tick % 6] = false;
    s.CheckInputs(h);
  }
  CHECK(s.state() == SupervisorState::kFault);
  CHECK(s.cause() == FaultCause::kReplyMissing);
  CHECK(tick <= 50);
  // A random 5 % of incomplete ticks (1 % frame loss on five replies) rides through.
  Supervisor lossy = Running();
  for (int k = 0; k < 20000; ++k) {
    TickHealth h = Healthy();
    h.replied[k % 5] = (k * 7919) % 100 >= 5;  // 5 in every 100 ticks, spread
    lossy.CheckInputs(h);
  }
  CHECK(lossy.state() == SupervisorState::kRun);
}

TEST_CASE("virtual walls: zero inside the soft range, a spring past it, damping only inwards",
          "[unit][app]") {
  exo::app::SoftLimits walls;
  walls.low_rad.fill(-1.0F);
  walls.high_rad.fill(1.0F);
  walls.stiffness_nm_rad = 20.0F;
  walls.damping_nms_rad = 2.0F;
  walls.damping_ramp_rad = 0.05F;
  using Joint = Eigen::Matrix<double, 5, 1>;
  const auto tau = [&](double q, double qd) {
    return exo::app::WallTorque<double, 5>(walls, Joint::Constant(q), Joint::Constant(qd))[2];
  };
  CHECK(tau(0.99, 3.0) == 0.0);                     // inside: transparency
  CHECK(tau(1.1, 0.0) == Approx(20.0 * 0.1));       // the spring: the user must push outwards
  CHECK(tau(-1.1, 0.0) == Approx(-20.0 * 0.1));     // and on the other side
  CHECK(tau(1.1, 0.5) == Approx(2.0 + 2.0 * 0.5));  // damping, fully faded in past the ramp
  CHECK(tau(1.1, -0.5) == Approx(2.0));             // none on the way out
  CHECK(tau(1.01, 0.5) == Approx(0.2 + 2.0 * 0.2 * 0.5));  // fading in over the ramp
  // Continuous at the edge: no step for a joint that crosses it at speed.
  CHECK(std::fabs(tau(1.0 + 1e-9, 2.0)) < 1e-6);
}

// Every counter of the supervisor counts through SaturatingIncrement: at its limit it stays there
// (a condition lasting 2^31 ticks stays counted, never wraps to a negative count under its limit).
TEST_CASE("supervisor: counters saturate at their limit", "[unit][app]") {
  constexpr int kMax = std::numeric_limits<int>::max();
  CHECK(exo::app::SaturatingIncrement(0) == 1);
  CHECK(exo::app::SaturatingIncrement(kMax - 1) == kMax);
  CHECK(exo::app::SaturatingIncrement(kMax) == kMax);
}
