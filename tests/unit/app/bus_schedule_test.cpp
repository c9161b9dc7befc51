// SPDX-License-Identifier: MIT
// The tick's traffic against a scripted bus as mean as a real one (bus_schedule.hpp): a reply that
// missed its tick waits in the receive queue, a frame may be stamped before it is read, and a
// stalled controller refuses frames or never empties its transmit queue.
#include "exo/app/bus_schedule.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cstdint>
#include <memory>

#include "exo/app/control_loop_instances.hpp"
#include "exo/drivers/mit_motor.hpp"
#include "exo/hal/clock.hpp"
#include "exo/model/exo_model.hpp"

namespace {

using exo::Status;
using exo::app::BusSchedule;
using exo::app::JointFlags;
using exo::drivers::BusLayout;
using exo::hal::CanFrame;

// One bus: a receive queue the test fills, actuators that answer their commands (optionally with
// a stamp before the command left), and a transmit side that can stall.
class ScriptedBus final : public exo::hal::CanBus {
 public:
  ScriptedBus(int bus, const BusLayout* layout, exo::hal::VirtualClock* clock)
      : bus_(bus), layout_(layout), clock_(clock) {}

  void Queue(const CanFrame& f) {
    if (size_ < static_cast<int>(queue_.size())) queue_[static_cast<std::size_t>(size_++)] = f;
  }
  // The reply of joint j as its actuator would encode it, stamped at `stamp_ns`.
  CanFrame ReplyOf(int j, std::uint64_t stamp_ns) const {
    exo::drivers::MitReply reply;
    reply.motor_id = layout_->actuators[j].can_id;
    reply.position_rad = 0.1F;
    CanFrame f = exo::drivers::EncodeMitReply(reply, layout_->actuators[j].ranges, 8);
    f.timestamp_ns = stamp_ns;
    return f;
  }

  bool answer = true;     // actuators answer their frames
  int stale_joint = -1;   // this joint's answer is stamped before its command left
  int silent_joint = -1;  // this joint never answers
  Status send_status = Status::kOk;
  Status flush_status = Status::kOk;
  std::array<int, exo::drivers::kJoints> frames_to{};  // frames sent to each joint's actuator

 private:
  Status DoSend(const CanFrame& f) override {
    if (send_status != Status::kOk) return send_status;
    for (int j = 0; j < exo::drivers::kJoints; ++j) {
      const auto& a = layout_->actuators[j];
      if (a.bus == bus_ && f.id == a.can_id) ++frames_to[static_cast<std::size_t>(j)];
    }
    if (!answer) return Status::kOk;
    for (int j = 0; j < exo::drivers::kJoints; ++j) {
      const auto& a = layout_->actuators[j];
      if (a.bus != bus_ || f.id != a.can_id || j == silent_joint) continue;
      const std::uint64_t now_ns = clock_->NowMicros() * 1000U;
      Queue(ReplyOf(j, j == stale_joint ? now_ns - 1000U : now_ns + 1000U));
    }
    return Status::kOk;
  }
  Status DoReceive(CanFrame* f, std::uint64_t /*deadline_us*/) override {
    if (head_ == size_) {
      head_ = size_ = 0;
      return Status::kTimeout;
    }
    *f = queue_[static_cast<std::size_t>(head_++)];
    return Status::kOk;
  }
  Status DoSetFilters(const exo::hal::CanFilter*, int) override { return Status::kOk; }
  Status DoFlush(std::uint64_t) override { return flush_status; }

  int bus_;
  const BusLayout* layout_;
  exo::hal::VirtualClock* clock_;
  std::array<CanFrame, 64> queue_{};
  int head_ = 0;
  int size_ = 0;
};

struct Rig {
  BusLayout layout;
  exo::hal::VirtualClock clock;
  ScriptedBus bus0{0, &layout, &clock};
  ScriptedBus bus1{1, &layout, &clock};
  ScriptedBus& On(int j) { return layout.actuators[j].bus == 0 ? bus0 : bus1; }
};

}  // namespace

TEST_CASE("bus schedule: a reply left over from the last tick is not this tick's", "[unit][app]") {
  for (int j = 0; j < exo::drivers::kJoints; ++j) {
    INFO("late joint " << j + 1);
    Rig rig;
    rig.clock.Set(5000);
    BusSchedule<double> schedule({&rig.bus0, &rig.bus1}, &rig.clock);
    REQUIRE(schedule.Configure(rig.layout, 300) == Status::kOk);
    // The late actuator's answer to the last tick's command arrives after this tick's SYNC; its
    // answer to this tick's command will come one tick late again.
    rig.On(j).Queue(rig.On(j).ReplyOf(j, 4900 * 1000U));
    rig.On(j).silent_joint = j;
    JointFlags answered{};
    schedule.Poll(rig.clock.NowMicros(), BusSchedule<double>::PollFrame::kCommand,
                  BusSchedule<double>::Joint::Zero(), &answered);
    for (int k = 0; k < exo::drivers::kJoints; ++k) CHECK(answered[k] == (k != j));
    CHECK(schedule.traffic().unexpected_replies == 1);
  }
}

TEST_CASE("bus schedule: a reply stamped before its command left is refused", "[unit][app]") {
  for (int j = 0; j < exo::drivers::kJoints; ++j) {
    INFO("stale joint " << j + 1);
    Rig rig;
    rig.clock.Set(5000);
    BusSchedule<double> schedule({&rig.bus0, &rig.bus1}, &rig.clock);
    REQUIRE(schedule.Configure(rig.layout, 300) == Status::kOk);
    rig.On(j).stale_joint = j;
    JointFlags answered{};
    schedule.Poll(rig.clock.NowMicros(), BusSchedule<double>::PollFrame::kCommand,
                  BusSchedule<double>::Joint::Zero(), &answered);
    for (int k = 0; k < exo::drivers::kJoints; ++k) CHECK(answered[k] == (k != j));
    CHECK(schedule.traffic().unexpected_replies == 1);
  }
}

// The quiet tick (bus_schedule.hpp): a joint whose answer missed tick k is sent nothing in k + 1,
// where what it sends is a straggler; polled again in k + 2. The safe stop's frames and a poll in
// fault (quiet_outstanding false) still reach it.
TEST_CASE("bus schedule: a joint that missed its answer is quiet for one tick, never for the stop",
          "[unit][app]") {
  using Schedule = BusSchedule<double>;
  for (int j = 0; j < exo::drivers::kJoints; ++j) {
    INFO("joint " << j + 1);
    Rig rig;
    rig.clock.Set(5000);
    Schedule schedule({&rig.bus0, &rig.bus1}, &rig.clock);
    REQUIRE(schedule.Configure(rig.layout, 300) == Status::kOk);
    const auto poll = [&](bool quiet_outstanding) {
      JointFlags answered{};
      schedule.BeginTick(0);
      schedule.Poll(rig.clock.NowMicros(), Schedule::PollFrame::kCommand, Schedule::Joint::Zero(),
                    &answered, {}, quiet_outstanding);
      rig.clock.Advance(1000);
      return answered;
    };
    const auto frames = [&] { return rig.On(j).frames_to[static_cast<std::size_t>(j)]; };
    rig.On(j).silent_joint = j;
    CHECK_FALSE(poll(true)[j]);  // tick k: its answer missed
    rig.On(j).silent_joint = -1;
    rig.On(j).Queue(rig.On(j).ReplyOf(j, rig.clock.NowMicros() * 1000U + 10));  // the straggler
    const int before_quiet = frames();
    JointFlags answered = poll(true);  // tick k + 1: quiet
    CHECK(frames() == before_quiet);
    CHECK_FALSE(answered[j]);
    CHECK(schedule.traffic().unexpected_replies == 1);
    for (int k = 0; k < exo::drivers::kJoints; ++k) CHECK(answered[k] == (k != j));
    CHECK(poll(true)[j]);  // tick k + 2: polled and answered
    rig.On(j).silent_joint = j;
    (void)poll(true);
    const int before_fault = frames();
    (void)poll(false);  // in fault: polled all the same
    CHECK(frames() == before_fault + 1);
    const int before_stop = frames();
    CHECK(schedule.SafeStop(true));  // zero torque and exit frame to the quiet joint too
    CHECK(frames() == before_stop + 2);
    schedule.SendDamping(Schedule::Joint::Zero(), {});
    CHECK(frames() == before_stop + 3);
  }
}

// The devices never answer, so the supervisor trips from wait-devices (no hold) and every tick in
// fault sends the safe stop: its flag must say whether the frames left.
TEST_CASE("control loop: safe_stop_sent is false when the stop's frames did not leave",
          "[unit][app]") {
  struct Stall {
    const char* name;
    Status send;
    Status flush;
    bool delivered;
  };
  const Stall stalls[] = {
      {"a healthy controller", Status::kOk, Status::kOk, true},
      {"Send refuses (transmit queue full)", Status::kUnavailable, Status::kOk, false},
      {"Flush times out (frames stuck in the controller)", Status::kOk, Status::kTimeout, false},
  };
  for (const Stall& s : stalls) {
    INFO(s.name);
    Rig rig;
    rig.bus0.answer = rig.bus1.answer = false;
    auto loop = std::make_unique<exo::app::ControlLoop<double>>(
        std::array<exo::hal::CanBus*, 2>{&rig.bus0, &rig.bus1}, &rig.clock);
    exo::app::LoopConfig config;
    REQUIRE(loop->Configure(config, exo::control::ControllerKind::kAfitsmc,
                            exo::model::MakeExoChain<double>(), {}) == Status::kOk);
    loop->Start();
    exo::app::TickReport report;
    for (int k = 0; k < 200 && report.state != exo::app::SupervisorState::kFault; ++k) {
      report = loop->Tick();
      rig.clock.Advance(1000);
    }
    REQUIRE(report.state == exo::app::SupervisorState::kFault);
    rig.bus0.send_status = rig.bus1.send_status = s.send;
    rig.bus0.flush_status = rig.bus1.flush_status = s.flush;
    for (int k = 0; k < 3; ++k) {
      report = loop->Tick();
      rig.clock.Advance(1000);
      CHECK(report.safe_stop_sent == s.delivered);
    }
  }
}
