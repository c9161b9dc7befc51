// SPDX-License-Identifier: MIT
// The MCU backend's cases on the bxCAN driver and model, written against a `check(passed, what,
// line)` as the conformance suite is, so that the defect test can count what a broken driver
// fails.
#pragma once

#include <cstdint>

#include "exo/hal/testing/bxcan_harness.hpp"
#include "exo/hal/testing/can_conformance.hpp"

namespace exo::hal::testing::bxcan_cases {

#define EXO_BXCAN_EXPECT(condition) check((condition), #condition, __LINE__)

// Counts what failed, for the defect test; `first_line` names the first failed expectation.
struct CountingCheck {
  int* failures;
  int* first_line;
  void operator()(bool passed, const char* /*what*/, int line) const {
    if (passed) return;
    if (*failures == 0) *first_line = line;
    ++*failures;
  }
};

using conformance::MakeFrame;

template <BxCanDefect kDefect, typename Check>
void FullTransmitQueue(Check&& check) {
  BxCanHarness<kDefect> h;
  EXO_BXCAN_EXPECT(h.started());
  int accepted = 0;
  for (int k = 0; k < 3 + 16; ++k) {  // the mailboxes, then the queue
    accepted += h.sender().Send(MakeFrame(0x300, 1, static_cast<std::uint8_t>(k))) == Status::kOk;
  }
  EXO_BXCAN_EXPECT(accepted == 3 + 16);
  EXO_BXCAN_EXPECT(h.sender().Send(MakeFrame(0x300, 1, 99)) == Status::kUnavailable);
  EXO_BXCAN_EXPECT(h.sender().counters().tx_overruns == 1);
  CanFrame got;
  int in_order = 0;
  for (int k = 0; k < 3 + 16; ++k) {
    in_order +=
        h.receiver().Receive(&got, h.NowMicros() + 10000) == Status::kOk && got.data[0] == k;
  }
  EXO_BXCAN_EXPECT(in_order == 3 + 16);
  EXO_BXCAN_EXPECT(h.sender().Flush(h.NowMicros() + 10000) == Status::kOk);
  EXO_BXCAN_EXPECT(h.receiver().Receive(&got, 0) == Status::kTimeout);
  EXO_BXCAN_EXPECT(h.receiver().counters().rx_overruns == 0);
}

// Five rounds to motors 3, 2, 1, the highest ID first: ID priority lets a refilled mailbox
// overtake an older frame to the same motor.
template <BxCanDefect kDefect, typename Check>
void OrderPerMotor(Check&& check) {
  BxCanHarness<kDefect> h;
  EXO_BXCAN_EXPECT(h.started());
  constexpr int kRounds = 5;
  for (int round = 0; round < kRounds; ++round) {
    for (std::uint32_t id = 3; id >= 1; --id) {
      EXO_BXCAN_EXPECT(h.sender().Send(MakeFrame(id, 1, static_cast<std::uint8_t>(round))) ==
                       Status::kOk);
    }
  }
  int last_round[4] = {-1, -1, -1, -1};
  int overtaken = 0;
  int received = 0;
  CanFrame got;
  while (received < 3 * kRounds &&
         h.receiver().Receive(&got, h.NowMicros() + 10000) == Status::kOk) {
    if (got.id < 1 || got.id > 3) break;
    overtaken += got.data[0] <= last_round[got.id] ? 1 : 0;
    last_round[got.id] = got.data[0];
    ++received;
  }
  EXO_BXCAN_EXPECT(received == 3 * kRounds);
  EXO_BXCAN_EXPECT(overtaken == 0);
  EXO_BXCAN_EXPECT(h.sender().Flush(h.NowMicros() + 10000) == Status::kOk);
}

// The receiver's core masked while five frames arrive: the FIFO keeps three (RFLM = 1), FOVR
// counts as a receive overrun, and the three come out in order once the mask lifts.
template <BxCanDefect kDefect, typename Check>
void FifoOverrun(Check&& check) {
  BxCanHarness<kDefect> h;
  EXO_BXCAN_EXPECT(h.started());
  const std::uint32_t masked = h.node_b().MaskInterrupts();
  for (int k = 0; k < 5; ++k) {
    EXO_BXCAN_EXPECT(h.sender().Send(MakeFrame(0x10, 1, static_cast<std::uint8_t>(k))) ==
                     Status::kOk);
  }
  EXO_BXCAN_EXPECT(h.sender().Flush(h.NowMicros() + 10000) == Status::kOk);
  h.node_b().UnmaskInterrupts(masked);
  CanFrame got;
  int in_order = 0;
  for (int k = 0; k < 3; ++k) {
    in_order += h.receiver().Receive(&got, 0) == Status::kOk && got.data[0] == k;
  }
  EXO_BXCAN_EXPECT(in_order == 3);
  EXO_BXCAN_EXPECT(h.receiver().Receive(&got, h.NowMicros() + 1000) == Status::kTimeout);
  EXO_BXCAN_EXPECT(h.receiver().counters().rx_overruns == 1);
  EXO_BXCAN_EXPECT(h.node_b().driver().fifo_overruns() == 1);
  EXO_BXCAN_EXPECT(h.node_b().stuck_interrupts() == 0);
}

// A short on the wire while frames are queued: every attempt fails with a bit error, TEC climbs
// by 8 an attempt, error passive at 128 is reported, bus-off past 255 too; the backend drops
// the queue and aborts the mailboxes (bxCAN would send them after the recovery), and after the
// loop's recovery request the first frame to leave is a new one.
template <BxCanDefect kDefect, typename Check>
void ShortedWire(Check&& check) {
  BxCanHarness<kDefect> h;
  EXO_BXCAN_EXPECT(h.started());
  h.wire().SetDominant(true);
  for (int k = 0; k < 8; ++k) {
    EXO_BXCAN_EXPECT(h.sender().Send(MakeFrame(0x600, 1, static_cast<std::uint8_t>(k))) ==
                     Status::kOk);
  }
  EXO_BXCAN_EXPECT(h.sender().Flush(h.NowMicros() + 5000) == Status::kBusOff);
  EXO_BXCAN_EXPECT(h.node_a().driver().bus_off());
  EXO_BXCAN_EXPECT(h.node_a().bus().bus_off());
  EXO_BXCAN_EXPECT(h.sender().counters().error_frames >= 1);  // error passive on the way
  EXO_BXCAN_EXPECT(h.wire().failed_attempts() == 32);
  EXO_BXCAN_EXPECT(h.node_a().bus().tx_queued() == 0);
  EXO_BXCAN_EXPECT(h.node_a().driver().TransmitIdle());
  EXO_BXCAN_EXPECT(h.sender().counters().tx_dropped == 8);
  EXO_BXCAN_EXPECT(h.sender().Send(MakeFrame(0x600, 1)) == Status::kBusOff);
  // Still shorted: the recovery cannot count its recessive bits.
  (void)h.sender().RequestRecovery();
  h.wire().Run(h.NowMicros() + 5000);
  EXO_BXCAN_EXPECT(h.node_a().driver().bus_off());
  h.wire().SetDominant(false);
  (void)h.sender().RequestRecovery();
  const std::uint64_t requested_us = h.NowMicros();
  h.wire().Run(requested_us + 1300);
  EXO_BXCAN_EXPECT(h.node_a().driver().bus_off());  // 128 x 11 bits are 1.408 ms
  h.wire().Run(requested_us + 1500);
  EXO_BXCAN_EXPECT(!h.node_a().driver().bus_off());
  EXO_BXCAN_EXPECT(h.node_a().driver().tec() == 0);
  // The backend hears of the recovery at its next masked section (BOFF clears silently).
  EXO_BXCAN_EXPECT(h.sender().Send(MakeFrame(0x7, 1, 0xEE)) == Status::kOk);
  CanFrame got;
  EXO_BXCAN_EXPECT(h.receiver().Receive(&got, h.NowMicros() + 2000) == Status::kOk &&
                   got.id == 0x7);
  EXO_BXCAN_EXPECT(h.receiver().Receive(&got, h.NowMicros() + 500) == Status::kTimeout);
}

#undef EXO_BXCAN_EXPECT

}  // namespace exo::hal::testing::bxcan_cases
