// SPDX-License-Identifier: MIT
// The safety supervisor: an explicit state machine over the control loop (docs/safety.md).
//
//   kBoot --Boot()--> kWaitDevices --every actuator answered the enter frame--> kRun
//   kWaitDevices --no answer within wait_devices_ticks--> kFault
//   kRun --any fault condition--> kFault (latched: safe torque off every tick)
//   kFault --RequestRecovery(), once the last tick was healthy--> kWaitDevices
//
// Fault conditions, checked every tick in kRun:
//   an actuator's reply missing for reply_misses consecutive ticks (one or two missing ticks ride
//   through with zero torque), or reply_window_misses times in its last reply_window_ticks ticks;
//   an actuator reporting an error code, or a temperature at its limit (a warning below it); the
//   cuff force above its limit; the sensor's sample missing for sensor_misses consecutive ticks
//   (the last sample is used meanwhile) or its overload flag set; a joint position outside its
//   hard range or a velocity outside its limit; the commanded torque saturated for
//   saturation_ticks consecutive ticks, or slewed by the torque-rate limit for rate_limited_ticks;
//   a NaN or inf in a measurement or in the controller's output; the tick overrunning its period
//   for overrun_ticks consecutive ticks (0: not checked, for lockstep runs); a bus reporting
//   bus-off.
// Pure logic, no I/O: the control loop feeds it a TickHealth and acts on the state.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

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
  // three misses are consecutive (two in every three trips after about 15 ticks). At a random 2 %
  // loss per reply (1 % per frame, both ways) ten of fifty has a probability of about 1e-7 per
  // window [misses, ticks; ticks <= 63].
  int reply_window_misses = 10;
  int reply_window_ticks = 50;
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
};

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

class Supervisor {
 public:
  void Configure(const SupervisorLimits& limits) {
    limits_ = limits;
    state_ = SupervisorState::kBoot;
    ClearCounters();
    cause_ = FaultCause::kNone;
    fault_joint_ = -1;
  }

  void Boot() {
    if (state_ == SupervisorState::kBoot) {
      Enter(SupervisorState::kWaitDevices);
    }
  }

  // kWaitDevices: whether every actuator has confirmed motor mode, once per tick.
  void DevicesChecked(bool all_ready) {
    if (state_ != SupervisorState::kWaitDevices) {
      return;
    }
    if (all_ready) {
      Enter(SupervisorState::kRun);
    } else if (++wait_ticks_ >= limits_.wait_devices_ticks) {
      Trip(FaultCause::kDevicesTimeout, -1);
    }
  }

  // kRun: the measurements of this tick, before the controller runs. True while running.
  bool CheckInputs(const TickHealth& h) {
    last_tick_healthy_ = Healthy(h);
    if (state_ != SupervisorState::kRun) {
      return false;
    }
    if (h.bus_off) {
      return Trip(FaultCause::kBusOff, -1);
    }
    temperature_warning_ = false;
    for (int j = 0; j < kSupervisedJoints; ++j) {
      reply_misses_[j] = h.replied[j] ? 0 : reply_misses_[j] + 1;
      if (reply_misses_[j] >= limits_.reply_misses || CountWindowMiss(j, !h.replied[j])) {
        return Trip(FaultCause::kReplyMissing, j);
      }
      if (!h.replied[j]) {
        continue;  // the joint's last state is stale: not judged
      }
      if (h.actuator_error[j] != 0) {
        return Trip(FaultCause::kActuatorError, j);
      }
      if (h.temperature_known[j]) {
        if (!(h.temperature_c[j] < limits_.temperature_limit_c)) {
          return Trip(FaultCause::kOverTemperature, j);
        }
        temperature_warning_ =
            temperature_warning_ || h.temperature_c[j] >= limits_.temperature_warning_c;
      }
      if (!std::isfinite(h.position_rad[j]) || !std::isfinite(h.velocity_rad_s[j])) {
        return Trip(FaultCause::kNonFinite, j);
      }
      if (!InsideHardRange(j, h.position_rad[j])) {
        return Trip(FaultCause::kPositionLimit, j);
      }
      if (std::fabs(h.velocity_rad_s[j]) > limits_.velocity_limit_rad_s[j]) {
        return Trip(FaultCause::kVelocityLimit, j);
      }
    }
    sensor_misses_ = h.sensor_fresh ? 0 : sensor_misses_ + 1;
    if (sensor_misses_ >= limits_.sensor_misses) {
      return Trip(FaultCause::kSensorMissing, -1);
    }
    if (h.sensor_fresh && h.sensor_overload) {
      return Trip(FaultCause::kSensorOverload, -1);
    }
    if (limits_.sensor_repeats > 0 && h.sensor_repeats >= limits_.sensor_repeats) {
      return Trip(FaultCause::kSensorStuck, -1);
    }
    if (!h.force_finite) {
      return Trip(FaultCause::kNonFinite, -1);
    }
    if (!(h.cuff_force_n <= limits_.cuff_force_limit_n)) {
      return Trip(FaultCause::kCuffForce, -1);
    }
    overruns_ = h.overrun ? overruns_ + 1 : 0;
    if (limits_.overrun_ticks > 0 && overruns_ >= limits_.overrun_ticks) {
      return Trip(FaultCause::kOverrun, -1);
    }
    return true;
  }

  // kRun: the controller's result for this tick (its command saturated; the command slewed by
  // the torque-rate limit). True while running.
  bool CheckOutputs(bool torque_finite, bool saturated, bool rate_limited = false) {
    if (state_ != SupervisorState::kRun) {
      return false;
    }
    if (!torque_finite) {
      return Trip(FaultCause::kNonFinite, -1);
    }
    saturated_ticks_ = saturated ? saturated_ticks_ + 1 : 0;
    if (saturated_ticks_ >= limits_.saturation_ticks) {
      return Trip(FaultCause::kTorqueSaturated, -1);
    }
    rate_limited_ticks_ = rate_limited ? rate_limited_ticks_ + 1 : 0;
    if (rate_limited_ticks_ >= limits_.rate_limited_ticks) {
      return Trip(FaultCause::kTorqueRate, -1);
    }
    return true;
  }

  // The explicit recovery command: from kFault back to kWaitDevices (the actuators are put in
  // motor mode again), only if the last tick's measurements were healthy. False if refused.
  bool RequestRecovery() {
    if (state_ != SupervisorState::kFault || !last_tick_healthy_) {
      return false;
    }
    Enter(SupervisorState::kWaitDevices);
    return true;
  }

  SupervisorState state() const { return state_; }
  FaultCause cause() const { return cause_; }
  int fault_joint() const { return fault_joint_; }  // -1: not joint-specific
  const SupervisorLimits& limits() const { return limits_; }
  // A motor at or above its warning temperature in the last tick (running on, but report it).
  bool temperature_warning() const { return temperature_warning_; }

 private:
  bool Trip(FaultCause cause, int joint) {
    cause_ = cause;
    fault_joint_ = joint;
    Enter(SupervisorState::kFault);
    return false;
  }

  void Enter(SupervisorState state) {
    state_ = state;
    ClearCounters();
  }

  // Shifts joint j's miss into its window; true when the window holds too many misses.
  bool CountWindowMiss(int j, bool missed) {
    const int n = limits_.reply_window_ticks;
    if (n <= 0 || n > 63 || limits_.reply_window_misses <= 0) {
      return false;  // not checked
    }
    const std::uint64_t leaving = (miss_history_[j] >> (n - 1)) & 1U;
    miss_history_[j] = ((miss_history_[j] << 1) | (missed ? 1U : 0U)) & ((1ULL << n) - 1);
    window_misses_[j] += (missed ? 1 : 0) - static_cast<int>(leaving);
    return window_misses_[j] >= limits_.reply_window_misses;
  }

  void ClearCounters() {
    reply_misses_ = {};
    miss_history_ = {};
    window_misses_ = {};
    sensor_misses_ = 0;
    saturated_ticks_ = 0;
    rate_limited_ticks_ = 0;
    overruns_ = 0;
    wait_ticks_ = 0;
  }

  // Every device fresh and sane: the precondition of a recovery. The sensor must have delivered
  // this tick and must not be frozen, so control never resumes on a stale force.
  bool Healthy(const TickHealth& h) const {
    if (h.bus_off || !h.force_finite || !h.sensor_fresh || h.sensor_overload ||
        (limits_.sensor_repeats > 0 && h.sensor_repeats >= limits_.sensor_repeats) ||
        !(h.cuff_force_n <= limits_.cuff_force_limit_n)) {
      return false;
    }
    for (int j = 0; j < kSupervisedJoints; ++j) {
      if (!h.replied[j] || h.actuator_error[j] != 0 ||
          (h.temperature_known[j] && !(h.temperature_c[j] < limits_.temperature_limit_c)) ||
          !InsideHardRange(j, h.position_rad[j]) ||
          !(std::fabs(h.velocity_rad_s[j]) <= limits_.velocity_limit_rad_s[j])) {
        return false;
      }
    }
    return true;
  }

  bool InsideHardRange(int j, float position_rad) const {
    return position_rad >= limits_.position_low_rad[j] &&
           position_rad <= limits_.position_high_rad[j];
  }

  SupervisorLimits limits_{};
  SupervisorState state_ = SupervisorState::kBoot;
  FaultCause cause_ = FaultCause::kNone;
  int fault_joint_ = -1;
  std::array<int, kSupervisedJoints> reply_misses_{};
  std::array<std::uint64_t, kSupervisedJoints> miss_history_{};  // bit k: missed k ticks ago
  std::array<int, kSupervisedJoints> window_misses_{};
  bool temperature_warning_ = false;
  int sensor_misses_ = 0;
  int saturated_ticks_ = 0;
  int rate_limited_ticks_ = 0;
  int overruns_ = 0;
  int wait_ticks_ = 0;
  bool last_tick_healthy_ = false;
};

}  // namespace exo::app
