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
//                (fault_injection.cpp; tests/target/backstop-case).
//   run          real time at the 1 kHz period, forever (a board without a debugger attached
//                must be built with the semihosting calls left out: see docs/boards/stm32f405.md).
#include <cstdint>

#include "exo/boards/stm32_clock.hpp"
#include "exo/boards/stm32_firmware.hpp"
#include "exo/target/cycle_counter.hpp"
#include "exo/target/semihost.hpp"
#include "exo/target/stack_watermark.hpp"

namespace exo::boards {
int RunInjection(Stm32f405Firmware& firmware, bool stack);
}  // namespace exo::boards

namespace {

exo::boards::Stm32f405Firmware g_firmware;

double g_instructions_per_tick = 6.0;  // under -icount shift=0: 1 ns an instruction, 168 MHz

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
  auto& loop = g_firmware.loop();
  loop.Start();
  const int allowed_ticks = loop.config().device.limits.wait_devices_ticks + 1;
  exo::app::TickReport report;
  int tick = 0;
  const std::uint64_t start_us = g_firmware.clock().NowMicros();
  for (; tick < allowed_ticks + 10 && report.state != exo::app::SupervisorState::kFault; ++tick) {
    report = g_firmware.TickAndWait(g_firmware.clock().NowMicros());
  }
  const std::uint64_t elapsed_us = g_firmware.clock().NowMicros() - start_us;
  const std::uint64_t allowed_us =
      static_cast<std::uint64_t>(tick) * loop.config().period_us * 3U / 2U;
  PrintReport("firmware", report);
  exo::target::Print("firmware: ");
  exo::target::PrintInt(tick);
  exo::target::Print(" ticks in ");
  exo::target::PrintInt(static_cast<std::int64_t>(elapsed_us));
  exo::target::Print(" us\n");
  const bool safe = report.state == exo::app::SupervisorState::kFault &&
                    report.cause == exo::app::FaultCause::kDevicesTimeout &&
                    report.safe_stop_sent && tick <= allowed_ticks && elapsed_us <= allowed_us;
  exo::target::Print(safe ? "firmware: safe state reached\n"
                          : "firmware: safe state NOT reached\n");
  return safe ? 0 : 1;
}

int FirmwareInTheLoop(std::uint32_t ticks) {
  auto& loop = g_firmware.loop();
  loop.Start();
  exo::app::TickReport report;
  exo::app::SupervisorState last_state = exo::app::SupervisorState::kBoot;
  std::uint64_t worst = 0, worst_tick = 0, sum = 0, interrupts = 0, counted = 0;
  for (std::uint32_t k = 0; k < ticks; ++k) {
    const std::uint64_t t0 = exo::target::CycleCounter::Ticks();
    const std::uint64_t slept0 = exo::boards::Stm32Core::slept_ticks();
    const std::uint32_t interrupts0 = g_firmware.links().interrupts();
    report = g_firmware.Tick();
    const std::uint64_t work = (exo::target::CycleCounter::Ticks() - t0) -
                               (exo::boards::Stm32Core::slept_ticks() - slept0);
    if (report.state == exo::app::SupervisorState::kRun) {
      sum += work;
      interrupts += g_firmware.links().interrupts() - interrupts0;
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
             " per tick\n");
  exo::target::Print("fil: worst tick ");
  exo::target::PrintInt(static_cast<std::int64_t>(worst_tick));
  exo::target::Print(" of ");
  exo::target::PrintInt(static_cast<std::int64_t>(counted));
  exo::target::Print(" control ticks; malformed lines ");
  exo::target::PrintInt(g_firmware.links().malformed(0));
  exo::target::Print(" / ");
  exo::target::PrintInt(g_firmware.links().malformed(1));
  exo::target::Print("\n");
  PrintBench("stack", exo::target::StackHighWaterBytes(), " bytes\n");
  exo::target::Print("fil: stack reserved ");
  exo::target::PrintInt(exo::target::StackSizeBytes());
  exo::target::Print(" bytes\n");
  return 0;
}

[[noreturn]] void RealTime() {
  g_firmware.loop().Start();
  std::uint64_t period_start_us = g_firmware.clock().NowMicros();
  for (;;) {
    (void)g_firmware.TickAndWait(period_start_us);
    period_start_us += g_firmware.loop().config().period_us;
  }
}

// No control: the stop frames (as far as the buses let them out) and the reason, then halt.
int SafeState(const char* why) {
  const int unsent = exo::boards::SendStopFrames();
  exo::target::Print("firmware: safe state: ");
  exo::target::Print(why);
  exo::target::Print(unsent == 0 ? "; stop frames sent" : "; stop frames NOT all sent");
  exo::target::Print(", control stays off\n");
  return 6;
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
  static char line[256];
  const char* command = exo::target::CommandLine(line, sizeof line) > 0 ? Arguments(line) : "";
  const bool fil = StartsWith(command, "fil ");
  const exo::Status configured =
      g_firmware.Configure(fil ? exo::boards::LockstepConfig() : exo::boards::RealTimeConfig());
  if (configured != exo::Status::kOk) {
    return SafeState(configured == exo::Status::kTimeout ? "a CAN cell never left init mode"
                                                         : "configuration refused");
  }
  if (command[0] == '\0') return SelfTest();
  if (fil) {
    g_instructions_per_tick = exo::target::CycleCounter::Calibrate(100000);
    const std::uint32_t ticks = ParseCount(command + 4);
    if (ticks == 0) {
      exo::target::Print("fil: expected 'fil TICKS'\n");
      return 2;
    }
    return FirmwareInTheLoop(ticks);
  }
  if (StartsWith(command, "run")) RealTime();
  if (StartsWith(command, "inject stack") || StartsWith(command, "inject fault")) {
    return exo::boards::RunInjection(g_firmware, StartsWith(command, "inject stack"));
  }
  exo::target::Print(
      "firmware: unknown command line (expected none, 'fil TICKS', 'run' or 'inject "
      "stack|fault')\n");
  return 2;
}
