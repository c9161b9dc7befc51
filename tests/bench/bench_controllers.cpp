// SPDX-License-Identifier: MIT
// One full control step of each controller on the host (double, the 5-DOF exoskeleton).
#include <cstdio>

#include "bench_util.hpp"
#include "exo/control/controller.hpp"
#include "exo/model/exo_model.hpp"

int main() {
  const auto chain = exo::model::MakeExoChain<double>();
  static exo::control::Controller<double, 5> controller;
  for (const auto kind : exo::control::kAllControllers) {
    if (controller.Configure(kind, chain, {}) != exo::Status::kOk) {
      return 1;
    }
    exo::control::Measurements<double, 5> m;
    m.q << 0.4, 0.4, -0.1, -0.1, 0.1;
    m.qd << -0.4, 0.6, -1.5, -1.5, 1;
    volatile double sink = 0;
    double phase = 0;
    const double ns = exo::bench::BestNanosecondsPerCall(
        [&] {
          m.cuff_force << 0.8 * phase, -0.3, 0.2;
          phase = phase > 1 ? -1 : phase + 0.01;
          sink = controller.Step(m, 1e-3).torque[1];
        },
        20000);
    char what[64];
    std::snprintf(what, sizeof what, "%s step double host", exo::control::ControllerName(kind));
    exo::bench::Report(what, ns, "ns");
  }
  return 0;
}
