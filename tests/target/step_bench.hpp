// SPDX-License-Identifier: MIT
// One controller step on this core in emulated instructions: the same measurements every time (a
// pose away from the singularities and joint rates of a brisk movement) and a cuff force that
// sweeps, so that the FIS fires on moving errors.
#pragma once

#include "exo/control/controller_types.hpp"
#include "exo/target/bench.hpp"

namespace exo::target {

template <typename Scalar, typename Controller>
double MeasureStep(Controller& controller, double per_tick) {
  control::Measurements<Scalar, 5> m;
  m.q << Scalar(0.4), Scalar(0.4), Scalar(-0.1), Scalar(-0.1), Scalar(0.1);
  m.qd << Scalar(-0.4), Scalar(0.6), Scalar(-1.5), Scalar(-1.5), Scalar(1);
  volatile float sink = 0;  // keeps the step from being optimised away
  Scalar phase = 0;
  return InstructionsPer(
      [&] {
        m.cuff_force << Scalar(0.8) * phase, Scalar(-0.3), Scalar(0.2);
        phase = phase > Scalar(1) ? Scalar(-1) : phase + Scalar(0.01);
        sink = static_cast<float>(controller.Step(m, Scalar(1e-3)).torque[1]);
      },
      200, per_tick);
}

}  // namespace exo::target
