// SPDX-License-Identifier: MIT
// The STM32F405 backstops (stm32_backstops.hpp).
#include <array>
#include <cstdint>

#include "exo/boards/stm32_backstops.hpp"
#include "exo/boards/stm32_clock.hpp"
#include "exo/boards/stm32_transport.hpp"
#include "exo/target/semihost.hpp"

extern "C" {
extern std::uint32_t __stack_guard;
extern std::uint32_t __stack_bottom;
extern volatile std::uint32_t __exo_reset_cause[2];
}

namespace exo::boards {
namespace {

std::array<std::array<hal::CanFrame, 2 * drivers::kJoints>, drivers::kMaxBuses> g_stop{};
std::array<int, drivers::kMaxBuses> g_stop_count{};
bool g_stop_armed = false;

volatile std::uint32_t& Reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
std::uintptr_t Address(const std::uint32_t* symbol) {
  return reinterpret_cast<std::uintptr_t>(symbol);
}
constexpr std::uintptr_t kIwdgKr = 0x40003000, kIwdgPr = 0x40003004, kIwdgRlr = 0x40003008;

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

ResetCause LatchedResetCause() {
  if ((Reg(rcc::kCsr) & rcc::kIwdgRstf) != 0U) RecordResetCause(ResetCause::kWatchdog);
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

void ArmStopFrames(const drivers::BusLayout& layout) {
  g_stop_armed = false;
  g_stop_count = {};
  for (const drivers::MitActuator& a : layout.actuators) {
    if (a.bus >= drivers::kMaxBuses) continue;
    g_stop[a.bus][g_stop_count[a.bus]++] = a.TorqueCommand(0.0F);
    g_stop[a.bus][g_stop_count[a.bus]++] = a.ExitMotorMode();
  }
  g_stop_armed = true;
}

int SendStopFrames() {
  if (!g_stop_armed) ArmStopFrames(drivers::BusLayout{});
  int unsent = 0;
  for (int b = 0; b < drivers::kMaxBuses; ++b) {
    unsent += PollStopFrames(b, g_stop[b].data(), g_stop_count[b], kSpinLimit);
  }
  return unsent;
}

bool EnableStackGuard() {
  constexpr std::uintptr_t kMpuType = 0xE000ED90, kMpuCtrl = 0xE000ED94, kMpuRnr = 0xE000ED98,
                           kMpuRbar = 0xE000ED9C, kMpuRasr = 0xE000EDA0;
  if (((Reg(kMpuType) >> 8) & 0xFFU) == 0U) return false;
  const std::uintptr_t base = Address(&__stack_guard);
  const auto size = static_cast<std::uint32_t>(Address(&__stack_bottom) - base);
  int log2 = 5;
  while (log2 < 31 && (1U << log2) < size) ++log2;
  if ((1U << log2) != size || (base & (size - 1U)) != 0U) return false;
  Reg(kMpuRnr) = 0;
  Reg(kMpuRbar) = static_cast<std::uint32_t>(base);
  Reg(kMpuRasr) = 1U << 28 | static_cast<std::uint32_t>(log2 - 1) << 1 | 1U;  // XN, no access
  Reg(kMpuCtrl) = 1U << 2 | 1U;  // PRIVDEFENA, enable; off in HardFault and NMI
  asm volatile("dsb\n isb" ::: "memory");
  return true;
}

std::uint32_t WatchdogTimeoutUs(const app::LoopConfig& config) {
  const std::uint64_t tick_us = static_cast<std::uint64_t>(config.period_us) +
                                16U * static_cast<std::uint64_t>(config.reply_timeout_us) +
                                16U * static_cast<std::uint64_t>(app::kStopFlushTimeoutUs);
  const std::uint64_t timeout_us = 2U * tick_us;
  constexpr std::uint64_t kMaxUs = 4095U * 8000U;
  return static_cast<std::uint32_t>(timeout_us < kMaxUs ? timeout_us : kMaxUs);
}

void StartWatchdog(std::uint32_t timeout_us) {
  const std::uint32_t counts = (timeout_us + 7999U) / 8000U;
  Reg(kIwdgKr) = 0x5555;  // unlock PR and RLR
  Reg(kIwdgPr) = 6;       // /256
  Reg(kIwdgRlr) = counts > 4095U ? 4095U : counts;
  Reg(kIwdgKr) = 0xCCCC;  // start (it cannot be stopped but by a reset)
  Reg(kIwdgKr) = 0xAAAA;
}

void KickWatchdog() {
  Reg(kIwdgKr) = 0xAAAA;
}

}  // namespace exo::boards

extern "C" [[noreturn]] void ExoFaultStop(std::uint32_t sp_at_fault) {
  const std::uint32_t cfsr = exo::boards::Reg(0xE000ED28);
  const bool overflow =
      sp_at_fault < exo::boards::Address(&__stack_bottom) || (cfsr & (1U << 4)) != 0U;  // MSTKERR
  exo::boards::RecordResetCause(exo::boards::ResetCause::kFault);
  const int unsent = exo::boards::SendStopFrames();
  exo::target::Print("fatal: hard fault, cfsr ");
  exo::target::PrintInt(cfsr);
  exo::target::Print(overflow ? " (stack guard: the main stack overflowed)\n" : "\n");
  exo::target::Print(unsent == 0 ? "fatal: stop frames sent; halted\n"
                                 : "fatal: stop frames NOT all sent\n");
  exo::target::Exit(3);
}

extern "C" __attribute__((naked)) void HardFault_Handler() {
  asm volatile(
      "mrs r0, msp\n"
      "ldr r1, =__fault_stack_top\n"
      "msr msp, r1\n"
      "b ExoFaultStop\n");
}
