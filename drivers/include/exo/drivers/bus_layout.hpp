// SPDX-License-Identifier: MIT
// Which device sits where: the joints' actuators (bus, CAN ID, motor model) and the bus of the
// cuff force sensor. The default is the exoskeleton of DESIGN.md section 2: bus 0 carries motors
// 1-3 (AK80-9), bus 1 motors 4 (AK80-9) and 5 (AK60-6) and the sensor.
#pragma once

#include <array>
#include <cstdint>

#include "exo/drivers/mit_actuator.hpp"
#include "exo/drivers/rft_sensor.hpp"
#include "exo/hal/can.hpp"
#include "exo/status.hpp"

namespace exo::drivers {

inline constexpr int kJoints = 5;
inline constexpr int kMaxBuses = 2;

// Why a layout is refused, for a message (the device file's loader prints it).
struct LayoutCheck {
  Status status = Status::kOk;  // kInvalidArgument: refused
  const char* reason = "";      // what is wrong, to follow the joint's name
  int joint = -1;               // the joint concerned; -1: the layout as a whole
  int other = -1;               // the joint it collides with; -1: none
};

struct BusLayout {
  int buses = 2;
  std::array<MitActuator, kJoints> actuators = {
      {{0, 1, kAk80_9}, {0, 2, kAk80_9}, {0, 3, kAk80_9}, {1, 4, kAk80_9}, {1, 5, kAk60_6}}};
  std::uint8_t sensor_bus = 1;

  // Every device on an existing bus, every actuator with its own valid standard ID on its bus,
  // and none whose command frames carry an ID of the sensor's frames on the sensor's bus (a
  // command is sent with the actuator's CAN ID: 0x01 and 0x02 would pass for force data, 0x64
  // for a sensor command).
  LayoutCheck Check() const {
    const auto refused = [](const char* reason, int joint, int other) {
      return LayoutCheck{Status::kInvalidArgument, reason, joint, other};
    };
    if (buses < 1 || buses > kMaxBuses) {
      return refused("has a bus count other than 1 or 2", -1, -1);
    }
    if (sensor_bus >= buses) {
      return refused("puts the force sensor on a bus the device does not have", -1, -1);
    }
    for (int j = 0; j < kJoints; ++j) {
      const MitActuator& a = actuators[j];
      if (a.bus >= buses) {
        return refused("sits on a bus the device does not have", j, -1);
      }
      if (a.can_id == 0 || a.can_id > 0x7F) {
        return refused("has a CAN ID outside 1-127", j, -1);
      }
      if (!(a.ranges.torque_nm > 0.0F)) {
        return refused("has no torque range", j, -1);
      }
      if (a.bus == sensor_bus &&
          (a.can_id == kRftFirstId || a.can_id == kRftSecondId || a.can_id == kRftCommandId)) {
        return refused("has a CAN ID that the force sensor's frames use on its bus", j, -1);
      }
      for (int k = 0; k < j; ++k) {
        if (actuators[k].bus == a.bus && actuators[k].can_id == a.can_id) {
          return refused("has the same bus and CAN ID as", j, k);
        }
      }
    }
    return LayoutCheck{};
  }
  bool Valid() const { return Check().status == Status::kOk; }

  // The receive filters of `bus`: what the firmware listens to there (the actuators' replies, and
  // the sensor's two frames on its bus), written to out[0, 3); returns their count.
  int ReceiveFilters(int bus, hal::CanFilter* out) const {
    int n = 0;
    out[n++] = {kMitReplyId, hal::kStandardIdMask, false};
    if (bus == sensor_bus) {
      out[n++] = {kRftFirstId, hal::kStandardIdMask, false};
      out[n++] = {kRftSecondId, hal::kStandardIdMask, false};
    }
    return n;
  }
  static constexpr int kMaxReceiveFilters = 3;

  // The joint of the n-th actuator on `bus` (in joint order), or -1.
  int NthActuatorOnBus(int bus, int n) const {
    int seen = 0;
    for (int j = 0; j < kJoints; ++j) {
      if (actuators[j].bus == bus) {
        if (seen == n) {
          return j;
        }
        ++seen;
      }
    }
    return -1;
  }

  int ActuatorsOnBus(int bus) const {
    int count = 0;
    for (const MitActuator& a : actuators) count += a.bus == bus ? 1 : 0;
    return count;
  }

  // Waits for replies per tick: the motors of a bus share the reply ID, so they are polled one at
  // a time while the buses overlap; the bus with the most motors sets the count.
  int RoundTripsPerTick() const {
    int most = 0;
    for (int b = 0; b < buses; ++b) {
      const int on_bus = ActuatorsOnBus(b);
      most = on_bus > most ? on_bus : most;
    }
    return most;
  }

  // The controllers' torque limit of joint j: the motor's own range [N m].
  float TorqueLimitNm(int j) const { return actuators[j].ranges.torque_nm; }
};

}  // namespace exo::drivers
