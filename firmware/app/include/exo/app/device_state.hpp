// SPDX-License-Identifier: MIT
// What the devices last said, decoded into the firmware's scalar: the latest reply per joint and
// the latest complete force sample. The bus schedule (bus_schedule.hpp) times the traffic; this
// decides which received frame counts. A reply counts only for an actuator polled in this tick,
// not yet answered, and not stamped before its command left: late, duplicate, unsolicited and
// stale replies are counted and dropped, and so is anything the firmware does not expect.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "exo/drivers/bus_layout.hpp"
#include "exo/drivers/rft_force_sensor.hpp"
#include "exo/hal/can.hpp"

namespace exo::app {

using drivers::kJoints;
using JointFlags = std::array<bool, kJoints>;

// Frames dropped in one tick's poll.
struct TrafficCounts {
  std::uint32_t malformed = 0;           // frames that failed to decode or were not expected
  std::uint32_t unexpected_replies = 0;  // late, duplicate, unsolicited or stale replies
  std::uint32_t tx_refused = 0;          // frames a full transmit queue refused (not sent)
};

template <typename Scalar>
class DeviceState {
 public:
  using Joint = Eigen::Matrix<Scalar, kJoints, 1>;
  using Force = Eigen::Matrix<Scalar, 3, 1>;

  // `sent_ns`: when each joint's command of this tick left, on the receive stamps' clock (0: not
  // known, not checked). A reply stamped before it answers an older command.
  void Dispatch(const drivers::BusLayout& layout, int bus, const hal::CanFrame& frame,
                const JointFlags& polled, const std::array<std::uint64_t, kJoints>& sent_ns,
                JointFlags* answered, TrafficCounts* counts) {
    if (frame.id == drivers::kMitReplyId) {
      for (int j = 0; j < kJoints; ++j) {
        const drivers::MitActuator& a = layout.actuators[j];
        if (!a.Owns(bus, frame)) {
          continue;
        }
        const bool stale = frame.timestamp_ns != 0 && frame.timestamp_ns < sent_ns[j];
        if (!polled[j] || (*answered)[j] || stale) {
          ++counts->unexpected_replies;
          return;
        }
        drivers::MitReply reply;
        if (a.DecodeReply(frame, &reply) == Status::kOk) {
          position_[j] = static_cast<Scalar>(reply.position_rad);
          velocity_[j] = static_cast<Scalar>(reply.velocity_rad_s);
          actuator_error_[j] = reply.error;
          temperature_known_[j] = reply.extended;
          temperature_c_[j] = reply.extended ? static_cast<float>(reply.byte6) : 0.0F;
          (*answered)[j] = true;
          return;
        }
      }
      ++counts->malformed;
      return;
    }
    if (bus == layout.sensor_bus && drivers::RftForceSensor::IsDataFrame(frame)) {
      const Status status = sensor_.Feed(frame);
      if (status == Status::kOk) {
        for (int i = 0; i < 3; ++i) {
          force_[i] = sensor_.template ForceN<Scalar>(i);
        }
      } else if (status == Status::kMalformed) {
        ++counts->malformed;
      }
      return;
    }
    ++counts->malformed;  // nothing the firmware expects
  }

  // Ends the tick's sample: fresh() reads false until the next complete sample.
  void ConsumeSensorSample() { sensor_.ClearFresh(); }

  const Joint& position() const { return position_; }  // [rad], latest reply per joint
  const Joint& velocity() const { return velocity_; }  // [rad/s]
  // The latest reply's error code (0: none) and temperature, per joint.
  const std::array<std::uint8_t, kJoints>& actuator_error() const { return actuator_error_; }
  const JointFlags& temperature_known() const { return temperature_known_; }
  const std::array<float, kJoints>& temperature_c() const { return temperature_c_; }  // [deg C]
  const Force& force() const { return force_; }  // [N], sensor frame, latest sample
  const drivers::RftForceSensor& sensor() const { return sensor_; }

 private:
  drivers::RftForceSensor sensor_;
  Joint position_ = Joint::Zero();
  Joint velocity_ = Joint::Zero();
  std::array<std::uint8_t, kJoints> actuator_error_{};
  JointFlags temperature_known_{};
  std::array<float, kJoints> temperature_c_{};
  Force force_ = Force::Zero();
};

}  // namespace exo::app
