// SPDX-License-Identifier: MIT
// Emulated instruction counts from SysTick. Under `qemu-system-arm -icount shift=0` virtual time
// advances 1 ns per instruction and SysTick runs from the CPU clock (25 MHz on the MPS2 boards,
// so one tick is 40 instructions; 168 MHz on the STM32F405, 6). Calibrate() measures that ratio
// with a loop of known length instead of trusting it.
#pragma once

#include <cstdint>

namespace exo::target {

class CycleCounter {
 public:
  // Starts SysTick free-running from the processor clock with its wrap interrupt enabled.
  static void Start();
  // SysTick ticks since Start() (64-bit, wraps counted in the interrupt).
  static std::uint64_t Ticks();
  // Runs `iterations` of a loop of exactly kInstructionsPerLoop instructions and returns
  // emulated instructions per SysTick tick (40 on the MPS2 boards with -icount shift=0).
  static double Calibrate(std::uint32_t iterations = 1000000);
  static constexpr int kInstructionsPerLoop = 4;
};

// Emulated instructions of one call of `body`, averaged over `repeats` calls (loop overhead
// included: a few instructions per call).
template <typename Body>
double InstructionsPer(Body&& body, std::uint32_t repeats, double instructions_per_tick) {
  const std::uint64_t t0 = CycleCounter::Ticks();
  for (std::uint32_t i = 0; i < repeats; ++i) {
    body();
  }
  const std::uint64_t t1 = CycleCounter::Ticks();
  return static_cast<double>(t1 - t0) * instructions_per_tick / static_cast<double>(repeats);
}

}  // namespace exo::target
