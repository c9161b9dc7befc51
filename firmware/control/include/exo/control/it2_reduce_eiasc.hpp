// SPDX-License-Identifier: MIT
// EIASC (Wu-Nie 2011): exact, points moved one by one from the ends, no switch search.
#pragma once

#include "exo/control/it2_rule_base.hpp"
#include "exo/core/scalar.hpp"

namespace exo::control {

template <typename Scalar, int kMaxRules>
void ReduceEiasc(const RuleBase<Scalar, kMaxRules>& rb,
                 const typename RuleBase<Scalar, kMaxRules>::Firing& lower,
                 const typename RuleBase<Scalar, kMaxRules>::Firing& upper,
                 Reduction<Scalar, kMaxRules>* out) {
  Scalar base_b(0);
  for (int i = 0; i < rb.rules; ++i) {
    base_b += lower[i];
  }
  // Left end: move points to their upper firing from the left until y_l <= next point.
  {
    Scalar a(0);
    for (int i = 0; i < rb.rules; ++i) {
      a += rb.yl[i] * lower[i];
    }
    Scalar b = base_b;
    int moved = 0;
    Scalar y = rb.fallback_output;
    for (int L = 0; L < rb.rules; ++L) {
      const int r = rb.order_l[L];
      a += rb.yl[r] * (upper[r] - lower[r]);
      b += upper[r] - lower[r];
      moved = L + 1;
      if (b > Scalar(0)) {
        y = a / b;
        if (L == rb.rules - 1 || y <= rb.yl[rb.order_l[L + 1]]) {
          break;
        }
      }
    }
    out->iterations_l = static_cast<std::uint8_t>(moved);
    (void)rb.SwitchWeights(true, moved, lower, upper, &y, &out->zeta_l);  // b > 0 at exit
    out->y_l = y;
  }
  // Right end: move points to their upper firing from the right until y_r >= previous point.
  {
    Scalar a(0);
    for (int i = 0; i < rb.rules; ++i) {
      a += rb.yr[i] * lower[i];
    }
    Scalar b = base_b;
    int on_lower = rb.rules;
    Scalar y = rb.fallback_output;
    for (int R = rb.rules - 1; R >= 0; --R) {
      const int r = rb.order_r[R];
      a += rb.yr[r] * (upper[r] - lower[r]);
      b += upper[r] - lower[r];
      on_lower = R;
      if (b > Scalar(0)) {
        y = a / b;
        if (R == 0 || y >= rb.yr[rb.order_r[R - 1]]) {
          break;
        }
      }
    }
    out->iterations_r = static_cast<std::uint8_t>(rb.rules - on_lower);
    (void)rb.SwitchWeights(false, on_lower, lower, upper, &y, &out->zeta_u);
    out->y_r = y;
  }
}

}  // namespace exo::control
