// SPDX-License-Identifier: MIT
// The device description: everything the firmware must know about one exoskeleton and the person
// in it, in one place (docs/safety.md). On the host a TOML file fills it (exo-fw, exo-plant and
// exo-study --device); on the MCU the defaults here are compiled in. The controllers' torque
// limits are the motors' ranges (layout); a controller limit above them is refused.
#pragma once

#include <array>

#include "exo/app/soft_limits.hpp"
#include "exo/app/supervisor.hpp"
#include "exo/drivers/bus_layout.hpp"
#include "exo/status.hpp"

namespace exo::app {

// What the firmware does on a fault: the actuators stay in motor mode for hold_ticks with zero
// torque and the MIT damping gain kd, so that the arm sinks at about G / kd instead of falling,
// then leave motor mode (docs/safety.md gives the figures behind the defaults).
struct SafeStopParams {
  int hold_ticks = 2000;  // [ticks] (2 s at 1 kHz)
  // [N m s/rad]; joint 5's is small because its inertia is: kd dt / I stays below 1 on the plant's
  // 1 kHz hold of the motor's law.
  std::array<float, kSupervisedJoints> kd_nms_rad = {3.0F, 3.0F, 3.0F, 3.0F, 0.5F};
};

// The soft range: the hard range less a margin on every side [rad].
inline SoftLimits WallsInside(const SupervisorLimits& hard, float margin_rad) {
  SoftLimits walls;
  for (int j = 0; j < kSupervisedJoints; ++j) {
    walls.low_rad[j] = hard.position_low_rad[j] + margin_rad;
    walls.high_rad[j] = hard.position_high_rad[j] - margin_rad;
  }
  return walls;
}

struct DeviceDescription {
  drivers::BusLayout layout{};  // the actuators and their ranges, the sensor
  SupervisorLimits limits{};    // hard ranges, speed, force and temperature limits, thresholds
  // 0.25 rad: a 20 N m/rad wall takes 5 N m from the user at the hard range, several times the
  // torque a relaxed arm's weight or a light push puts on any joint.
  SoftLimits walls = WallsInside(limits, 0.25F);
  // The command's rate limit per joint, 5 N m per 1 ms tick: above the wearable AFITSMC's and
  // gravity compensation's largest steps on s1-s3 and the tuning scenario (6.7 N m, the first
  // tick's step from zero to the gravity torque; docs/safety.md). At 1 N m per tick the slew's
  // lag drove AFITSMC on s2 into a limit cycle [N m/s].
  float torque_rate_limit_nm_s = 5000.0F;
  SafeStopParams safe_stop{};

  // Every range ordered and inside what the hardware can carry; kInvalidArgument otherwise. A
  // speed limit at or above the replies' velocity range never trips (the study's devices).
  Status Validate() const {
    if (!layout.Valid() || !(torque_rate_limit_nm_s > 0.0F) || safe_stop.hold_ticks < 0 ||
        !(walls.stiffness_nm_rad >= 0.0F) || !(walls.damping_nms_rad >= 0.0F) ||
        !(walls.damping_ramp_rad > 0.0F)) {
      return Status::kInvalidArgument;
    }
    for (int j = 0; j < kSupervisedJoints; ++j) {
      const drivers::MitRanges& motor = layout.actuators[j].ranges;
      const float low = limits.position_low_rad[j];
      const float high = limits.position_high_rad[j];
      if (!(-motor.position_rad < low && low <= walls.low_rad[j] &&
            walls.low_rad[j] < walls.high_rad[j] && walls.high_rad[j] <= high &&
            high < motor.position_rad) ||
          !(limits.velocity_limit_rad_s[j] > 0.0F) ||
          !(safe_stop.kd_nms_rad[j] >= 0.0F && safe_stop.kd_nms_rad[j] <= motor.kd_max)) {
        return Status::kInvalidArgument;
      }
    }
    return Status::kOk;
  }
};

}  // namespace exo::app
