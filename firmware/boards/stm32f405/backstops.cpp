// SPDX-License-Identifier: MIT
// The STM32F405 backstops (stm32_backstops.hpp).
#include <array>
#include <cstdint>

#include "exo/boards/stm32_backstops.hpp"
#include "exo/boards/stm32_clock.hpp"
#include "exo/boards/stm32_transport.hpp"

namespace exo::boards {
namespace {

std::array<std::array<hal::CanFrame, 2 * drivers::kJoints>, drivers::kMaxBuses> g_stop{};
std::array<int, drivers::kMaxBuses> g_stop_count{};
bool g_stop_armed = false;

volatile std::uint32_t& Reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
constexpr std::uintptr_t kIwdgKr = 0x40003000, kIwdgPr = 0x40003004, kIwdgRlr = 0x40003008;

}  // namespace

void LatchWatchdogReset() {
  if ((Reg(rcc::kCsr) & rcc::kIwdgRstf) != 0U) RecordResetCause(ResetCause::kWatchdog);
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
  const std::uint32_t cfsr = exo::boards::FaultStatus();
  exo::boards::StopAfterFault(cfsr, exo::boards::MainStackOverflowed(sp_at_fault, cfsr));
}
