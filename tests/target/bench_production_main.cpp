// SPDX-License-Identifier: MIT
// The step of the controller the board's image runs (mps2_firmware.hpp): AFITSMC alone, with the
// paper's type reducer alone, in the paper's configuration (21 sections, gains every tick), in an
// image of its own. bench_controllers compiles every controller and reducer into one image, where
// each one's code shares the inlining and the registers with the others; here the step is
// compiled as the firmware compiles it.
#include "exo/boards/board_scalar.hpp"
#include "exo/control/controller.hpp"
#include "exo/model/exo_model.hpp"
#include "exo/target/bench.hpp"
#include "step_bench.hpp"

namespace {

using Scalar = exo::boards::BoardScalar;

exo::control::Controller<Scalar, 5, 21, exo::control::kFirmwareReducers,
                         exo::control::ControllerBit(exo::control::ControllerKind::kAfitsmc)>
    g_production;

}  // namespace

int main() {
  const double per_tick = exo::target::StartInstructionCounting();
  const auto chain = exo::model::MakeExoChain<double>().Cast<Scalar>();
  if (g_production.Configure(exo::control::ControllerKind::kAfitsmc, chain,
                             exo::control::ControllerParams<Scalar, 5>{}) != exo::Status::kOk) {
    exo::target::Print("bench: configuration refused\n");
    return 1;
  }
  exo::target::PrintBench("afitsmc step (production image)",
                          exo::target::MeasureStep<Scalar>(g_production, per_tick), "instructions");
  return 0;
}
