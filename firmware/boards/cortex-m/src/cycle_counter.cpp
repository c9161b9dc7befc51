// SPDX-License-Identifier: MIT
#include "exo/target/cycle_counter.hpp"

#include <cstdint>

namespace exo::target {
namespace {

// Armv7-M system control space (ARM DDI 0403, B3.3 SysTick, B3.2.4 ICSR).
volatile std::uint32_t& Register(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
constexpr std::uintptr_t kSystCsr = 0xE000E010;
constexpr std::uintptr_t kSystRvr = 0xE000E014;
constexpr std::uintptr_t kSystCvr = 0xE000E018;
constexpr std::uintptr_t kIcsr = 0xE000ED04;
constexpr std::uint32_t kIcsrPendstset = 1U << 26;
constexpr std::uint32_t kReload = 0x00FFFFFF;  // 24-bit down counter

volatile std::uint32_t g_wraps = 0;  // only the SysTick handler writes it

}  // namespace

void CycleCounter::Start() {
  Register(kSystCsr) = 0;
  Register(kSystRvr) = kReload;
  Register(kSystCvr) = 0;
  g_wraps = 0;
  Register(kSystCsr) = 0x7;  // enable, wrap interrupt, processor clock
  // Writing CVR clears it; it reads 0 until the first reload, which would look like a full wrap.
  for (int spin = 0; spin < 1000 && Register(kSystCvr) == 0U; ++spin) {
  }
}

std::uint64_t CycleCounter::Ticks() {
  for (;;) {
    const std::uint32_t wraps_before = g_wraps;
    const std::uint32_t value = Register(kSystCvr);
    const bool pending = (Register(kIcsr) & kIcsrPendstset) != 0U;
    if (wraps_before != g_wraps) {
      continue;  // the handler ran in between: read again
    }
    // A wrap that happened just before the read but whose handler has not run yet.
    const std::uint32_t wraps = wraps_before + ((pending && value > kReload / 2U) ? 1U : 0U);
    return static_cast<std::uint64_t>(wraps) * (kReload + 1ULL) + (kReload - value);
  }
}

double CycleCounter::Calibrate(std::uint32_t iterations) {
  const std::uint64_t t0 = Ticks();
  std::uint32_t counter = iterations;
  asm volatile(
      "1:\n"
      "  nop\n"
      "  nop\n"
      "  subs %0, %0, #1\n"
      "  bne 1b\n"
      : "+r"(counter)
      :
      : "cc");
  const std::uint64_t t1 = Ticks();
  return static_cast<double>(kInstructionsPerLoop) * iterations / static_cast<double>(t1 - t0);
}

}  // namespace exo::target

extern "C" void SysTick_Handler() {
  exo::target::g_wraps = exo::target::g_wraps + 1U;
}
