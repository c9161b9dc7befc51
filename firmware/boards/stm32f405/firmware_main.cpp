// SPDX-License-Identifier: MIT
// The STM32F405 firmware image: the composition root (stm32_firmware.hpp) with its interrupt
// handlers. Boot: the clock tree (stm32_clock.hpp), whose failure keeps the image in its safe
// state; the stack guard; the latched reset cause. The semihosting command line picks the run,
// as on the MPS2 image (firmware/boards/mps2/firmware_main.cpp):
//   (none)       the self-test: no actuator answers (QEMU's -serial null), so within the
//                supervisor's wait the image must reach the safe state (devices-timeout).
//   fil TICKS    firmware in the loop (scripts/fil --board stm32f405): lockstep against exo-plant
//                over SLCAN on USART1/USART2, then the tick's cost and the stack's high water.
//   inject stack|fault  a few ticks, then a stack overflow or an undefined instruction
//                (injected_faults.hpp; tests/target/backstop-case). The hang case is the
//                IWDG's, which QEMU does not model.
//   run          real time at the 1 kHz period, forever (a board without a debugger attached
//                must be built with the semihosting calls left out: see docs/boards/stm32f405.md).
#include <cstdint>

#include "exo/boards/firmware_runs.hpp"
#include "exo/boards/injected_faults.hpp"
#include "exo/boards/stm32_clock.hpp"
#include "exo/boards/stm32_firmware.hpp"
#include "exo/target/cycle_counter.hpp"
#include "exo/target/semihost.hpp"

namespace {

exo::boards::Stm32f405Firmware g_firmware;

// No control: the stop frames (as far as the buses let them out) and the reason, then halt.
int SafeState(const char* why) {
  const int unsent = exo::boards::SendStopFrames();
  exo::target::Print("firmware: safe state: ");
  exo::target::Print(why);
  exo::target::Print(unsent == 0 ? "; stop frames sent" : "; stop frames NOT all sent");
  exo::target::Print(", control stays off\n");
  return 6;
}

}  // namespace

#if EXO_STM32F405_BXCAN
extern "C" void Irq19_Handler() {
  g_firmware.OnIrq(0, 0);
}  // CAN1 TX
extern "C" void Irq20_Handler() {
  g_firmware.OnIrq(0, 1);
}  // CAN1 RX0
extern "C" void Irq21_Handler() {
  g_firmware.OnIrq(0, 2);
}  // CAN1 RX1
extern "C" void Irq22_Handler() {
  g_firmware.OnIrq(0, 3);
}  // CAN1 SCE
extern "C" void Irq63_Handler() {
  g_firmware.OnIrq(1, 0);
}  // CAN2 TX
extern "C" void Irq64_Handler() {
  g_firmware.OnIrq(1, 1);
}  // CAN2 RX0
extern "C" void Irq65_Handler() {
  g_firmware.OnIrq(1, 2);
}  // CAN2 RX1
extern "C" void Irq66_Handler() {
  g_firmware.OnIrq(1, 3);
}  // CAN2 SCE
#else
extern "C" void Irq37_Handler() {
  g_firmware.OnIrq(0, 0);
}  // USART1
extern "C" void Irq38_Handler() {
  g_firmware.OnIrq(1, 0);
}  // USART2
#endif

int main() {
  exo::boards::Mmio mmio;
  const exo::boards::ClockResult clock = exo::boards::StartClockTree(mmio);
  exo::target::CycleCounter::Start();
  exo::target::Print("firmware: stm32f405, clock: ");
  exo::target::Print(exo::boards::ClockResultName(clock));
  exo::target::Print(", buses: ");
  exo::target::Print(exo::boards::Stm32Links::kName);
  exo::target::Print("\n");
  exo::boards::LatchWatchdogReset();
  const exo::boards::ResetCause cause = exo::boards::LatchedResetCause();
  exo::target::Print("firmware: reset cause ");
  exo::target::Print(exo::boards::ResetCauseName(cause));
  exo::target::Print("\n");
  if (!exo::boards::EnableStackGuard()) {
    exo::target::Print("firmware: no MPU for the stack guard\n");
    return 1;
  }
  exo::boards::ConfigurePins();
  if (clock != exo::boards::ClockResult::kPll && clock != exo::boards::ClockResult::kNoRcc) {
    return SafeState(exo::boards::ClockResultName(clock));
  }
  if (cause != exo::boards::ResetCause::kPowerOn) return SafeState("a backstop reset the part");
  using exo::boards::StartsWith;
  static char line[256];
  const char* command =
      exo::target::CommandLine(line, sizeof line) > 0 ? exo::boards::Arguments(line) : "";
  const bool fil = StartsWith(command, "fil ");
  const exo::Status configured =
      g_firmware.Configure(fil ? exo::boards::LockstepConfig() : exo::boards::RealTimeConfig());
  if (configured != exo::Status::kOk) {
    return SafeState(configured == exo::Status::kTimeout ? "a CAN cell never left init mode"
                                                         : "configuration refused");
  }
  if (command[0] == '\0') return exo::boards::EndSelfTest(exo::boards::RunSelfTest(g_firmware));
  if (fil) {
    // Instructions per SysTick count under -icount shift=0 (6: 1 ns an instruction, 168 MHz).
    const double instructions_per_tick = exo::target::CycleCounter::Calibrate(100000);
    const std::uint32_t ticks = exo::boards::ParseCount(command + 4);
    if (ticks == 0) {
      exo::target::Print("fil: expected 'fil TICKS'\n");
      return 2;
    }
    return exo::boards::RunFirmwareInTheLoop(g_firmware, ticks, instructions_per_tick,
                                             " per tick\n");
  }
  if (StartsWith(command, "run")) exo::boards::RunRealTime(g_firmware);
  if (StartsWith(command, "inject stack") || StartsWith(command, "inject fault")) {
    const bool stack = StartsWith(command, "inject stack");
    exo::boards::RunRealTimeTicks(g_firmware, 5);
    exo::target::Print(stack ? "inject: stack after 5 ticks\n" : "inject: fault after 5 ticks\n");
    return stack ? exo::boards::OverflowTheStack() : exo::boards::ExecuteUndefinedInstruction();
  }
  exo::target::Print(
      "firmware: unknown command line (expected none, 'fil TICKS', 'run' or 'inject "
      "stack|fault')\n");
  return 2;
}
