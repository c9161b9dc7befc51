// SPDX-License-Identifier: MIT
// A simulated CMSDK APB UART and the core's interrupt controller, for the SLCAN transport
// (hal/slcan_controller.hpp), as mean as the hardware:
// - the transmit interrupt is raised only on the transmit buffer's full-to-empty edge, and only
//   if it is enabled at that instant (Arm DDI 0479C 4.3; QEMU's cmsdk-apb-uart does the same):
//   enabling it while the buffer is empty raises nothing;
// - the byte may leave at the worst instant the test picks: inside the data register write (QEMU
//   with an unthrottled chardev), just before an interrupt-enable write takes effect, or only
//   after a byte time in the core's sleep;
// - the mask masks: an interrupt raised while masked, or while a handler runs (one priority), is
//   held pending and delivered at the unmask or the handler's return, as on the NVIC; WFI with
//   the mask set returns on a pending interrupt without running it.
// Heap-free: fixed buffers.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "exo/hal/clock.hpp"

namespace exo::hal::testing {

// PRIMASK and the pending bits of a few interrupts, all at one priority.
class FakeNvic {
 public:
  static constexpr int kIrqs = 8;
  using Handler = void (*)(void*);

  void Attach(int irq, Handler handler, void* context) {
    handlers_[static_cast<std::size_t>(irq)] = handler;
    contexts_[static_cast<std::size_t>(irq)] = context;
  }
  void Raise(int irq) {
    pending_ |= 1U << irq;
    Deliver();
  }
  std::uint32_t Mask() {
    const std::uint32_t previous = masked_ ? 1U : 0U;
    masked_ = true;
    return previous;
  }
  void Restore(std::uint32_t previous) {
    masked_ = previous != 0;
    Deliver();
  }
  bool any_pending() const { return pending_ != 0; }
  bool masked() const { return masked_; }
  std::uint32_t delivered() const { return delivered_; }

 private:
  // Runs the pending handlers, lowest number first, one at a time: one raised by a running
  // handler waits for its return. Bounded: a handler that re-raises itself forever is a bug.
  void Deliver() {
    if (masked_ || active_) return;
    active_ = true;
    for (int guard = 0; guard < 4096 && pending_ != 0 && !masked_; ++guard) {
      int irq = 0;
      while ((pending_ & (1U << irq)) == 0U) ++irq;
      pending_ &= ~(1U << irq);  // acknowledged on entry: a new edge pends it again
      ++delivered_;
      if (handlers_[static_cast<std::size_t>(irq)] != nullptr) {
        handlers_[static_cast<std::size_t>(irq)](contexts_[static_cast<std::size_t>(irq)]);
      }
    }
    active_ = false;
  }

  std::array<Handler, kIrqs> handlers_{};
  std::array<void*, kIrqs> contexts_{};
  std::uint32_t pending_ = 0;
  bool masked_ = false;
  bool active_ = false;
  std::uint32_t delivered_ = 0;
};

class FakeUart {
 public:
  // When a byte written to the transmit buffer leaves it.
  enum class Drain {
    kInWait,                 // after a byte time, in the core's sleep
    kOnWrite,                // at once, inside the data register write
    kBeforeInterruptEnable,  // at the next transmit-interrupt enable, just before it takes effect
  };
  static constexpr int kTxIrq = 1;
  static constexpr int kRxIrq = 0;
  static constexpr int kWireCapacity = 4096;  // [bytes] the peer has read
  static constexpr int kRxCapacity = 512;     // [bytes] the peer has sent

  void Connect(FakeNvic* nvic) { nvic_ = nvic; }
  void SetDrain(Drain drain) { drain_ = drain; }

  // The board's UART driver, as SlcanController uses it.
  bool TryWrite(std::uint8_t byte) {
    if (tx_full_) return false;
    tx_register_ = byte;
    tx_full_ = true;
    if (drain_ == Drain::kOnWrite) TransmitByte();
    return true;
  }
  bool TxDone() const { return !tx_full_; }
  bool TryRead(std::uint8_t* byte) {
    if (rx_head_ == rx_tail_) return false;
    *byte = rx_[rx_tail_ % kRxCapacity];
    ++rx_tail_;
    return true;
  }
  void SetTxInterrupt(bool on) {
    if (on && drain_ == Drain::kBeforeInterruptEnable) TransmitByte();  // under the old enable
    tx_interrupt_ = on;
  }

  // The wire: one byte time has passed. The byte in the transmit buffer leaves; bytes the peer
  // sent raise the receive interrupt.
  void ByteTime() {
    TransmitByte();
    if (rx_head_ != rx_tail_ && nvic_ != nullptr) nvic_->Raise(kRxIrq);
  }
  // The peer sends `length` bytes.
  void Inject(const char* bytes, int length) {
    for (int i = 0; i < length && rx_head_ - rx_tail_ < kRxCapacity; ++i) {
      rx_[rx_head_ % kRxCapacity] = static_cast<std::uint8_t>(bytes[i]);
      ++rx_head_;
    }
  }

  const char* wire() const { return wire_.data(); }
  int wire_length() const { return wire_length_; }
  bool tx_interrupt() const { return tx_interrupt_; }
  bool tx_full() const { return tx_full_; }

 private:
  // The full-to-empty edge: the interrupt only if it is enabled now.
  void TransmitByte() {
    if (!tx_full_) return;
    if (wire_length_ < kWireCapacity)
      wire_[static_cast<std::size_t>(wire_length_++)] = static_cast<char>(tx_register_);
    tx_full_ = false;
    if (tx_interrupt_ && nvic_ != nullptr) nvic_->Raise(kTxIrq);
  }

  FakeNvic* nvic_ = nullptr;
  Drain drain_ = Drain::kInWait;
  std::uint8_t tx_register_ = 0;
  bool tx_full_ = false;
  bool tx_interrupt_ = false;
  std::array<char, kWireCapacity> wire_{};
  int wire_length_ = 0;
  std::array<std::uint8_t, kRxCapacity> rx_{};
  int rx_head_ = 0;
  int rx_tail_ = 0;
};

// The core for SlcanController's `Core` parameter: static functions over one board (a test sets
// `nvic`, `uart` and `clock`). Wait: WFI with the mask set returns at once on a pending
// interrupt; otherwise one byte time passes (10 bits at 1 Mbaud), or less if the deadline's timer
// comes first, and the interrupts the wire raised stay pending until the unmask.
struct FakeUartCore {
  static constexpr std::uint64_t kByteTimeUs = 10;
  inline static FakeNvic* nvic = nullptr;
  inline static FakeUart* uart = nullptr;
  inline static VirtualClock* clock = nullptr;

  static std::uint32_t Mask() { return nvic->Mask(); }
  static void Restore(std::uint32_t previous) { nvic->Restore(previous); }
  static void Wait(std::uint64_t deadline_us) {
    if (nvic->any_pending()) return;
    const std::uint64_t now_us = clock->NowMicros();
    if (deadline_us <= now_us) return;
    clock->Advance(deadline_us - now_us < kByteTimeUs ? deadline_us - now_us : kByteTimeUs);
    uart->ByteTime();
  }
};

}  // namespace exo::hal::testing
