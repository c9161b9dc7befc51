// SPDX-License-Identifier: MIT
// Enhanced Karnik-Mendel (Wu-Mendel 2009): exact, with its initial switch and incremental sums.
#pragma once

#include "exo/control/it2_rule_base.hpp"
#include "exo/core/scalar.hpp"

namespace exo::control {

template <typename Scalar, int kMaxRules>
bool ReduceEnhancedKarnikMendel(const RuleBase<Scalar, kMaxRules>& rb,
                                const typename RuleBase<Scalar, kMaxRules>::Firing& lower,
                                const typename RuleBase<Scalar, kMaxRules>::Firing& upper,
                                Reduction<Scalar, kMaxRules>* out) {
  for (const bool left : {true, false}) {
    const auto& order = left ? rb.order_l : rb.order_r;
    const auto& x = left ? rb.yl : rb.yr;
    // Wu-Mendel's initial switch: N/2.4 for the left end, N/1.7 for the right (as counts).
    const Scalar n = static_cast<Scalar>(rb.rules);
    int k = static_cast<int>(Floor(n / (left ? Scalar(2.4) : Scalar(1.7)) + Scalar(0.5)));
    Scalar a(0), b(0);
    for (int i = 0; i < rb.rules; ++i) {
      const int r = order[i];
      const bool use_upper = left ? (i < k) : (i >= k);
      const Scalar w = use_upper ? upper[r] : lower[r];
      a += x[r] * w;
      b += w;
    }
    if (!(b > Scalar(0))) {
      return false;
    }
    Scalar y = a / b;
    std::uint8_t iterations = 1;
    for (int guard = 0; guard <= rb.rules + 1; ++guard) {
      const int next = rb.SwitchCount(left, y);
      if (next == k) {
        break;
      }
      // Points between the two switches change side: left end moves them to upper firing when
      // the switch grows, right end moves them to lower firing.
      const int from = next < k ? next : k;
      const int to = next < k ? k : next;
      const Scalar direction = (next > k) == left ? Scalar(1) : Scalar(-1);
      for (int i = from; i < to; ++i) {
        const int r = order[i];
        const Scalar spread = upper[r] - lower[r];
        a += direction * x[r] * spread;
        b += direction * spread;
      }
      if (!(b > Scalar(0))) {
        return false;
      }
      y = a / b;
      k = next;
      ++iterations;
    }
    Scalar check(0);
    if (!rb.SwitchWeights(left, k, lower, upper, &check, left ? &out->zeta_l : &out->zeta_u)) {
      return false;
    }
    // The incremental sums and the direct sum agree to rounding; report the direct one so the
    // end point and its weights are consistent.
    (left ? out->y_l : out->y_r) = check;
    (left ? out->iterations_l : out->iterations_r) = iterations;
  }
  return true;
}

}  // namespace exo::control
