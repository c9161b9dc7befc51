// SPDX-License-Identifier: MIT
// The CanBus contract, one suite for every backend: the host test runs it on the loopback and on
// the MCU backend over a simulated peripheral, the target image runs it on the MCU backend in
// QEMU, and the hil suite runs it on SocketCAN over vcan. No Catch2, heap or exceptions here: the
// caller passes `check(bool passed, const char* what, int line)`.
//
// A harness provides:
//   CanBus& sender(); CanBus& receiver();   two nodes on one medium
//   std::uint64_t NowMicros();                the clock the backend's deadlines are on
//   void SetBusDown(bool down);               take the medium down and bring it back
//   static constexpr bool kWaitsForDeadline;  Receive blocks until the deadline (false: a
//                                             single-threaded backend answers at once)
//   static constexpr bool kCountsFilteredFrames;  filtering happens in software, counted
#pragma once

#include <cstdint>

#include "exo/hal/can.hpp"

namespace exo::hal::conformance {

#define EXO_CAN_EXPECT(condition) check((condition), #condition, __LINE__)

inline CanFrame MakeFrame(std::uint32_t id, std::uint8_t dlc, std::uint8_t fill = 0) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  f.data.fill(fill);
  return f;
}

// Empties the receiver's queue so that each case starts from silence (bounded: 256 frames).
inline void Drain(CanBus& bus) {
  CanFrame f;
  for (int k = 0; k < 256 && bus.Receive(&f, 0) == Status::kOk; ++k) {
  }
}

template <typename Harness, typename Check>
void DeliversToOthersNotSender(Harness& h, Check&& check) {
  Drain(h.receiver());
  Drain(h.sender());
  const CanCounters sender_before = h.sender().counters();
  const CanCounters receiver_before = h.receiver().counters();
  EXO_CAN_EXPECT(h.sender().Send(MakeFrame(0x123, 3, 0xAB)) == Status::kOk);
  CanFrame got;
  EXO_CAN_EXPECT(h.receiver().Receive(&got, h.NowMicros() + 200000) == Status::kOk);
  EXO_CAN_EXPECT(got.id == 0x123 && got.dlc == 3 && got.data[0] == 0xAB && got.data[2] == 0xAB);
  EXO_CAN_EXPECT(!got.extended && !got.remote);
  EXO_CAN_EXPECT(h.sender().Receive(&got, h.NowMicros() + 2000) == Status::kTimeout);
  EXO_CAN_EXPECT(h.sender().counters().tx_frames == sender_before.tx_frames + 1);
  EXO_CAN_EXPECT(h.receiver().counters().rx_frames == receiver_before.rx_frames + 1);
}

template <typename Harness, typename Check>
void RefusesInvalidFrames(Harness& h, Check&& check) {
  Drain(h.receiver());
  const std::uint32_t rejected_before = h.sender().counters().tx_rejected;
  EXO_CAN_EXPECT(h.sender().Send(MakeFrame(0x123, 9)) == Status::kInvalidArgument);
  EXO_CAN_EXPECT(h.sender().Send(MakeFrame(0x800, 1)) == Status::kInvalidArgument);  // 12 bits
  CanFrame too_long_extended = MakeFrame(0x20000000, 1);
  too_long_extended.extended = true;
  EXO_CAN_EXPECT(h.sender().Send(too_long_extended) == Status::kInvalidArgument);
  EXO_CAN_EXPECT(h.sender().counters().tx_rejected == rejected_before + 3);
  CanFrame got;
  EXO_CAN_EXPECT(h.receiver().Receive(&got, h.NowMicros() + 2000) ==
                 Status::kTimeout);  // nothing left
}

template <typename Harness, typename Check>
void CarriesEveryFrameKind(Harness& h, Check&& check) {
  Drain(h.receiver());
  CanFrame extended = MakeFrame(0x1ABCDEF, 8);
  extended.extended = true;
  for (int i = 0; i < 8; ++i) extended.data[i] = static_cast<std::uint8_t>(0x11 * (i + 1));
  CanFrame remote = MakeFrame(0x7FF, 2);
  remote.remote = true;
  const CanFrame empty = MakeFrame(0x000, 0);
  EXO_CAN_EXPECT(h.sender().Send(extended) == Status::kOk);
  EXO_CAN_EXPECT(h.sender().Send(remote) == Status::kOk);
  EXO_CAN_EXPECT(h.sender().Send(empty) == Status::kOk);
  CanFrame got;
  EXO_CAN_EXPECT(h.receiver().Receive(&got, h.NowMicros() + 200000) == Status::kOk);
  EXO_CAN_EXPECT(got.extended && got.id == 0x1ABCDEF && got.dlc == 8 && got.data == extended.data);
  EXO_CAN_EXPECT(h.receiver().Receive(&got, h.NowMicros() + 200000) == Status::kOk);
  EXO_CAN_EXPECT(got.remote && !got.extended && got.id == 0x7FF && got.dlc == 2);
  EXO_CAN_EXPECT(h.receiver().Receive(&got, h.NowMicros() + 200000) == Status::kOk);
  EXO_CAN_EXPECT(!got.remote && got.id == 0x000 && got.dlc == 0);
}

template <typename Harness, typename Check>
void KeepsOrderAndTimestamps(Harness& h, Check&& check) {
  Drain(h.receiver());
  constexpr int kFrames = 12;
  for (int k = 0; k < kFrames; ++k) {
    EXO_CAN_EXPECT(h.sender().Send(MakeFrame(0x100 + static_cast<std::uint32_t>(k % 3), 1,
                                             static_cast<std::uint8_t>(k))) == Status::kOk);
  }
  CanFrame got;
  std::uint64_t last_stamp_ns = 0;
  int in_order = 0;
  for (int k = 0; k < kFrames; ++k) {
    if (h.receiver().Receive(&got, h.NowMicros() + 200000) == Status::kOk && got.data[0] == k &&
        got.timestamp_ns >= last_stamp_ns) {
      ++in_order;
    }
    last_stamp_ns = got.timestamp_ns;
  }
  EXO_CAN_EXPECT(in_order == kFrames);
}

template <typename Harness, typename Check>
void FiltersPassOnlyWhatTheyMatch(Harness& h, Check&& check) {
  Drain(h.receiver());
  const std::uint32_t filtered_before = h.receiver().counters().rx_filtered;
  const CanFilter filters[] = {{0x000, 0x7FF, false}, {0x000, 0x7F0, false}};  // 0x000, 0x00x
  EXO_CAN_EXPECT(h.receiver().SetFilters(filters, 2) == Status::kOk);
  const std::uint32_t ids[] = {0x000, 0x001, 0x00F, 0x010, 0x064, 0x080};
  for (const std::uint32_t id : ids) {
    EXO_CAN_EXPECT(h.sender().Send(MakeFrame(id, 1)) == Status::kOk);
  }
  CanFrame extended = MakeFrame(0x001, 1);  // same number, other kind: not matched
  extended.extended = true;
  EXO_CAN_EXPECT(h.sender().Send(extended) == Status::kOk);
  CanFrame got;
  int received = 0;
  int outside = 0;
  for (int k = 0; k < 8 && h.receiver().Receive(&got, h.NowMicros() + 20000) == Status::kOk; ++k) {
    ++received;
    outside += (got.id >= 0x010 || got.extended) ? 1 : 0;
  }
  EXO_CAN_EXPECT(received == 3);
  EXO_CAN_EXPECT(outside == 0);
  if (Harness::kCountsFilteredFrames) {
    EXO_CAN_EXPECT(h.receiver().counters().rx_filtered == filtered_before + 4);
  }
  CanFilter too_many[CanBus::kMaxFilters + 1] = {};
  EXO_CAN_EXPECT(h.receiver().SetFilters(too_many, CanBus::kMaxFilters + 1) ==
                 Status::kCapacityExceeded);
  const CanFilter bad{0x800, 0x7FF, false};
  EXO_CAN_EXPECT(h.receiver().SetFilters(&bad, 1) == Status::kInvalidArgument);
  EXO_CAN_EXPECT(h.receiver().SetFilters(nullptr, 0) == Status::kOk);  // accept all again
  EXO_CAN_EXPECT(h.sender().Send(MakeFrame(0x080, 1)) == Status::kOk);
  EXO_CAN_EXPECT(h.receiver().Receive(&got, h.NowMicros() + 200000) == Status::kOk &&
                 got.id == 0x080);
}

template <typename Harness, typename Check>
void HonoursTheDeadline(Harness& h, Check&& check) {
  Drain(h.receiver());
  CanFrame got;
  const std::uint64_t deadline_us = h.NowMicros() + 3000;
  EXO_CAN_EXPECT(h.receiver().Receive(&got, deadline_us) == Status::kTimeout);
  if (Harness::kWaitsForDeadline) {
    EXO_CAN_EXPECT(h.NowMicros() >= deadline_us);
  }
  // A deadline already past still delivers a frame that is waiting (once it has left the sender:
  // on a wire that takes time, as bxCAN's, 55 us at 1 Mbit/s).
  EXO_CAN_EXPECT(h.sender().Send(MakeFrame(0x42, 1)) == Status::kOk);
  EXO_CAN_EXPECT(h.sender().Flush(h.NowMicros() + 200000) == Status::kOk);
  EXO_CAN_EXPECT(h.receiver().Receive(&got, 0) == Status::kOk && got.id == 0x42);
}

template <typename Harness, typename Check>
void ReportsBusOffAndRecovers(Harness& h, Check&& check) {
  Drain(h.receiver());
  h.SetBusDown(true);
  EXO_CAN_EXPECT(h.sender().Send(MakeFrame(0x100, 1)) == Status::kBusOff);
  EXO_CAN_EXPECT(h.sender().counters().bus_off);
  h.SetBusDown(false);
  Drain(h.receiver());  // a backend may report the transition once
  Drain(h.sender());
  EXO_CAN_EXPECT(h.sender().Send(MakeFrame(0x101, 1)) == Status::kOk);
  CanFrame got;
  EXO_CAN_EXPECT(h.receiver().Receive(&got, h.NowMicros() + 200000) == Status::kOk &&
                 got.id == 0x101);
}

template <typename Harness, typename Check>
void RunAll(Harness& h, Check&& check) {
  DeliversToOthersNotSender(h, check);
  RefusesInvalidFrames(h, check);
  CarriesEveryFrameKind(h, check);
  KeepsOrderAndTimestamps(h, check);
  FiltersPassOnlyWhatTheyMatch(h, check);
  HonoursTheDeadline(h, check);
  ReportsBusOffAndRecovers(h, check);
}

#undef EXO_CAN_EXPECT

}  // namespace exo::hal::conformance
