// SPDX-License-Identifier: MIT
// The MCU backend: the CanBus contract over a chip's CAN peripheral. What is chip-specific
// (mailboxes, filter banks, bit timing, interrupt wiring) lives behind CanController, one
// implementation per peripheral (bxCAN, FDCAN in classic mode, MCAN, FlexCAN); what is common
// lives here: the receive queue the interrupt fills, the transmit queue the transmit-complete
// interrupt drains, the deadline wait, bus-off and the counters.
//
// Threading: the peripheral's interrupt handlers call the On*Isr methods; the control loop calls
// Send/Receive/Flush. The receive queue is single-producer single-consumer with acquire/release
// indices. The transmit queue is filled by the loop with interrupts masked and drained by the
// transmit-complete interrupt, so that a mailbox freed between "all mailboxes busy" and "queued"
// cannot strand a frame. The waits check and sleep with interrupts masked: WFI still wakes on an
// interrupt that became pending after the check, so none is lost.
//
// kRxCapacity: the frames a tick may leave unread (16 holds the default layout's 7 frames a tick
// twice over). kTxCapacity: frames waiting for a mailbox (16 holds a tick's 8 frames on one bus,
// or the safe stop's 6, behind three busy mailboxes). Both powers of two.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "exo/hal/can.hpp"
#include "exo/hal/clock.hpp"

namespace exo::hal {

// What a peripheral driver implements. Status codes as for CanBus::Send/SetFilters.
class CanController {
 public:
  // Puts the frame in a free transmit mailbox: kOk, kUnavailable (all mailboxes busy), kBusOff.
  virtual Status Transmit(const CanFrame& frame) = 0;
  // true when no mailbox holds a frame that has yet to leave.
  virtual bool TransmitIdle() const = 0;
  // Programs the hardware acceptance filters (count = 0: accept everything).
  virtual Status ConfigureFilters(const CanFilter* filters, int count) = 0;
  // Masks this node's interrupts (PRIMASK on a Cortex-M) and returns what UnmaskInterrupts
  // restores; an interrupt raised meanwhile stays pending and runs at the unmask.
  virtual std::uint32_t MaskInterrupts() = 0;
  virtual void UnmaskInterrupts(std::uint32_t previous) = 0;
  // Called with interrupts masked: sleeps until an interrupt is pending (WFI) or the deadline
  // [us, on the bus's clock] has come, or returns at once if one already is pending. A board
  // arms a timer for the deadline: a wait for a reply that never comes must end at its
  // deadline, not at whatever interrupt happens next.
  virtual void WaitForInterrupt(std::uint64_t deadline_us) = 0;
  // Starts recovery from bus-off (128 x 11 recessive bits on the wire).
  virtual void RequestBusOffRecovery() = 0;

 protected:
  ~CanController() = default;
};

template <int kRxCapacity = 16, int kTxCapacity = 16>
class McuCanBus final : public CanBus {
  static_assert(kRxCapacity >= 2 && (kRxCapacity & (kRxCapacity - 1)) == 0,
                "receive capacity must be a power of two");
  static_assert(kTxCapacity >= 2 && (kTxCapacity & (kTxCapacity - 1)) == 0,
                "transmit capacity must be a power of two");

 public:
  McuCanBus(CanController* controller, Clock* clock) : controller_(controller), clock_(clock) {}

  // Receive interrupt: a frame the hardware filters accepted, stamped [ns] by the caller.
  void OnReceiveIsr(const CanFrame& frame) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    const std::uint32_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail == static_cast<std::uint32_t>(kRxCapacity)) {
      isr_overruns_.fetch_add(1, std::memory_order_relaxed);  // oldest frames kept: first in wins
      return;
    }
    queue_[head & kRxMask] = frame;
    head_.store(head + 1, std::memory_order_release);
  }
  // Transmit-complete interrupt: mailboxes are free; the queued frames take them, in order.
  void OnTransmitCompleteIsr() {
    // Bounded: each pass either empties a queue slot or stops at the first refusal.
    std::uint32_t tail = tx_tail_.load(std::memory_order_relaxed);
    const std::uint32_t head = tx_head_.load(std::memory_order_acquire);
    for (; tail != head; ++tail) {
      if (controller_->Transmit(tx_queue_[tail & kTxMask]) != Status::kOk) {
        break;  // every mailbox busy again (the next completion continues), or bus-off
      }
    }
    tx_tail_.store(tail, std::memory_order_release);
  }
  // Error interrupt: an error frame was seen (error counters rose).
  void OnErrorIsr() { isr_error_frames_.fetch_add(1, std::memory_order_relaxed); }
  // Status-change interrupt: the controller left or rejoined the bus. Frames still queued at
  // bus-off are dropped and counted: after a recovery they would be stale commands.
  void OnBusOffIsr() {
    bus_off_.store(true, std::memory_order_release);
    const std::uint32_t head = tx_head_.load(std::memory_order_acquire);
    isr_tx_dropped_.fetch_add(head - tx_tail_.load(std::memory_order_relaxed),
                              std::memory_order_relaxed);
    tx_tail_.store(head, std::memory_order_release);
  }
  void OnBusRecoveredIsr() { bus_off_.store(false, std::memory_order_release); }

  bool bus_off() const { return bus_off_.load(std::memory_order_acquire); }
  int tx_queued() const {  // frames waiting for a mailbox
    return static_cast<int>(tx_head_.load(std::memory_order_relaxed) -
                            tx_tail_.load(std::memory_order_acquire));
  }

 private:
  static constexpr std::uint32_t kRxMask = static_cast<std::uint32_t>(kRxCapacity) - 1U;
  static constexpr std::uint32_t kTxMask = static_cast<std::uint32_t>(kTxCapacity) - 1U;

  // Into a free mailbox if nothing waits before it, else behind the waiting frames.
  Status DoSend(const CanFrame& frame) override {
    FoldIsrCounters();
    if (bus_off()) {
      return Status::kBusOff;
    }
    const std::uint32_t previous = controller_->MaskInterrupts();
    const std::uint32_t head = tx_head_.load(std::memory_order_relaxed);
    const std::uint32_t tail = tx_tail_.load(std::memory_order_acquire);
    Status status = Status::kUnavailable;
    if (head == tail) {
      status = controller_->Transmit(frame);
    }
    if (status == Status::kUnavailable) {
      if (head - tail == static_cast<std::uint32_t>(kTxCapacity)) {
        controller_->UnmaskInterrupts(previous);
        return Status::kUnavailable;  // counted as a TX overrun by CanBus::Send
      }
      tx_queue_[head & kTxMask] = frame;
      tx_head_.store(head + 1, std::memory_order_release);
      status = Status::kOk;
    }
    controller_->UnmaskInterrupts(previous);
    return status;
  }

  // Waits by sleeping between interrupts; the deadline [us] is on the board's clock.
  Status DoReceive(CanFrame* frame, std::uint64_t deadline_us) override {
    for (;;) {
      FoldIsrCounters();
      const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
      if (head_.load(std::memory_order_acquire) != tail) {
        *frame = queue_[tail & kRxMask];
        tail_.store(tail + 1, std::memory_order_release);
        return Status::kOk;
      }
      if (bus_off()) {
        return Status::kBusOff;
      }
      if (clock_->NowMicros() >= deadline_us) {
        return Status::kTimeout;
      }
      SleepUnless(deadline_us,
                  [this, tail] { return head_.load(std::memory_order_acquire) != tail; });
    }
  }

  Status DoFlush(std::uint64_t deadline_us) override {
    for (;;) {
      FoldIsrCounters();
      if (bus_off()) {
        return Status::kBusOff;
      }
      if (TransmitDone()) {
        return Status::kOk;
      }
      if (clock_->NowMicros() >= deadline_us) {
        return Status::kTimeout;
      }
      SleepUnless(deadline_us, [this] { return TransmitDone(); });
    }
  }

  Status DoSetFilters(const CanFilter* filters, int count) override {
    return controller_->ConfigureFilters(filters, count);
  }

  Status DoRequestRecovery() override {
    controller_->RequestBusOffRecovery();
    return Status::kOk;
  }

  bool TransmitDone() const {
    return tx_head_.load(std::memory_order_relaxed) == tx_tail_.load(std::memory_order_acquire) &&
           controller_->TransmitIdle();
  }

  // The check that decides to sleep and the sleep itself, with interrupts masked: an interrupt
  // after the check is pending, so WFI returns at once instead of sleeping past it.
  template <typename Done>
  void SleepUnless(std::uint64_t deadline_us, Done&& done) {
    const std::uint32_t previous = controller_->MaskInterrupts();
    if (!done() && !bus_off()) {
      controller_->WaitForInterrupt(deadline_us);
    }
    controller_->UnmaskInterrupts(previous);
  }

  // The interrupt counts into atomics; the consumer side owns the plain counters.
  void FoldIsrCounters() {
    mutable_counters().rx_overruns += isr_overruns_.exchange(0, std::memory_order_relaxed);
    mutable_counters().error_frames += isr_error_frames_.exchange(0, std::memory_order_relaxed);
    mutable_counters().tx_dropped += isr_tx_dropped_.exchange(0, std::memory_order_relaxed);
  }

  CanController* controller_;
  Clock* clock_;
  std::array<CanFrame, kRxCapacity> queue_{};
  std::atomic<std::uint32_t> head_{0};  // written by the interrupt only
  std::atomic<std::uint32_t> tail_{0};  // written by the consumer only
  // The transmit queue: the loop writes tx_head_ (with interrupts masked), the interrupts tx_tail_.
  std::array<CanFrame, kTxCapacity> tx_queue_{};
  std::atomic<std::uint32_t> tx_head_{0};
  std::atomic<std::uint32_t> tx_tail_{0};
  std::atomic<std::uint32_t> isr_overruns_{0};
  std::atomic<std::uint32_t> isr_error_frames_{0};
  std::atomic<std::uint32_t> isr_tx_dropped_{0};
  std::atomic<bool> bus_off_{false};
};

}  // namespace exo::hal
