// SPDX-License-Identifier: MIT
// The MCU backend: the CanBus contract over a chip's CAN peripheral. What is chip-specific
// (mailboxes, filter banks, bit timing, interrupt wiring) lives behind CanController, one
// implementation per peripheral (bxCAN, FDCAN in classic mode, MCAN, FlexCAN); what is common
// lives here: the receive queue the interrupt fills, the transmit queue the transmit-complete
// interrupt drains, the deadline wait, bus-off and the counters.
//
// Threading: the peripheral's interrupt handlers call the On*Isr methods; the control loop calls
// Send/Receive/Flush. The receive queue is single-producer single-consumer with acquire/release
// indices. The transmit queue has one writer for each index: the loop writes tx_head_ (with
// interrupts masked), and Drain alone writes tx_tail_; Drain runs in the transmit-complete handler
// or in the loop with interrupts masked, which the contract below makes exclusive. A frame freed
// between "all mailboxes busy" and "queued" cannot strand a frame: the loop drains after it
// queues. The bus-off handler writes only bus_off_ and bus_off_events_; the next Drain aborts the
// mailboxes and drops the queue, counting both, so a bus-off at any instant (even one that
// preempted a masked window) leaves the queue consistent. The waits check and sleep with
// interrupts masked: WFI still wakes on an interrupt that became pending after the check, so none
// is lost.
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
//
// The contract the backend relies on:
// - One interrupt priority for all of a controller's handlers (receive, transmit-complete, error,
//   status change: on bxCAN four vectors, on FDCAN two lines): they never preempt one another,
//   and MaskInterrupts masks them all.
// - FIFO transmit order: frames leave in the order Transmit accepted them, once the backend has
//   asked for it (RequestFifoTransmitOrder). A peripheral that sends its pending mailboxes by ID
//   priority (bxCAN with TXFP = 0; on equal IDs the lowest mailbox first) lets a later command to
//   a motor overtake an earlier one as soon as a freed mailbox is refilled.
// - At bus-off the driver calls OnBusOffIsr, and the backend then aborts the mailboxes that have
//   yet to leave (AbortPendingTransmissions): bxCAN keeps them pending through bus-off and sends
//   them after the recovery, stale.
class CanController {
 public:
  // Puts the frame in a free transmit mailbox: kOk, kUnavailable (all mailboxes busy), kBusOff.
  virtual Status Transmit(const CanFrame& frame) = 0;
  // true when no mailbox holds a frame that has yet to leave.
  virtual bool TransmitIdle() const = 0;
  // Sets the peripheral to send its pending mailboxes in the order Transmit filled them (bxCAN:
  // TXFP = 1; FDCAN: the Tx FIFO, not the Tx queue). false: it cannot; the backend then keeps one
  // frame in the mailboxes at a time.
  virtual bool RequestFifoTransmitOrder() = 0;
  // Aborts every mailbox whose frame has yet to leave (bxCAN: ABRQx) and returns how many.
  virtual int AbortPendingTransmissions() = 0;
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
  void OnTransmitCompleteIsr() { Drain(); }
  // Receive interrupt: the peripheral's own FIFO overran (bxCAN FOVR), at least one frame lost.
  void OnReceiveOverrunIsr() { isr_overruns_.fetch_add(1, std::memory_order_relaxed); }
  // Error interrupt: an error frame was seen (error counters rose).
  void OnErrorIsr() { isr_error_frames_.fetch_add(1, std::memory_order_relaxed); }
  // Status-change interrupt: the controller left or rejoined the bus. The frames still queued or
  // in a mailbox at bus-off are aborted and counted by the next Drain: after a recovery they
  // would be stale commands.
  void OnBusOffIsr() {
    bus_off_events_.store(bus_off_events_.load(std::memory_order_relaxed) + 1U,
                          std::memory_order_release);
    bus_off_.store(true, std::memory_order_release);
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

  // Behind the waiting frames, then as many as the mailboxes take. bus-off is checked with
  // interrupts masked: one that came just before the mask is seen, and no frame is queued after it.
  Status DoSend(const CanFrame& frame) override {
    const std::uint32_t previous = controller_->MaskInterrupts();
    if (!order_requested_) {  // before the first frame is queued: Drain reads it after that
      fifo_order_ = controller_->RequestFifoTransmitOrder();
      order_requested_ = true;
    }
    Drain();  // a bus-off since the last drain: abort and count what it stranded first
    Status status = Status::kOk;
    const std::uint32_t head = tx_head_.load(std::memory_order_relaxed);
    if (bus_off()) {
      status = Status::kBusOff;
    } else if (head - tx_tail_.load(std::memory_order_acquire) ==
               static_cast<std::uint32_t>(kTxCapacity)) {
      status = Status::kUnavailable;  // counted as a TX overrun by CanBus::Send
    } else {
      tx_queue_[head & kTxMask] = frame;
      tx_head_.store(head + 1, std::memory_order_release);
      Drain();
    }
    controller_->UnmaskInterrupts(previous);
    FoldIsrCounters();
    return status;
  }

  // The only writer of tx_tail_ and drained_events_. After a bus-off it aborts the mailboxes and
  // drops the queue, counting both; otherwise it hands the queued frames over in order, one at a
  // time if the peripheral cannot keep FIFO order. Bounded: each pass hands one frame over or
  // stops at the first refusal.
  void Drain() {
    std::uint32_t tail = tx_tail_.load(std::memory_order_relaxed);
    const std::uint32_t head = tx_head_.load(std::memory_order_acquire);
    const std::uint32_t events = bus_off_events_.load(std::memory_order_acquire);
    if (events != drained_events_) {
      drained_events_ = events;
      const int aborted = controller_->AbortPendingTransmissions();
      isr_tx_dropped_.fetch_add(head - tail + static_cast<std::uint32_t>(aborted > 0 ? aborted : 0),
                                std::memory_order_relaxed);
      tx_tail_.store(head, std::memory_order_release);
      return;
    }
    for (; tail != head && !bus_off(); ++tail) {
      if (!fifo_order_ && !controller_->TransmitIdle()) break;  // one frame in flight
      if (controller_->Transmit(tx_queue_[tail & kTxMask]) != Status::kOk) {
        break;  // every mailbox busy again (the next completion continues), or bus-off
      }
    }
    tx_tail_.store(tail, std::memory_order_release);
  }

  // bus-off seen by the loop: the abort and the drop happen now, not at the next interrupt.
  Status BusOff() {
    const std::uint32_t previous = controller_->MaskInterrupts();
    Drain();
    controller_->UnmaskInterrupts(previous);
    FoldIsrCounters();
    return Status::kBusOff;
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
        return BusOff();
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
        return BusOff();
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
  // The transmit queue: the loop writes tx_head_ (with interrupts masked), Drain tx_tail_.
  std::array<CanFrame, kTxCapacity> tx_queue_{};
  std::atomic<std::uint32_t> tx_head_{0};
  std::atomic<std::uint32_t> tx_tail_{0};
  std::atomic<std::uint32_t> bus_off_events_{0};  // written by the bus-off handler only
  std::uint32_t drained_events_ = 0;              // Drain's: the bus-off events it has handled
  bool order_requested_ = false;                  // written once, by the first Send, masked
  bool fifo_order_ = false;
  std::atomic<std::uint32_t> isr_overruns_{0};
  std::atomic<std::uint32_t> isr_error_frames_{0};
  std::atomic<std::uint32_t> isr_tx_dropped_{0};
  std::atomic<bool> bus_off_{false};
};

}  // namespace exo::hal
