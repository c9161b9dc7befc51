// SPDX-License-Identifier: MIT
// Kernel smoke test on the target: runs under QEMU, exit status = number of failed checks.
#include "exo/target/cycle_counter.hpp"
#include "smoke_kernel.hpp"
#include "target_check.hpp"

#ifndef EXO_SMOKE_SCALAR
#error "EXO_SMOKE_SCALAR must name the scalar type of this board"
#endif
#define EXO_STRINGIFY_IMPL(x) #x
#define EXO_STRINGIFY(x) EXO_STRINGIFY_IMPL(x)

int main() {
  using Scalar = EXO_SMOKE_SCALAR;
  constexpr bool kSingle = sizeof(Scalar) == 4;
  exo::target::Print("smoke: scalar " EXO_STRINGIFY(EXO_SMOKE_SCALAR) "\n");

  const Scalar solve_error = exo::test::SmokeSolveError<Scalar>();
  exo::target::Print("smoke: 5x5 solve max error = ");
  exo::target::PrintDouble(static_cast<double>(solve_error), 4);
  exo::target::Print("\n");
  EXO_CHECK_NEAR(solve_error, 0.0, kSingle ? 2e-6 : 1e-14);

  const Scalar filter_error = exo::test::SmokeFilterError<Scalar>(Scalar(0.99), 1000);
  exo::target::Print("smoke: first-order filter max error = ");
  exo::target::PrintDouble(static_cast<double>(filter_error), 4);
  exo::target::Print("\n");
  EXO_CHECK_NEAR(filter_error, 0.0, kSingle ? 1e-5 : 1e-13);

  exo::target::CycleCounter::Start();
  const double per_tick = exo::target::CycleCounter::Calibrate();
  exo::target::Print("smoke: emulated instructions per SysTick tick = ");
  exo::target::PrintDouble(per_tick, 6);
  exo::target::Print("\n");
  // One instruction per nanosecond (-icount shift=0) and SysTick on the core clock: 25 MHz on the
  // MPS2 boards (40 a tick), 168 MHz on netduinoplus2 (5.95).
#ifndef EXO_SYSTICK_MHZ
#define EXO_SYSTICK_MHZ 25
#endif
  EXO_CHECK_NEAR(per_tick, 1000.0 / EXO_SYSTICK_MHZ, 12.5 / EXO_SYSTICK_MHZ);

  return exo::test::Finish("smoke");
}
