// SPDX-License-Identifier: MIT
// The MCU backend: the CanBus contract over a chip's CAN peripheral. What is chip-specific
// (mailboxes, filter banks, bit timing, interrupt wiring) lives behind CanController, one
// implementation per peripheral (bxCAN, FDCAN in classic mode, MCAN, FlexCAN); what is common
// lives here: the receive queue the interrupt fills, the deadline wait, bus-off and the counters.
//
// Threading: the peripheral's interrupt handlers call the On*Isr methods (one producer); the
// control loop calls Send/Receive (one consumer). The queue is single-producer single-consumer
// with acquire/release indices, so neither side masks interrupts. kRxCapacity is the number of
// frames a tick may leave unread (a power of two; 16 holds the default layout's 7 frames a tick
// twice over).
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
  // Programs the hardware acceptance filters (count = 0: accept everything).
  virtual Status ConfigureFilters(const CanFilter* filters, int count) = 0;
  // Sleeps until the next interrupt (WFI) or returns at once; the clock's tick interrupt bounds it.
  virtual void WaitForInterrupt() = 0;
  // Starts recovery from bus-off (128 x 11 recessive bits on the wire).
  virtual void RequestBusOffRecovery() = 0;

 protected:
  ~CanController() = default;
};

template <int kRxCapacity = 16>
class McuCanBus final : public CanBus {
  static_assert(kRxCapacity >= 2 && (kRxCapacity & (kRxCapacity - 1)) == 0,
                "receive capacity must be a power of two");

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
    queue_[head & kIndexMask] = frame;
    head_.store(head + 1, std::memory_order_release);
  }
  // Error interrupt: an error frame was seen (error counters rose).
  void OnErrorIsr() { isr_error_frames_.fetch_add(1, std::memory_order_relaxed); }
  // Status-change interrupt: the controller left or rejoined the bus.
  void OnBusOffIsr() { bus_off_.store(true, std::memory_order_release); }
  void OnBusRecoveredIsr() { bus_off_.store(false, std::memory_order_release); }

  bool bus_off() const { return bus_off_.load(std::memory_order_acquire); }
  void RequestRecovery() { controller_->RequestBusOffRecovery(); }

 private:
  static constexpr std::uint32_t kIndexMask = static_cast<std::uint32_t>(kRxCapacity) - 1U;

  Status DoSend(const CanFrame& frame) override {
    FoldIsrCounters();
    if (bus_off()) {
      return Status::kBusOff;
    }
    return controller_->Transmit(frame);
  }

  // Waits by sleeping between interrupts; the deadline [us] is on the board's clock.
  Status DoReceive(CanFrame* frame, std::uint64_t deadline_us) override {
    for (;;) {
      FoldIsrCounters();
      const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
      if (head_.load(std::memory_order_acquire) != tail) {
        *frame = queue_[tail & kIndexMask];
        tail_.store(tail + 1, std::memory_order_release);
        return Status::kOk;
      }
      if (bus_off()) {
        return Status::kBusOff;
      }
      if (clock_->NowMicros() >= deadline_us) {
        return Status::kTimeout;
      }
      controller_->WaitForInterrupt();
    }
  }

  Status DoSetFilters(const CanFilter* filters, int count) override {
    return controller_->ConfigureFilters(filters, count);
  }

  // The interrupt counts into atomics; the consumer side owns the plain counters.
  void FoldIsrCounters() {
    mutable_counters().rx_overruns += isr_overruns_.exchange(0, std::memory_order_relaxed);
    mutable_counters().error_frames += isr_error_frames_.exchange(0, std::memory_order_relaxed);
  }

  CanController* controller_;
  Clock* clock_;
  std::array<CanFrame, kRxCapacity> queue_{};
  std::atomic<std::uint32_t> head_{0};  // written by the interrupt only
  std::atomic<std::uint32_t> tail_{0};  // written by the consumer only
  std::atomic<std::uint32_t> isr_overruns_{0};
  std::atomic<std::uint32_t> isr_error_frames_{0};
  std::atomic<bool> bus_off_{false};
};

}  // namespace exo::hal
