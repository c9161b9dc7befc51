// SPDX-License-Identifier: MIT
// The supervisor's state machine, condition by condition (supervisor.hpp).
#include "exo/app/supervisor.hpp"

#include <catch2/catch.hpp>
#include <limits>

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
  SECTION("velocity") {
    Supervisor s = Running();
    TickHealth h = Healthy();
    h.velocity_rad_s[0] = 20.5F;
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
  CHECK_FALSE(s.CheckInputs(Healthy()));
  CHECK(s.RequestRecovery());
  CHECK(s.state() == SupervisorState::kWaitDevices);
  s.DevicesChecked(true);
  CHECK(s.state() == SupervisorState::kRun);
  CHECK_FALSE(s.RequestRecovery());  // nothing to recover from
}
