// SPDX-License-Identifier: MIT
// The safety supervisor: an explicit state machine over the control loop (docs/safety.md).
//
//   kBoot --Boot()--> kWaitDevices --every actuator answered the enter frame--> kRun
//   kWaitDevices --no answer within wait_devices_ticks--> kFault
//   kRun --any fault condition--> kFault (latched: safe torque off every tick)
//   kFault --RequestRecovery(), after recovery_healthy_ticks healthy ticks with every joint
//            slower than recovery_speed_rad_s--> kWaitDevices
//
// Fault conditions, checked every tick in kRun:
//   an actuator's reply missing for reply_misses consecutive ticks (one lost reply, two missing
//   ticks with its quiet tick, rides through on the last command held), or reply_window_misses
//   times in its last reply_window_ticks ticks;
//   incomplete_window_misses ticks with some reply missing in the last incomplete_window_ticks
//   (misses spread over the joints, each under its own budget, still starve the controller);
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

#include "exo/app/supervisor_limits.hpp"

namespace exo::app {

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
    } else if ((wait_ticks_ = SaturatingIncrement(wait_ticks_)) >= limits_.wait_devices_ticks) {
      Trip(FaultCause::kDevicesTimeout, -1);
    }
  }

  // kRun: the measurements of this tick, before the controller runs. True while running.
  bool CheckInputs(const TickHealth& h) {
    last_tick_healthy_ = Healthy(h);
    healthy_ticks_ = last_tick_healthy_ && AllSlow(h) ? SaturatingIncrement(healthy_ticks_) : 0;
    if (state_ != SupervisorState::kRun) {
      return false;
    }
    if (h.bus_off) {
      return Trip(FaultCause::kBusOff, -1);
    }
    int first_missing = -1;
    for (int j = kSupervisedJoints - 1; j >= 0; --j) {
      first_missing = h.replied[j] ? first_missing : j;
    }
    if (CountIncomplete(first_missing >= 0)) {
      return Trip(FaultCause::kReplyMissing, first_missing);
    }
    temperature_warning_ = false;
    for (int j = 0; j < kSupervisedJoints; ++j) {
      reply_misses_[j] = h.replied[j] ? 0 : SaturatingIncrement(reply_misses_[j]);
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
    sensor_misses_ = h.sensor_fresh ? 0 : SaturatingIncrement(sensor_misses_);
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
    overruns_ = h.overrun ? SaturatingIncrement(overruns_) : 0;  // counts on with the check off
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
    saturated_ticks_ = saturated ? SaturatingIncrement(saturated_ticks_) : 0;
    if (saturated_ticks_ >= limits_.saturation_ticks) {
      return Trip(FaultCause::kTorqueSaturated, -1);
    }
    rate_limited_ticks_ = rate_limited ? SaturatingIncrement(rate_limited_ticks_) : 0;
    if (rate_limited_ticks_ >= limits_.rate_limited_ticks) {
      return Trip(FaultCause::kTorqueRate, -1);
    }
    return true;
  }

  // The explicit recovery command: from kFault back to kWaitDevices (the actuators are put in
  // motor mode again), only once the last recovery_healthy_ticks ticks were healthy with every
  // joint slower than recovery_speed_rad_s. False if refused.
  bool RequestRecovery() {
    if (state_ != SupervisorState::kFault || !last_tick_healthy_ ||
        healthy_ticks_ < limits_.recovery_healthy_ticks) {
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

  // Shifts this tick into the window of incomplete ticks; true when it holds too many.
  bool CountIncomplete(bool incomplete) {
    const int n = limits_.incomplete_window_ticks;
    if (n <= 0 || n > 63 || limits_.incomplete_window_misses <= 0) {
      return false;  // not checked
    }
    const std::uint64_t leaving = (incomplete_history_ >> (n - 1)) & 1U;
    incomplete_history_ = ((incomplete_history_ << 1) | (incomplete ? 1U : 0U)) & ((1ULL << n) - 1);
    incomplete_ticks_ += (incomplete ? 1 : 0) - static_cast<int>(leaving);
    return incomplete_ticks_ >= limits_.incomplete_window_misses;
  }

  bool AllSlow(const TickHealth& h) const {
    for (int j = 0; j < kSupervisedJoints; ++j) {
      if (!(std::fabs(h.velocity_rad_s[j]) < limits_.recovery_speed_rad_s)) {
        return false;
      }
    }
    return true;
  }

  void ClearCounters() {
    reply_misses_ = {};
    incomplete_history_ = 0;
    incomplete_ticks_ = 0;
    healthy_ticks_ = 0;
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
  std::uint64_t incomplete_history_ = 0;  // bit k: some reply missed k ticks ago
  int incomplete_ticks_ = 0;
  int healthy_ticks_ = 0;  // consecutive healthy ticks with every joint slow
  bool temperature_warning_ = false;
  int sensor_misses_ = 0;
  int saturated_ticks_ = 0;
  int rate_limited_ticks_ = 0;
  int overruns_ = 0;
  int wait_ticks_ = 0;
  bool last_tick_healthy_ = false;
};

}  // namespace exo::app
