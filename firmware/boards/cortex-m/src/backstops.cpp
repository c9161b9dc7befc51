// SPDX-License-Identifier: MIT
// The Cortex-M backstops' shared handlers and state (cortex_m_backstops.hpp). The HardFault vector
// defined here replaces startup.cpp's weak default in the firmware image only.
#include <cstdint>

#include "exo/boards/cortex_m_backstops.hpp"
#include "exo/target/semihost.hpp"

extern "C" {
extern std::uint32_t __stack_guard;
extern std::uint32_t __stack_bottom;
extern volatile std::uint32_t __exo_reset_cause[2];
}

namespace exo::boards {
namespace {

constexpr std::uintptr_t kMpuType = 0xE000ED90;
constexpr std::uintptr_t kMpuCtrl = 0xE000ED94;
constexpr std::uintptr_t kMpuRnr = 0xE000ED98;
constexpr std::uintptr_t kMpuRbar = 0xE000ED9C;
constexpr std::uintptr_t kMpuRasr = 0xE000EDA0;
constexpr std::uintptr_t kCfsr = 0xE000ED28;
constexpr std::uintptr_t kMmfar = 0xE000ED34;

volatile std::uint32_t& Reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

std::uintptr_t Address(const std::uint32_t* symbol) {
  return reinterpret_cast<std::uintptr_t>(symbol);
}

}  // namespace

const char* ResetCauseName(ResetCause cause) {
  switch (cause) {
    case ResetCause::kWatchdog:
      return "watchdog";
    case ResetCause::kFault:
      return "fault";
    case ResetCause::kPowerOn:
      break;
  }
  return "power-on";
}

// Not cleared on reading: a latched cause survives every later reset (the reset button
// included) and only a power cycle, which loses the RAM, clears it.
ResetCause LatchedResetCause() {
  const std::uint32_t cause = __exo_reset_cause[0];
  const bool valid = __exo_reset_cause[1] == ~cause &&
                     (cause == static_cast<std::uint32_t>(ResetCause::kWatchdog) ||
                      cause == static_cast<std::uint32_t>(ResetCause::kFault));
  return valid ? static_cast<ResetCause>(cause) : ResetCause::kPowerOn;
}

void RecordResetCause(ResetCause cause) {
  __exo_reset_cause[0] = static_cast<std::uint32_t>(cause);
  __exo_reset_cause[1] = ~static_cast<std::uint32_t>(cause);
}

std::uint32_t StackGuardBytes() {
  return static_cast<std::uint32_t>(Address(&__stack_bottom) - Address(&__stack_guard));
}

bool EnableStackGuard() {
  if (((Reg(kMpuType) >> 8) & 0xFFU) == 0U) return false;  // DREGION: no MPU
  const std::uintptr_t base = Address(&__stack_guard);
  const std::uint32_t size = StackGuardBytes();
  int log2 = 5;  // regions are 2^(SIZE + 1) bytes, 32 at least
  while (log2 < 31 && (1U << log2) < size) ++log2;
  if ((1U << log2) != size || (base & (size - 1U)) != 0U) return false;
  constexpr std::uint32_t kExecuteNever = 1U << 28;  // AP (bits 24-26) = 0: no access at all
  constexpr std::uint32_t kRegionEnable = 1U << 0;
  Reg(kMpuRnr) = 0;
  Reg(kMpuRbar) = static_cast<std::uint32_t>(base);
  Reg(kMpuRasr) = kExecuteNever | (static_cast<std::uint32_t>(log2 - 1) << 1) | kRegionEnable;
  // PRIVDEFENA: the default map elsewhere. HFNMIENA clear: the MPU is off in the HardFault and
  // NMI handlers, which must reach whatever they need.
  constexpr std::uint32_t kPrivDefEna = 1U << 2;
  constexpr std::uint32_t kMpuEnable = 1U << 0;
  Reg(kMpuCtrl) = kPrivDefEna | kMpuEnable;
  asm volatile("dsb\n isb" ::: "memory");
  return true;
}

std::uint32_t WatchdogTimeoutUs(const app::LoopConfig& config, std::uint64_t max_us) {
  const std::uint64_t tick_us = static_cast<std::uint64_t>(config.period_us) +
                                16U * static_cast<std::uint64_t>(config.reply_timeout_us) +
                                16U * static_cast<std::uint64_t>(app::kStopFlushTimeoutUs);
  const std::uint64_t timeout_us = 2U * tick_us;
  return static_cast<std::uint32_t>(timeout_us < max_us ? timeout_us : max_us);
}

std::uint32_t FaultStatus() {
  return Reg(kCfsr);
}

bool MainStackOverflowed(std::uint32_t sp_at_fault, std::uint32_t cfsr) {
  constexpr std::uint32_t kMemStackingError = 1U << 4;  // MSTKERR
  return (cfsr & kMemStackingError) != 0U || sp_at_fault < Address(&__stack_bottom);
}

bool FaultAddressInGuard(std::uint32_t cfsr) {
  constexpr std::uint32_t kMmarValid = 1U << 7;
  const std::uintptr_t mmfar = Reg(kMmfar);
  return (cfsr & kMmarValid) != 0U && mmfar >= Address(&__stack_guard) &&
         mmfar < Address(&__stack_bottom);
}

void StopAfterFault(std::uint32_t cfsr, bool overflow) {
  using exo::target::Print;
  RecordResetCause(ResetCause::kFault);
  const int unsent = SendStopFrames();
  Print("fatal: hard fault, cfsr ");
  exo::target::PrintInt(cfsr);
  Print(overflow ? " (stack guard: the main stack overflowed)\n" : "\n");
  Print(unsent == 0 ? "fatal: stop frames sent; halted\n" : "fatal: stop frames NOT all sent\n");
  exo::target::Exit(3);
}

}  // namespace exo::boards

// The handler leaves the stack it was entered on at once: it may be the overflowed one.
extern "C" __attribute__((naked)) void HardFault_Handler() {
  asm volatile(
      "mrs r0, msp\n"
      "ldr r1, =__fault_stack_top\n"
      "msr msp, r1\n"
      "b ExoFaultStop\n");
}
