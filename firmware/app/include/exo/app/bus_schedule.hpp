// SPDX-License-Identifier: MIT
// The tick's traffic on the CAN buses (DESIGN.md section 2), with the devices of the bus layout:
//   1. SYNC (tick counter mod 256) on every bus;
//   2. the force sensor's two frames for this tick (the latest complete sample is used);
//   3. one frame per actuator (a torque command, or the enter frame while waiting for the
//      devices), each answered at once with its state: the frames on different buses go out
//      together and their replies are collected together, since the buses are independent.
//      Before a round is sent, what its buses already hold is read and dispatched: a reply that
//      missed its tick waits there, and would otherwise pass for the answer to this round.
//      A joint whose answer did not arrive in its tick is quiet in the next one (no frame: its
//      actuator holds its last command), so that a late answer, which MIT replies cannot tell
//      from a fresh one, cannot come after a new command: whatever it sends then is dropped;
//   4. on a fault, the safe stop: zero torque and the exit frame to every actuator, waited for
//      until they have left (a frame the transmit queue refuses is sent again after the wait).
//      Safety frames are never held back for a quiet joint.
// What arrives is decoded by device_state.hpp, which also decides which reply counts; the frames
// are sent and read by bus_io.hpp. It knows nothing of the supervisor or the controller: the tick
// policy (control_loop.hpp) says what to send.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "exo/app/bus_io.hpp"
#include "exo/app/device_state.hpp"
#include "exo/drivers/bus_layout.hpp"
#include "exo/drivers/sync_frame.hpp"
#include "exo/hal/can.hpp"
#include "exo/hal/clock.hpp"

namespace exo::app {

template <typename Scalar>
class BusSchedule : public BusIo<Scalar> {
  using Io = BusIo<Scalar>;
  using Io::bus_off_, Io::bus_off_on_;
  using Io::buses_, Io::clock_, Io::layout_, Io::reply_timeout_us_, Io::sent_ns_, Io::traffic_;

 public:
  using Joint = typename Io::Joint;
  // kCommand: the torques; kDamping: the torques with the safe stop's damping gains; kEnter: the
  // enter-motor-mode frame.
  enum class PollFrame : std::uint8_t { kCommand, kDamping, kEnter };

  BusSchedule(std::array<hal::CanBus*, kMaxBuses> buses, hal::Clock* clock) : Io(buses, clock) {}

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
    outstanding_ = {};
    return Status::kOk;
  }

  // Step 1; clears the tick's counters and the bus-off flags.
  void BeginTick(std::uint32_t tick) {
    bus_off_ = false;
    bus_off_on_ = {};
    traffic_ = {};
    sent_ns_ = {};
    for (int b = 0; b < layout_.buses; ++b) {
      this->SendOn(b, drivers::EncodeSync(static_cast<std::uint8_t>(tick & 0xFF)));
    }
  }

  // Start: the enter frame to each actuator in turn, waiting for its answer (which confirms motor
  // mode in `confirmed`), then the sensor's bias and start commands.
  void StartDevices(JointFlags* confirmed) {
    for (int j = 0; j < kJoints; ++j) {
      this->SendOn(layout_.actuators[j].bus, layout_.actuators[j].EnterMotorMode());
      JointFlags only_j{};
      only_j[j] = true;
      this->DrainOneReply(layout_.actuators[j].bus, only_j, confirmed);
      outstanding_[j] = !(*confirmed)[j];
    }
    this->SendOn(layout_.sensor_bus, drivers::RftForceSensor::SetBiasFrame());
    this->SendOn(layout_.sensor_bus, drivers::RftForceSensor::StartFrame());
  }

  // Steps 2 and 3. Each round sends the next frame on every bus (a command with `torque_nm`, or
  // the enter frame to an actuator not yet in `answered`), then collects that round's replies; the
  // sensor's frames come right after SYNC, so the first round expects them too. Round r's
  // deadline is start_us + (r + 1) reply timeouts. With kDamping, a joint in `released` is sent
  // the exit frame instead: its actuator faulted, and it holds no torque. With
  // `quiet_outstanding`, a joint whose last frame had no answer in its tick is sent nothing (its
  // state stays unanswered for the tick); in fault the loop passes false: no safety frame is
  // held back.
  void Poll(std::uint64_t start_us, PollFrame kind, const Joint& torque_nm, JointFlags* answered,
            const JointFlags& released = {}, bool quiet_outstanding = true) {
    const JointFlags quiet = quiet_outstanding ? outstanding_ : JointFlags{};
    JointFlags polled{};
    std::array<int, kMaxBuses> next{};  // index into the bus's actuator list
    for (int round = 0; round < kJoints; ++round) {
      bool sent_any = false;
      std::array<int, kMaxBuses> expected{-1, -1};
      for (int b = 0; b < layout_.buses; ++b) {
        int j = layout_.NthActuatorOnBus(b, next[b]);
        // Skipped: the confirmed (enter frames), the quiet.
        while (j >= 0 && ((kind == PollFrame::kEnter && (*answered)[j]) || quiet[j])) {
          j = layout_.NthActuatorOnBus(b, ++next[b]);
        }
        if (j >= 0) {
          const drivers::MitActuator& a = layout_.actuators[j];
          const float torque = static_cast<float>(torque_nm[j]);
          // What the bus holds now answers nothing of this round: read it before the command.
          this->DispatchQueued(b, polled, answered);
          sent_ns_[j] = clock_->NowMicros() * 1000U;
          this->SendOn(b, kind == PollFrame::kEnter ? a.EnterMotorMode()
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
      this->Collect(start_us + reply_timeout_us_ * static_cast<std::uint32_t>(round + 1), expected,
                    round == 0, polled, answered);
      if (!sent_any) {
        break;
      }
    }
    MarkOutstanding(polled, *answered);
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
        delivered = this->SendStopFrame(a.bus, a.TorqueCommand(0.0F)) && delivered;
      }
      delivered = this->SendStopFrame(a.bus, a.ExitMotorMode()) && delivered;
    }
    delivered = this->FlushAll() && delivered;
    JointFlags all{};
    all.fill(true);
    JointFlags ignored{};
    this->DrainReplies(all, &ignored, (zero_torque_first ? 2 : 1) * kJoints);
    outstanding_.fill(true);  // which frame a late answer belongs to is unknown: a recovery
    return delivered;         // begins with a quiet tick
  }

  // The damped stop's first frames, in the tick of the trip (its poll carried the last torques):
  // `torque_nm` with the damping gains to every actuator, the exit frame to those `released`; the
  // answers are read as in SafeStop.
  void SendDamping(const Joint& torque_nm, const JointFlags& released) {
    for (int j = 0; j < kJoints; ++j) {
      const drivers::MitActuator& a = layout_.actuators[j];
      (void)this->SendStopFrame(
          a.bus, released[j]
                     ? a.ExitMotorMode()
                     : a.DampedTorqueCommand(static_cast<float>(torque_nm[j]), damping_kd_[j]));
    }
    (void)this->FlushAll();
    JointFlags all{};
    all.fill(true);
    JointFlags ignored{};
    this->DrainReplies(all, &ignored, kJoints);
    outstanding_.fill(true);  // as in SafeStop
  }

 private:
  // Joints whose last frame had no answer in its tick: that answer may still come.
  void MarkOutstanding(const JointFlags& polled, const JointFlags& answered) {
    for (int j = 0; j < kJoints; ++j) outstanding_[j] = polled[j] && !answered[j];
  }

  std::array<float, kJoints> damping_kd_{};  // [N m s/rad]
  JointFlags outstanding_{};                 // sent a frame whose answer did not arrive in its tick
};

}  // namespace exo::app
