// SPDX-License-Identifier: MIT
// A CAN wire between bxCAN models (bxcan_model.hpp), on a virtual clock [us]: when the bus is
// idle the online cells' next mailboxes arbitrate (the lowest arbitration key wins, the others
// lose arbitration and try again at the next idle), the winner's frame occupies the wire for its
// bits at the cell's bit time, and at its end every other online cell with the same bit time
// acknowledges and receives it (through its filters); no such cell: an ACK error. A wire held
// dominant (a short, a missing transceiver) fails every attempt with a bit error and keeps the
// cells from ever seeing 11 recessive bits. Time moves only when a caller runs the wire: the
// nodes' sleeps and handshake polls (bxcan_harness.hpp).
#pragma once

#include <array>
#include <cstdint>

#include "exo/hal/clock.hpp"
#include "exo/hal/testing/bxcan_model.hpp"

namespace exo::hal::testing {

class BxCanWire {
 public:
  static constexpr int kMaxNodes = 4;
  static constexpr std::uint32_t kErrorAttemptBits = 20;  // SOF to the error frame's delimiter

  explicit BxCanWire(VirtualClock* clock) : clock_(clock) {}
  void Attach(BxCanModel* node) {
    if (count_ < kMaxNodes) node_[count_++] = node;
  }
  void SetDominant(bool dominant) { dominant_ = dominant; }
  std::uint32_t frames_carried() const { return carried_; }
  std::uint32_t failed_attempts() const { return failed_; }

  // Runs the wire to `until_us`, or until `stop()` after an event (a frame's end, a handshake or
  // a recovery completing). Bounded: 100 000 events.
  template <typename Stop>
  void Run(std::uint64_t until_us, Stop&& stop) {
    if (running_) return;  // a handler the wire ran reached back into it: time is already moving
    running_ = true;
    RunEvents(until_us, stop);
    running_ = false;
  }
  void Run(std::uint64_t until_us) {
    Run(until_us, [] { return false; });
  }

 private:
  template <typename Stop>
  void RunEvents(std::uint64_t until_us, Stop& stop) {
    for (int guard = 0; guard < 100000; ++guard) {
      const std::uint64_t now_us = clock_->NowMicros();
      if (sender_ >= 0) {
        if (end_us_ > until_us) {
          Elapse(until_us, false);
          return;
        }
        Elapse(end_us_, false);
        Finish();
        NotifyAll();
        if (stop()) return;
        continue;
      }
      if (StartNext(now_us)) continue;
      std::uint64_t next_us = until_us;
      for (int i = 0; i < count_; ++i) {
        const std::uint64_t event_ns = node_[i]->NextEventNs();
        if (event_ns == ~0ULL) continue;
        const std::uint64_t event_us = (event_ns + 999) / 1000;
        const std::uint64_t at = event_us > now_us ? event_us : now_us;
        next_us = at < next_us ? at : next_us;
      }
      Elapse(next_us, !dominant_);
      NotifyAll();
      if (stop() || next_us >= until_us) return;
    }
  }

  void Elapse(std::uint64_t t_us, bool recessive_idle) {
    clock_->Set(t_us);
    for (int i = 0; i < count_; ++i) node_[i]->Elapse(t_us * 1000, recessive_idle);
  }
  void NotifyAll() {
    for (int i = 0; i < count_; ++i) node_[i]->Notify();
  }

  // Arbitration at an idle bus: true when a frame (or a failing attempt) started.
  bool StartNext(std::uint64_t now_us) {
    int winner = -1;
    std::uint32_t best = 0;
    for (int i = 0; i < count_; ++i) {
      const int box = node_[i]->NextMailbox();
      if (box < 0) continue;
      const std::uint32_t key = node_[i]->MailboxFrame(box).ArbitrationKey();
      if (winner < 0 || key < best) {
        winner = i;
        best = key;
      }
    }
    if (winner < 0) return false;
    for (int i = 0; i < count_; ++i) {
      const int box = node_[i]->NextMailbox();
      if (i == winner || box < 0) continue;
      node_[i]->StartTransmit(box);
      node_[i]->EndTransmit(BxCanAttempt::kArbitrationLost);
    }
    sender_ = winner;
    const int box = node_[winner]->NextMailbox();
    frame_ = node_[winner]->MailboxFrame(box);
    node_[winner]->StartTransmit(box);
    const std::uint64_t bits = dominant_ ? kErrorAttemptBits : frame_.Bits();
    end_us_ = now_us + (bits * node_[winner]->BitTimeNs() + 999) / 1000;
    for (int i = 0; i < count_; ++i) {
      node_[i]->SawStartOfFrame();
      if (node_[i]->Online()) node_[i]->FrameBegan();
    }
    return true;
  }

  void Finish() {
    BxCanModel* sender = node_[sender_];
    sender_ = -1;
    bool acknowledged = false;
    if (!dominant_) {
      for (int i = 0; i < count_; ++i) {
        BxCanModel* node = node_[i];
        if (node == sender || !node->Online() || node->BitTimeNs() != sender->BitTimeNs()) continue;
        acknowledged = true;
        node->Receive(frame_);
      }
    }
    const BxCanAttempt result = dominant_      ? BxCanAttempt::kBitError
                                : acknowledged ? BxCanAttempt::kOk
                                               : BxCanAttempt::kAckError;
    carried_ += result == BxCanAttempt::kOk ? 1U : 0U;
    failed_ += result == BxCanAttempt::kOk ? 0U : 1U;
    sender->EndTransmit(result);
    for (int i = 0; i < count_; ++i) node_[i]->FrameEnded(!dominant_);
  }

  VirtualClock* clock_;
  std::array<BxCanModel*, kMaxNodes> node_{};
  int count_ = 0;
  bool dominant_ = false;
  bool running_ = false;
  int sender_ = -1;
  BxCanWireFrame frame_{};
  std::uint64_t end_us_ = 0;
  std::uint32_t carried_ = 0;
  std::uint32_t failed_ = 0;
};

}  // namespace exo::hal::testing
