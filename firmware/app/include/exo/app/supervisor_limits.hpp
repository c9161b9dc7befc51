// SPDX-License-Identifier: MIT
// What the supervisor (supervisor.hpp) works with: its states and fault causes, the limits it
// trips on (SupervisorLimits, part of the device description), and what one tick observed.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

namespace exo::app {

inline constexpr int kSupervisedJoints = 5;

enum class SupervisorState : std::uint8_t { kBoot, kWaitDevices, kRun, kFault };

enum class FaultCause : std::uint8_t {
  kNone,
  kReplyMissing,
  kSensorMissing,
  kSensorOverload,
  kSensorStuck,
  kPositionLimit,
  kVelocityLimit,
  kTorqueSaturated,
  kNonFinite,
  kOverrun,
  kBusOff,
  kDevicesTimeout,
  kActuatorError,
  kOverTemperature,
  kCuffForce,
  kTorqueRate,
};

inline const char* FaultCauseName(FaultCause cause) {
  switch (cause) {
    case FaultCause::kNone:
      return "none";
    case FaultCause::kReplyMissing:
      return "reply-missing";
    case FaultCause::kSensorMissing:
      return "sensor-missing";
    case FaultCause::kSensorOverload:
      return "sensor-overload";
    case FaultCause::kSensorStuck:
      return "sensor-stuck";
    case FaultCause::kPositionLimit:
      return "position-limit";
    case FaultCause::kVelocityLimit:
      return "velocity-limit";
    case FaultCause::kTorqueSaturated:
      return "torque-saturated";
    case FaultCause::kNonFinite:
      return "non-finite";
    case FaultCause::kOverrun:
      return "overrun";
    case FaultCause::kBusOff:
      return "bus-off";
    case FaultCause::kDevicesTimeout:
      return "devices-timeout";
    case FaultCause::kActuatorError:
      return "actuator-error";
    case FaultCause::kOverTemperature:
      return "over-temperature";
    case FaultCause::kCuffForce:
      return "cuff-force";
    case FaultCause::kTorqueRate:
      return "torque-rate";
  }
  return "unknown";
}

inline const char* SupervisorStateName(SupervisorState state) {
  switch (state) {
    case SupervisorState::kBoot:
      return "boot";
    case SupervisorState::kWaitDevices:
      return "wait-devices";
    case SupervisorState::kRun:
      return "run";
    case SupervisorState::kFault:
      return "fault";
  }
  return "unknown";
}

struct SupervisorLimits {
  int reply_misses = 3;  // consecutive ticks [ticks]
  // Intermittent loss: a joint whose replies go missing this often is not trusted even if no
  // three misses are consecutive (two in every three trips after about 15 ticks). The quiet tick
  // after each miss counts too, so 5 lost replies in 50 ticks trip: at a random 1 % loss per
  // reply about 1e-4 per window, at 2 % about 2e-3 (docs/safety.md) [misses, ticks; ticks <= 63].
  int reply_window_misses = 10;
  int reply_window_ticks = 50;
  // Ticks with any reply missing, whichever joint: a pattern that misses each joint in turn keeps
  // every joint under its own budget while the controller steps once in six periods. 20 of 50
  // trips such a pattern within 24 ticks; at a random 1 % loss per reply (about 10 % of ticks
  // incomplete, each loss with its quiet tick) about 2e-5 per window [ticks, ticks; ticks <= 63].
  int incomplete_window_misses = 20;
  int incomplete_window_ticks = 50;
  int sensor_misses = 3;    // consecutive ticks [ticks]
  int sensor_repeats = 10;  // consecutive bit-identical samples [samples]; 0 = not checked
  // A saturated command means the device cannot render what the controller asks. The shipped
  // controllers saturate only in transients of a few ticks on every scenario with the device's
  // limits (docs/safety.md); 50 ms of it is a controller that has lost authority, well before a
  // person's voluntary reaction (about 150 ms) [ticks].
  int saturation_ticks = 50;
  // The torque-rate limit slews the command; slewed this long, the controller is chattering or
  // running away rather than following the arm [ticks].
  int rate_limited_ticks = 25;
  int overrun_ticks = 3;         // consecutive ticks [ticks]; 0 = not checked
  int wait_devices_ticks = 100;  // [ticks]
  // The hard range of every joint (the linkage's stops, from the human range of motion; the
  // defaults are app/device.hpp's) [rad], and the joint speed limits [rad/s].
  std::array<float, kSupervisedJoints> position_low_rad = {-1.05F, -0.79F, -1.22F, -2.62F, -1.48F};
  std::array<float, kSupervisedJoints> position_high_rad = {3.14F, 3.14F, 1.57F, 0.26F, 1.48F};
  std::array<float, kSupervisedJoints> velocity_limit_rad_s = {6.0F, 6.0F, 6.0F, 8.0F, 15.0F};
  // The interaction force: a zero-force device is pushed with a few newtons; 50 N is ten times the
  // study's peaks and a third of ISO/TS 15066's quasi-static limit for the forearm (160 N) [N].
  float cuff_force_limit_n = 50.0F;
  // Motor temperature, where the actuator reports it (CubeMars, DLC 8; byte 6 read as degrees
  // Celsius): a warning, then a fault below the driver's own over-temperature cut-out [deg C].
  float temperature_warning_c = 65.0F;
  float temperature_limit_c = 80.0F;
  // Recovery: the measurements healthy for this many consecutive ticks (one healthy tick is one
  // frame from each device, not a recovered device) [ticks], with every joint slower than this,
  // so that the controller is not handed an arm that is still falling or swinging [rad/s].
  int recovery_healthy_ticks = 50;
  float recovery_speed_rad_s = 0.2F;
};

// Counters that count while a condition lasts stop at their limit instead of wrapping: a
// condition that lasted 2^31 ticks (25 days at 1 kHz) must not read as one that just began.
inline int SaturatingIncrement(int n) {
  return n < std::numeric_limits<int>::max() ? n + 1 : n;
}

// What one tick observed, in SI units (positions [rad], velocities [rad/s]).
struct TickHealth {
  std::array<bool, kSupervisedJoints> replied{};
  std::array<float, kSupervisedJoints> position_rad{};
  std::array<float, kSupervisedJoints> velocity_rad_s{};
  bool sensor_fresh = false;
  bool sensor_overload = false;
  int sensor_repeats = 0;  // consecutive bit-identical samples
  bool force_finite = true;
  bool bus_off = false;
  bool overrun = false;
  std::array<std::uint8_t, kSupervisedJoints> actuator_error{};  // 0: none (MIT reply byte 7)
  std::array<bool, kSupervisedJoints> temperature_known{};       // the reply carries one
  std::array<float, kSupervisedJoints> temperature_c{};
  float cuff_force_n = 0;  // |f_c| of the latest sample [N]
};

}  // namespace exo::app
