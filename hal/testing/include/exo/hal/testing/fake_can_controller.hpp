// SPDX-License-Identifier: MIT
// A simulated CAN peripheral for the MCU backend, as mean as the hardware: two controllers wired
// to each other, hardware acceptance filters applied on delivery, a few transmit mailboxes (3, as
// bxCAN has) that free only when the wire has carried their frames, interrupts that stay pending
// while the node masks them or while one of its handlers runs (one priority), and a sleep (WFI)
// that lasts until the next interrupt: the board's tick, or the wire's transmit completions. A
// test can raise an interrupt at a chosen instant, including between a wait's check and its sleep,
// and a bus-off at the worst instants (see ArmBusOff).
//
// Transmit order: out of reset the pending mailboxes leave by ID priority, the lowest ID first and
// on equal IDs the lowest mailbox (bxCAN with TXFP = 0), so a refilled mailbox can overtake an
// older frame; FIFO order only once the driver asks for it (RequestFifoTransmitOrder), and only if
// SetFifoCapable left it able to. Bus-off keeps the mailboxes pending (bxCAN does): they leave
// after the recovery unless aborted. Heap-free: it runs in QEMU too.
//
// Timing model: in FIFO order a frame reaches the peer when it is transmitted; by ID priority, at
// its completion, in arbitration order. Completions happen at the next sleep of either node, one
// frame at a time, each with its transmit-complete interrupt (which refills a mailbox before the
// next arbitration if the node is not masked), so a burst longer than the mailboxes waits in the
// backend's queue until someone sleeps.
#pragma once

#include <array>
#include <cstdint>

#include "exo/hal/clock.hpp"
#include "exo/hal/mcu_can.hpp"

namespace exo::hal::testing {

class FakeCanController final : public CanController {
 public:
  static constexpr std::uint64_t kDefaultTickUs = 50;  // the board's tick interrupt period
  static constexpr int kDefaultMailboxes = 3;
  static constexpr int kMaxMailboxes = 32;
  static constexpr int kPendingCapacity = 32;  // the peripheral's receive FIFO, for masked spans

  // Where ArmBusOff puts the bus-off: at the start of the n-th Transmit call from now, its
  // interrupt pending until the node's mask or handler allows it (kInTransmit), or run at once
  // as a handler the mask does not cover would (kInTransmitPreempting); or at the next
  // MaskInterrupts, just before the mask takes effect (kBeforeMask).
  enum class BusOffAt { kBeforeMask, kInTransmit, kInTransmitPreempting };

  // `node` is the backend this peripheral serves, `peer` the peripheral on the other end.
  void Wire(McuCanBus<16>* node, FakeCanController* peer, VirtualClock* clock) {
    node_ = node;
    peer_ = peer;
    clock_ = clock;
  }
  // The controller leaves (or rejoins) the bus; the test calls the node's handler.
  void SetDown(bool down) { down_ = down; }
  void SetMailboxes(int mailboxes) {
    mailboxes_ = mailboxes < kMaxMailboxes ? mailboxes : kMaxMailboxes;
  }
  // A wire that carries nothing to the end (no node acknowledges): mailboxes never free.
  void SetStalled(bool stalled) { stalled_ = stalled; }
  void SetTickUs(std::uint64_t tick_us) { tick_us_ = tick_us; }
  // false: a peripheral with no FIFO transmit mode (ID priority only).
  void SetFifoCapable(bool capable) { fifo_capable_ = capable; }
  void ArmBusOff(BusOffAt at, int nth_transmit = 1) {
    bus_off_at_ = at;
    bus_off_countdown_ = nth_transmit;
    bus_off_armed_ = true;
  }
  // `hook(context)` runs once, at the start of the next WaitForInterrupt: after the caller's
  // check, before the sleep.
  void SetSleepHook(void (*hook)(void*), void* context) {
    sleep_hook_ = hook;
    hook_context_ = context;
  }

  bool Accepts(const CanFrame& frame) const {
    return FilterAccepts(filters_.data(), filter_count_, frame);
  }
  // The receive interrupt for `frame` (if the filters pass it): now, or when the node allows it.
  void RaiseReceive(const CanFrame& frame) {
    if (!Accepts(frame)) return;
    CanFrame stamped = frame;
    stamped.timestamp_ns = clock_->NowMicros() * 1000U;
    if (pending_count_ < kPendingCapacity) {
      pending_[pending_count_++] = stamped;
    } else {
      ++fifo_overruns_;
    }
    RunHandlers();
  }
  // The wire carries the pending mailboxes, one frame at a time in the transmit order, each
  // followed by its transmit-complete interrupt (now, or when the node allows it).
  void CompleteTransmissions() {
    if (stalled_ || down_) return;
    for (int n = 0; n < mailboxes_; ++n) {
      const int pick = NextToLeave();
      if (pick < 0) return;
      Mailbox& box = mailbox_[pick];
      if (!box.delivered) Deliver(box);
      box.pending = false;
      pending_transmit_complete_ = true;
      RunHandlers();
    }
  }

  Status Transmit(const CanFrame& frame) override {
    if (bus_off_armed_ && bus_off_at_ != BusOffAt::kBeforeMask && --bus_off_countdown_ == 0) {
      bus_off_armed_ = false;
      GoBusOff(bus_off_at_ == BusOffAt::kInTransmitPreempting);
    }
    int free_box = -1;
    bool held = false;  // a frame still to leave: a new one may not pass it in FIFO order
    for (int i = 0; i < mailboxes_; ++i) {
      if (!mailbox_[i].pending && free_box < 0) free_box = i;
      held = held || (mailbox_[i].pending && !mailbox_[i].delivered);
    }
    if (free_box < 0) return Status::kUnavailable;
    Mailbox& box = mailbox_[free_box];  // accepted even in bus-off, as bxCAN does
    box.frame = frame;
    box.pending = true;
    box.delivered = false;
    box.sequence = next_sequence_++;
    if (fifo_ && !down_ && !stalled_ && !held) Deliver(box);
    return Status::kOk;
  }
  bool TransmitIdle() const override {
    for (int i = 0; i < mailboxes_; ++i) {
      if (mailbox_[i].pending) return false;
    }
    return true;
  }
  bool RequestFifoTransmitOrder() override {
    fifo_ = fifo_capable_;
    return fifo_;
  }
  int AbortPendingTransmissions() override {
    int aborted = 0;
    for (int i = 0; i < mailboxes_; ++i) {
      aborted += mailbox_[i].pending && !mailbox_[i].delivered ? 1 : 0;
      mailbox_[i].pending = false;
    }
    aborted_ += static_cast<std::uint32_t>(aborted);
    return aborted;
  }
  Status ConfigureFilters(const CanFilter* filters, int count) override {
    for (int i = 0; i < count; ++i) filters_[i] = filters[i];
    filter_count_ = count;
    return Status::kOk;
  }
  std::uint32_t MaskInterrupts() override {
    if (bus_off_armed_ && bus_off_at_ == BusOffAt::kBeforeMask) {
      bus_off_armed_ = false;
      GoBusOff(false);  // not masked yet: the handler runs now
    }
    const std::uint32_t previous = masked_ ? 1U : 0U;
    masked_ = true;
    return previous;
  }
  void UnmaskInterrupts(std::uint32_t previous) override {
    masked_ = previous != 0;
    RunHandlers();
  }
  // WFI: returns at once on a pending interrupt; otherwise sleeps to the next interrupt, which is
  // the tick (the wire's completions happen then too) or the deadline's timer, whichever comes
  // first. One that has come already ends the sleep at once.
  void WaitForInterrupt(std::uint64_t deadline_us) override {
    if (sleep_hook_ != nullptr) {
      void (*hook)(void*) = sleep_hook_;
      sleep_hook_ = nullptr;
      hook(hook_context_);
    }
    if (pending_count_ > 0 || pending_transmit_complete_ || pending_bus_off_) {
      return;
    }
    const std::uint64_t now_us = clock_->NowMicros();
    if (deadline_us <= now_us) {
      ++deadline_wakes_;
      return;
    }
    const std::uint64_t sleep_us =
        deadline_us - now_us < tick_us_ ? deadline_us - now_us : tick_us_;
    deadline_wakes_ += sleep_us < tick_us_ ? 1U : 0U;
    clock_->Advance(sleep_us);
    CompleteTransmissions();
    peer_->CompleteTransmissions();
  }
  void RequestBusOffRecovery() override { ++recovery_requests_; }

  int recovery_requests() const { return recovery_requests_; }
  // Sleeps the deadline's timer ended (before the tick would have).
  std::uint32_t deadline_wakes() const { return deadline_wakes_; }
  std::uint32_t transmitted() const { return transmitted_; }  // frames the wire carried
  std::uint32_t aborted() const { return aborted_; }
  std::uint32_t fifo_overruns() const { return fifo_overruns_; }
  bool masked() const { return masked_; }

 private:
  struct Mailbox {
    CanFrame frame;
    bool pending = false;    // holds a frame that has yet to complete
    bool delivered = false;  // the peer has it (FIFO order delivers at Transmit)
    std::uint32_t sequence = 0;
  };

  // The pending mailbox the arbitration sends next, or -1.
  int NextToLeave() const {
    int pick = -1;
    for (int i = 0; i < mailboxes_; ++i) {
      if (!mailbox_[i].pending) continue;
      if (pick < 0) {
        pick = i;
      } else if (fifo_ ? mailbox_[i].sequence < mailbox_[pick].sequence
                       : mailbox_[i].frame.id < mailbox_[pick].frame.id) {
        pick = i;  // on equal IDs the lower mailbox stays first
      }
    }
    return pick;
  }
  void Deliver(Mailbox& box) {
    box.delivered = true;
    ++transmitted_;
    peer_->RaiseReceive(box.frame);
  }
  void GoBusOff(bool preempting) {
    down_ = true;
    if (preempting) {
      node_->OnBusOffIsr();
      return;
    }
    pending_bus_off_ = true;
    RunHandlers();
  }
  // The node's handlers, one at a time: none while it is masked or one of them runs.
  void RunHandlers() {
    if (masked_ || in_handler_) return;
    in_handler_ = true;
    for (int guard = 0; guard < 4 * kPendingCapacity && !masked_; ++guard) {
      if (pending_bus_off_) {
        pending_bus_off_ = false;
        node_->OnBusOffIsr();
      } else if (pending_count_ > 0) {
        for (int i = 0; i < pending_count_; ++i) node_->OnReceiveIsr(pending_[i]);
        pending_count_ = 0;
      } else if (pending_transmit_complete_) {
        pending_transmit_complete_ = false;
        node_->OnTransmitCompleteIsr();
      } else {
        break;
      }
    }
    in_handler_ = false;
  }

  McuCanBus<16>* node_ = nullptr;
  FakeCanController* peer_ = nullptr;
  VirtualClock* clock_ = nullptr;
  std::array<CanFilter, CanBus::kMaxFilters> filters_{};
  int filter_count_ = 0;
  int mailboxes_ = kDefaultMailboxes;
  std::array<Mailbox, kMaxMailboxes> mailbox_{};
  std::uint32_t next_sequence_ = 0;
  bool fifo_capable_ = true;
  bool fifo_ = false;  // TXFP = 0 out of reset
  std::uint64_t tick_us_ = kDefaultTickUs;
  bool masked_ = false;
  bool in_handler_ = false;
  std::array<CanFrame, kPendingCapacity> pending_{};
  int pending_count_ = 0;
  bool pending_transmit_complete_ = false;
  bool pending_bus_off_ = false;
  BusOffAt bus_off_at_ = BusOffAt::kInTransmit;
  int bus_off_countdown_ = 0;
  bool bus_off_armed_ = false;
  void (*sleep_hook_)(void*) = nullptr;
  void* hook_context_ = nullptr;
  bool down_ = false;
  bool stalled_ = false;
  int recovery_requests_ = 0;
  std::uint32_t deadline_wakes_ = 0;
  std::uint32_t transmitted_ = 0;
  std::uint32_t aborted_ = 0;
  std::uint32_t fifo_overruns_ = 0;
};

// Two MCU-backend nodes over the simulated peripheral, in the conformance suite's harness shape.
class McuHarness {
 public:
  static constexpr bool kWaitsForDeadline = true;
  static constexpr bool kCountsFilteredFrames = false;  // the hardware filters: nothing to count

  // `clock`: a clock shared with other harnesses (one firmware on two buses); default its own.
  explicit McuHarness(VirtualClock* clock = nullptr)
      : clock_(clock != nullptr ? clock : &own_clock_) {
    controller_a_.Wire(&a_, &controller_b_, clock_);
    controller_b_.Wire(&b_, &controller_a_, clock_);
  }
  CanBus& sender() { return a_; }
  CanBus& receiver() { return b_; }
  std::uint64_t NowMicros() { return clock_->NowMicros(); }
  void SetBusDown(bool down) {
    controller_a_.SetDown(down);
    controller_b_.SetDown(down);
    if (down) {
      a_.OnBusOffIsr();
      b_.OnBusOffIsr();
    } else {
      a_.OnBusRecoveredIsr();
      b_.OnBusRecoveredIsr();
    }
  }
  McuCanBus<16>& node_a() { return a_; }
  McuCanBus<16>& node_b() { return b_; }
  FakeCanController& controller_a() { return controller_a_; }
  FakeCanController& controller_b() { return controller_b_; }
  VirtualClock& clock() { return *clock_; }

 private:
  VirtualClock own_clock_;
  VirtualClock* clock_;
  FakeCanController controller_a_, controller_b_;
  McuCanBus<16> a_{&controller_a_, clock_};
  McuCanBus<16> b_{&controller_b_, clock_};
};

}  // namespace exo::hal::testing
