// SPDX-License-Identifier: MIT
// The production controller on its own, open loop, for its flash and RAM figures (scripts/size):
// AFITSMC alone, in the board's scalar (float on Cortex-M4F, double on M7, Q11.20 on M3),
// configured with the paper's parameters and stepped for 1 s of control. The test checks the steps
// ran and stayed inside the torque range.
#include "exo/boards/board_scalar.hpp"
#include "exo/control/controller.hpp"
#include "exo/model/exo_model.hpp"
#include "target_check.hpp"

namespace {

using Scalar = exo::boards::BoardScalar;

exo::control::Controller<Scalar, 5> g_controller;

}  // namespace

int main() {
  EXO_CHECK(g_controller.Configure(exo::control::ControllerKind::kAfitsmc,
                                   exo::model::MakeExoChain<double>().Cast<Scalar>(),
                                   {}) == exo::Status::kOk);
  exo::control::Measurements<Scalar, 5> m;
  m.q << Scalar(0.4), Scalar(0.4), Scalar(-0.1), Scalar(-0.1), Scalar(0.1);
  double peak = 0;
  int ok = 0;
  for (int k = 0; k < 1000; ++k) {
    m.cuff_force << Scalar(0.002 * (k % 200) - 0.2), Scalar(-0.3), Scalar(0.2);
    const auto out = g_controller.Step(m, Scalar(1e-3));
    ok += out.status == exo::Status::kOk ? 1 : 0;
    for (int j = 0; j < 5; ++j) {
      const double t = static_cast<double>(out.torque[j]);
      peak = (t > peak ? t : (-t > peak ? -t : peak));
    }
  }
  EXO_CHECK(ok == 1000);
  EXO_CHECK(peak > 0.0 && peak <= 18.0);  // AK80-9 range
  return exo::test::Finish("afitsmc-image");
}
