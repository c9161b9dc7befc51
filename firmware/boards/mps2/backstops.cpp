// SPDX-License-Identifier: MIT
// The backstops' handlers and state (backstops.hpp). The NMI and HardFault vectors defined here
// replace startup.cpp's weak defaults in the firmware image only.
#include "exo/boards/backstops.hpp"

#include <array>
#include <cstdint>

#include "exo/boards/cmsdk_uart.hpp"
#include "exo/hal/slcan_codec.hpp"
#include "exo/target/cycle_counter.hpp"
#include "exo/target/semihost.hpp"

extern "C" {
extern std::uint32_t __stack_guard;
extern std::uint32_t __stack_bottom;
extern volatile std::uint32_t __exo_reset_cause[2];
}

namespace exo::boards {
namespace {

// Two frames per actuator, each line at most kSlcanMaxLine characters.
constexpr int kStopTextCapacity = 2 * drivers::kJoints * hal::kSlcanMaxLine;
struct StopText {
  std::array<char, kStopTextCapacity> text{};
  int length = 0;
};
std::array<StopText, drivers::kMaxBuses> g_stop{};
bool g_stop_armed = false;
std::uint64_t g_last_kick_counts = 0;  // [SysTick counts]
std::uint32_t g_watchdog_timeout_us = 0;

void Append(StopText* out, const hal::CanFrame& frame) {
  out->length +=
      hal::EncodeSlcan(frame, out->text.data() + out->length, kStopTextCapacity - out->length);
}

// 0: written; 1: the transmit buffer stayed full for kUartSpinLimit polls.
int WriteByte(CmsdkUart* uart, char byte) {
  for (int spin = 0; spin < kUartSpinLimit; ++spin) {
    if (uart->TryWrite(static_cast<std::uint8_t>(byte))) return 0;
  }
  return 1;
}

constexpr std::uintptr_t kMpuType = 0xE000ED90;
constexpr std::uintptr_t kMpuCtrl = 0xE000ED94;
constexpr std::uintptr_t kMpuRnr = 0xE000ED98;
constexpr std::uintptr_t kMpuRbar = 0xE000ED9C;
constexpr std::uintptr_t kMpuRasr = 0xE000EDA0;
constexpr std::uintptr_t kCfsr = 0xE000ED28;
constexpr std::uintptr_t kMmfar = 0xE000ED34;
constexpr std::uintptr_t kAircr = 0xE000ED0C;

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

void ArmStopFrames(const drivers::BusLayout& layout) {
  g_stop_armed = false;
  for (StopText& bus : g_stop) bus.length = 0;
  for (const drivers::MitActuator& a : layout.actuators) {
    if (a.bus >= drivers::kMaxBuses) continue;
    Append(&g_stop[a.bus], a.TorqueCommand(0.0F));
    Append(&g_stop[a.bus], a.ExitMotorMode());
  }
  g_stop_armed = true;
}

int SendStopFrames() {
  if (!g_stop_armed) ArmStopFrames(drivers::BusLayout{});
  int unsent = 0;
  for (int b = 0; b < drivers::kMaxBuses; ++b) {
    // Transmitter on and the interrupts off (they cannot run here, and the core is halting).
    CmsdkUart uart(CmsdkUart::BaseOf(b));
    uart.Enable();
    uart.SetTxInterrupt(false);
    const int length = g_stop[b].length < kStopTextCapacity ? g_stop[b].length : kStopTextCapacity;
    // A UART that does not drain one byte is given up (the rest counted unsent): a dead one costs
    // one spin limit, not one per byte.
    int i = WriteByte(&uart, '\r') == 0 ? 0 : length;
    for (; i < length && WriteByte(&uart, g_stop[b].text[i]) == 0; ++i) {
    }
    unsent += length - i;
  }
  return unsent;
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

std::uint32_t WatchdogTimeoutUs(const app::LoopConfig& config) {
  const std::uint64_t tick_us = static_cast<std::uint64_t>(config.period_us) +
                                16U * static_cast<std::uint64_t>(config.reply_timeout_us) +
                                16U * static_cast<std::uint64_t>(app::kStopFlushTimeoutUs);
  const std::uint64_t timeout_us = 2U * tick_us;
  constexpr std::uint64_t kMaxUs = 0xFFFFFFFFU / 25U;  // 32 bits of 25 MHz counts
  return static_cast<std::uint32_t>(timeout_us < kMaxUs ? timeout_us : kMaxUs);
}

void StartWatchdog(std::uint32_t timeout_us) {
  g_watchdog_timeout_us = timeout_us;
  g_last_kick_counts = target::CycleCounter::Ticks();
  CmsdkWatchdog().Start(timeout_us);
}

void KickWatchdog() {
  CmsdkWatchdog().Kick();
  g_last_kick_counts = target::CycleCounter::Ticks();
}

}  // namespace exo::boards

// The handlers' C++ halves, entered on the fault stack.
extern "C" [[noreturn]] void ExoFaultStop(std::uint32_t sp_at_fault) {
  using exo::target::Print;
  const std::uint32_t cfsr = exo::boards::Reg(exo::boards::kCfsr);
  const std::uintptr_t guard = exo::boards::Address(&__stack_guard);
  const std::uintptr_t bottom = exo::boards::Address(&__stack_bottom);
  constexpr std::uint32_t kMmarValid = 1U << 7;
  constexpr std::uint32_t kMemStackingError = 1U << 4;
  const std::uintptr_t mmfar = exo::boards::Reg(exo::boards::kMmfar);
  const bool in_guard = (cfsr & kMmarValid) != 0U && mmfar >= guard && mmfar < bottom;
  const bool overflow = in_guard || (cfsr & kMemStackingError) != 0U || sp_at_fault < bottom;
  // The cause and the stop first, the report last: on a board without a debugger the report's
  // semihosting call may never return.
  exo::boards::RecordResetCause(exo::boards::ResetCause::kFault);
  const int unsent = exo::boards::SendStopFrames();
  Print("fatal: hard fault, cfsr ");
  exo::target::PrintInt(cfsr);
  Print(overflow ? " (stack guard: the main stack overflowed)\n" : "\n");
  Print(unsent == 0 ? "fatal: stop frames sent; halted\n" : "fatal: stop frames NOT all sent\n");
  exo::target::Exit(3);
}

extern "C" [[noreturn]] void ExoWatchdogStop() {
  using exo::target::Print;
  // SysTick wraps every 0.67 s and its handler cannot run while the hang masks interrupts;
  // Ticks() counts one pending wrap, enough for a timeout below that.
  const std::uint64_t since_kick =
      exo::target::CycleCounter::Ticks() - exo::boards::g_last_kick_counts;
  // The cause and the stop first, the report last (see ExoFaultStop).
  exo::boards::RecordResetCause(exo::boards::ResetCause::kWatchdog);
  const int unsent = exo::boards::SendStopFrames();
  Print("firmware: watchdog expired: a tick did not end in time, ");
  exo::target::PrintInt(static_cast<std::int64_t>(since_kick / 25U));
  Print(" us after the last kick (timeout ");
  exo::target::PrintInt(exo::boards::g_watchdog_timeout_us);
  Print(" us)\n");
  Print(unsent == 0 ? "firmware: stop frames sent; reset\n"
                    : "firmware: stop frames NOT all sent; reset\n");
  constexpr std::uint32_t kSysResetRequest = 0x05FA0004U;  // VECTKEY and SYSRESETREQ
  asm volatile("dsb" ::: "memory");
  exo::boards::Reg(exo::boards::kAircr) = kSysResetRequest;
  asm volatile("dsb" ::: "memory");
  for (;;) {
    // The reset takes effect; else the watchdog's second expiry resets the core.
  }
}

// Both handlers leave the stack they were entered on at once: it may be the overflowed one.
extern "C" __attribute__((naked)) void HardFault_Handler() {
  asm volatile(
      "mrs r0, msp\n"
      "ldr r1, =__fault_stack_top\n"
      "msr msp, r1\n"
      "b ExoFaultStop\n");
}

extern "C" __attribute__((naked)) void NMI_Handler() {
  asm volatile(
      "ldr r1, =__fault_stack_top\n"
      "msr msp, r1\n"
      "b ExoWatchdogStop\n");
}
