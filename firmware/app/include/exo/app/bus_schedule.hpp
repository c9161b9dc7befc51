// SPDX-License-Identifier: MIT
// The tick's traffic on the CAN buses (DESIGN.md section 2), with the devices of the bus layout:
//   1. SYNC (tick counter mod 256) on every bus;
//   2. the force sensor's two frames for this tick (the latest complete sample is used);
//   3. one frame per actuator (a torque command, or the enter frame while waiting for the
//      devices), each answered at once with its state: the frames on different buses go out
//      together and their replies are collected together, since the buses are independent;
//   4. on a fault, the safe stop: zero torque and the exit frame to every actuator, waited for
//      until they have left (a frame the transmit queue refuses is sent again after the wait).
// It decodes what arrives into the latest joint state and force, in the firmware's scalar. A
// reply counts only for an actuator polled in this tick and not yet answered: late, duplicate or
// unsolicited replies are counted and dropped, and so is anything the firmware does not expect.
// It knows nothing of the supervisor or the controller: the tick policy (control_loop.hpp) says
// what to send.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "exo/drivers/bus_layout.hpp"
#include "exo/drivers/rft_force_sensor.hpp"
#include "exo/drivers/sync_frame.hpp"
#include "exo/hal/can.hpp"
#include "exo/hal/clock.hpp"

namespace exo::app {

using drivers::kJoints;
using drivers::kMaxBuses;
using JointFlags = std::array<bool, kJoints>;

// Frames dropped in one tick's poll.
struct TrafficCounts {
  std::uint32_t malformed = 0;           // frames that failed to decode or were not expected
  std::uint32_t unexpected_replies = 0;  // late, duplicate or unsolicited replies
  std::uint32_t tx_refused = 0;          // frames a full transmit queue refused (not sent)
};

// How long the safe stop waits for its frames to leave a bus [us]: a tick's worth of frames on
// one bus (8 at about 130 us each at 1 Mbit/s) with room for arbitration losses.
inline constexpr std::uint32_t kStopFlushTimeoutUs = 2000;

template <typename Scalar>
class BusSchedule {
 public:
  using Joint = Eigen::Matrix<Scalar, kJoints, 1>;
  using Force = Eigen::Matrix<Scalar, 3, 1>;
  // kCommand: the torques; kDamping: the torques with the safe stop's damping gains; kEnter: the
  // enter-motor-mode frame.
  enum class PollFrame : std::uint8_t { kCommand, kDamping, kEnter };

  BusSchedule(std::array<hal::CanBus*, kMaxBuses> buses, hal::Clock* clock)
      : buses_(buses), clock_(clock) {}

  // The layout must be Valid() and name only buses this schedule was given; `damping_kd` are the
  // damping gains of kDamping frames [N m s/rad].
  Status Configure(const drivers::BusLayout& layout, std::uint32_t reply_timeout_us,
                   const std::array<float, kJoints>& damping_kd = {}) {
    if (!layout.Valid()) {
      return Status::kInvalidArgument;
    }
    for (int b = 0; b < layout.buses; ++b) {
      if (buses_[b] == nullptr) {
        return Status::kInvalidArgument;
      }
    }
    layout_ = layout;
    reply_timeout_us_ = reply_timeout_us;
    damping_kd_ = damping_kd;
    return Status::kOk;
  }

  // Step 1; clears the tick's counters and the bus-off flags.
  void BeginTick(std::uint32_t tick) {
    bus_off_ = false;
    bus_off_on_ = {};
    traffic_ = {};
    for (int b = 0; b < layout_.buses; ++b) {
      SendOn(b, drivers::EncodeSync(static_cast<std::uint8_t>(tick & 0xFF)));
    }
  }

  // Start: the enter frame to each actuator in turn, waiting for its answer (which confirms motor
  // mode in `confirmed`), then the sensor's bias and start commands.
  void StartDevices(JointFlags* confirmed) {
    for (int j = 0; j < kJoints; ++j) {
      SendOn(layout_.actuators[j].bus, layout_.actuators[j].EnterMotorMode());
      JointFlags only_j{};
      only_j[j] = true;
      DrainOneReply(layout_.actuators[j].bus, only_j, confirmed);
    }
    SendOn(layout_.sensor_bus, drivers::RftForceSensor::SetBiasFrame());
    SendOn(layout_.sensor_bus, drivers::RftForceSensor::StartFrame());
  }

  // Steps 2 and 3. Each round sends the next frame on every bus (a command with `torque_nm`, or
  // the enter frame to an actuator not yet in `answered`), then collects that round's replies; the
  // sensor's frames come right after SYNC, so the first round expects them too. Round r's
  // deadline is start_us + (r + 1) reply timeouts.
  void Poll(std::uint64_t start_us, PollFrame kind, const Joint& torque_nm, JointFlags* answered) {
    JointFlags polled{};
    std::array<int, kMaxBuses> next{};  // index into the bus's actuator list
    for (int round = 0; round < kJoints; ++round) {
      bool sent_any = false;
      std::array<int, kMaxBuses> expected{-1, -1};
      for (int b = 0; b < layout_.buses; ++b) {
        int j = layout_.NthActuatorOnBus(b, next[b]);
        while (kind == PollFrame::kEnter && j >= 0 && (*answered)[j]) {  // skip the confirmed
          j = layout_.NthActuatorOnBus(b, ++next[b]);
        }
        if (j >= 0) {
          const drivers::MitActuator& a = layout_.actuators[j];
          const float torque = static_cast<float>(torque_nm[j]);
          SendOn(b, kind == PollFrame::kEnter     ? a.EnterMotorMode()
                    : kind == PollFrame::kDamping ? a.DampedTorqueCommand(torque, damping_kd_[j])
                                                  : a.TorqueCommand(torque));
          polled[j] = true;
          ++next[b];
          expected[b] = j;
          sent_any = true;
        }
      }
      if (!sent_any && round > 0) {
        break;
      }
      Collect(start_us + reply_timeout_us_ * static_cast<std::uint32_t>(round + 1), expected,
              round == 0, polled, answered);
      if (!sent_any) {
        break;
      }
    }
  }

  // Step 4: zero torque to every actuator (unless the tick's poll just sent it), then the exit
  // frame (out of motor mode it holds no torque whatever arrives later); then the answers are
  // read so that the next tick starts from silence. The sensor keeps running for the log.
  void SafeStop(bool zero_torque_first) {
    for (const drivers::MitActuator& a : layout_.actuators) {
      if (zero_torque_first) {
        SendStopFrame(a.bus, a.TorqueCommand(0.0F));
      }
      SendStopFrame(a.bus, a.ExitMotorMode());
    }
    FlushAll();
    JointFlags all{};
    all.fill(true);
    JointFlags ignored{};
    DrainReplies(all, &ignored, (zero_torque_first ? 2 : 1) * kJoints);
  }

  // The damped stop's first frames, in the tick of the trip (its poll carried the last torques):
  // `torque_nm` with the damping gains to every actuator; the answers are read as in SafeStop.
  void SendDamping(const Joint& torque_nm) {
    for (int j = 0; j < kJoints; ++j) {
      const drivers::MitActuator& a = layout_.actuators[j];
      SendStopFrame(a.bus, a.DampedTorqueCommand(static_cast<float>(torque_nm[j]), damping_kd_[j]));
    }
    FlushAll();
    JointFlags all{};
    all.fill(true);
    JointFlags ignored{};
    DrainReplies(all, &ignored, kJoints);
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
  const drivers::BusLayout& layout() const { return layout_; }
  const TrafficCounts& traffic() const { return traffic_; }
  bool bus_off() const { return bus_off_; }  // some bus reported bus-off in this tick
  bool bus_off_on(int bus) const { return bus_off_on_[bus]; }

  // Bus-off recovery, once a bus has reported bus-off for `hold_off_ticks` consecutive ticks
  // (and again every hold_off_ticks while it stays off); true if this tick requested one. Call
  // once per tick, after its traffic.
  bool RecoverBusOff(std::uint32_t hold_off_ticks) {
    bool requested = false;
    for (int b = 0; b < layout_.buses; ++b) {
      if (!bus_off_on_[b]) {
        off_ticks_[b] = 0;
        continue;
      }
      if (++off_ticks_[b] >= hold_off_ticks) {
        off_ticks_[b] = 0;
        (void)buses_[b]->RequestRecovery();  // kOk or nothing to do: the next ticks tell
        requested = true;
      }
    }
    return requested;
  }

 private:
  // A refused frame of the tick's traffic is counted (the tick report shows it) and the next
  // tick carries fresh ones: nothing is retried here but the safe stop's frames.
  void SendOn(int bus, const hal::CanFrame& frame) { (void)SendCounted(bus, frame); }

  Status SendCounted(int bus, const hal::CanFrame& frame) {
    const Status status = buses_[bus]->Send(frame);
    if (status == Status::kBusOff) {
      bus_off_ = true;
      bus_off_on_[bus] = true;
    } else if (status == Status::kUnavailable) {
      ++traffic_.tx_refused;
    }
    return status;
  }

  // A frame of the safe stop is not given up on a full transmit queue: the queue is waited out
  // (bounded) and the frame sent once more.
  void SendStopFrame(int bus, const hal::CanFrame& frame) {
    if (SendCounted(bus, frame) == Status::kUnavailable) {
      (void)buses_[bus]->Flush(clock_->NowMicros() + kStopFlushTimeoutUs);
      SendOn(bus, frame);
    }
  }

  // Waits until the stop's frames have left every bus (bounded per bus).
  void FlushAll() {
    for (int b = 0; b < layout_.buses; ++b) {
      if (buses_[b]->Flush(clock_->NowMicros() + kStopFlushTimeoutUs) == Status::kBusOff) {
        bus_off_ = true;
        bus_off_on_[b] = true;
      }
    }
  }

  // Reads each bus until it has delivered what this round expects (the reply of actuator
  // expected[b], and on the sensor's bus the sensor sample if `want_sensor`) or the deadline
  // passed. Frames that arrive meanwhile are dispatched too.
  void Collect(std::uint64_t deadline_us, const std::array<int, kMaxBuses>& expected,
               bool want_sensor, const JointFlags& polled, JointFlags* answered) {
    for (int b = 0; b < layout_.buses; ++b) {
      hal::CanFrame frame;
      // Bounded: a bus cannot deliver more frames than its queue holds before the deadline.
      for (int guard = 0; guard < 64; ++guard) {
        const bool reply_done = expected[b] < 0 || (*answered)[expected[b]];
        const bool sensor_done = !want_sensor || b != layout_.sensor_bus || sensor_.fresh();
        if (reply_done && sensor_done) {
          break;
        }
        const Status status = buses_[b]->Receive(&frame, deadline_us);
        if (status != Status::kOk) {
          bus_off_ = bus_off_ || status == Status::kBusOff;
          break;
        }
        Dispatch(b, frame, polled, answered, &traffic_);
      }
    }
  }

  // Reads answers until `replies` actuator replies have arrived or the deadline passed (a dead
  // peer costs one reply timeout, a live one a round trip).
  void DrainReplies(const JointFlags& polled, JointFlags* answered, int replies) {
    TrafficCounts uncounted;
    const std::uint64_t deadline = clock_->NowMicros() + reply_timeout_us_;
    for (int b = 0; b < layout_.buses; ++b) {
      hal::CanFrame frame;
      int seen = 0;
      const int wanted = replies * layout_.ActuatorsOnBus(b) / kJoints;
      for (int guard = 0;
           guard < 64 && seen < wanted && buses_[b]->Receive(&frame, deadline) == Status::kOk;
           ++guard) {
        seen += frame.id == drivers::kMitReplyId ? 1 : 0;
        Dispatch(b, frame, polled, answered, &uncounted);
      }
    }
  }

  // The answer of the one actuator just sent its enter frame.
  void DrainOneReply(int bus, const JointFlags& polled, JointFlags* confirmed) {
    TrafficCounts uncounted;
    const std::uint64_t deadline = clock_->NowMicros() + reply_timeout_us_;
    hal::CanFrame frame;
    for (int guard = 0; guard < 64 && buses_[bus]->Receive(&frame, deadline) == Status::kOk;
         ++guard) {
      const bool was_confirmed = AllOf(polled, *confirmed);
      Dispatch(bus, frame, polled, confirmed, &uncounted);
      if (!was_confirmed && AllOf(polled, *confirmed)) {
        return;
      }
    }
  }

  static bool AllOf(const JointFlags& polled, const JointFlags& confirmed) {
    for (int j = 0; j < kJoints; ++j) {
      if (polled[j] && !confirmed[j]) return false;
    }
    return true;
  }

  void Dispatch(int bus, const hal::CanFrame& frame, const JointFlags& polled, JointFlags* answered,
                TrafficCounts* counts) {
    if (frame.id == drivers::kMitReplyId) {
      for (int j = 0; j < kJoints; ++j) {
        const drivers::MitActuator& a = layout_.actuators[j];
        if (!a.Owns(bus, frame)) {
          continue;
        }
        if (!polled[j] || (*answered)[j]) {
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
    if (bus == layout_.sensor_bus && drivers::RftForceSensor::IsDataFrame(frame)) {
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

  std::array<hal::CanBus*, kMaxBuses> buses_;
  hal::Clock* clock_;
  drivers::BusLayout layout_{};
  std::uint32_t reply_timeout_us_ = 300;
  std::array<float, kJoints> damping_kd_{};  // [N m s/rad]
  drivers::RftForceSensor sensor_;
  Joint position_ = Joint::Zero();
  Joint velocity_ = Joint::Zero();
  std::array<std::uint8_t, kJoints> actuator_error_{};
  JointFlags temperature_known_{};
  std::array<float, kJoints> temperature_c_{};
  Force force_ = Force::Zero();
  TrafficCounts traffic_{};
  bool bus_off_ = false;
  std::array<bool, kMaxBuses> bus_off_on_{};
  std::array<std::uint32_t, kMaxBuses> off_ticks_{};  // consecutive ticks a bus reported bus-off
};

}  // namespace exo::app
