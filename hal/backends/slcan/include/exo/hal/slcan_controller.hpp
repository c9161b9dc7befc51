// SPDX-License-Identifier: MIT
// A CanController on a UART that speaks SLCAN (slcan_codec.hpp): the serial CAN transport of the
// boards that have no CAN controller the emulator models, one UART per bus. Its "mailboxes" are
// kLines encoded lines waiting for the UART; the UART's transmit interrupt shifts them out byte
// by byte and frees each line when its '\r' has gone, which is the backend's transmit-complete
// interrupt. The receive interrupt feeds the line decoder and hands each frame that passes the
// filters to the backend. A serial line has no bus-off: recovery has nothing to do.
//
// `Uart` is the board's UART driver: bool TryWrite(std::uint8_t) (false: the transmit register
// is full), bool TxDone() (the transmitter holds no byte), bool TryRead(std::uint8_t*) (false:
// nothing received), void SetTxInterrupt(bool).
// `Core` gives the core's interrupt mask and sleep as static functions: std::uint32_t Mask(),
// void Restore(std::uint32_t), void Wait(std::uint64_t deadline_us) (WFI, a timer armed for the
// deadline on the clock given here).
#pragma once

#include <array>
#include <cstdint>

#include "exo/hal/clock.hpp"
#include "exo/hal/mcu_can.hpp"
#include "exo/hal/slcan_codec.hpp"

namespace exo::hal {

template <typename Uart, typename Core, int kLines = 3>
class SlcanController final : public CanController {
  static_assert(kLines >= 1 && kLines <= 16, "one to sixteen line buffers");

 public:
  SlcanController(Uart* uart, Clock* clock) : uart_(uart), clock_(clock) {}
  void Attach(McuCanBus<16>* node) { node_ = node; }

  // UART transmit interrupt (the transmit register emptied).
  void OnUartTxIsr() {
    const bool freed = Shift();
    if (freed && node_ != nullptr) node_->OnTransmitCompleteIsr();
  }

  // UART receive interrupt: every byte waiting, through the line decoder.
  void OnUartRxIsr() {
    std::uint8_t byte = 0;
    for (int guard = 0; guard < 64 && uart_->TryRead(&byte); ++guard) {
      CanFrame frame;
      if (decoder_.Feed(static_cast<char>(byte), &frame) != Status::kOk) continue;
      if (!FilterAccepts(filters_.data(), filter_count_, frame)) continue;
      frame.timestamp_ns = clock_->NowMicros() * 1000U;
      if (node_ != nullptr) node_->OnReceiveIsr(frame);
    }
  }

  Status Transmit(const CanFrame& frame) override {
    if (busy_ == kLines) return Status::kUnavailable;
    const int slot = (head_ + busy_) % kLines;
    Line& line = lines_[static_cast<std::size_t>(slot)];
    line.length = EncodeSlcan(frame, line.text.data(), kSlcanMaxLine);
    if (line.length == 0) return Status::kInvalidArgument;  // CanBus::Send refused it already
    line.sent = 0;
    ++busy_;
    if (busy_ == 1) {
      // An idle UART raises no transmit interrupt: the first bytes go from here (called with
      // interrupts masked, or from the backend's transmit-complete handler).
      (void)Shift();
    }
    return Status::kOk;
  }
  bool TransmitIdle() const override { return busy_ == 0 && uart_->TxDone(); }
  // The lines leave in the order they were filled: a ring on one UART.
  bool RequestFifoTransmitOrder() override { return true; }
  // Never called: a serial line has no bus-off.
  int AbortPendingTransmissions() override { return 0; }
  Status ConfigureFilters(const CanFilter* filters, int count) override {
    for (int i = 0; i < count; ++i) filters_[static_cast<std::size_t>(i)] = filters[i];
    filter_count_ = count;
    return Status::kOk;
  }
  std::uint32_t MaskInterrupts() override { return Core::Mask(); }
  void UnmaskInterrupts(std::uint32_t previous) override { Core::Restore(previous); }
  void WaitForInterrupt(std::uint64_t deadline_us) override { Core::Wait(deadline_us); }
  void RequestBusOffRecovery() override {}

  std::uint32_t malformed_lines() const { return decoder_.malformed(); }

 private:
  struct Line {
    std::array<char, kSlcanMaxLine> text{};
    int length = 0;
    int sent = 0;
  };

  // Writes bytes while the UART takes them; true if a line finished. The transmit interrupt is on
  // while lines wait, and it is switched on before the first write: the CMSDK UART raises it only
  // on the buffer's full-to-empty edge while it is enabled, so a byte that left between the write
  // and a later enable would raise none, and the lines would wait for an interrupt that never
  // comes (the bus silent, the safe stop included).
  bool Shift() {
    bool freed = false;
    if (busy_ > 0) uart_->SetTxInterrupt(true);
    // Bounded: at most every byte of every line.
    for (int guard = 0; guard < kLines * kSlcanMaxLine && busy_ > 0; ++guard) {
      Line& line = lines_[static_cast<std::size_t>(head_)];
      if (!uart_->TryWrite(
              static_cast<std::uint8_t>(line.text[static_cast<std::size_t>(line.sent)]))) {
        break;
      }
      if (++line.sent == line.length) {
        head_ = (head_ + 1) % kLines;
        --busy_;
        freed = true;
      }
    }
    if (busy_ == 0) uart_->SetTxInterrupt(false);
    return freed;
  }

  Uart* uart_;
  Clock* clock_;
  McuCanBus<16>* node_ = nullptr;
  std::array<Line, kLines> lines_{};
  int head_ = 0;  // the line being shifted out
  int busy_ = 0;  // lines waiting or in progress
  SlcanDecoder decoder_;
  std::array<CanFilter, CanBus::kMaxFilters> filters_{};
  int filter_count_ = 0;
};

}  // namespace exo::hal
