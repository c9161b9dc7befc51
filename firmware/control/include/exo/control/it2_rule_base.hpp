// SPDX-License-Identifier: MIT
// The rule base of centre-of-sets type reduction: rule i has the consequent interval
// [yl_i, yr_i] and fires in [lower_i, upper_i]. What every reducer shares lives here: the reducer
// names, the result, the consequents with their two sorted orders, and the switch helpers. The
// reducers have a header each (it2_reduce_*.hpp); CentreOfSets (it2_type_reduction.hpp) picks one
// at run time among those compiled in. docs/fuzzy.md has the formulas.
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
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "exo/core/scalar.hpp"
#include "exo/status.hpp"

namespace exo::control {

enum class TypeReducer : std::uint8_t {
  kPaper,                 // eqs. (48)-(57), as printed
  kPaperWeighted,         // eqs. (58)-(59): per-rule uncertainty weights omega_i
  kKarnikMendel,          // exact, iterative
  kEnhancedKarnikMendel,  // exact, Wu-Mendel 2009 initialisation and incremental sums
  kEiasc,                 // exact, Wu-Nie 2011, no switch search
  kNieTan,                // closed form, approximate
  kBegianMelekMendel,     // closed form, m = n = 1/2 by default
  kWuMendel,              // closed-form uncertainty bounds (max form for the inner bound of y_r)
};

constexpr const char* TypeReducerName(TypeReducer reducer) {
  switch (reducer) {
    case TypeReducer::kPaper:
      return "paper";
    case TypeReducer::kPaperWeighted:
      return "paper-weighted";
    case TypeReducer::kKarnikMendel:
      return "km";
    case TypeReducer::kEnhancedKarnikMendel:
      return "ekm";
    case TypeReducer::kEiasc:
      return "eiasc";
    case TypeReducer::kNieTan:
      return "nt";
    case TypeReducer::kBegianMelekMendel:
      return "bmm";
    case TypeReducer::kWuMendel:
      return "wm";
  }
  return "unknown";
}

// The reducers an object can run, as a bit set: an image compiles only the ones in its set.
using ReducerSet = std::uint16_t;
constexpr ReducerSet ReducerBit(TypeReducer reducer) {
  return static_cast<ReducerSet>(1U << static_cast<unsigned>(reducer));
}
inline constexpr ReducerSet kAllReducers = 0xFF;
// What the firmware runs: the paper's closed form (eqs. 48-57).
inline constexpr ReducerSet kFirmwareReducers = ReducerBit(TypeReducer::kPaper);
constexpr bool Contains(ReducerSet set, TypeReducer reducer) {
  return (set & ReducerBit(reducer)) != 0;
}

// Whether the reducer's output is a weighted average of the consequents (zeta vectors defined).
constexpr bool HasWeights(TypeReducer reducer) {
  return reducer != TypeReducer::kWuMendel;
}

// Whether the reducer reads the consequents in sorted order (the exact ones and Wu-Mendel's
// end points).
constexpr bool NeedsOrder(TypeReducer reducer) {
  return reducer == TypeReducer::kKarnikMendel || reducer == TypeReducer::kEnhancedKarnikMendel ||
         reducer == TypeReducer::kEiasc || reducer == TypeReducer::kWuMendel;
}

template <typename Scalar, int kMaxRules>
struct Reduction {
  Scalar y_l{0};
  Scalar y_r{0};
  Scalar y{0};
  std::array<Scalar, kMaxRules> zeta_l{};  // sums to 1 (BMM: to m + n)
  std::array<Scalar, kMaxRules> zeta_u{};
  // Wu-Mendel only: the guaranteed bounds y_l in [y_l_min, y_l_max], y_r in [y_r_min, y_r_max].
  Scalar y_l_min{0}, y_l_max{0}, y_r_min{0}, y_r_max{0};
  std::uint8_t iterations_l = 0;  // KM/EKM: weighted sums evaluated; EIASC: points moved
  std::uint8_t iterations_r = 0;
  bool fallback = false;  // no rule fired, or a closed form had no defined value
};

template <typename Scalar, int kMaxRules>
using RuleFiring = std::array<Scalar, kMaxRules>;

// zeta = w / den and y = num / den, by one reciprocal when den is at least 1e-3: below it 1/den
// would overflow in float for a denormal sum of firings and saturate in Q11.20 (range 2048),
// so weak firing keeps its divisions.
template <typename Scalar, std::size_t kSize>
Scalar NormaliseWeights(Scalar numerator, Scalar denominator, int rules,
                        std::array<Scalar, kSize>* zeta) {
  if (denominator >= Scalar(1e-3)) {
    const Scalar inverse = Scalar(1) / denominator;
    for (int i = 0; i < rules; ++i) {
      (*zeta)[i] = (*zeta)[i] * inverse;
    }
    return numerator * inverse;
  }
  for (int i = 0; i < rules; ++i) {
    (*zeta)[i] = (*zeta)[i] / denominator;
  }
  return numerator / denominator;
}

// Consequents, uncertainty weights and the index orders sorted by yl and by yr, checked and
// sorted by CentreOfSets; read-only for the reducers.
template <typename Scalar, int kMaxRules>
struct RuleBase {
  static_assert(kMaxRules >= 1 && kMaxRules <= 250, "rule capacity out of range");
  using Firing = RuleFiring<Scalar, kMaxRules>;

  std::array<Scalar, kMaxRules> yl{};
  std::array<Scalar, kMaxRules> yr{};
  std::array<Scalar, kMaxRules> omega{};
  std::array<std::uint8_t, kMaxRules> order_l{};
  std::array<std::uint8_t, kMaxRules> order_r{};
  int rules = 0;
  Scalar fallback_output{0};
  Scalar bmm_m{0.5};
  Scalar bmm_n{0.5};

  void SortOrders() {
    InsertionSort(order_l, yl);
    InsertionSort(order_r, yr);
  }
  void InsertionSort(std::array<std::uint8_t, kMaxRules>& order,
                     const std::array<Scalar, kMaxRules>& key) const {
    for (int i = 1; i < rules; ++i) {
      const std::uint8_t moving = order[i];
      int j = i - 1;
      while (j >= 0 && key[order[j]] > key[moving]) {
        order[j + 1] = order[j];
        --j;
      }
      order[j + 1] = moving;
    }
  }

  // No rule fired: the configured output with uniform weights.
  Reduction<Scalar, kMaxRules> Fallback() const {
    Reduction<Scalar, kMaxRules> result;
    result.y_l = result.y_r = result.y = fallback_output;
    const Scalar uniform = Scalar(1) / static_cast<Scalar>(rules);
    for (int i = 0; i < rules; ++i) {
      result.zeta_l[i] = result.zeta_u[i] = uniform;
    }
    result.fallback = true;
    return result;
  }

  // Weights of the left end with the first `k` points (in yl order) on the upper firing, or of
  // the right end with the first `k` points (in yr order) on the lower firing; normalised into
  // zeta. Returns false when the weights sum to zero.
  bool SwitchWeights(bool left, int k, const RuleFiring<Scalar, kMaxRules>& lower,
                     const RuleFiring<Scalar, kMaxRules>& upper, Scalar* y,
                     std::array<Scalar, kMaxRules>* zeta) const {
    const auto& order = left ? order_l : order_r;
    const auto& x = left ? yl : yr;
    Scalar numerator(0), denominator(0);
    for (int i = 0; i < rules; ++i) {
      const int r = order[i];
      const bool use_upper = left ? (i < k) : (i >= k);
      const Scalar w = use_upper ? upper[r] : lower[r];
      (*zeta)[r] = w;
      numerator += x[r] * w;
      denominator += w;
    }
    if (!(denominator > Scalar(0))) {
      return false;
    }
    for (int i = 0; i < rules; ++i) {
      (*zeta)[i] = (*zeta)[i] / denominator;
    }
    *y = numerator / denominator;
    return true;
  }

  // Number of points (in the end's order) at or below y (left) or strictly below y (right): the
  // switch that keeps a positively weighted point on the side that needs it (docs/fuzzy.md).
  int SwitchCount(bool left, Scalar y) const {
    const auto& order = left ? order_l : order_r;
    const auto& x = left ? yl : yr;
    int count = 0;
    while (count < rules && (left ? x[order[count]] <= y : x[order[count]] < y)) {
      ++count;
    }
    return count;
  }
};

}  // namespace exo::control
