// SPDX-License-Identifier: MIT
// The CMSDK APB UART of the MPS2 boards (Arm DDI 0479C, section 4.3), as the serial CAN
// transport's UART (hal/slcan_controller.hpp): one byte of transmit and one of receive buffer,
// a transmit interrupt when the transmit buffer empties and a receive interrupt when a byte
// arrives. QEMU connects each UART to a host chardev (`-serial`), without rate limiting.
// On AN385/AN386/AN500: UART n at 0x40004000 + 0x1000 n (n < 3), receive IRQ 2n, transmit 2n + 1.
#pragma once

#include <cstdint>

namespace exo::boards {

class CmsdkUart {
 public:
  static constexpr std::uintptr_t kUart0Base = 0x40004000;
  static constexpr int ReceiveIrq(int uart) { return 2 * uart; }
  static constexpr int TransmitIrq(int uart) { return 2 * uart + 1; }
  static constexpr std::uintptr_t BaseOf(int uart) {
    return kUart0Base + 0x1000U * static_cast<std::uintptr_t>(uart);
  }

  explicit constexpr CmsdkUart(std::uintptr_t base) : base_(base) {}

  // Transmitter and receiver on, receive interrupt on. `bauddiv`: the clock divider (>= 16; a
  // real board at 25 MHz and 1.5625 Mbaud takes 16).
  void Enable(std::uint32_t bauddiv = 16) {
    Register(kBauddiv) = bauddiv;
    Register(kIntClear) = kIntTx | kIntRx;
    ctrl_ = kTxEnable | kRxEnable | kRxInterrupt;
    Register(kCtrl) = ctrl_;
  }

  // false: the transmit buffer holds a byte still.
  bool TryWrite(std::uint8_t byte) {
    if ((Register(kState) & kStateTxFull) != 0U) return false;
    Register(kData) = byte;
    return true;
  }
  // The transmit buffer is empty (the byte has gone to the shift register or the host).
  bool TxDone() const { return (Register(kState) & kStateTxFull) == 0U; }
  // false: nothing received.
  bool TryRead(std::uint8_t* byte) {
    if ((Register(kState) & kStateRxFull) == 0U) return false;
    *byte = static_cast<std::uint8_t>(Register(kData));
    return true;
  }
  void SetTxInterrupt(bool on) {
    ctrl_ = on ? (ctrl_ | kTxInterrupt) : (ctrl_ & ~kTxInterrupt);
    Register(kCtrl) = ctrl_;
  }
  // The interrupt handlers acknowledge first: a byte that arrives while the handler runs raises
  // the flag again instead of being lost.
  void AcknowledgeTx() { Register(kIntClear) = kIntTx; }
  void AcknowledgeRx() { Register(kIntClear) = kIntRx; }

 private:
  static constexpr std::uintptr_t kData = 0x00;
  static constexpr std::uintptr_t kState = 0x04;
  static constexpr std::uintptr_t kCtrl = 0x08;
  static constexpr std::uintptr_t kIntClear = 0x0C;  // INTSTATUS on read, write 1 to clear
  static constexpr std::uintptr_t kBauddiv = 0x10;
  static constexpr std::uint32_t kStateTxFull = 1U << 0;
  static constexpr std::uint32_t kStateRxFull = 1U << 1;
  static constexpr std::uint32_t kTxEnable = 1U << 0;
  static constexpr std::uint32_t kRxEnable = 1U << 1;
  static constexpr std::uint32_t kTxInterrupt = 1U << 2;
  static constexpr std::uint32_t kRxInterrupt = 1U << 3;
  static constexpr std::uint32_t kIntTx = 1U << 0;
  static constexpr std::uint32_t kIntRx = 1U << 1;

  volatile std::uint32_t& Register(std::uintptr_t offset) const {
    return *reinterpret_cast<volatile std::uint32_t*>(base_ + offset);
  }

  std::uintptr_t base_;
  std::uint32_t ctrl_ = 0;  // CTRL's last written value: the ISR and the thread both change it
};

}  // namespace exo::boards
