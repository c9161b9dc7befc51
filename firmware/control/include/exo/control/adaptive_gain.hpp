// SPDX-License-Identifier: MIT
// A switching gain adapted through an IT2 FIS, paper eqs. (60)-(72):
//   K^ = W_U^T zeta_U + W_L^T zeta_L                                  (60), (61)
//   dW_U/dt = (eta/2) |s|^p zeta_U,  dW_L/dt = (eta/2) |s|^p zeta_L     (69)-(72)
// with p = 1 for K1 and p = 1.5 for K2. The paper prints the four laws with duplicated subscripts;
// they are read as one law per upper and lower centre vector (docs/control.md).
//
// The wearable variant adds a dead zone on |s| and a leak of every centre towards its initial
// value (sigma-modification, Ioannou and Kokotovic 1983): the gains then fall as well as rise.
//
// The centres are the consequents [W_L,i, W_U,i] of the FIS rules; zeta_U, zeta_L are the
// normalised weights of the type reduction. The laws only ever grow W, so the update is followed
// by a Euclidean projection onto {W_L,i <= W_U,i} and the box [K_min/2, K_max/2]: since zeta_U and
// zeta_L each sum to one, that keeps K^ inside [K_min, K_max] for every firing pattern, which an
// MCU needs and the paper's unbounded law does not give.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "exo/control/adaptive_gain_params.hpp"
#include "exo/control/it2_mean_side.hpp"
#include "exo/control/it2_type_reduction.hpp"
#include "exo/core/fixed.hpp"
#include "exo/core/scalar.hpp"
#include "exo/status.hpp"

namespace exo::control {

template <typename Scalar, int kRules, ReducerSet kReducers = kAllReducers>
class AdaptiveGain {
 public:
  using Firing = std::array<Scalar, kRules>;

  static bool Valid(const AdaptiveGainParams<Scalar>& params, TypeReducer reducer) {
    return IsFinite(params.rate) && params.rate >= Scalar(0) && IsFinite(params.surface_power) &&
           params.surface_power > Scalar(0) && params.gain_min >= Scalar(0) &&
           params.gain_max > params.gain_min && IsFinite(params.gain_max) &&
           params.initial_gain >= params.gain_min && params.initial_gain <= params.gain_max &&
           params.dead_zone >= Scalar(0) && params.leak_per_s >= Scalar(0) &&
           HasWeights(reducer) &&  // the law needs zeta vectors
           CentreOfSets<Scalar, kRules, kReducers>::Supports(reducer);
  }

  Status Configure(const AdaptiveGainParams<Scalar>& params, TypeReducer reducer) {
    if (!Valid(params, reducer)) {
      return Status::kInvalidArgument;
    }
    params_ = params;
    reducer_ = reducer;
    // The per-tick constants: the law's eta/2 and the box and rest of each centre (K / 2).
    half_rate_ = params.rate / Scalar(2);
    power_ = KindOfExponent(params.surface_power);
    centre_low_ = params.gain_min / Scalar(2);
    centre_high_ = params.gain_max / Scalar(2);
    centre_rest_ = params.initial_gain / Scalar(2);
    return Reset();
  }

  Status Reset() {
    upper_.fill(centre_rest_);
    lower_.fill(centre_rest_);
    pending_upper_per_s_.fill(Scalar(0));
    pending_lower_per_s_.fill(Scalar(0));
    gain_ = params_.initial_gain;
    return rules_.Configure(lower_.data(), upper_.data(), kRules);
  }

  // A firing as the paper's reducer reads it: clipped to 0 <= lower <= upper (as CentreOfSets
  // clips it), with the sums and the per-rule terms both gains of a joint share. One per joint and
  // tick: K1 and K2 read the same firing.
  // Made by PrepareOrdered only, which writes every rule of every array (not zeroed first: the
  // firing is prepared twice per joint and tick).
  struct PreparedFiring {
    Firing lower;
    Firing upper;
    Firing both;     // upper + lower
    Firing raised;   // both + (upper - lower): a rule's weight above the mean
    Firing lowered;  // both - (upper - lower): below it
    Scalar sum_lower{0};
    Scalar sum_upper{0};
  };

  static PreparedFiring Prepare(const Firing& lower_in, const Firing& upper_in) {
    Firing lower, upper;
    for (int i = 0; i < kRules; ++i) {
      const Scalar hi = IsFinite(upper_in[i]) && upper_in[i] > Scalar(0) ? upper_in[i] : Scalar(0);
      const Scalar lo = IsFinite(lower_in[i]) && lower_in[i] > Scalar(0) ? lower_in[i] : Scalar(0);
      upper[i] = hi;
      lower[i] = lo < hi ? lo : hi;
    }
    return PrepareOrdered(lower, upper);
  }

  // The same for a firing that is already finite with 0 <= lower <= upper (GainFisFiring's, by
  // its construction): no clipping.
  static PreparedFiring PrepareOrdered(const Firing& lower, const Firing& upper) {
    PreparedFiring f;
    f.lower = lower;
    f.upper = upper;
    CompleteOrdered(&f);
    return f;
  }
  // PrepareOrdered on a firing written into f->lower and f->upper in place (no copy of them).
  static void CompleteOrdered(PreparedFiring* f) {
    Scalar sum_upper(0), sum_lower(0);
    for (int i = 0; i < kRules; ++i) {
      const Scalar upper = f->upper[i];
      const Scalar lower = f->lower[i];
      const Scalar spread = upper - lower;
      const Scalar both = upper + lower;
      f->both[i] = both;
      f->raised[i] = both + spread;
      f->lowered[i] = both - spread;
      sum_upper += upper;
      sum_lower += lower;
    }
    f->sum_upper = sum_upper;
    f->sum_lower = sum_lower;
  }

  // K^ for this tick's firing (eq. 60). Keeps the reduction for Adapt().
  Scalar Evaluate(const Firing& lower, const Firing& upper) {
    return Evaluate(Prepare(lower, upper));
  }
  [[gnu::noinline]] Scalar Evaluate(const PreparedFiring& firing) {
    Scalar gain(0);
    if (reducer_ == TypeReducer::kPaper && ReducePaperInPlace(firing)) {
      gain = reduction_.y_l + reduction_.y_r;  // W_L . zeta_L + W_U . zeta_U
    } else {
      // The paper's reducer fails only where CentreOfSets would fall back (its rule base does not
      // hold the adapted centres: Adapt() leaves them in place for this reducer).
      reduction_ = reducer_ == TypeReducer::kPaper
                       ? rules_.rule_base().Fallback()
                       : rules_.Reduce(reducer_, firing.lower, firing.upper);
      weights_u_ = reduction_.zeta_u;
      weights_l_ = reduction_.zeta_l;
      weight_scale_u_ = weight_scale_l_ = Scalar(1);
      for (int i = 0; i < kRules; ++i) {
        gain += upper_[i] * reduction_.zeta_u[i] + lower_[i] * reduction_.zeta_l[i];
      }
    }
    gain_ = Clamp(gain, params_.gain_min, params_.gain_max);  // rounding only: the box holds it
    return gain_;
  }

  // One explicit Euler step of eqs. (69)-(72) over dt [s] with the last Evaluate()'s weights,
  // then the projection. A non-finite s or dt leaves the centres untouched.
  void Adapt(Scalar surface, Scalar dt_s) {
    if (!IsFinite(dt_s) || !(dt_s > Scalar(0))) {
      return;
    }
    AdaptFinite(surface, dt_s);
  }
  // Adapt() for a finite dt > 0 [s] (the sliding-mode law's: its period was checked with its
  // measurements). A non-finite s still leaves the centres untouched, through the drive's check.
  [[gnu::noinline]] void AdaptFinite(Scalar surface, Scalar dt_s) {
    const Scalar excess = Abs(surface) - params_.dead_zone;
    // A NaN s gives a NaN excess, which is neither above nor below 0 and is kept as the drive.
    const Scalar drive = excess > Scalar(0)
                             ? half_rate_ * PowerOfPositive(excess, power_, params_.surface_power)
                         : excess <= Scalar(0) ? Scalar(0)
                                               : excess;
    if (!IsFinite(drive)) {  // a non-finite s, or one so large that its power overflows
      return;
    }
    const Scalar low = centre_low_;
    const Scalar high = centre_high_;
    const Scalar rest = centre_rest_;
    if (!(dt_s == step_dt_s_)) {  // the period is constant: one division per configuration
      step_dt_s_ = dt_s;
      inverse_dt_per_s_ = Scalar(1) / dt_s;
      const Scalar leak_per_step = params_.leak_per_s * dt_s;
      leak_per_step_ = leak_per_step < kLeakStepCap ? leak_per_step : kLeakStepCap;
    }
    // zeta = weight x scale: the scale goes into the drive once per side.
    const Scalar drive_upper = drive * weight_scale_u_;
    const Scalar drive_lower = drive * weight_scale_l_;
    if constexpr (kIsFloatingPoint<Scalar>) {
      // W + dt drive zeta - leak_step (W - rest) as two fused steps, the leak per step capped
      // just below 1 (it cannot take more than the whole offset). Then no centre goes below
      // rest >= K_min / 2: drive zeta >= 0, so the first step gives at least W; the second is one
      // rounding of at least W - leak_step fl(W - rest), and fl(W - rest) exceeds W - rest by at
      // most half an ulp (2^-24 of it in float), which the margin (1 - leak_step)(W - rest)
      // covers for leak_step <= 1 - 2^-22; rounding to nearest keeps the result >= rest (it is
      // monotonic and rest is representable). Only the top of the box needs a clamp.
      const Scalar upper_step = drive_upper * dt_s;
      const Scalar lower_step = drive_lower * dt_s;
      const Scalar leak = -leak_per_step_;
      for (int i = 0; i < kRules; ++i) {
        Scalar up = MulAdd(leak, upper_[i] - rest, MulAdd(upper_step, weights_u_[i], upper_[i]));
        Scalar lo = MulAdd(leak, lower_[i] - rest, MulAdd(lower_step, weights_l_[i], lower_[i]));
        if (lo > up) {  // projection onto {W_L <= W_U}: both to their mean
          const Scalar mean = (lo + up) * Scalar(0.5);
          lo = up = mean;
        }
        upper_[i] = up < high ? up : high;
        lower_[i] = lo < high ? lo : high;
      }
    } else {
      for (int i = 0; i < kRules; ++i) {
        Scalar up = upper_[i] + Step(drive_upper * weights_u_[i], upper_[i] - rest, dt_s,
                                     &pending_upper_per_s_[i]);
        Scalar lo = lower_[i] + Step(drive_lower * weights_l_[i], lower_[i] - rest, dt_s,
                                     &pending_lower_per_s_[i]);
        if (lo > up) {
          const Scalar mean = (lo + up) * Scalar(0.5);
          lo = up = mean;
        }
        upper_[i] = Clamp(up, low, high);
        lower_[i] = Clamp(lo, low, high);
      }
    }
    // Ordered and finite here; the index orders are repaired only for reducers that read them.
    // The paper's reducer reads the centres in place (ReducePaperInPlace), its fallback none.
    if (reducer_ != TypeReducer::kPaper) {
      (void)rules_.UpdateConsequents(lower_.data(), upper_.data(), NeedsOrder(reducer_));
    }
  }

  Scalar gain() const { return gain_; }
  const std::array<Scalar, kRules>& upper_centres() const { return upper_; }
  const std::array<Scalar, kRules>& lower_centres() const { return lower_; }
  // The last Evaluate()'s reduction, with its normalised weights zeta.
  Reduction<Scalar, kRules> last_reduction() const {
    Reduction<Scalar, kRules> reduction = reduction_;
    for (int i = 0; i < kRules; ++i) {
      reduction.zeta_u[i] = weights_u_[i] * weight_scale_u_;
      reduction.zeta_l[i] = weights_l_[i] * weight_scale_l_;
    }
    return reduction;
  }

 private:
  // The paper's reduction, eqs. (48)-(57), on the centres in place: what ReducePaper computes,
  // term for term, without its copies, its sums of products fused in float (MulAdd), and its
  // weights left unnormalised (Normalise). The means keep their divisions in floating point (with
  // equal centres, the state after a reset, the sign of y_i minus the mean should come out 0,
  // which a division-free form of the same sign does not give under rounding); fixed point
  // compares with the same quotients exactly, without dividing (MeanSide).
  // Returns false when no rule fires or a side has no weight: CentreOfSets falls back there.
  bool ReducePaperInPlace(const PreparedFiring& f) {
    if constexpr (!Contains(kReducers, TypeReducer::kPaper)) {
      return false;
    }
    if (!(f.sum_upper > Scalar(0))) {
      return false;
    }
    Scalar hi_wr(0), lo_wl(0);
    for (int i = 0; i < kRules; ++i) {
      hi_wr = MulAdd(f.upper[i], upper_[i], hi_wr);
      lo_wl = MulAdd(f.lower[i], lower_[i], lo_wl);
    }
    const MeanSide<Scalar> mean_upper(hi_wr, f.sum_upper);
    const MeanSide<Scalar> mean_lower = [&] {
      if (f.sum_lower > Scalar(0)) {
        return MeanSide<Scalar>(lo_wl, f.sum_lower);
      }
      // eq. (51) is undefined without lower firing; the mean of both firings stands in
      Scalar mid_wl(0);
      for (int i = 0; i < kRules; ++i) {
        mid_wl = MulAdd(f.both[i], lower_[i], mid_wl);
      }
      return MeanSide<Scalar>(mid_wl, f.sum_upper);
    }();
    Scalar den_u(0), den_l(0), num_u(0), num_l(0);
    // both + spread sgn(y_i - mean), eq. (52), as a choice of three (the same bits).
    const auto weight = [&f](int i, Scalar centre, const MeanSide<Scalar>& mean) {
      const int side = mean.Of(centre);
      return side > 0 ? f.raised[i] : (side < 0 ? f.lowered[i] : f.both[i]);
    };
    for (int i = 0; i < kRules; ++i) {
      const Scalar w_u = weight(i, upper_[i], mean_upper);
      const Scalar w_l = weight(i, lower_[i], mean_lower);
      weights_u_[i] = w_u;
      weights_l_[i] = w_l;
      den_u += w_u;
      den_l += w_l;
      num_u = MulAdd(w_u, upper_[i], num_u);
      num_l = MulAdd(w_l, lower_[i], num_l);
    }
    if (!(den_u > Scalar(0)) || !(den_l > Scalar(0))) {
      return false;
    }
    reduction_.y_r = Normalise(num_u, den_u, &weights_u_, &weight_scale_u_);
    reduction_.y_l = Normalise(num_l, den_l, &weights_l_, &weight_scale_l_);
    reduction_.y = (reduction_.y_l + reduction_.y_r) * Scalar(0.5);
    reduction_.fallback = false;
    return true;
  }

  // num / den, and zeta = weights x *scale: NormaliseWeights without its products, which the
  // drive takes instead (one product per side in Adapt). Weak firing (den < 1e-3) keeps
  // NormaliseWeights' divisions, and then the scale is 1.
  static Scalar Normalise(Scalar num, Scalar den, std::array<Scalar, kRules>* weights,
                          Scalar* scale) {
    if (den >= Scalar(1e-3)) {
      *scale = Reciprocal(den);
      return num * *scale;
    }
    *scale = Scalar(1);
    return NormaliseWeights(num, den, kRules, weights);
  }

  // One centre's Euler step [gain units] in fixed point, for its drive [1/s] and its offset from
  // rest. The rate is resolved finely but a step of dt = 1 ms is a few LSB in Q11.20, so what
  // rounding drops from a step is kept in `pending` [1/s] and added to the next one (error
  // feedback): small drives and leaks still move the centre on average, as they do in double.
  // (Floating point needs none: a product's rounding is relative, and nothing is lost that way.)
  Scalar Step(Scalar drive_per_s, Scalar offset, Scalar dt_s, Scalar* pending_per_s) const {
    const Scalar rate_per_s = drive_per_s - params_.leak_per_s * offset + *pending_per_s;
    const Scalar step = rate_per_s * dt_s;
    *pending_per_s = rate_per_s - step * inverse_dt_per_s_;
    return step;
  }

  AdaptiveGainParams<Scalar> params_{};
  TypeReducer reducer_ = TypeReducer::kPaper;
  CentreOfSets<Scalar, kRules, kReducers> rules_;
  Reduction<Scalar, kRules> reduction_{};   // its zeta is not kept: weights_ and the scales are
  std::array<Scalar, kRules> weights_u_{};  // the reduction's weights before normalisation
  std::array<Scalar, kRules> weights_l_{};
  Scalar weight_scale_u_{1};  // zeta = weight x scale
  Scalar weight_scale_l_{1};
  std::array<Scalar, kRules> upper_{};
  std::array<Scalar, kRules> lower_{};
  std::array<Scalar, kRules> pending_upper_per_s_{};
  std::array<Scalar, kRules> pending_lower_per_s_{};
  ExponentKind power_ = ExponentKind::kOther;  // of p, told apart once (K1's 1, K2's 1.5)
  static constexpr Scalar kLeakStepCap = Scalar(1.0 - 1.0 / (1 << 22));
  Scalar half_rate_{0};    // eta / 2
  Scalar centre_low_{0};   // K_min / 2
  Scalar centre_high_{0};  // K_max / 2
  Scalar centre_rest_{0};  // initial K / 2
  Scalar step_dt_s_{0};
  Scalar inverse_dt_per_s_{0};
  Scalar leak_per_step_{0};  // leak x dt, at most 1 (floating point)
  Scalar gain_{0};
};

}  // namespace exo::control
