// SPDX-License-Identifier: MIT
// The measurement filters of the model feed-forward (feedforward.hpp): the joint-acceleration
// estimate and the cuff force's low-pass. Both are first-order lags discretised exactly,
// alpha = 1 - exp(-2 pi fc dt), recomputed only when the period changes.
#pragma once

#include <Eigen/Core>

#include "exo/control/controller_types.hpp"
#include "exo/core/scalar.hpp"

namespace exo::control {

// alpha of a first-order lag with corner `cutoff_hz` sampled every `dt_s`.
template <typename Scalar>
Scalar FirstOrderLagAlpha(Scalar cutoff_hz, Scalar dt_s) {
  return Scalar(1) - Exp(-Scalar(2) * Scalar(3.14159265358979) * cutoff_hz * dt_s);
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

// The cuff force [N, sensor frame] through a first-order low-pass. The first sample after a reset
// passes unchanged: the filter starts where the force is, not at zero.
template <typename Scalar>
class CuffForceFilter {
 public:
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;

  void Configure(Scalar cutoff_hz) {
    cutoff_hz_ = cutoff_hz;
    step_dt_s_ = Scalar(0);
  }
  void Reset() { primed_ = false; }

  const Vector3& Update(const Vector3& force_n, Scalar dt_s) {
    if (!primed_ || !(dt_s > Scalar(0))) {
      filtered_n_ = force_n;
      primed_ = true;
      return filtered_n_;
    }
    if (!(dt_s == step_dt_s_)) {
      step_dt_s_ = dt_s;
      alpha_ = FirstOrderLagAlpha(cutoff_hz_, dt_s);
    }
    for (int i = 0; i < 3; ++i) {
      filtered_n_[i] = MulAdd(alpha_, force_n[i] - filtered_n_[i], filtered_n_[i]);
    }
    return filtered_n_;
  }

 private:
  Scalar cutoff_hz_{0};
  Scalar step_dt_s_{0};  // the period alpha_ is for [s]
  Scalar alpha_{0};
  bool primed_ = false;
  Vector3 filtered_n_ = Vector3::Zero();
};

}  // namespace exo::control
