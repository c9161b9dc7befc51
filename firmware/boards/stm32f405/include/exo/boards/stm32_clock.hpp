// SPDX-License-Identifier: MIT
// The STM32F405 clock tree (RM0090 chapter 7): HSE (8 MHz crystal, as on the Olimex STM32-H405;
// set kHseHz for another board) through the main PLL to SYSCLK 168 MHz, AHB 168 MHz, APB1
// 42 MHz (bxCAN, USART2), APB2 84 MHz (USART1), 48 MHz for USB; flash at 5 wait states (2.7-3.6 V)
// with prefetch and caches. The divisors are checked here at compile time against the part's
// limits. Every wait is bounded by a poll count; a clock that never comes up is returned as such,
// the part left on its 16 MHz HSI, and the image stays in its safe state (firmware_main.cpp).
//
// `Bus` reaches the registers: std::uint32_t Read(std::uintptr_t), void Write(std::uintptr_t,
// std::uint32_t) (Mmio on the part; a model on the host).
#pragma once

#include <cstdint>

namespace exo::boards {

inline constexpr std::uint32_t kHseHz = 8000000;
inline constexpr std::uint32_t kPllM = 8, kPllN = 336, kPllP = 2, kPllQ = 7;
inline constexpr std::uint32_t kSysclkHz = kHseHz / kPllM * kPllN / kPllP;
inline constexpr std::uint32_t kApb1Hz = kSysclkHz / 4;
inline constexpr std::uint32_t kApb2Hz = kSysclkHz / 2;
static_assert(kHseHz / kPllM >= 1000000 && kHseHz / kPllM <= 2000000, "PLL input 1-2 MHz");
static_assert(kHseHz / kPllM * kPllN >= 100000000U && kHseHz / kPllM * kPllN <= 432000000U,
              "VCO 100-432 MHz");
static_assert(kSysclkHz == 168000000U, "SYSCLK 168 MHz (the part's maximum)");
static_assert(kHseHz / kPllM * kPllN / kPllQ == 48000000U, "48 MHz for USB and SDIO");
static_assert(kApb1Hz == 42000000U && kApb2Hz == 84000000U, "APB1 <= 42 MHz, APB2 <= 84 MHz");

enum class ClockResult {
  kPll,       // SYSCLK from the PLL at 168 MHz
  kNoHse,     // HSERDY never set: the crystal is missing or dead; still on HSI
  kNoPll,     // PLLRDY never set; still on HSI
  kNoSwitch,  // SWS never showed the PLL; back on HSI
  kNoRcc,     // HSIRDY reads 0, which a running part cannot show: an emulator without RCC
};
const char* ClockResultName(ClockResult result);

namespace rcc {
inline constexpr std::uintptr_t kCr = 0x40023800;
inline constexpr std::uintptr_t kPllcfgr = 0x40023804;
inline constexpr std::uintptr_t kCfgr = 0x40023808;
inline constexpr std::uintptr_t kAhb1enr = 0x40023830;
inline constexpr std::uintptr_t kApb1enr = 0x40023840;
inline constexpr std::uintptr_t kApb2enr = 0x40023844;
inline constexpr std::uintptr_t kCsr = 0x40023874;
inline constexpr std::uintptr_t kFlashAcr = 0x40023C00;
inline constexpr std::uint32_t kHsiRdy = 1U << 1;
inline constexpr std::uint32_t kHseOn = 1U << 16;
inline constexpr std::uint32_t kHseRdy = 1U << 17;
inline constexpr std::uint32_t kPllOn = 1U << 24;
inline constexpr std::uint32_t kPllRdy = 1U << 25;
inline constexpr std::uint32_t kIwdgRstf = 1U << 29;  // RCC_CSR
}  // namespace rcc

// Polls per wait: the HSE's start-up is specified within 2 ms at most crystals, and ST's HAL
// allows 100 ms; 2 000 000 polls of a few HSI cycles each are well over 100 ms.
inline constexpr int kClockPolls = 2000000;

template <typename Bus>
bool WaitBits(Bus& bus, std::uintptr_t reg, std::uint32_t mask, std::uint32_t expected) {
  for (int poll = 0; poll < kClockPolls; ++poll) {
    if ((bus.Read(reg) & mask) == expected) return true;
  }
  return false;
}

template <typename Bus>
ClockResult StartClockTree(Bus& bus) {
  if ((bus.Read(rcc::kCr) & rcc::kHsiRdy) == 0U) return ClockResult::kNoRcc;
  bus.Write(rcc::kCr, bus.Read(rcc::kCr) | rcc::kHseOn);
  if (!WaitBits(bus, rcc::kCr, rcc::kHseRdy, rcc::kHseRdy)) {
    bus.Write(rcc::kCr, bus.Read(rcc::kCr) & ~rcc::kHseOn);
    return ClockResult::kNoHse;
  }
  constexpr std::uint32_t kSrcHse = 1U << 22;
  bus.Write(rcc::kPllcfgr, kPllM | kPllN << 6 | (kPllP / 2 - 1) << 16 | kSrcHse | kPllQ << 24);
  bus.Write(rcc::kCr, bus.Read(rcc::kCr) | rcc::kPllOn);
  if (!WaitBits(bus, rcc::kCr, rcc::kPllRdy, rcc::kPllRdy)) return ClockResult::kNoPll;
  // The wait states before the faster clock: 5 at 168 MHz and 2.7-3.6 V (RM0090 table 10).
  constexpr std::uint32_t kAcr = 5U | 1U << 8 | 1U << 9 | 1U << 10;  // LATENCY, PRFTEN, ICEN, DCEN
  bus.Write(rcc::kFlashAcr, kAcr);
  if (!WaitBits(bus, rcc::kFlashAcr, 0xFU, 5U)) return ClockResult::kNoSwitch;
  // AHB /1, APB1 /4 (PPRE1 = 101), APB2 /2 (PPRE2 = 100), then SW = PLL.
  constexpr std::uint32_t kPrescalers = 5U << 10 | 4U << 13;
  bus.Write(rcc::kCfgr, kPrescalers);
  bus.Write(rcc::kCfgr, kPrescalers | 2U);
  if (!WaitBits(bus, rcc::kCfgr, 3U << 2, 2U << 2)) {
    bus.Write(rcc::kCfgr, 0);  // back to HSI
    return ClockResult::kNoSwitch;
  }
  return ClockResult::kPll;
}

// Volatile word accesses at absolute addresses (the part).
struct Mmio {
  std::uint32_t Read(std::uintptr_t address) const {
    return *reinterpret_cast<volatile const std::uint32_t*>(address);
  }
  void Write(std::uintptr_t address, std::uint32_t value) const {
    *reinterpret_cast<volatile std::uint32_t*>(address) = value;
  }
};

inline const char* ClockResultName(ClockResult result) {
  switch (result) {
    case ClockResult::kPll:
      return "PLL 168 MHz from HSE";
    case ClockResult::kNoHse:
      return "HSE never ready";
    case ClockResult::kNoPll:
      return "PLL never locked";
    case ClockResult::kNoSwitch:
      return "SYSCLK never switched to the PLL";
    case ClockResult::kNoRcc:
      break;
  }
  return "no clock controller (emulator: SYSCLK fixed at 168 MHz)";
}

}  // namespace exo::boards
