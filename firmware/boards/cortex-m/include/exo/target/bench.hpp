// SPDX-License-Identifier: MIT
// Benchmark output of target images, in the project's one format:
//   bench: <what> <core> = <value> <unit>
// Costs are emulated instructions (QEMU -icount shift=0), calibrated in the same run.
#pragma once

#include "exo/target/cycle_counter.hpp"
#include "exo/target/semihost.hpp"

#ifndef EXO_CORE_NAME
#error "EXO_CORE_NAME (cm4f, cm7, cm3) comes from the board's runtime target"
#endif

namespace exo::target {

inline void PrintBench(const char* what, double value, const char* unit) {
  Print("bench: ");
  Print(what);
  Print(" " EXO_CORE_NAME " = ");
  PrintFixed(value, 1);
  Print(" ");
  Print(unit);
  Print("\n");
}

// Starts the counter and returns emulated instructions per SysTick tick, printed as a figure.
inline double StartInstructionCounting() {
  CycleCounter::Start();
  const double per_tick = CycleCounter::Calibrate();
  PrintBench("instructions per systick tick", per_tick, "instructions");
  return per_tick;
}

}  // namespace exo::target
