// SPDX-License-Identifier: MIT
// The runs of a Cortex-M firmware image that its semihosting command line picks (each board's
// firmware_main.cpp: which run, and what the board does around it), on the board's composition
// root `Firmware`, whose loop is configured and not started. `Firmware` gives: loop(), clock(),
// Tick() (the watchdog kicked first), TickAndWait(period_start_us), serial_interrupts() (since
// reset), malformed_lines(bus), and Firmware::Core::slept_ticks() (SysTick counts spent waiting
// for the bus since reset).
#pragma once

#include <cstdint>

#include "exo/app/control_loop.hpp"
#include "exo/target/cycle_counter.hpp"
#include "exo/target/semihost.hpp"
#include "exo/target/stack_watermark.hpp"

#ifndef EXO_CORE_NAME
#error "EXO_CORE_NAME comes from the board's runtime target (exo_cortex_m)"
#endif

namespace exo::boards {
// Internal linkage, as when each board's firmware_main.cpp had its own: the compiler inlines the
// runs (each called once) and spends its inlining budget in the image as it did.
namespace {

// `prefix`: "fil" or "firmware", the run's name in the log.
inline void PrintReport(const char* prefix, const app::TickReport& report) {
  target::Print(prefix);
  target::Print(": tick ");
  target::PrintInt(report.tick);
  target::Print(" state ");
  target::Print(app::SupervisorStateName(report.state));
  target::Print(" cause ");
  target::Print(app::FaultCauseName(report.cause));
  target::Print(" joint ");
  target::PrintInt(report.fault_joint + 1);
  target::Print(" safe-stop ");
  target::PrintInt(report.safe_stop_sent ? 1 : 0);
  target::Print(" hold ");
  target::PrintInt(report.damped_hold ? 1 : 0);
  target::Print("\n");
}

inline void PrintFilBench(const char* what, std::uint64_t value, const char* unit) {
  target::Print("bench: fil ");
  target::Print(what);
  target::Print(" " EXO_CORE_NAME " = ");
  target::PrintInt(static_cast<std::int64_t>(value));
  target::Print(unit);
}

// The self-test's ticks: no actuator answers, so within the supervisor's wait the loop must reach
// the safe state (devices-timeout) and send the safe stop, every tick keeping its period (each
// wait for a reply ends at its deadline). Prints the last report and the time taken; the caller
// may add its counters before EndSelfTest.
template <class Firmware>
bool RunSelfTest(Firmware& firmware) {
  auto& loop = firmware.loop();
  loop.Start();
  const int allowed_ticks = loop.config().device.limits.wait_devices_ticks + 1;
  app::TickReport report;
  int tick = 0;
  const std::uint64_t start_us = firmware.clock().NowMicros();
  for (; tick < allowed_ticks + 10 && report.state != app::SupervisorState::kFault; ++tick) {
    report = firmware.TickAndWait(firmware.clock().NowMicros());
  }
  // A wait that slept to the next unrelated interrupt would take a SysTick wrap (0.1-0.67 s).
  const std::uint64_t elapsed_us = firmware.clock().NowMicros() - start_us;
  const std::uint64_t allowed_us =
      static_cast<std::uint64_t>(tick) * loop.config().period_us * 3U / 2U;
  PrintReport("firmware", report);
  target::Print("firmware: ");
  target::PrintInt(tick);
  target::Print(" ticks in ");
  target::PrintInt(static_cast<std::int64_t>(elapsed_us));
  target::Print(" us\n");
  return report.state == app::SupervisorState::kFault &&
         report.cause == app::FaultCause::kDevicesTimeout && report.safe_stop_sent &&
         tick <= allowed_ticks && elapsed_us <= allowed_us;
}

// The self-test's verdict and exit status (0 only if the safe state was reached).
inline int EndSelfTest(bool safe) {
  target::Print(safe ? "firmware: safe state reached\n" : "firmware: safe state NOT reached\n");
  return safe ? 0 : 1;
}

// Firmware in the loop (scripts/fil): lockstep against exo-plant for `ticks` ticks, then the stop.
// Prints a tick report every 1 000 ticks and at each change of state, then the control ticks'
// cost in emulated instructions (`instructions_per_count`: the calibrated instructions per SysTick
// count; work only, the wait for the bus left out), their serial interrupts (`interrupts_unit`
// ends that line) and the stack's high-water mark.
template <class Firmware>
int RunFirmwareInTheLoop(Firmware& firmware, std::uint32_t ticks, double instructions_per_count,
                         const char* interrupts_unit) {
  using Core = typename Firmware::Core;
  auto& loop = firmware.loop();
  loop.Start();
  app::TickReport report;
  app::SupervisorState last_state = app::SupervisorState::kBoot;
  std::uint64_t worst = 0, worst_tick = 0, sum = 0, interrupts = 0, counted = 0;
  for (std::uint32_t k = 0; k < ticks; ++k) {
    const std::uint64_t t0 = target::CycleCounter::Ticks();
    const std::uint64_t slept0 = Core::slept_ticks();
    const std::uint32_t interrupts0 = firmware.serial_interrupts();
    report = firmware.Tick();
    const std::uint64_t work =
        (target::CycleCounter::Ticks() - t0) - (Core::slept_ticks() - slept0);
    // The control ticks: start-up waits on each actuator in turn and is not a period's work.
    if (report.state == app::SupervisorState::kRun) {
      sum += work;
      interrupts += firmware.serial_interrupts() - interrupts0;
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
  const auto instructions = [instructions_per_count](std::uint64_t counts) {
    return static_cast<std::uint64_t>(static_cast<double>(counts) * instructions_per_count + 0.5);
  };
  PrintFilBench("tick", instructions(worst), " instructions (worst)\n");
  PrintFilBench("tick mean", counted > 0 ? instructions(sum / counted) : 0, " instructions\n");
  PrintFilBench("uart interrupts mean", counted > 0 ? (interrupts + counted / 2) / counted : 0,
                interrupts_unit);
  target::Print("fil: worst tick ");
  target::PrintInt(static_cast<std::int64_t>(worst_tick));
  target::Print(" of ");
  target::PrintInt(static_cast<std::int64_t>(counted));
  target::Print(" control ticks; malformed lines ");
  target::PrintInt(firmware.malformed_lines(0));
  target::Print(" / ");
  target::PrintInt(firmware.malformed_lines(1));
  target::Print("\n");
  PrintFilBench("stack", target::StackHighWaterBytes(), " bytes\n");
  target::Print("fil: stack reserved ");
  target::PrintInt(target::StackSizeBytes());
  target::Print(" bytes\n");
  return 0;
}

// `ticks` real-time periods (the injections' lead-in).
template <class Firmware>
void RunRealTimeTicks(Firmware& firmware, int ticks) {
  firmware.loop().Start();
  std::uint64_t period_start_us = firmware.clock().NowMicros();
  for (int k = 0; k < ticks; ++k) {
    (void)firmware.TickAndWait(period_start_us);
    period_start_us += firmware.loop().config().period_us;
  }
}

// Real time at the loop's period, forever (a board without a host).
template <class Firmware>
[[noreturn]] void RunRealTime(Firmware& firmware) {
  firmware.loop().Start();
  std::uint64_t period_start_us = firmware.clock().NowMicros();
  for (;;) {
    (void)firmware.TickAndWait(period_start_us);
    period_start_us += firmware.loop().config().period_us;
  }
}

// The decimal number at `text`, or 0.
inline std::uint32_t ParseCount(const char* text) {
  std::uint32_t value = 0;
  for (int i = 0; i < 10 && text[i] >= '0' && text[i] <= '9'; ++i) {
    value = value * 10U + static_cast<std::uint32_t>(text[i] - '0');
  }
  return value;
}

inline bool StartsWith(const char* text, const char* prefix) {
  int i = 0;
  for (; prefix[i] != '\0'; ++i) {
    if (text[i] != prefix[i]) return false;
  }
  return true;
}

// The command line (at most 256 characters) after its first word (argv[0]).
inline const char* Arguments(const char* line) {
  int i = 0;
  for (; i < 255 && line[i] != '\0' && line[i] != ' '; ++i) {
  }
  for (; i < 255 && line[i] == ' '; ++i) {
  }
  return line + i;
}

}  // namespace
}  // namespace exo::boards
