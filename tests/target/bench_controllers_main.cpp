// SPDX-License-Identifier: MIT
// One full control step of each controller (model + fractional operators + FIS + adaptation) on
// this core, in emulated instructions. The board's scalar: float on Cortex-M4F, double on M7,
// Q11.20 fixed point on the FPU-less M3 (which also reports AFITSMC in software float beside it).
#include "exo/boards/board_scalar.hpp"
#include "exo/control/controller.hpp"
#include "exo/model/exo_model.hpp"
#include "exo/target/bench.hpp"
#include "step_bench.hpp"

namespace {

using Scalar = exo::boards::BoardScalar;

// Static: 12-24 KiB of controller state does not belong on the stack.
exo::control::Controller<Scalar, 5> g_controller;

}  // namespace

exo::control::Controller<Scalar, 5, 10> g_controller_m10;
#if EXO_BOARD_SCALAR_FIXED
exo::control::Controller<float, 5> g_soft_float;
#endif

int main() {
  const double per_tick = exo::target::StartInstructionCounting();
  const auto chain = exo::model::MakeExoChain<double>().Cast<Scalar>();
  // The embedded configuration: M = 10 sections and the gains updated at 250 Hz.
  exo::control::ControllerParams<Scalar, 5> embedded;
  embedded.sliding.sections = 10;
  embedded.sliding.gain_update_divider = 4;
  if (g_controller_m10.Configure(exo::control::ControllerKind::kAfitsmc, chain, embedded) !=
      exo::Status::kOk) {
    return 1;
  }
  exo::target::PrintBench("afitsmc step (M=10, gains at 250 Hz)",
                          exo::target::MeasureStep<Scalar>(g_controller_m10, per_tick),
                          "instructions");
  for (const auto kind : exo::control::kAllControllers) {
    if (g_controller.Configure(kind, chain, exo::control::ControllerParams<Scalar, 5>{}) !=
        exo::Status::kOk) {
      exo::target::Print("bench: configuration refused\n");
      return 1;
    }
    const double cost = exo::target::MeasureStep<Scalar>(g_controller, per_tick);
    char what[48] = {};
    const char* name = exo::control::ControllerName(kind);
    int n = 0;
    while (name[n] != '\0' && n < 30) {
      what[n] = name[n];
      ++n;
    }
    const char suffix[] = " step";
    for (int i = 0; suffix[i] != '\0'; ++i) {
      what[n++] = suffix[i];
    }
    exo::target::PrintBench(what, cost, "instructions");
  }
#if EXO_BOARD_SCALAR_FIXED
  if (g_soft_float.Configure(exo::control::ControllerKind::kAfitsmc,
                             exo::model::MakeExoChain<double>().Cast<float>(),
                             {}) != exo::Status::kOk) {
    return 1;
  }
  exo::target::PrintBench("afitsmc step (software float)",
                          exo::target::MeasureStep<float>(g_soft_float, per_tick), "instructions");
#endif
  return 0;
}
