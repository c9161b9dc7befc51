// SPDX-License-Identifier: MIT
// The approximate closed forms: Nie-Tan, Begian-Melek-Mendel and the Wu-Mendel uncertainty
// bounds (the max form for the inner bound of y_r).
#pragma once

#include "exo/control/it2_rule_base.hpp"
#include "exo/core/scalar.hpp"

namespace exo::control {

template <typename Scalar, int kMaxRules>
void ReduceNieTan(const RuleBase<Scalar, kMaxRules>& rb,
                  const typename RuleBase<Scalar, kMaxRules>::Firing& lower,
                  const typename RuleBase<Scalar, kMaxRules>::Firing& upper,
                  Reduction<Scalar, kMaxRules>* out) {
  Scalar numerator(0), denominator(0);
  for (int i = 0; i < rb.rules; ++i) {
    const Scalar w = lower[i] + upper[i];
    out->zeta_l[i] = w;
    numerator += (rb.yl[i] + rb.yr[i]) / Scalar(2) * w;
    denominator += w;
  }
  for (int i = 0; i < rb.rules; ++i) {
    out->zeta_l[i] = out->zeta_u[i] = out->zeta_l[i] / denominator;
  }
  out->y = out->y_l = out->y_r = numerator / denominator;
}

template <typename Scalar, int kMaxRules>
void ReduceBegianMelekMendel(const RuleBase<Scalar, kMaxRules>& rb,
                             const typename RuleBase<Scalar, kMaxRules>::Firing& lower,
                             const typename RuleBase<Scalar, kMaxRules>::Firing& upper,
                             Reduction<Scalar, kMaxRules>* out) {
  Scalar lower_sum(0), upper_sum(0), lower_num(0), upper_num(0);
  for (int i = 0; i < rb.rules; ++i) {
    const Scalar centre = (rb.yl[i] + rb.yr[i]) / Scalar(2);
    lower_sum += lower[i];
    upper_sum += upper[i];
    lower_num += lower[i] * centre;
    upper_num += upper[i] * centre;
  }
  // With no lower firing the lower-weighted mean is undefined: the upper one stands in for it.
  const bool lower_defined = lower_sum > Scalar(0);
  for (int i = 0; i < rb.rules; ++i) {
    const Scalar lower_part = lower_defined ? lower[i] / lower_sum : upper[i] / upper_sum;
    out->zeta_l[i] = out->zeta_u[i] = rb.bmm_m * lower_part + rb.bmm_n * upper[i] / upper_sum;
  }
  const Scalar lower_mean = lower_defined ? lower_num / lower_sum : upper_num / upper_sum;
  out->y = out->y_l = out->y_r = rb.bmm_m * lower_mean + rb.bmm_n * upper_num / upper_sum;
  out->fallback = !lower_defined;
}

template <typename Scalar, int kMaxRules>
bool ReduceWuMendel(const RuleBase<Scalar, kMaxRules>& rb,
                    const typename RuleBase<Scalar, kMaxRules>::Firing& lower,
                    const typename RuleBase<Scalar, kMaxRules>::Firing& upper,
                    Reduction<Scalar, kMaxRules>* out) {
  Scalar sum_lo(0), sum_hi(0), lo_yl(0), hi_yl(0), lo_yr(0), hi_yr(0), spread(0);
  for (int i = 0; i < rb.rules; ++i) {
    sum_lo += lower[i];
    sum_hi += upper[i];
    lo_yl += lower[i] * rb.yl[i];
    hi_yl += upper[i] * rb.yl[i];
    lo_yr += lower[i] * rb.yr[i];
    hi_yr += upper[i] * rb.yr[i];
    spread += upper[i] - lower[i];
  }
  if (!(sum_lo > Scalar(0))) {
    return false;  // the bounds need both firing sums
  }
  const Scalar yl_first = rb.yl[rb.order_l[0]], yl_last = rb.yl[rb.order_l[rb.rules - 1]];
  const Scalar yr_first = rb.yr[rb.order_r[0]], yr_last = rb.yr[rb.order_r[rb.rules - 1]];
  Scalar A(0), B(0), C(0), D(0);
  for (int i = 0; i < rb.rules; ++i) {
    A += lower[i] * (rb.yl[i] - yl_first);
    B += upper[i] * (yl_last - rb.yl[i]);
    C += upper[i] * (rb.yr[i] - yr_first);
    D += lower[i] * (yr_last - rb.yr[i]);
  }
  const Scalar c = spread / (sum_hi * sum_lo);
  const Scalar yl_outer_a = lo_yl / sum_lo, yl_outer_b = hi_yl / sum_hi;
  const Scalar yr_outer_a = hi_yr / sum_hi, yr_outer_b = lo_yr / sum_lo;
  out->y_l_max = yl_outer_a < yl_outer_b ? yl_outer_a : yl_outer_b;
  // y_r is the maximum over all admissible weights, so its inner bound is the larger of the two
  // weighted means (one popular library takes the smaller: docs/fuzzy.md).
  out->y_r_min = yr_outer_a > yr_outer_b ? yr_outer_a : yr_outer_b;
  out->y_l_min = out->y_l_max - (A + B > Scalar(0) ? c * A * B / (A + B) : Scalar(0));
  out->y_r_max = out->y_r_min + (C + D > Scalar(0) ? c * C * D / (C + D) : Scalar(0));
  out->y_l = (out->y_l_min + out->y_l_max) / Scalar(2);
  out->y_r = (out->y_r_min + out->y_r_max) / Scalar(2);
  return true;
}

}  // namespace exo::control
