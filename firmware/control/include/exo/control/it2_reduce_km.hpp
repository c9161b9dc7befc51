// SPDX-License-Identifier: MIT
// Karnik-Mendel type reduction: exact, iterative (at most N switch changes per end).
#pragma once

#include "exo/control/it2_rule_base.hpp"
#include "exo/core/scalar.hpp"

namespace exo::control {

template <typename Scalar, int kMaxRules>
bool ReduceKarnikMendel(const RuleBase<Scalar, kMaxRules>& rb,
                        const typename RuleBase<Scalar, kMaxRules>::Firing& lower,
                        const typename RuleBase<Scalar, kMaxRules>::Firing& upper,
                        Reduction<Scalar, kMaxRules>* out) {
  for (const bool left : {true, false}) {
    const auto& x = left ? rb.yl : rb.yr;
    Scalar numerator(0), denominator(0);
    for (int i = 0; i < rb.rules; ++i) {
      const Scalar theta = (lower[i] + upper[i]) / Scalar(2);
      numerator += x[i] * theta;
      denominator += theta;
    }
    Scalar y = numerator / denominator;  // > 0: some upper firing is positive
    int k = -1;
    std::uint8_t iterations = 0;
    Scalar& end = left ? out->y_l : out->y_r;
    auto& zeta = left ? out->zeta_l : out->zeta_u;
    // KM converges in at most N switch changes; the bound is a guard, not a tuning knob.
    for (int guard = 0; guard <= rb.rules + 1; ++guard) {
      const int next = rb.SwitchCount(left, y);
      if (next == k) {
        break;
      }
      k = next;
      if (!rb.SwitchWeights(left, k, lower, upper, &y, &zeta)) {
        return false;
      }
      ++iterations;
    }
    end = y;
    (left ? out->iterations_l : out->iterations_r) = iterations;
  }
  return true;
}

}  // namespace exo::control
