// SPDX-License-Identifier: MIT
// One MIT-mode actuator on a bus: where it sits (bus, CAN ID), what its frames can carry (its
// ranges), and the frames the firmware exchanges with it. The torque range here is the motor's:
// the controllers' torque limits are read from it (BusLayout::TorqueLimitNm), never typed again.
#pragma once

#include <cstdint>

#include "exo/drivers/mit_motor.hpp"
#include "exo/hal/can.hpp"
#include "exo/status.hpp"

namespace exo::drivers {

struct MitActuator {
  std::uint8_t bus = 0;
  std::uint8_t can_id = 1;
  MitRanges ranges = kAk80_9;

  // Inside +/- the motor's torque range; NaN gives 0 (no NaN reaches an actuator) [N m].
  float ClampTorque(float torque_nm) const {
    const float limit = ranges.torque_nm;
    return torque_nm == torque_nm
               ? (torque_nm > limit ? limit : (torque_nm < -limit ? -limit : torque_nm))
               : 0.0F;
  }
  // A pure torque command (kp = kd = 0), clamped first [N m].
  hal::CanFrame TorqueCommand(float torque_nm) const {
    MitCommand c;
    c.torque_nm = ClampTorque(torque_nm);
    return EncodeMitCommand(can_id, c, ranges);
  }
  // Torque [N m] with the damping gain kd [N m s/rad] towards zero speed (kp = 0): the motor's
  // own servo loop brakes the joint. kd is clamped to [0, kd_max], a NaN gives 0.
  hal::CanFrame DampedTorqueCommand(float torque_nm, float kd_nms_rad) const {
    MitCommand c;
    c.torque_nm = ClampTorque(torque_nm);
    c.kd = kd_nms_rad > 0.0F ? (kd_nms_rad < ranges.kd_max ? kd_nms_rad : ranges.kd_max) : 0.0F;
    return EncodeMitCommand(can_id, c, ranges);
  }
  hal::CanFrame EnterMotorMode() const {
    return EncodeMitSpecial(can_id, MitSpecial::kEnterMotorMode);
  }
  hal::CanFrame ExitMotorMode() const {
    return EncodeMitSpecial(can_id, MitSpecial::kExitMotorMode);
  }

  // A position at the end of what the replies encode [rad]: an encoder that lost its count or
  // reads past the linkage's stops, not a joint position (the hard range lies well inside).
  bool AtRangeEnd(float position_rad) const {
    const float end = 0.999F * ranges.position_rad;
    return !(position_rad > -end && position_rad < end);
  }
  // Whether a reply frame received on `on_bus` names this actuator (the reply ID is shared: byte
  // 0 tells the motors apart).
  bool Owns(int on_bus, const hal::CanFrame& f) const {
    return on_bus == bus && f.id == kMitReplyId && f.dlc >= 1 && f.data[0] == can_id;
  }
  // Position [rad] and velocity [rad/s] of a reply this actuator Owns(); kMalformed as
  // DecodeMitReply.
  Status DecodeReply(const hal::CanFrame& f, MitReply* reply) const {
    return DecodeMitReply(f, ranges, reply);
  }
};

}  // namespace exo::drivers
