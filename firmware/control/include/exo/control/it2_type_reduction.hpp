// SPDX-License-Identifier: MIT
// Centre-of-sets type reduction of an interval type-2 rule base: rule i has the consequent
// interval [yl_i, yr_i] and fires in [lower_i, upper_i]. docs/fuzzy.md has the formulas, how the
// paper's closed form relates to the exact reducers, and measured differences.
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
#include <cstdint>

#include "exo/core/scalar.hpp"
#include "exo/status.hpp"

namespace exo::control {

enum class TypeReducer : std::uint8_t {
  kPaper,                  // eqs. (48)-(57), as printed
  kPaperWeighted,          // eqs. (58)-(59): per-rule uncertainty weights omega_i
  kKarnikMendel,           // exact, iterative
  kEnhancedKarnikMendel,   // exact, Wu-Mendel 2009 initialisation and incremental sums
  kEiasc,                  // exact, Wu-Nie 2011, no switch search
  kNieTan,                 // closed form, approximate
  kBegianMelekMendel,      // closed form, m = n = 1/2 by default
  kWuMendel,               // closed-form uncertainty bounds (max form for the inner bound of y_r)
};

constexpr const char* TypeReducerName(TypeReducer reducer) {
  switch (reducer) {
    case TypeReducer::kPaper: return "paper";
    case TypeReducer::kPaperWeighted: return "paper-weighted";
    case TypeReducer::kKarnikMendel: return "km";
    case TypeReducer::kEnhancedKarnikMendel: return "ekm";
    case TypeReducer::kEiasc: return "eiasc";
    case TypeReducer::kNieTan: return "nt";
    case TypeReducer::kBegianMelekMendel: return "bmm";
    case TypeReducer::kWuMendel: return "wm";
  }
  return "unknown";
}

// Whether the reducer's output is a weighted average of the consequents (zeta vectors defined).
constexpr bool HasWeights(TypeReducer reducer) { return reducer != TypeReducer::kWuMendel; }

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
  bool fallback = false;          // no rule fired, or a closed form had no defined value
};

template <typename Scalar, int kMaxRules>
class CentreOfSets {
  static_assert(kMaxRules >= 1 && kMaxRules <= 250, "rule capacity out of range");

 public:
  using Firing = std::array<Scalar, kMaxRules>;
  using Result = Reduction<Scalar, kMaxRules>;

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
    rules_ = rules;
    Scalar midpoint_sum(0);
    for (int i = 0; i < rules; ++i) {
      yl_[i] = yl[i];
      yr_[i] = yr[i];
      omega_[i] = omega != nullptr ? omega[i] : Scalar(1);
      order_l_[i] = order_r_[i] = static_cast<std::uint8_t>(i);
      midpoint_sum += (yl[i] + yr[i]) / Scalar(2);
    }
    fallback_output_ = midpoint_sum / static_cast<Scalar>(rules);
    SortOrders();
    return Status::kOk;
  }

  // Moves the consequents of an adapted rule base. With `keep_sorted` the index orders are
  // repaired by insertion sort, O(N) when the order did not change and at most N^2/2 moves when it
  // did; without it they go stale and only the reducers for which NeedsOrder() is false may run.
  Status UpdateConsequents(const Scalar* yl, const Scalar* yr, bool keep_sorted = true) {
    for (int i = 0; i < rules_; ++i) {
      if (!IsFinite(yl[i]) || !IsFinite(yr[i]) || yl[i] > yr[i]) {
        return Status::kInvalidArgument;
      }
    }
    for (int i = 0; i < rules_; ++i) {
      yl_[i] = yl[i];
      yr_[i] = yr[i];
    }
    if (keep_sorted) {
      SortOrders();
    }
    return Status::kOk;
  }

  void SetFallbackOutput(Scalar y) { fallback_output_ = y; }
  // BMM's design parameters (y = m * lower-weighted mean + n * upper-weighted mean).
  void SetBmmWeights(Scalar m, Scalar n) {
    bmm_m_ = m;
    bmm_n_ = n;
  }
  int rules() const { return rules_; }

  Result Reduce(TypeReducer reducer, const Firing& lower_in, const Firing& upper_in) const {
    Firing lower;
    Firing upper;
    Scalar upper_sum(0);
    for (int i = 0; i < rules_; ++i) {
      upper[i] = (IsFinite(upper_in[i]) && upper_in[i] > Scalar(0)) ? upper_in[i] : Scalar(0);
      const Scalar lo = (IsFinite(lower_in[i]) && lower_in[i] > Scalar(0)) ? lower_in[i] : Scalar(0);
      lower[i] = lo < upper[i] ? lo : upper[i];
      upper_sum += upper[i];
    }
    if (!(upper_sum > Scalar(0))) {
      return Fallback();
    }
    Result result;
    switch (reducer) {
      case TypeReducer::kPaper:
      case TypeReducer::kPaperWeighted:
        if (!PaperClosedForm(lower, upper, reducer == TypeReducer::kPaperWeighted, &result)) {
          return Fallback();
        }
        break;
      case TypeReducer::kKarnikMendel:
        if (!KarnikMendel(lower, upper, &result)) {
          Eiasc(lower, upper, &result);
        }
        break;
      case TypeReducer::kEnhancedKarnikMendel:
        if (!EnhancedKarnikMendel(lower, upper, &result)) {
          Eiasc(lower, upper, &result);
        }
        break;
      case TypeReducer::kEiasc:
        Eiasc(lower, upper, &result);
        break;
      case TypeReducer::kNieTan:
        NieTan(lower, upper, &result);
        break;
      case TypeReducer::kBegianMelekMendel:
        BegianMelekMendel(lower, upper, &result);
        break;
      case TypeReducer::kWuMendel:
        if (!WuMendel(lower, upper, &result)) {
          Eiasc(lower, upper, &result);
          result.fallback = true;
        }
        break;
    }
    if (reducer != TypeReducer::kNieTan && reducer != TypeReducer::kBegianMelekMendel) {
      result.y = (result.y_l + result.y_r) / Scalar(2);
    }
    return result;
  }

 private:
  // ---- helpers over the sorted orders --------------------------------------------------------

  void SortOrders() {
    InsertionSort(order_l_, yl_);
    InsertionSort(order_r_, yr_);
  }
  void InsertionSort(std::array<std::uint8_t, kMaxRules>& order,
                     const std::array<Scalar, kMaxRules>& key) const {
    for (int i = 1; i < rules_; ++i) {
      const std::uint8_t moving = order[i];
      int j = i - 1;
      while (j >= 0 && key[order[j]] > key[moving]) {
        order[j + 1] = order[j];
        --j;
      }
      order[j + 1] = moving;
    }
  }

  Result Fallback() const {
    Result result;
    result.y_l = result.y_r = result.y = fallback_output_;
    const Scalar uniform = Scalar(1) / static_cast<Scalar>(rules_);
    for (int i = 0; i < rules_; ++i) {
      result.zeta_l[i] = result.zeta_u[i] = uniform;
    }
    result.fallback = true;
    return result;
  }

  // Weights of the left end with the first `k` points (in yl order) on the upper firing, or of
  // the right end with the first `k` points (in yr order) on the lower firing; normalised into
  // zeta. Returns false when the weights sum to zero.
  bool SwitchWeights(bool left, int k, const Firing& lower, const Firing& upper, Scalar* y,
                     std::array<Scalar, kMaxRules>* zeta) const {
    const auto& order = left ? order_l_ : order_r_;
    const auto& x = left ? yl_ : yr_;
    Scalar numerator(0), denominator(0);
    for (int i = 0; i < rules_; ++i) {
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
    for (int i = 0; i < rules_; ++i) {
      (*zeta)[i] = (*zeta)[i] / denominator;
    }
    *y = numerator / denominator;
    return true;
  }

  // Number of points (in the end's order) at or below y (left) or strictly below y (right): the
  // switch that keeps a positively weighted point on the side that needs it (docs/fuzzy.md).
  int SwitchCount(bool left, Scalar y) const {
    const auto& order = left ? order_l_ : order_r_;
    const auto& x = left ? yl_ : yr_;
    int count = 0;
    while (count < rules_ && (left ? x[order[count]] <= y : x[order[count]] < y)) {
      ++count;
    }
    return count;
  }

  // ---- exact reducers ---------------------------------------------------------------------------

  bool KarnikMendel(const Firing& lower, const Firing& upper, Result* out) const {
    for (const bool left : {true, false}) {
      const auto& x = left ? yl_ : yr_;
      Scalar numerator(0), denominator(0);
      for (int i = 0; i < rules_; ++i) {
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
      for (int guard = 0; guard <= rules_ + 1; ++guard) {
        const int next = SwitchCount(left, y);
        if (next == k) {
          break;
        }
        k = next;
        if (!SwitchWeights(left, k, lower, upper, &y, &zeta)) {
          return false;
        }
        ++iterations;
      }
      end = y;
      (left ? out->iterations_l : out->iterations_r) = iterations;
    }
    return true;
  }

  bool EnhancedKarnikMendel(const Firing& lower, const Firing& upper, Result* out) const {
    for (const bool left : {true, false}) {
      const auto& order = left ? order_l_ : order_r_;
      const auto& x = left ? yl_ : yr_;
      // Wu-Mendel's initial switch: N/2.4 for the left end, N/1.7 for the right (as counts).
      const Scalar n = static_cast<Scalar>(rules_);
      int k = static_cast<int>(Floor(n / (left ? Scalar(2.4) : Scalar(1.7)) + Scalar(0.5)));
      Scalar a(0), b(0);
      for (int i = 0; i < rules_; ++i) {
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
      for (int guard = 0; guard <= rules_ + 1; ++guard) {
        const int next = SwitchCount(left, y);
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
      if (!SwitchWeights(left, k, lower, upper, &check, left ? &out->zeta_l : &out->zeta_u)) {
        return false;
      }
      // The incremental sums and the direct sum agree to rounding; report the direct one so the
      // end point and its weights are consistent.
      (left ? out->y_l : out->y_r) = check;
      (left ? out->iterations_l : out->iterations_r) = iterations;
    }
    return true;
  }

  void Eiasc(const Firing& lower, const Firing& upper, Result* out) const {
    Scalar base_b(0);
    for (int i = 0; i < rules_; ++i) {
      base_b += lower[i];
    }
    // Left end: move points to their upper firing from the left until y_l <= next point.
    {
      Scalar a(0);
      for (int i = 0; i < rules_; ++i) {
        a += yl_[i] * lower[i];
      }
      Scalar b = base_b;
      int moved = 0;
      Scalar y = fallback_output_;
      for (int L = 0; L < rules_; ++L) {
        const int r = order_l_[L];
        a += yl_[r] * (upper[r] - lower[r]);
        b += upper[r] - lower[r];
        moved = L + 1;
        if (b > Scalar(0)) {
          y = a / b;
          if (L == rules_ - 1 || y <= yl_[order_l_[L + 1]]) {
            break;
          }
        }
      }
      out->iterations_l = static_cast<std::uint8_t>(moved);
      (void)SwitchWeights(true, moved, lower, upper, &y, &out->zeta_l);  // b > 0 at exit
      out->y_l = y;
    }
    // Right end: move points to their upper firing from the right until y_r >= previous point.
    {
      Scalar a(0);
      for (int i = 0; i < rules_; ++i) {
        a += yr_[i] * lower[i];
      }
      Scalar b = base_b;
      int on_lower = rules_;
      Scalar y = fallback_output_;
      for (int R = rules_ - 1; R >= 0; --R) {
        const int r = order_r_[R];
        a += yr_[r] * (upper[r] - lower[r]);
        b += upper[r] - lower[r];
        on_lower = R;
        if (b > Scalar(0)) {
          y = a / b;
          if (R == 0 || y >= yr_[order_r_[R - 1]]) {
            break;
          }
        }
      }
      out->iterations_r = static_cast<std::uint8_t>(rules_ - on_lower);
      (void)SwitchWeights(false, on_lower, lower, upper, &y, &out->zeta_u);
      out->y_r = y;
    }
  }

  // ---- closed forms -----------------------------------------------------------------------------

  void NieTan(const Firing& lower, const Firing& upper, Result* out) const {
    Scalar numerator(0), denominator(0);
    for (int i = 0; i < rules_; ++i) {
      const Scalar w = lower[i] + upper[i];
      out->zeta_l[i] = w;
      numerator += (yl_[i] + yr_[i]) / Scalar(2) * w;
      denominator += w;
    }
    for (int i = 0; i < rules_; ++i) {
      out->zeta_l[i] = out->zeta_u[i] = out->zeta_l[i] / denominator;
    }
    out->y = out->y_l = out->y_r = numerator / denominator;
  }

  void BegianMelekMendel(const Firing& lower, const Firing& upper, Result* out) const {
    Scalar lower_sum(0), upper_sum(0), lower_num(0), upper_num(0);
    for (int i = 0; i < rules_; ++i) {
      const Scalar centre = (yl_[i] + yr_[i]) / Scalar(2);
      lower_sum += lower[i];
      upper_sum += upper[i];
      lower_num += lower[i] * centre;
      upper_num += upper[i] * centre;
    }
    // With no lower firing the lower-weighted mean is undefined: the upper one stands in for it.
    const bool lower_defined = lower_sum > Scalar(0);
    for (int i = 0; i < rules_; ++i) {
      const Scalar lower_part = lower_defined ? lower[i] / lower_sum : upper[i] / upper_sum;
      out->zeta_l[i] = out->zeta_u[i] = bmm_m_ * lower_part + bmm_n_ * upper[i] / upper_sum;
    }
    const Scalar lower_mean = lower_defined ? lower_num / lower_sum : upper_num / upper_sum;
    out->y = out->y_l = out->y_r = bmm_m_ * lower_mean + bmm_n_ * upper_num / upper_sum;
    out->fallback = !lower_defined;
  }

  bool WuMendel(const Firing& lower, const Firing& upper, Result* out) const {
    Scalar sum_lo(0), sum_hi(0), lo_yl(0), hi_yl(0), lo_yr(0), hi_yr(0), spread(0);
    for (int i = 0; i < rules_; ++i) {
      sum_lo += lower[i];
      sum_hi += upper[i];
      lo_yl += lower[i] * yl_[i];
      hi_yl += upper[i] * yl_[i];
      lo_yr += lower[i] * yr_[i];
      hi_yr += upper[i] * yr_[i];
      spread += upper[i] - lower[i];
    }
    if (!(sum_lo > Scalar(0))) {
      return false;  // the bounds need both firing sums
    }
    const Scalar yl_first = yl_[order_l_[0]], yl_last = yl_[order_l_[rules_ - 1]];
    const Scalar yr_first = yr_[order_r_[0]], yr_last = yr_[order_r_[rules_ - 1]];
    Scalar A(0), B(0), C(0), D(0);
    for (int i = 0; i < rules_; ++i) {
      A += lower[i] * (yl_[i] - yl_first);
      B += upper[i] * (yl_last - yl_[i]);
      C += upper[i] * (yr_[i] - yr_first);
      D += lower[i] * (yr_last - yr_[i]);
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

  // Eqs. (48)-(57), weighted variant (58)-(59) when `weighted`. Rule i's weight on the upper
  // output is omega_i (A_hi + A_lo) + dA sgn(m_hi_i), with m_hi_i the offset of its upper centre
  // from the upper-firing-weighted mean (eq. 50); likewise on the lower output (eq. 51).
  bool PaperClosedForm(const Firing& lower, const Firing& upper, bool weighted, Result* out) const {
    Scalar sum_hi(0), sum_lo(0), hi_wr(0), lo_wl(0), mid_sum(0), mid_wl(0);
    for (int i = 0; i < rules_; ++i) {
      sum_hi += upper[i];
      sum_lo += lower[i];
      hi_wr += upper[i] * yr_[i];
      lo_wl += lower[i] * yl_[i];
      mid_sum += lower[i] + upper[i];
      mid_wl += (lower[i] + upper[i]) * yl_[i];
    }
    const Scalar mean_upper = hi_wr / sum_hi;
    // Eq. (51) is undefined without lower firing; the mean of both firings stands in.
    const Scalar mean_lower = sum_lo > Scalar(0) ? lo_wl / sum_lo : mid_wl / mid_sum;
    Scalar den_u(0), den_l(0), num_u(0), num_l(0);
    for (int i = 0; i < rules_; ++i) {
      const Scalar omega = weighted ? omega_[i] : Scalar(1);
      const Scalar both = omega * (upper[i] + lower[i]);
      const Scalar spread = upper[i] - lower[i];
      const Scalar w_u = both + spread * Sign(yr_[i] - mean_upper);
      const Scalar w_l = both + spread * Sign(yl_[i] - mean_lower);
      out->zeta_u[i] = w_u;
      out->zeta_l[i] = w_l;
      den_u += w_u;
      den_l += w_l;
      num_u += w_u * yr_[i];
      num_l += w_l * yl_[i];
    }
    if (!(den_u > Scalar(0)) || !(den_l > Scalar(0))) {
      return false;
    }
    for (int i = 0; i < rules_; ++i) {
      out->zeta_u[i] = out->zeta_u[i] / den_u;
      out->zeta_l[i] = out->zeta_l[i] / den_l;
    }
    out->y_r = num_u / den_u;  // Y_U, eq. (53)
    out->y_l = num_l / den_l;  // Y_L, eq. (54)
    return true;
  }

  std::array<Scalar, kMaxRules> yl_{};
  std::array<Scalar, kMaxRules> yr_{};
  std::array<Scalar, kMaxRules> omega_{};
  std::array<std::uint8_t, kMaxRules> order_l_{};
  std::array<std::uint8_t, kMaxRules> order_r_{};
  int rules_ = 0;
  Scalar fallback_output_{0};
  Scalar bmm_m_{0.5};
  Scalar bmm_n_{0.5};
};

}  // namespace exo::control
