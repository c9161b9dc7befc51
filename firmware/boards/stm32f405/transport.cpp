// SPDX-License-Identifier: MIT
// Pins, clocks and the polled stop frames of the STM32F405 buses (stm32_transport.hpp).
#include <cstdint>

#include "exo/boards/stm32_transport.hpp"
#include "exo/hal/slcan_codec.hpp"

namespace exo::boards {
namespace {

volatile std::uint32_t& Reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

constexpr std::uintptr_t kGpioA = 0x40020000, kGpioB = 0x40020400;

void SetAlternate(std::uintptr_t port, int pin, std::uint32_t af) {
  const auto shift2 = static_cast<std::uint32_t>(2 * pin);
  Reg(port) = (Reg(port) & ~(3U << shift2)) | 2U << shift2;  // MODER: alternate function
  const std::uintptr_t afr = port + (pin < 8 ? 0x20U : 0x24U);
  const auto shift4 = static_cast<std::uint32_t>(4 * (pin % 8));
  Reg(afr) = (Reg(afr) & ~(0xFU << shift4)) | af << shift4;
}

}  // namespace

void ConfigurePins() {
  Reg(rcc::kAhb1enr) = Reg(rcc::kAhb1enr) | 3U;  // GPIOA, GPIOB
#if EXO_STM32F405_BXCAN
  Reg(rcc::kApb1enr) = Reg(rcc::kApb1enr) | 1U << 25 | 1U << 26;  // CAN1, CAN2 (needs CAN1's)
  SetAlternate(kGpioB, 8, 9);
  SetAlternate(kGpioB, 9, 9);
  SetAlternate(kGpioB, 12, 9);
  SetAlternate(kGpioB, 13, 9);
#else
  Reg(rcc::kApb2enr) = Reg(rcc::kApb2enr) | 1U << 4;   // USART1
  Reg(rcc::kApb1enr) = Reg(rcc::kApb1enr) | 1U << 17;  // USART2
  SetAlternate(kGpioA, 9, 7);
  SetAlternate(kGpioA, 10, 7);
  SetAlternate(kGpioA, 2, 7);
  SetAlternate(kGpioA, 3, 7);
#endif
}

#if EXO_STM32F405_BXCAN
int PollStopFrames(int bus, const hal::CanFrame* frames, int count, int spin_limit) {
  const hal::bxcan::MmioBxCan cell(bus == 0 ? hal::bxcan::kCan1Base : hal::bxcan::kCan2Base);
  for (int i = 0; i < count; ++i) {
    int spin = 0;
    while (spin < spin_limit && (cell.Read(hal::bxcan::kTsr) & hal::bxcan::TsrTme(0)) == 0U) {
      ++spin;
    }
    if (spin == spin_limit) return count - i;  // mailbox 0 never freed: given up
    const hal::CanFrame& f = frames[i];
    const std::uint32_t box = hal::bxcan::TxMailbox(0);
    const std::uint32_t ir = f.id << hal::bxcan::kIrStidShift;
    std::uint32_t lo = 0, hi = 0;
    for (int k = 0; k < 4; ++k) {
      lo |= static_cast<std::uint32_t>(f.data[k]) << (8 * k);
      hi |= static_cast<std::uint32_t>(f.data[4 + k]) << (8 * k);
    }
    cell.Write(box + 4, f.dlc);
    cell.Write(box + 8, lo);
    cell.Write(box + 12, hi);
    cell.Write(box, ir | hal::bxcan::kIrTxrq);
  }
  return 0;
}
#else
int PollStopFrames(int bus, const hal::CanFrame* frames, int count, int spin_limit) {
  Stm32Usart usart(Stm32Usart::BaseOf(bus));
  usart.SetTxInterrupt(false);
  const auto put = [&](char byte) {
    for (int spin = 0; spin < spin_limit; ++spin) {
      if (usart.TryWrite(static_cast<std::uint8_t>(byte))) return true;
    }
    return false;
  };
  if (!put('\r')) return count;  // ends a line the driver left half sent
  for (int i = 0; i < count; ++i) {
    char line[hal::kSlcanMaxLine];
    const int length = hal::EncodeSlcan(frames[i], line, hal::kSlcanMaxLine);
    for (int k = 0; k < length; ++k) {
      if (!put(line[k])) return count - i;
    }
  }
  return 0;
}
#endif

}  // namespace exo::boards
