// SPDX-License-Identifier: MIT
// The measurement filters of the model feed-forward (feedforward.hpp): the joint-acceleration
// estimate and the cuff force's filter. The lags are first order, discretised exactly,
// alpha = 1 - exp(-2 pi fc dt), recomputed only when the period changes; the cuff force may also
// be averaged over its last two samples.
#pragma once

#include <Eigen/Core>

#include "exo/control/controller_types.hpp"
#include "exo/core/scalar.hpp"

namespace exo::control {

// The highest corner a filter accepts [Hz]: below the 1 kHz loop's Nyquist frequency, and
// fc dt stays far inside Q11.20's range.
inline constexpr double kMaxFilterCutoffHz = 400;

// alpha of a first-order lag with corner `cutoff_hz` sampled every `dt_s`. fc dt first: at most
// 0.4 for a valid corner at 1 kHz, where 2 pi fc alone passes Q11.20's 2 048 above 326 Hz.
template <typename Scalar>
Scalar FirstOrderLagAlpha(Scalar cutoff_hz, Scalar dt_s) {
  return Scalar(1) - Exp(-(cutoff_hz * dt_s) * Scalar(2 * 3.14159265358979));
}

// q''^ = first-order low-pass of the velocity difference (q'[k] - q'[k-1]) / dt. The first call
// after a reset returns 0 (no difference yet).
template <typename Scalar, int N>
class AccelerationEstimator {
 public:
  void Configure(Scalar cutoff_hz) {
    cutoff_hz_ = cutoff_hz;
    step_dt_s_ = Scalar(0);
  }
  void Reset() {
    primed_ = false;
    estimate_.setZero();
  }

  const JointVector<Scalar, N>& Update(const JointVector<Scalar, N>& qd, Scalar dt_s) {
    if (primed_ && dt_s > Scalar(0)) {
      if (!(dt_s == step_dt_s_)) {  // the period is constant: one division and exp per change
        step_dt_s_ = dt_s;
        inverse_dt_per_s_ = Scalar(1) / dt_s;
        alpha_ = FirstOrderLagAlpha(cutoff_hz_, dt_s);
      }
      const JointVector<Scalar, N> raw = (qd - previous_) * inverse_dt_per_s_;
      estimate_ += alpha_ * (raw - estimate_);
    }
    previous_ = qd;
    primed_ = true;
    return estimate_;
  }
  const JointVector<Scalar, N>& estimate() const { return estimate_; }

 private:
  Scalar cutoff_hz_{20};
  Scalar step_dt_s_{0};         // the period alpha_ and inverse_dt_per_s_ are for [s]
  Scalar inverse_dt_per_s_{0};  // [1/s]
  Scalar alpha_{0};
  bool primed_ = false;
  JointVector<Scalar, N> previous_ = JointVector<Scalar, N>::Zero();
  JointVector<Scalar, N> estimate_ = JointVector<Scalar, N>::Zero();
};

// The cuff force [N, sensor frame] the law sees: the sample, optionally averaged with the one
// before (a zero at the Nyquist frequency for half a period of delay: 2.9 degrees at the 16 Hz
// exoskeleton-cuff mode at 1 kHz), then optionally through a first-order low-pass; and of that,
// a share w: f + w (filtered - f), w = 1 unless a law lowers it (the wearable law does while its
// oscillation monitor sees the exoskeleton-cuff mode grow, docs/control.md, item 11). The filter
// runs on every sample whatever w, so a share that comes back finds it current. The first sample
// after a reset passes unchanged: the filter starts where the force is, not at zero. A non-finite
// sample is returned as it is (the caller refuses it) and the filter starts again at the next
// finite one, so one bad sample cannot hold the output at NaN.
template <typename Scalar>
class CuffForceFilter {
 public:
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;

  void Configure(Scalar cutoff_hz, bool two_sample_mean = false) {
    cutoff_hz_ = cutoff_hz;
    two_sample_mean_ = two_sample_mean;
    step_dt_s_ = Scalar(0);
    Reset();
  }
  void Reset() {  // the whole filter again, from the next sample
    primed_ = false;
    weight_ = Scalar(1);
  }
  bool enabled() const { return two_sample_mean_ || cutoff_hz_ > Scalar(0); }
  // The filtered share w of the next outputs, clamped to [0, 1] (1 after a reset): 0 is the
  // sample, without the filter's delay.
  void set_weight(Scalar weight) { weight_ = Clamp(weight, Scalar(0), Scalar(1)); }

  // One sample [N] over the period dt [s].
  const Vector3& Update(const Vector3& force_n, Scalar dt_s) {
    if (!AllFinite3(force_n)) {
      primed_ = false;
      output_n_ = force_n;
      return output_n_;
    }
    return UpdateFinite(force_n, dt_s);
  }
  // Update() for a sample known to be finite (the feed-forward's: its measurements are checked).
  // A start (the first sample, or a period that is not positive) sets the states to the sample,
  // so the same loop passes it unchanged.
  const Vector3& UpdateFinite(const Vector3& force_n, Scalar dt_s) {
    const bool low_pass = cutoff_hz_ > Scalar(0);
    if (!primed_ || !(dt_s > Scalar(0))) {
      primed_ = true;
      previous_n_ = force_n;
      filtered_n_ = force_n;
    } else if (low_pass && !(dt_s == step_dt_s_)) {
      NewPeriod(dt_s);
    }
    if (two_sample_mean_ && low_pass) {  // the wearable law's: both in one pass
      for (int i = 0; i < 3; ++i) {
        const Scalar mean_n = Scalar(0.5) * (force_n[i] + previous_n_[i]);
        filtered_n_[i] = MulAdd(alpha_, mean_n - filtered_n_[i], filtered_n_[i]);
      }
    } else if (two_sample_mean_) {
      for (int i = 0; i < 3; ++i) {
        filtered_n_[i] = Scalar(0.5) * (force_n[i] + previous_n_[i]);
      }
    } else {
      for (int i = 0; i < 3; ++i) {
        filtered_n_[i] = MulAdd(alpha_, force_n[i] - filtered_n_[i], filtered_n_[i]);
      }
    }
    previous_n_ = force_n;
    if (weight_ == Scalar(1)) {
      return filtered_n_;
    }
    for (int i = 0; i < 3; ++i) {
      output_n_[i] = MulAdd(weight_, filtered_n_[i] - force_n[i], force_n[i]);
    }
    return output_n_;
  }

 private:
  static bool AllFinite3(const Vector3& v) {
    return IsFinite(v[0]) && IsFinite(v[1]) && IsFinite(v[2]);
  }

  // Out of line, for a call made once per change of the period: inlined into the tick's
  // evaluation, the fixed-point exponential of the filter's earlier Update cost the Cortex-M3
  // about 3 900 instructions a step (the inliner's budget went to it instead of the kinematics).
  // After skipped ticks it runs twice (the long step and the next), on the steps that follow an
  // overrun.
  [[gnu::noinline]] void NewPeriod(Scalar dt_s) {
    step_dt_s_ = dt_s;
    alpha_ = FirstOrderLagAlpha(cutoff_hz_, dt_s);
  }

  Scalar cutoff_hz_{0};
  Scalar step_dt_s_{0};  // the period alpha_ is for [s]
  Scalar alpha_{0};
  Scalar weight_{1};  // the filtered share of the output [1]
  bool two_sample_mean_ = false;
  bool primed_ = false;
  Vector3 previous_n_ = Vector3::Zero();  // the last finite sample [N]
  Vector3 filtered_n_ = Vector3::Zero();  // the mean, the low-pass's state, or both's [N]
  Vector3 output_n_ = Vector3::Zero();    // a share of the filter, or a refused sample [N]
};

// The wearable law's share of the cuff force's filter for the oscillation monitor's largest
// joint level [N m]: 1 up to the threshold, 0 from twice it, linear between. The filter's delay
// is what a growing exoskeleton-cuff mode cannot spare (docs/control.md, item 11).
template <typename Scalar>
class CuffForceFilterFade {
 public:
  void Configure(Scalar threshold_nm) {  // > 0
    threshold_nm_ = threshold_nm;
    inverse_threshold_per_nm_ = Scalar(1.0 / static_cast<double>(threshold_nm));
  }
  Scalar Share(Scalar level_nm) const {
    const Scalar excess_nm = level_nm - threshold_nm_;
    return excess_nm > Scalar(0)
               ? Scalar(1) - Clamp(excess_nm * inverse_threshold_per_nm_, Scalar(0), Scalar(1))
               : Scalar(1);
  }

 private:
  Scalar threshold_nm_{1};
  Scalar inverse_threshold_per_nm_{1};  // [1/(N m)]
};

}  // namespace exo::control
