// SPDX-License-Identifier: MIT
// The CAN bus contract (can_conformance.hpp) on the in-memory loopback and on the MCU backend over
// a simulated peripheral; the SocketCAN backend runs the same cases in the hil suite
// (can_conformance_socketcan.cpp), where a vcan interface exists. Then what only one backend has.

#include "can_conformance_catch.hpp"
#include "exo/hal/loopback_can.hpp"
#include "exo/hal/testing/fake_can_controller.hpp"

using exo::Status;
using exo::hal::CanFrame;
using exo::hal::conformance::MakeFrame;

namespace {

class LoopbackHarness {
 public:
  static constexpr bool kWaitsForDeadline = false;  // one thread: nothing can arrive meanwhile
  static constexpr bool kCountsFilteredFrames = true;

  LoopbackHarness() {
    (void)medium_.Attach(&a_);
    (void)medium_.Attach(&b_);
  }
  exo::hal::CanBus& sender() { return a_; }
  exo::hal::CanBus& receiver() { return b_; }
  std::uint64_t NowMicros() { return 0; }
  void SetBusDown(bool down) { medium_.SetDown(down); }

 private:
  exo::hal::LoopbackMedium medium_;
  exo::hal::LoopbackNode a_{&medium_}, b_{&medium_};
};

}  // namespace

#define EXO_CONFORMANCE_CASE(name, function)                                                     \
  TEMPLATE_TEST_CASE(name, "[unit][can][hal]", LoopbackHarness, exo::hal::testing::McuHarness) { \
    TestType harness;                                                                            \
    exo::hal::conformance::function(harness, exo::hal::conformance::CatchCheck{});               \
  }

EXO_CAN_CONFORMANCE_CASES(EXO_CONFORMANCE_CASE)

TEST_CASE("loopback: a full queue drops and counts, the medium has a node capacity",
          "[unit][can][hal]") {
  exo::hal::LoopbackMedium medium;
  exo::hal::LoopbackNode a(&medium), b(&medium);
  REQUIRE(medium.Attach(&a) == Status::kOk);
  REQUIRE(medium.Attach(&b) == Status::kOk);
  for (int k = 0; k < exo::hal::LoopbackNode::kQueueCapacity + 5; ++k) {
    REQUIRE(a.Send(MakeFrame(0x100, 1, static_cast<std::uint8_t>(k))) == Status::kOk);
  }
  CHECK(b.counters().rx_overruns == 5);
  CanFrame got;
  REQUIRE(b.Receive(&got, 0) == Status::kOk);
  CHECK(got.data[0] == 0);  // first in, first out
  exo::hal::LoopbackNode extra1(&medium), extra2(&medium), extra3(&medium);
  REQUIRE(medium.Attach(&extra1) == Status::kOk);
  REQUIRE(medium.Attach(&extra2) == Status::kOk);
  CHECK(medium.Attach(&extra3) == Status::kCapacityExceeded);
}

TEST_CASE("loopback: a synchronous handler answers within the sender's call", "[unit][can][hal]") {
  struct Echo final : exo::hal::FrameHandler {
    exo::hal::LoopbackNode* node = nullptr;
    void OnFrame(const CanFrame& f) override {
      CanFrame reply = f;
      reply.id = f.id + 1;
      (void)node->Send(reply);
    }
  } echo;
  exo::hal::LoopbackMedium medium;
  exo::hal::LoopbackNode host(&medium), device(&medium, &echo);
  echo.node = &device;
  REQUIRE(medium.Attach(&host) == Status::kOk);
  REQUIRE(medium.Attach(&device) == Status::kOk);
  REQUIRE(host.Send(MakeFrame(0x10, 2, 7)) == Status::kOk);
  CanFrame got;
  REQUIRE(host.Receive(&got, 0) == Status::kOk);
  CHECK(got.id == 0x11);
  CHECK(got.data[1] == 7);
}

TEST_CASE("MCU backend: a full interrupt queue keeps the oldest frames and counts the rest",
          "[unit][can][hal]") {
  exo::hal::testing::McuHarness h;
  h.controller_a().SetMailboxes(32);  // the receive side is under test: every frame leaves at once
  for (int k = 0; k < 16 + 3; ++k) {
    REQUIRE(h.sender().Send(MakeFrame(0x100, 1, static_cast<std::uint8_t>(k))) == Status::kOk);
  }
  CanFrame got;
  for (int k = 0; k < 16; ++k) {
    REQUIRE(h.receiver().Receive(&got, 0) == Status::kOk);
    CHECK(got.data[0] == k);
  }
  CHECK(h.receiver().counters().rx_overruns == 3);
  CHECK(h.receiver().Receive(&got, 0) == Status::kTimeout);
}

TEST_CASE("MCU backend: error interrupts are counted, recovery is the driver's to start",
          "[unit][can][hal]") {
  exo::hal::testing::McuHarness h;
  h.node_b().OnErrorIsr();
  h.node_b().OnErrorIsr();
  CanFrame got;
  CHECK(h.receiver().Receive(&got, 0) == Status::kTimeout);
  CHECK(h.receiver().counters().error_frames == 2);
  h.node_a().OnBusOffIsr();
  CHECK(h.sender().Send(MakeFrame(0x1, 1)) == Status::kBusOff);
  CHECK(h.node_a().RequestRecovery() == Status::kOk);
  CHECK(h.controller_a().recovery_requests() == 1);
  CHECK(h.sender().counters().recovery_requests == 1);
  h.node_a().OnBusRecoveredIsr();
  CHECK(h.sender().Send(MakeFrame(0x1, 1)) == Status::kOk);
}

TEST_CASE("MCU backend: a burst longer than the mailboxes waits in the queue and leaves in order",
          "[unit][can][hal]") {
  exo::hal::testing::McuHarness h;  // three transmit mailboxes
  for (int k = 0; k < 10; ++k) {
    REQUIRE(h.sender().Send(MakeFrame(0x200, 1, static_cast<std::uint8_t>(k))) == Status::kOk);
  }
  CHECK(h.node_a().tx_queued() == 7);
  CanFrame got;
  for (int k = 0; k < 10; ++k) {
    REQUIRE(h.receiver().Receive(&got, h.NowMicros() + 10000) == Status::kOk);
    CHECK(got.data[0] == k);
  }
  CHECK(h.sender().Flush(h.NowMicros() + 10000) == Status::kOk);
  CHECK(h.node_a().tx_queued() == 0);
  CHECK(h.controller_a().TransmitIdle());
  CHECK(h.sender().counters().tx_overruns == 0);
}

TEST_CASE("MCU backend: a full transmit queue refuses and counts, and loses nothing it took",
          "[unit][can][hal]") {
  exo::hal::testing::McuHarness h;
  for (int k = 0; k < 3 + 16; ++k) {  // the mailboxes, then the queue
    REQUIRE(h.sender().Send(MakeFrame(0x300, 1, static_cast<std::uint8_t>(k))) == Status::kOk);
  }
  CHECK(h.sender().Send(MakeFrame(0x300, 1, 99)) == Status::kUnavailable);
  CHECK(h.sender().counters().tx_overruns == 1);
  CanFrame got;
  for (int k = 0; k < 3 + 16; ++k) {
    REQUIRE(h.receiver().Receive(&got, h.NowMicros() + 10000) == Status::kOk);
    CHECK(got.data[0] == k);
  }
  CHECK(h.sender().Flush(h.NowMicros() + 10000) == Status::kOk);
  CHECK(h.receiver().Receive(&got, 0) == Status::kTimeout);
  CHECK(h.receiver().counters().rx_overruns == 0);
}

TEST_CASE("MCU backend: Flush waits for the wire and keeps its deadline", "[unit][can][hal]") {
  exo::hal::testing::McuHarness h;
  h.controller_a().SetStalled(true);  // nobody acknowledges: the mailbox never frees
  REQUIRE(h.sender().Send(MakeFrame(0x400, 1)) == Status::kOk);
  const std::uint64_t deadline_us = h.NowMicros() + 500;
  CHECK(h.sender().Flush(deadline_us) == Status::kTimeout);
  CHECK(h.NowMicros() >= deadline_us);
  h.controller_a().SetStalled(false);
  const std::uint64_t before_us = h.NowMicros();
  CHECK(h.sender().Flush(before_us + 500) == Status::kOk);
  CHECK(h.NowMicros() - before_us <= exo::hal::testing::FakeCanController::kDefaultTickUs);
}

namespace {
struct LateFrame {
  exo::hal::testing::FakeCanController* controller;
  CanFrame frame;
};
void RaiseLateFrame(void* context) {
  auto* late = static_cast<LateFrame*>(context);
  late->controller->RaiseReceive(late->frame);
}
}  // namespace

TEST_CASE("MCU backend: a frame that arrives between the wait's check and its sleep wakes it",
          "[unit][can][hal]") {
  exo::hal::testing::McuHarness h;
  // A 1 kHz tick: a lost wake-up would sleep to the next tick, 1 ms late.
  h.controller_b().SetTickUs(1000);
  LateFrame late{&h.controller_b(), MakeFrame(0x55, 1, 7)};
  h.controller_b().SetSleepHook(RaiseLateFrame, &late);
  const std::uint64_t before_us = h.NowMicros();
  CanFrame got;
  REQUIRE(h.receiver().Receive(&got, before_us + 5000) == Status::kOk);
  CHECK(got.id == 0x55);
  CHECK(h.NowMicros() == before_us);  // received without sleeping
  CHECK_FALSE(h.controller_b().masked());
}

TEST_CASE("MCU backend: a wait for a frame that never comes ends at its deadline",
          "[unit][can][hal]") {
  exo::hal::testing::McuHarness h;
  // The peripheral's next unrelated interrupt is 10 ms away: without a timer armed for the
  // deadline, the wait would sleep to it (on the MPS2 boards, SysTick's wrap: 0.67 s).
  h.controller_b().SetTickUs(10000);
  const std::uint64_t before_us = h.NowMicros();
  CanFrame got;
  CHECK(h.receiver().Receive(&got, before_us + 300) == Status::kTimeout);
  CHECK(h.NowMicros() == before_us + 300);
  CHECK(h.controller_b().deadline_wakes() == 1);
}

TEST_CASE("MCU backend: bus-off drops the queued frames and counts them", "[unit][can][hal]") {
  exo::hal::testing::McuHarness h;
  for (int k = 0; k < 8; ++k) {
    REQUIRE(h.sender().Send(MakeFrame(0x600, 1, static_cast<std::uint8_t>(k))) == Status::kOk);
  }
  REQUIRE(h.node_a().tx_queued() == 5);
  h.node_a().OnBusOffIsr();  // the handler only flags it: the backend's next call drops
  CHECK(h.sender().Send(MakeFrame(0x600, 1)) == Status::kBusOff);
  CHECK(h.node_a().tx_queued() == 0);
  CHECK(h.sender().counters().tx_dropped == 5);  // the mailboxes' three had left (FIFO order)
  CHECK(h.sender().Flush(h.NowMicros() + 1000) == Status::kBusOff);
}

TEST_CASE(
    "MCU backend: frames to each motor arrive in the order sent, on a controller that "
    "sends its mailboxes by ID priority unless asked for FIFO order",
    "[unit][can][hal]") {
  const bool fifo_capable = GENERATE(true, false);
  INFO((fifo_capable ? "FIFO mode on request (bxCAN TXFP = 1)" : "ID priority only"));
  exo::hal::testing::McuHarness h;
  h.controller_a().SetFifoCapable(fifo_capable);
  // Five rounds to motors 3, 2, 1 (the highest ID first: the worst case for ID priority), each
  // frame numbered by its round: 15 frames, what one mailbox and the queue hold.
  constexpr int kRounds = 5;
  for (int round = 0; round < kRounds; ++round) {
    for (std::uint32_t id = 3; id >= 1; --id) {
      REQUIRE(h.sender().Send(MakeFrame(id, 1, static_cast<std::uint8_t>(round))) == Status::kOk);
    }
  }
  std::array<int, 4> last_round{-1, -1, -1, -1};
  int overtaken = 0;
  int received = 0;
  CanFrame got;
  while (received < 3 * kRounds &&
         h.receiver().Receive(&got, h.NowMicros() + 10000) == Status::kOk) {
    REQUIRE(got.id >= 1);
    REQUIRE(got.id <= 3);
    overtaken += got.data[0] <= last_round[got.id] ? 1 : 0;
    last_round[got.id] = got.data[0];
    ++received;
  }
  CHECK(received == 3 * kRounds);
  CHECK(overtaken == 0);
  CHECK(h.sender().Flush(h.NowMicros() + 10000) == Status::kOk);
  CHECK(h.node_a().tx_queued() == 0);
}

TEST_CASE(
    "MCU backend: a bus-off at the worst instant loses no frame silently and leaves the "
    "queue consistent",
    "[unit][can][hal]") {
  using At = exo::hal::testing::FakeCanController::BusOffAt;
  const At at = GENERATE(At::kBeforeMask, At::kInTransmit, At::kInTransmitPreempting);
  const int nth = GENERATE(1, 2, 3);
  const bool fifo_capable = GENERATE(true, false);
  INFO("bus-off " << (at == At::kBeforeMask   ? "just before the loop's mask"
                      : at == At::kInTransmit ? "in a masked Transmit, pending"
                                              : "in a Transmit, preempting")
                  << ", Transmit call " << nth << (fifo_capable ? ", FIFO" : ", ID priority"));
  exo::hal::testing::McuHarness h;
  h.controller_a().SetFifoCapable(fifo_capable);
  int accepted = 0;
  for (int k = 0; k < 5; ++k) {  // the mailboxes busy, frames in the queue
    REQUIRE(h.sender().Send(MakeFrame(0x10 + static_cast<std::uint32_t>(k % 3), 1,
                                      static_cast<std::uint8_t>(k))) == Status::kOk);
    ++accepted;
  }
  h.controller_a().ArmBusOff(at, nth);
  for (int k = 5; k < 12; ++k) {
    const Status status = h.sender().Send(
        MakeFrame(0x10 + static_cast<std::uint32_t>(k % 3), 1, static_cast<std::uint8_t>(k)));
    REQUIRE((status == Status::kOk || status == Status::kBusOff));
    accepted += status == Status::kOk ? 1 : 0;
  }
  // The loop waits for the stop frames: the wire's completions run, and the bus-off comes.
  const Status flushed = h.sender().Flush(h.NowMicros() + 2000);
  CHECK(flushed == Status::kBusOff);
  CHECK(h.node_a().bus_off());
  // Consistent: nothing queued, no mailbox that would leave after the recovery.
  CHECK(h.node_a().tx_queued() == 0);
  CHECK(h.controller_a().TransmitIdle());
  // Counted: every frame Send took either reached the peer or is in tx_dropped.
  CanFrame got;
  int received = 0;
  while (received < 64 && h.receiver().Receive(&got, 0) == Status::kOk) ++received;
  CHECK(accepted == received + static_cast<int>(h.sender().counters().tx_dropped));
  // After the recovery, no stale frame: the first one to leave is the first one sent.
  h.controller_a().SetDown(false);
  h.node_a().OnBusRecoveredIsr();
  REQUIRE(h.sender().Send(MakeFrame(0x7, 1, 0xEE)) == Status::kOk);
  CHECK(h.sender().Flush(h.NowMicros() + 2000) == Status::kOk);
  REQUIRE(h.receiver().Receive(&got, h.NowMicros() + 2000) == Status::kOk);
  CHECK(got.id == 0x7);
  CHECK(h.receiver().Receive(&got, h.NowMicros() + 200) == Status::kTimeout);
  CHECK(h.node_a().tx_queued() == 0);
}
