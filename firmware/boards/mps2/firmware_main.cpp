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
#include "exo/boards/mps2_firmware.hpp"
#include "exo/target/cycle_counter.hpp"
#include "exo/target/semihost.hpp"
#include "exo/target/stack_watermark.hpp"

namespace {

exo::boards::Mps2Firmware g_firmware;

// Instructions per SysTick count under -icount shift=0 (measured at boot).
double g_instructions_per_tick = 40.0;

// `prefix`: "fil" or "firmware", the run's name in the log.
void PrintReport(const char* prefix, const exo::app::TickReport& report) {
  exo::target::Print(prefix);
  exo::target::Print(": tick ");
  exo::target::PrintInt(report.tick);
  exo::target::Print(" state ");
  exo::target::Print(exo::app::SupervisorStateName(report.state));
  exo::target::Print(" cause ");
  exo::target::Print(exo::app::FaultCauseName(report.cause));
  exo::target::Print(" joint ");
  exo::target::PrintInt(report.fault_joint + 1);
  exo::target::Print(" safe-stop ");
  exo::target::PrintInt(report.safe_stop_sent ? 1 : 0);
  exo::target::Print(" hold ");
  exo::target::PrintInt(report.damped_hold ? 1 : 0);
  exo::target::Print("\n");
}

void PrintBench(const char* what, std::uint64_t value, const char* unit) {
  exo::target::Print("bench: fil ");
  exo::target::Print(what);
  exo::target::Print(" " EXO_CORE_NAME " = ");
  exo::target::PrintInt(static_cast<std::int64_t>(value));
  exo::target::Print(unit);
}

int SelfTest() {
  if (g_firmware.Configure(exo::boards::RealTimeConfig()) != exo::Status::kOk) {
    exo::target::Print("firmware: configuration refused\n");
    return 1;
  }
  auto& loop = g_firmware.loop();
  loop.Start();
  const int allowed_ticks = loop.config().device.limits.wait_devices_ticks + 1;
  exo::app::TickReport report;
  int tick = 0;
  const std::uint64_t start_us = g_firmware.clock().NowMicros();
  for (; tick < allowed_ticks + 10 && report.state != exo::app::SupervisorState::kFault; ++tick) {
    report = g_firmware.TickAndWait(g_firmware.clock().NowMicros());
  }
  // Each wait for a reply ends at its deadline (timer 0), so every tick keeps its period; a wait
  // that slept to the next unrelated interrupt would take SysTick's wrap, 0.67 s.
  const std::uint64_t elapsed_us = g_firmware.clock().NowMicros() - start_us;
  const std::uint64_t allowed_us =
      static_cast<std::uint64_t>(tick) * loop.config().period_us * 3U / 2U;
  PrintReport("firmware", report);
  exo::target::Print("firmware: ");
  exo::target::PrintInt(tick);
  exo::target::Print(" ticks in ");
  exo::target::PrintInt(static_cast<std::int64_t>(elapsed_us));
  exo::target::Print(" us\n");
  exo::target::Print("firmware: frames sent ");
  exo::target::PrintInt(g_firmware.bus(0).counters().tx_frames);
  exo::target::Print(" / ");
  exo::target::PrintInt(g_firmware.bus(1).counters().tx_frames);
  exo::target::Print("\n");
  const bool safe = report.state == exo::app::SupervisorState::kFault &&
                    report.cause == exo::app::FaultCause::kDevicesTimeout &&
                    report.safe_stop_sent && tick <= allowed_ticks && elapsed_us <= allowed_us;
  exo::target::Print(safe ? "firmware: safe state reached\n"
                          : "firmware: safe state NOT reached\n");
  return safe ? 0 : 1;
}

int FirmwareInTheLoop(std::uint32_t ticks) {
  if (g_firmware.Configure(exo::boards::LockstepConfig()) != exo::Status::kOk) {
    exo::target::Print("fil: configuration refused\n");
    return 1;
  }
  auto& loop = g_firmware.loop();
  loop.Start();
  exo::app::TickReport report;
  exo::app::SupervisorState last_state = exo::app::SupervisorState::kBoot;
  std::uint64_t worst = 0, worst_tick = 0, sum = 0, interrupts = 0, counted = 0;
  for (std::uint32_t k = 0; k < ticks; ++k) {
    const std::uint64_t t0 = exo::target::CycleCounter::Ticks();
    const std::uint64_t slept0 = exo::boards::CortexMCore::slept_ticks();
    const std::uint32_t interrupts0 = g_firmware.uart_interrupts();
    report = g_firmware.Tick();
    const std::uint64_t work = (exo::target::CycleCounter::Ticks() - t0) -
                               (exo::boards::CortexMCore::slept_ticks() - slept0);
    // The control ticks: start-up waits on each actuator in turn and is not a period's work.
    if (report.state == exo::app::SupervisorState::kRun) {
      sum += work;
      interrupts += g_firmware.uart_interrupts() - interrupts0;
      ++counted;
      if (work > worst) {
        worst = work;
        worst_tick = k;
      }
    }
    if (report.state != last_state || k % 1000U == 0U) {
      PrintReport("fil", report);
      last_state = report.state;
    }
  }
  loop.Stop();
  PrintReport("fil", report);
  const auto instructions = [](std::uint64_t counts) {
    return static_cast<std::uint64_t>(static_cast<double>(counts) * g_instructions_per_tick + 0.5);
  };
  PrintBench("tick", instructions(worst), " instructions (worst)\n");
  PrintBench("tick mean", counted > 0 ? instructions(sum / counted) : 0, " instructions\n");
  PrintBench("uart interrupts mean", counted > 0 ? (interrupts + counted / 2) / counted : 0,
             " per tick (the serial transport interrupts once per byte received)\n");
  exo::target::Print("fil: worst tick ");
  exo::target::PrintInt(static_cast<std::int64_t>(worst_tick));
  exo::target::Print(" of ");
  exo::target::PrintInt(static_cast<std::int64_t>(counted));
  exo::target::Print(" control ticks; malformed lines ");
  exo::target::PrintInt(g_firmware.transport(0).malformed_lines());
  exo::target::Print(" / ");
  exo::target::PrintInt(g_firmware.transport(1).malformed_lines());
  exo::target::Print("\n");
  PrintBench("stack", exo::target::StackHighWaterBytes(), " bytes\n");
  exo::target::Print("fil: stack reserved ");
  exo::target::PrintInt(exo::target::StackSizeBytes());
  exo::target::Print(" bytes\n");
  return 0;
}

[[noreturn]] void RealTime() {
  if (g_firmware.Configure(exo::boards::RealTimeConfig()) != exo::Status::kOk) {
    exo::target::Print("firmware: configuration refused\n");
    exo::target::Exit(1);
  }
  g_firmware.loop().Start();
  std::uint64_t period_start_us = g_firmware.clock().NowMicros();
  for (;;) {
    (void)g_firmware.TickAndWait(period_start_us);
    period_start_us += g_firmware.loop().config().period_us;
  }
}

// After a backstop's reset: the stop frames again, and no control until power is cycled. A board
// without a host (`run`) keeps sending them every 100 ms, the watchdog kicked; under QEMU the run
// ends with status 6.
int SafeStateAfterReset(bool forever) {
  (void)exo::boards::SendStopFrames();
  exo::target::Print("firmware: safe state after reset: stop frames sent, control stays off\n");
  if (!forever) return 6;
  exo::boards::StartWatchdog(1000000);
  exo::boards::SysTickClock clock;
  for (std::uint64_t next_us = clock.NowMicros();; next_us += 100000U) {
    clock.SleepUntil(next_us);
    exo::boards::KickWatchdog();
    (void)exo::boards::SendStopFrames();
  }
}

// The decimal number at `text`, or 0.
std::uint32_t ParseCount(const char* text) {
  std::uint32_t value = 0;
  for (int i = 0; i < 10 && text[i] >= '0' && text[i] <= '9'; ++i) {
    value = value * 10U + static_cast<std::uint32_t>(text[i] - '0');
  }
  return value;
}

bool StartsWith(const char* text, const char* prefix) {
  int i = 0;
  for (; prefix[i] != '\0'; ++i) {
    if (text[i] != prefix[i]) return false;
  }
  return true;
}

// The command line after its first word (argv[0]).
const char* Arguments(const char* line) {
  int i = 0;
  for (; i < 255 && line[i] != '\0' && line[i] != ' '; ++i) {
  }
  for (; i < 255 && line[i] == ' '; ++i) {
  }
  return line + i;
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
  static char line[256];
  const char* command = exo::target::CommandLine(line, sizeof line) > 0 ? Arguments(line) : "";
  if (cause != exo::boards::ResetCause::kPowerOn) {
    return SafeStateAfterReset(StartsWith(command, "run"));
  }
  if (command[0] == '\0') {
    return SelfTest();
  }
  if (StartsWith(command, "fil ")) {
    g_instructions_per_tick = exo::target::CycleCounter::Calibrate(100000);
    const std::uint32_t ticks = ParseCount(command + 4);
    if (ticks == 0) {
      exo::target::Print("fil: expected 'fil TICKS'\n");
      return 2;
    }
    return FirmwareInTheLoop(ticks);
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
