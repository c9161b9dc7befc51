// SPDX-License-Identifier: MIT
// Centre-of-sets type reduction of an interval type-2 rule base (the rule base and the shared
// helpers: it2_rule_base.hpp; each reducer in its own header). docs/fuzzy.md has the formulas,
// how the paper's closed form relates to the exact reducers, and measured differences.
//
// Every reducer returns the end points, their mean, and (where the reducer is a weighted average)
// the normalised weight vectors zeta_l, zeta_u with y_l = yl . zeta_l and y_r = yr . zeta_u: the
// adaptive gains of eqs. (60)-(72) are linear in them.
//
// Total on its inputs: a negative, non-finite or inverted firing interval is clipped to
// 0 <= lower <= upper before use, and when no rule fires (sum of upper firing = 0) the reduction
// returns the configured fallback output with uniform weights and sets `fallback`. Nothing
// divides by zero and nothing returns NaN.
#pragma once

#include <array>
#include <cstdint>

#include "exo/control/it2_reduce_closed_forms.hpp"
#include "exo/control/it2_reduce_eiasc.hpp"
#include "exo/control/it2_reduce_ekm.hpp"
#include "exo/control/it2_reduce_km.hpp"
#include "exo/control/it2_reduce_paper.hpp"
#include "exo/control/it2_rule_base.hpp"
#include "exo/core/scalar.hpp"
#include "exo/status.hpp"

namespace exo::control {

// `kReducers`: the reducers this object can run; Reduce() with any other returns the fallback.
template <typename Scalar, int kMaxRules, ReducerSet kReducers = kAllReducers>
class CentreOfSets {
 public:
  using Firing = RuleFiring<Scalar, kMaxRules>;
  using Result = Reduction<Scalar, kMaxRules>;

  static constexpr bool Supports(TypeReducer reducer) { return Contains(kReducers, reducer); }

  // Consequent intervals (yl_i <= yr_i), rule count, and the paper's uncertainty weights omega_i
  // (nullptr: all 1). Sorts the two index orders here, never at run time.
  Status Configure(const Scalar* yl, const Scalar* yr, int rules, const Scalar* omega = nullptr) {
    if (rules < 1 || rules > kMaxRules) {
      return Status::kCapacityExceeded;
    }
    for (int i = 0; i < rules; ++i) {
      if (!IsFinite(yl[i]) || !IsFinite(yr[i]) || yl[i] > yr[i] ||
          (omega != nullptr && !(IsFinite(omega[i]) && omega[i] > Scalar(0)))) {
        return Status::kInvalidArgument;
      }
    }
    rb_.rules = rules;
    Scalar midpoint_sum(0);
    for (int i = 0; i < rules; ++i) {
      rb_.yl[i] = yl[i];
      rb_.yr[i] = yr[i];
      rb_.omega[i] = omega != nullptr ? omega[i] : Scalar(1);
      rb_.order_l[i] = rb_.order_r[i] = static_cast<std::uint8_t>(i);
      midpoint_sum += (yl[i] + yr[i]) / Scalar(2);
    }
    rb_.fallback_output = midpoint_sum / static_cast<Scalar>(rules);
    rb_.SortOrders();
    return Status::kOk;
  }

  // Moves the consequents of an adapted rule base. With `keep_sorted` the index orders are
  // repaired by insertion sort, O(N) when the order did not change and at most N^2/2 moves when it
  // did; without it they go stale and only the reducers for which NeedsOrder() is false may run.
  Status UpdateConsequents(const Scalar* yl, const Scalar* yr, bool keep_sorted = true) {
    for (int i = 0; i < rb_.rules; ++i) {
      if (!IsFinite(yl[i]) || !IsFinite(yr[i]) || yl[i] > yr[i]) {
        return Status::kInvalidArgument;
      }
    }
    for (int i = 0; i < rb_.rules; ++i) {
      rb_.yl[i] = yl[i];
      rb_.yr[i] = yr[i];
    }
    if (keep_sorted) {
      rb_.SortOrders();
    }
    return Status::kOk;
  }

  void SetFallbackOutput(Scalar y) { rb_.fallback_output = y; }
  // BMM's design parameters (y = m * lower-weighted mean + n * upper-weighted mean).
  void SetBmmWeights(Scalar m, Scalar n) {
    rb_.bmm_m = m;
    rb_.bmm_n = n;
  }
  int rules() const { return rb_.rules; }
  const RuleBase<Scalar, kMaxRules>& rule_base() const { return rb_; }

  Result Reduce(TypeReducer reducer, const Firing& lower_in, const Firing& upper_in) const {
    Firing lower;
    Firing upper;
    Scalar upper_sum(0);
    for (int i = 0; i < rb_.rules; ++i) {
      upper[i] = (IsFinite(upper_in[i]) && upper_in[i] > Scalar(0)) ? upper_in[i] : Scalar(0);
      const Scalar lo =
          (IsFinite(lower_in[i]) && lower_in[i] > Scalar(0)) ? lower_in[i] : Scalar(0);
      lower[i] = lo < upper[i] ? lo : upper[i];
      upper_sum += upper[i];
    }
    if (!(upper_sum > Scalar(0))) {
      return rb_.Fallback();
    }
    Result result;
    if (!Supports(reducer)) {
      return rb_.Fallback();
    }
    switch (reducer) {
      case TypeReducer::kPaper:
      case TypeReducer::kPaperWeighted:
        if constexpr (Contains(kReducers, TypeReducer::kPaper) ||
                      Contains(kReducers, TypeReducer::kPaperWeighted)) {
          if (!ReducePaper(rb_, lower, upper, reducer == TypeReducer::kPaperWeighted, &result)) {
            return rb_.Fallback();
          }
        }
        break;
      case TypeReducer::kKarnikMendel:
        if constexpr (Contains(kReducers, TypeReducer::kKarnikMendel)) {
          if (!ReduceKarnikMendel(rb_, lower, upper, &result)) {
            ReduceEiasc(rb_, lower, upper, &result);
          }
        }
        break;
      case TypeReducer::kEnhancedKarnikMendel:
        if constexpr (Contains(kReducers, TypeReducer::kEnhancedKarnikMendel)) {
          if (!ReduceEnhancedKarnikMendel(rb_, lower, upper, &result)) {
            ReduceEiasc(rb_, lower, upper, &result);
          }
        }
        break;
      case TypeReducer::kEiasc:
        if constexpr (Contains(kReducers, TypeReducer::kEiasc)) {
          ReduceEiasc(rb_, lower, upper, &result);
        }
        break;
      case TypeReducer::kNieTan:
        if constexpr (Contains(kReducers, TypeReducer::kNieTan)) {
          ReduceNieTan(rb_, lower, upper, &result);
        }
        break;
      case TypeReducer::kBegianMelekMendel:
        if constexpr (Contains(kReducers, TypeReducer::kBegianMelekMendel)) {
          ReduceBegianMelekMendel(rb_, lower, upper, &result);
        }
        break;
      case TypeReducer::kWuMendel:
        if constexpr (Contains(kReducers, TypeReducer::kWuMendel)) {
          if (!ReduceWuMendel(rb_, lower, upper, &result)) {
            ReduceEiasc(rb_, lower, upper, &result);
            result.fallback = true;
          }
        }
        break;
    }
    if (reducer != TypeReducer::kNieTan && reducer != TypeReducer::kBegianMelekMendel) {
      result.y = (result.y_l + result.y_r) * Scalar(0.5);
    }
    return result;
  }

 private:
  RuleBase<Scalar, kMaxRules> rb_{};
};

}  // namespace exo::control
