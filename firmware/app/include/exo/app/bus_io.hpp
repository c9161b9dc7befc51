// SPDX-License-Identifier: MIT
// The frames of one tick to and from the CAN buses, counted: what was refused, what reported
// bus-off, what arrived and was dispatched to the devices' state (device_state.hpp). Sends,
// bounded waits and reads only; which frame goes when is the bus schedule's (bus_schedule.hpp).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "exo/app/device_state.hpp"
#include "exo/drivers/bus_layout.hpp"
#include "exo/hal/can.hpp"
#include "exo/hal/clock.hpp"

namespace exo::app {

using drivers::kMaxBuses;

// How long the safe stop waits for its frames to leave a bus [us]: a tick's worth of frames on
// one bus (8 at about 130 us each at 1 Mbit/s) with room for arbitration losses.
inline constexpr std::uint32_t kStopFlushTimeoutUs = 2000;

template <typename Scalar>
class BusIo {
 public:
  using Joint = Eigen::Matrix<Scalar, kJoints, 1>;
  using Force = Eigen::Matrix<Scalar, 3, 1>;

  BusIo(std::array<hal::CanBus*, kMaxBuses> buses, hal::Clock* clock)
      : buses_(buses), clock_(clock) {}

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

 protected:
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
  DeviceState<Scalar> state_;
  // When each joint's command of this tick left [ns, on the clock's timeline]; 0: not sent.
  std::array<std::uint64_t, kJoints> sent_ns_{};
  TrafficCounts traffic_{};
  bool bus_off_ = false;
  std::array<bool, kMaxBuses> bus_off_on_{};
  std::array<std::uint32_t, kMaxBuses> off_ticks_{};  // consecutive ticks a bus reported bus-off
};

}  // namespace exo::app
