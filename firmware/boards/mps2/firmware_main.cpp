// SPDX-License-Identifier: MIT
// The MPS2 firmware image: the composition root (mps2_firmware.hpp) with its interrupt handlers,
// as the board ships it. The semihosting command line (its first word is the program's name, as
// argv[0]; QEMU gives the image's path when it has no -semihosting-config arg=) picks the run:
//   (none)         the self-test: the UARTs lead nowhere (QEMU's -serial null), so no actuator
//                  answers; within the supervisor's wait the image must reach the safe state
//                  (devices-timeout) and keep sending the safe stop, every tick keeping its
//                  period (each wait for a reply ends at its deadline). Exit 0 only if it did.
//   fil TICKS      firmware in the loop (scripts/fil): lockstep against exo-plant on the UARTs for
//                  TICKS ticks, then the stop. Prints a tick report every 1 000 ticks and at each
//                  change of state, then the tick's cost in emulated instructions (work only:
//                  the sleep waiting for the bus is left out) and the stack's high-water mark.
//   run            real time at the 1 kHz period, forever (a board without a host).
//   inject WHAT    a few real-time ticks, then an injected fault (fault_injection.hpp): the
//                  backstops' tests (tests/target/backstop-case).
// Every run starts with the stack guard on and reports its reset cause; after a backstop's reset
// (watchdog, fault) the image does not run its command but stays in the safe state.
#include <cstdint>

#include "exo/boards/fault_injection.hpp"
#include "exo/boards/firmware_runs.hpp"
#include "exo/boards/mps2_firmware.hpp"
#include "exo/target/cycle_counter.hpp"
#include "exo/target/semihost.hpp"

namespace {

exo::boards::Mps2Firmware g_firmware;

int SelfTest() {
  if (g_firmware.Configure(exo::boards::RealTimeConfig()) != exo::Status::kOk) {
    exo::target::Print("firmware: configuration refused\n");
    return 1;
  }
  // Each wait for a reply ends at its deadline (timer 0), so every tick keeps its period.
  const bool safe = exo::boards::RunSelfTest(g_firmware);
  exo::target::Print("firmware: frames sent ");
  exo::target::PrintInt(g_firmware.bus(0).counters().tx_frames);
  exo::target::Print(" / ");
  exo::target::PrintInt(g_firmware.bus(1).counters().tx_frames);
  exo::target::Print("\n");
  return exo::boards::EndSelfTest(safe);
}

int FirmwareInTheLoop(std::uint32_t ticks, double instructions_per_tick) {
  if (g_firmware.Configure(exo::boards::LockstepConfig()) != exo::Status::kOk) {
    exo::target::Print("fil: configuration refused\n");
    return 1;
  }
  return exo::boards::RunFirmwareInTheLoop(
      g_firmware, ticks, instructions_per_tick,
      " per tick (the serial transport interrupts once per byte received)\n");
}

[[noreturn]] void RealTime() {
  if (g_firmware.Configure(exo::boards::RealTimeConfig()) != exo::Status::kOk) {
    exo::target::Print("firmware: configuration refused\n");
    exo::target::Exit(1);
  }
  exo::boards::RunRealTime(g_firmware);
}

// After a backstop's reset: the stop frames again, and no control until power is cycled. A board
// without a host (`run`) keeps sending them every 100 ms, the watchdog kicked; under QEMU the run
// ends with status 6.
int SafeStateAfterReset(bool forever) {
  (void)exo::boards::SendStopFrames();
  exo::target::Print("firmware: safe state after reset: stop frames sent, control stays off\n");
  if (!forever) return 6;
  exo::boards::StartWatchdog(1000000);
  exo::boards::Mps2Clock clock;
  for (std::uint64_t next_us = clock.NowMicros();; next_us += 100000U) {
    clock.SleepUntil(next_us);
    exo::boards::KickWatchdog();
    (void)exo::boards::SendStopFrames();
  }
}

}  // namespace

extern "C" void Irq0_Handler() {  // UART0 receive
  g_firmware.OnUartReceive(0);
}
extern "C" void Irq1_Handler() {  // UART0 transmit
  g_firmware.OnUartTransmit(0);
}
extern "C" void Irq2_Handler() {  // UART1 receive
  g_firmware.OnUartReceive(1);
}
extern "C" void Irq3_Handler() {  // UART1 transmit
  g_firmware.OnUartTransmit(1);
}
extern "C" void Irq8_Handler() {  // timer 0: a bus wait's deadline
  exo::boards::CortexMCore::OnTimerIrq();
}

int main() {
  exo::target::CycleCounter::Start();
  const exo::boards::ResetCause cause = exo::boards::LatchedResetCause();
  exo::target::Print("firmware: boot, reset cause ");
  exo::target::Print(exo::boards::ResetCauseName(cause));
  exo::target::Print("\n");
  if (!exo::boards::EnableStackGuard()) {
    exo::target::Print("firmware: no MPU for the stack guard\n");
    return 1;
  }
  using exo::boards::StartsWith;
  static char line[256];
  const char* command =
      exo::target::CommandLine(line, sizeof line) > 0 ? exo::boards::Arguments(line) : "";
  if (cause != exo::boards::ResetCause::kPowerOn) {
    return SafeStateAfterReset(StartsWith(command, "run"));
  }
  if (command[0] == '\0') {
    return SelfTest();
  }
  if (StartsWith(command, "fil ")) {
    // Instructions per SysTick count under -icount shift=0.
    const double instructions_per_tick = exo::target::CycleCounter::Calibrate(100000);
    const std::uint32_t ticks = exo::boards::ParseCount(command + 4);
    if (ticks == 0) {
      exo::target::Print("fil: expected 'fil TICKS'\n");
      return 2;
    }
    return FirmwareInTheLoop(ticks, instructions_per_tick);
  }
  if (StartsWith(command, "run")) {
    RealTime();
  }
  if (StartsWith(command, "inject ")) {
    return exo::boards::RunInjection(g_firmware, command + 7);
  }
  exo::target::Print(
      "firmware: unknown command line (expected none, 'fil TICKS', 'run' or 'inject WHAT')\n");
  return 2;
}
