// SPDX-License-Identifier: MIT
// A simulated CAN peripheral for the MCU backend, as mean as the hardware: two controllers wired
// to each other, hardware acceptance filters applied on delivery, a few transmit mailboxes (3, as
// bxCAN has) that free only when the wire has carried their frames, interrupts that stay pending
// while the node masks them, and a sleep (WFI) that lasts until the next interrupt: the board's
// tick, or the wire's transmit completions. A test can raise an interrupt at a chosen instant,
// including between a wait's check and its sleep. Heap-free: it runs in QEMU too.
//
// Timing model: a frame reaches the peer when it is transmitted; its mailbox frees at the next
// sleep of either node (the wire's transmit-complete interrupt), so a burst longer than the
// mailboxes waits in the backend's queue until someone sleeps.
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
  static constexpr int kPendingCapacity = 32;  // the peripheral's receive FIFO, for masked spans

  // `node` is the backend this peripheral serves, `peer` the peripheral on the other end.
  void Wire(McuCanBus<16>* node, FakeCanController* peer, VirtualClock* clock) {
    node_ = node;
    peer_ = peer;
    clock_ = clock;
  }
  void SetDown(bool down) {
    down_ = down;
    if (down) occupied_ = 0;  // bus-off aborts the mailboxes
  }
  void SetMailboxes(int mailboxes) { mailboxes_ = mailboxes; }
  // A wire that carries nothing to the end (no node acknowledges): mailboxes never free.
  void SetStalled(bool stalled) { stalled_ = stalled; }
  void SetTickUs(std::uint64_t tick_us) { tick_us_ = tick_us; }
  // `hook(context)` runs once, at the start of the next WaitForInterrupt: after the caller's
  // check, before the sleep.
  void SetSleepHook(void (*hook)(void*), void* context) {
    sleep_hook_ = hook;
    hook_context_ = context;
  }

  bool Accepts(const CanFrame& frame) const {
    return FilterAccepts(filters_.data(), filter_count_, frame);
  }
  // The receive interrupt for `frame` (if the filters pass it): now, or at the unmask.
  void RaiseReceive(const CanFrame& frame) {
    if (!Accepts(frame)) return;
    CanFrame stamped = frame;
    stamped.timestamp_ns = clock_->NowMicros() * 1000U;
    if (!masked_) {
      node_->OnReceiveIsr(stamped);
    } else if (pending_count_ < kPendingCapacity) {
      pending_[pending_count_++] = stamped;
    } else {
      ++fifo_overruns_;
    }
  }
  // The wire has carried every frame in the mailboxes: they free, and the transmit-complete
  // interrupt fires (now, or at the unmask).
  void CompleteTransmissions() {
    if (occupied_ == 0 || stalled_) return;
    occupied_ = 0;
    if (masked_) {
      pending_transmit_complete_ = true;
    } else {
      node_->OnTransmitCompleteIsr();
    }
  }

  Status Transmit(const CanFrame& frame) override {
    if (down_) {
      return Status::kBusOff;
    }
    if (occupied_ >= mailboxes_) {
      return Status::kUnavailable;
    }
    ++occupied_;
    ++transmitted_;
    peer_->RaiseReceive(frame);
    return Status::kOk;
  }
  bool TransmitIdle() const override { return occupied_ == 0; }
  Status ConfigureFilters(const CanFilter* filters, int count) override {
    for (int i = 0; i < count; ++i) filters_[i] = filters[i];
    filter_count_ = count;
    return Status::kOk;
  }
  std::uint32_t MaskInterrupts() override {
    const std::uint32_t previous = masked_ ? 1U : 0U;
    masked_ = true;
    return previous;
  }
  void UnmaskInterrupts(std::uint32_t previous) override {
    masked_ = previous != 0;
    if (masked_) return;
    for (int i = 0; i < pending_count_; ++i) node_->OnReceiveIsr(pending_[i]);
    pending_count_ = 0;
    if (pending_transmit_complete_) {
      pending_transmit_complete_ = false;
      node_->OnTransmitCompleteIsr();
    }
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
    if (pending_count_ > 0 || pending_transmit_complete_) {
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
  std::uint32_t transmitted() const { return transmitted_; }
  std::uint32_t fifo_overruns() const { return fifo_overruns_; }
  bool masked() const { return masked_; }

 private:
  McuCanBus<16>* node_ = nullptr;
  FakeCanController* peer_ = nullptr;
  VirtualClock* clock_ = nullptr;
  std::array<CanFilter, CanBus::kMaxFilters> filters_{};
  int filter_count_ = 0;
  int mailboxes_ = kDefaultMailboxes;
  int occupied_ = 0;
  std::uint64_t tick_us_ = kDefaultTickUs;
  bool masked_ = false;
  std::array<CanFrame, kPendingCapacity> pending_{};
  int pending_count_ = 0;
  bool pending_transmit_complete_ = false;
  void (*sleep_hook_)(void*) = nullptr;
  void* hook_context_ = nullptr;
  bool down_ = false;
  bool stalled_ = false;
  int recovery_requests_ = 0;
  std::uint32_t deadline_wakes_ = 0;
  std::uint32_t transmitted_ = 0;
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
