// SPDX-License-Identifier: MIT
// The tick's traffic on the CAN buses (DESIGN.md section 2), with the devices of the bus layout:
//   1. SYNC (tick counter mod 256) on every bus;
//   2. the force sensor's two frames for this tick (the latest complete sample is used);
//   3. one frame per actuator (a torque command, or the enter frame while waiting for the
//      devices), each answered at once with its state: the frames on different buses go out
//      together and their replies are collected together, since the buses are independent.
//      Before a round is sent, what its buses already hold is read and dispatched: a reply that
//      missed its tick waits there, and would otherwise pass for the answer to this round;
//   4. on a fault, the safe stop: zero torque and the exit frame to every actuator, waited for
//      until they have left (a frame the transmit queue refuses is sent again after the wait).
// What arrives is decoded by device_state.hpp, which also decides which reply counts. It knows
// nothing of the supervisor or the controller: the tick policy (control_loop.hpp) says what to
// send.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "exo/app/device_state.hpp"
#include "exo/drivers/bus_layout.hpp"
#include "exo/drivers/sync_frame.hpp"
#include "exo/hal/can.hpp"
#include "exo/hal/clock.hpp"

namespace exo::app {

using drivers::kMaxBuses;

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
    sent_ns_ = {};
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
  // deadline is start_us + (r + 1) reply timeouts. With kDamping, a joint in `released` is sent
  // the exit frame instead: its actuator faulted, and it holds no torque.
  void Poll(std::uint64_t start_us, PollFrame kind, const Joint& torque_nm, JointFlags* answered,
            const JointFlags& released = {}) {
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
          // What the bus holds now answers nothing of this round: read it before the command.
          DispatchQueued(b, polled, answered);
          sent_ns_[j] = clock_->NowMicros() * 1000U;
          SendOn(b, kind == PollFrame::kEnter ? a.EnterMotorMode()
                    : kind == PollFrame::kDamping
                        ? (released[j] ? a.ExitMotorMode()
                                       : a.DampedTorqueCommand(torque, damping_kd_[j]))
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
  // read so that the next tick starts from silence. The sensor keeps running for the log. True
  // only if every frame was accepted and every bus reported it gone: a stalled controller (its
  // queue full, or never emptying) makes it false.
  bool SafeStop(bool zero_torque_first) {
    bool delivered = true;
    for (const drivers::MitActuator& a : layout_.actuators) {
      if (zero_torque_first) {
        delivered = SendStopFrame(a.bus, a.TorqueCommand(0.0F)) && delivered;
      }
      delivered = SendStopFrame(a.bus, a.ExitMotorMode()) && delivered;
    }
    delivered = FlushAll() && delivered;
    JointFlags all{};
    all.fill(true);
    JointFlags ignored{};
    DrainReplies(all, &ignored, (zero_torque_first ? 2 : 1) * kJoints);
    return delivered;
  }

  // The damped stop's first frames, in the tick of the trip (its poll carried the last torques):
  // `torque_nm` with the damping gains to every actuator, the exit frame to those `released`; the
  // answers are read as in SafeStop.
  void SendDamping(const Joint& torque_nm, const JointFlags& released) {
    for (int j = 0; j < kJoints; ++j) {
      const drivers::MitActuator& a = layout_.actuators[j];
      (void)SendStopFrame(
          a.bus, released[j]
                     ? a.ExitMotorMode()
                     : a.DampedTorqueCommand(static_cast<float>(torque_nm[j]), damping_kd_[j]));
    }
    (void)FlushAll();
    JointFlags all{};
    all.fill(true);
    JointFlags ignored{};
    DrainReplies(all, &ignored, kJoints);
  }

  // Ends the tick's sample: fresh() reads false until the next complete sample.
  void ConsumeSensorSample() { state_.ConsumeSensorSample(); }

  const Joint& position() const { return state_.position(); }  // [rad], latest reply per joint
  const Joint& velocity() const { return state_.velocity(); }  // [rad/s]
  // The latest reply's error code (0: none) and temperature, per joint.
  const std::array<std::uint8_t, kJoints>& actuator_error() const {
    return state_.actuator_error();
  }
  const JointFlags& temperature_known() const { return state_.temperature_known(); }
  const std::array<float, kJoints>& temperature_c() const { return state_.temperature_c(); }
  const Force& force() const { return state_.force(); }  // [N], sensor frame, latest sample
  const drivers::RftForceSensor& sensor() const { return state_.sensor(); }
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
  // (bounded) and the frame sent once more. True if the frame was accepted.
  bool SendStopFrame(int bus, const hal::CanFrame& frame) {
    Status status = SendCounted(bus, frame);
    if (status == Status::kUnavailable) {
      (void)buses_[bus]->Flush(clock_->NowMicros() + kStopFlushTimeoutUs);
      status = SendCounted(bus, frame);
    }
    return status == Status::kOk;
  }

  // Waits until the stop's frames have left every bus (bounded per bus); true if every bus
  // reported them gone.
  bool FlushAll() {
    bool flushed = true;
    for (int b = 0; b < layout_.buses; ++b) {
      const Status status = buses_[b]->Flush(clock_->NowMicros() + kStopFlushTimeoutUs);
      if (status == Status::kBusOff) {
        bus_off_ = true;
        bus_off_on_[b] = true;
      }
      flushed = flushed && status == Status::kOk;
    }
    return flushed;
  }

  // Reads what `bus` already holds, without waiting: a reply to a command of an earlier tick
  // (or of no command) is counted and dropped, the sensor's frames are taken. Bounded by the
  // receive queue's depth.
  void DispatchQueued(int bus, const JointFlags& polled, JointFlags* answered) {
    hal::CanFrame frame;
    for (int guard = 0; guard < 64; ++guard) {
      const Status status = buses_[bus]->Receive(&frame, 0);
      if (status != Status::kOk) {
        if (status == Status::kBusOff) bus_off_ = bus_off_on_[bus] = true;  // RecoverBusOff's
        return;
      }
      Dispatch(bus, frame, polled, answered, &traffic_);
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
        const bool sensor_done = !want_sensor || b != layout_.sensor_bus || state_.sensor().fresh();
        if (reply_done && sensor_done) {
          break;
        }
        const Status status = buses_[b]->Receive(&frame, deadline_us);
        if (status != Status::kOk) {
          if (status == Status::kBusOff) bus_off_ = bus_off_on_[b] = true;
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
    state_.Dispatch(layout_, bus, frame, polled, sent_ns_, answered, counts);
  }

  std::array<hal::CanBus*, kMaxBuses> buses_;
  hal::Clock* clock_;
  drivers::BusLayout layout_{};
  std::uint32_t reply_timeout_us_ = 300;
  std::array<float, kJoints> damping_kd_{};  // [N m s/rad]
  DeviceState<Scalar> state_;
  // When each joint's command of this tick left [ns, on the clock's timeline]; 0: not sent.
  std::array<std::uint64_t, kJoints> sent_ns_{};
  TrafficCounts traffic_{};
  bool bus_off_ = false;
  std::array<bool, kMaxBuses> bus_off_on_{};
  std::array<std::uint32_t, kMaxBuses> off_ticks_{};  // consecutive ticks a bus reported bus-off
};

}  // namespace exo::app
