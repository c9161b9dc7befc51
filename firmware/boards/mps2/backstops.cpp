// SPDX-License-Identifier: MIT
// The MPS2 backstops' stop frames, watchdog and handlers (backstops.hpp). The NMI vector defined
// here replaces startup.cpp's weak default in the firmware image only (the HardFault one is
// cortex-m's backstops.cpp).
#include "exo/boards/backstops.hpp"

#include <array>
#include <cstdint>

#include "exo/boards/cmsdk_uart.hpp"
#include "exo/hal/slcan_codec.hpp"
#include "exo/target/cycle_counter.hpp"
#include "exo/target/semihost.hpp"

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

constexpr std::uintptr_t kAircr = 0xE000ED0C;

}  // namespace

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

// The handlers' C++ halves, entered on the fault stack. The fault's: on this board a MemManage
// address in the guard counts as an overflow too.
extern "C" [[noreturn]] void ExoFaultStop(std::uint32_t sp_at_fault) {
  const std::uint32_t cfsr = exo::boards::FaultStatus();
  exo::boards::StopAfterFault(cfsr, exo::boards::FaultAddressInGuard(cfsr) ||
                                        exo::boards::MainStackOverflowed(sp_at_fault, cfsr));
}

extern "C" [[noreturn]] void ExoWatchdogStop() {
  using exo::target::Print;
  // SysTick wraps every 0.67 s and its handler cannot run while the hang masks interrupts;
  // Ticks() counts one pending wrap, enough for a timeout below that.
  const std::uint64_t since_kick =
      exo::target::CycleCounter::Ticks() - exo::boards::g_last_kick_counts;
  // The cause and the stop first, the report last (see StopAfterFault).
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
  *reinterpret_cast<volatile std::uint32_t*>(exo::boards::kAircr) = kSysResetRequest;
  asm volatile("dsb" ::: "memory");
  for (;;) {
    // The reset takes effect; else the watchdog's second expiry resets the core.
  }
}

// As the HardFault handler, it leaves the stack it was entered on at once: it may be the
// overflowed one.
extern "C" __attribute__((naked)) void NMI_Handler() {
  asm volatile(
      "ldr r1, =__fault_stack_top\n"
      "msr msp, r1\n"
      "b ExoWatchdogStop\n");
}
