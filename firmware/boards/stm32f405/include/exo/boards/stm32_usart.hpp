// SPDX-License-Identifier: MIT
// The STM32F4 USART (RM0090 chapter 30) as the serial CAN transport's UART
// (hal/slcan_controller.hpp): one data register each way, TXE/RXNE flags, one interrupt line for
// both directions (TXE while TXEIE is set: a level, not an edge). USART1 (APB2, 84 MHz) carries
// bus 0, USART2 (APB1, 42 MHz) bus 1, both at 2 Mbaud, 8N1. QEMU's netduinoplus2 connects
// USART1, USART2... to its -serial options in that order; its USART sends at once (TXE reads 1)
// and ignores the baud rate.
#pragma once

#include <cstdint>

namespace exo::boards {

class Stm32Usart {
 public:
  static constexpr std::uintptr_t kUsart1Base = 0x40011000;
  static constexpr std::uintptr_t kUsart2Base = 0x40004400;
  static constexpr std::uint32_t kBaud = 2000000;
  static constexpr std::uintptr_t BaseOf(int bus) { return bus == 0 ? kUsart1Base : kUsart2Base; }
  static constexpr int IrqOf(int bus) { return bus == 0 ? 37 : 38; }
  // The kernel clock of each [Hz]: APB2 for USART1, APB1 for USART2 (stm32_clock.hpp).
  static constexpr std::uint32_t ClockOf(int bus) { return bus == 0 ? 84000000U : 42000000U; }
  // BRR with 16x oversampling: f_ck / baud in sixteenths (mantissa.fraction).
  static constexpr std::uint32_t Brr(std::uint32_t clock_hz, std::uint32_t baud) {
    return (clock_hz + baud / 2) / baud;
  }

  explicit constexpr Stm32Usart(std::uintptr_t base) : base_(base) {}

  // 8N1, transmitter and receiver on, receive interrupt on, transmit interrupt off.
  void Enable(std::uint32_t brr) {
    Register(kBrr) = brr;
    ctrl_ = kUe | kTe | kRe | kRxneie;
    Register(kCr1) = ctrl_;
  }
  bool TryWrite(std::uint8_t byte) {
    if ((Register(kSr) & kTxe) == 0U) return false;
    Register(kDr) = byte;
    return true;
  }
  bool TxDone() const { return (Register(kSr) & kTc) != 0U; }
  // Reading SR then DR clears RXNE and an overrun (ORE).
  bool TryRead(std::uint8_t* byte) {
    if ((Register(kSr) & (kRxne | kOre)) == 0U) return false;
    *byte = static_cast<std::uint8_t>(Register(kDr));
    return true;
  }
  void SetTxInterrupt(bool on) {
    ctrl_ = on ? (ctrl_ | kTxeie) : (ctrl_ & ~kTxeie);
    Register(kCr1) = ctrl_;
  }
  bool RxPending() const { return (Register(kSr) & (kRxne | kOre)) != 0U; }
  bool TxWanted() const { return (ctrl_ & kTxeie) != 0U && (Register(kSr) & kTxe) != 0U; }

 private:
  static constexpr std::uintptr_t kSr = 0x00;
  static constexpr std::uintptr_t kDr = 0x04;
  static constexpr std::uintptr_t kBrr = 0x08;
  static constexpr std::uintptr_t kCr1 = 0x0C;
  static constexpr std::uint32_t kOre = 1U << 3;
  static constexpr std::uint32_t kRxne = 1U << 5;
  static constexpr std::uint32_t kTc = 1U << 6;
  static constexpr std::uint32_t kTxe = 1U << 7;
  static constexpr std::uint32_t kRe = 1U << 2;
  static constexpr std::uint32_t kTe = 1U << 3;
  static constexpr std::uint32_t kRxneie = 1U << 5;
  static constexpr std::uint32_t kTxeie = 1U << 7;
  static constexpr std::uint32_t kUe = 1U << 13;

  volatile std::uint32_t& Register(std::uintptr_t offset) const {
    return *reinterpret_cast<volatile std::uint32_t*>(base_ + offset);
  }

  std::uintptr_t base_;
  std::uint32_t ctrl_ = 0;  // CR1's last written value
};

static_assert(Stm32Usart::Brr(84000000U, Stm32Usart::kBaud) == 42 &&
                  Stm32Usart::Brr(42000000U, Stm32Usart::kBaud) == 21,
              "2 Mbaud divides both USART clocks exactly");

}  // namespace exo::boards
