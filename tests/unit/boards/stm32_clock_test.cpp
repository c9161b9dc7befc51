// SPDX-License-Identifier: MIT
// The STM32F405 clock tree (firmware/boards/stm32f405/include/exo/boards/stm32_clock.hpp) on a
// model of the RCC and the flash interface: the register values RM0090 chapter 7 asks for, the
// wait states set before SYSCLK switches to the PLL, and every wait bounded: a crystal that
// never starts, a PLL that never locks, and an RCC that answers nothing (QEMU's) each end in
// their own result, the part left on HSI.
#include "exo/boards/stm32_clock.hpp"

#include <catch2/catch.hpp>
#include <cstdint>
#include <map>
#include <vector>

namespace rcc = exo::boards::rcc;
using exo::boards::ClockResult;

namespace {

struct FakeRcc {
  bool present = true;  // false: every read 0, writes dropped (an emulator without RCC)
  bool crystal = true;
  bool pll_locks = true;
  int hse_delay_reads = 50;  // reads of RCC_CR before HSERDY follows HSEON
  std::map<std::uintptr_t, std::uint32_t> reg;
  // Filled here, not from an initializer list: GCC 12 at -O3 (host-release) warns that the list's
  // temporary may be used uninitialized, and -Werror makes that an error.
  FakeRcc() { reg[rcc::kCr] = 0x00000083; }  // HSION, HSIRDY
  std::vector<std::uintptr_t> writes;
  long reads = 0;

  std::uint32_t Read(std::uintptr_t address) {
    ++reads;
    if (!present) return 0;
    std::uint32_t value = reg[address];
    if (address == rcc::kCr) {
      if (crystal && (value & rcc::kHseOn) != 0 && --hse_delay_reads <= 0) value |= rcc::kHseRdy;
      if (pll_locks && (value & rcc::kPllOn) != 0) value |= rcc::kPllRdy;
      reg[address] = value;
    }
    if (address == rcc::kCfgr) value = (value & ~0xCU) | (value & 3U) << 2;  // SWS follows SW
    return value;
  }
  void Write(std::uintptr_t address, std::uint32_t value) {
    if (!present) return;
    writes.push_back(address);
    reg[address] =
        address == rcc::kCr ? (value & 0x010D0001U) | (reg[address] & 0x02020002U) : value;
  }
};

}  // namespace

TEST_CASE("stm32f405 clock: HSE 8 MHz -> PLL -> 168 MHz, wait states before the switch",
          "[unit][boards]") {
  FakeRcc bus;
  CHECK(exo::boards::StartClockTree(bus) == ClockResult::kPll);
  CHECK(bus.reg[rcc::kPllcfgr] == 0x07405408U);  // M 8, N 336, P 2, HSE, Q 7
  CHECK((bus.reg[rcc::kFlashAcr] & 0xFU) == 5U);
  CHECK(bus.reg[rcc::kCfgr] == 0x00009402U);  // APB1 /4, APB2 /2, SW = PLL
  std::size_t acr_at = 0, switch_at = 0;
  for (std::size_t i = 0; i < bus.writes.size(); ++i) {
    if (bus.writes[i] == rcc::kFlashAcr) acr_at = i;
    if (bus.writes[i] == rcc::kCfgr) switch_at = i;
  }
  CHECK(acr_at < switch_at);
}

TEST_CASE("stm32f405 clock: a dead crystal is reported after a bounded wait, HSE switched off",
          "[unit][boards]") {
  FakeRcc bus;
  bus.crystal = false;
  CHECK(exo::boards::StartClockTree(bus) == ClockResult::kNoHse);
  CHECK((bus.reg[rcc::kCr] & rcc::kHseOn) == 0U);
  CHECK(bus.reg.count(rcc::kPllcfgr) == 0);  // the PLL never touched
  CHECK(bus.reads <= exo::boards::kClockPolls + 8);
}

TEST_CASE("stm32f405 clock: a PLL that never locks; an RCC that answers nothing",
          "[unit][boards]") {
  FakeRcc bus;
  bus.pll_locks = false;
  CHECK(exo::boards::StartClockTree(bus) == ClockResult::kNoPll);
  CHECK(bus.reg.count(rcc::kCfgr) == 0);  // SYSCLK stays on HSI
  FakeRcc none;
  none.present = false;
  CHECK(exo::boards::StartClockTree(none) == ClockResult::kNoRcc);
  CHECK(none.reads == 1);
}
