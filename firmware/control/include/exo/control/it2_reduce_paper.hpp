// SPDX-License-Identifier: MIT
// The paper's closed-form type reduction, eqs. (48)-(57), and its weighted variant (58)-(59).
#pragma once

#include "exo/control/it2_rule_base.hpp"
#include "exo/core/scalar.hpp"

namespace exo::control {

// Eqs. (48)-(57), weighted variant (58)-(59) when `weighted`. Rule i's weight on the upper
// output is omega_i (A_hi + A_lo) + dA sgn(m_hi_i), with m_hi_i the offset of its upper centre
// from the upper-firing-weighted mean (eq. 50); likewise on the lower output (eq. 51).
template <typename Scalar, int kMaxRules>
bool ReducePaper(const RuleBase<Scalar, kMaxRules>& rb,
                 const typename RuleBase<Scalar, kMaxRules>::Firing& lower,
                 const typename RuleBase<Scalar, kMaxRules>::Firing& upper, bool weighted,
                 Reduction<Scalar, kMaxRules>* out) {
  Scalar sum_hi(0), sum_lo(0), hi_wr(0), lo_wl(0), mid_sum(0), mid_wl(0);
  for (int i = 0; i < rb.rules; ++i) {
    sum_hi += upper[i];
    sum_lo += lower[i];
    hi_wr += upper[i] * rb.yr[i];
    lo_wl += lower[i] * rb.yl[i];
    mid_sum += lower[i] + upper[i];
    mid_wl += (lower[i] + upper[i]) * rb.yl[i];
  }
  const Scalar mean_upper = hi_wr / sum_hi;
  // Eq. (51) is undefined without lower firing; the mean of both firings stands in.
  const Scalar mean_lower = sum_lo > Scalar(0) ? lo_wl / sum_lo : mid_wl / mid_sum;
  Scalar den_u(0), den_l(0), num_u(0), num_l(0);
  for (int i = 0; i < rb.rules; ++i) {
    const Scalar omega = weighted ? rb.omega[i] : Scalar(1);
    const Scalar both = omega * (upper[i] + lower[i]);
    const Scalar spread = upper[i] - lower[i];
    const Scalar w_u = both + spread * Sign(rb.yr[i] - mean_upper);
    const Scalar w_l = both + spread * Sign(rb.yl[i] - mean_lower);
    out->zeta_u[i] = w_u;
    out->zeta_l[i] = w_l;
    den_u += w_u;
    den_l += w_l;
    num_u += w_u * rb.yr[i];
    num_l += w_l * rb.yl[i];
  }
  if (!(den_u > Scalar(0)) || !(den_l > Scalar(0))) {
    return false;
  }
  out->y_r = NormaliseWeights(num_u, den_u, rb.rules, &out->zeta_u);  // Y_U, eq. (53)
  out->y_l = NormaliseWeights(num_l, den_l, rb.rules, &out->zeta_l);  // Y_L, eq. (54)
  return true;
}

}  // namespace exo::control
