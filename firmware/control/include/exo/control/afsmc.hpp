// SPDX-License-Identifier: MIT
// Adaptive fuzzy sliding mode control, per joint. RECONSTRUCTION: the law of Esmaeili et al. 2018,
// the paper's baseline, was not available; this is the textbook structure the title names
// (docs/control.md):
//   s = e + lambda I[e],  I' = e - w_I I                   (integral sliding surface on e, leaky)
//   u = M q''^ + C q' + G + lambda I[e] + f^(q') + K^ sat(s / phi)
//   f^ = theta^T xi(q')      type-1 fuzzy approximator of the unmodelled joint torque (friction,
//                            model error): 5 Gaussian sets on the joint rate, normalised firing xi
//   theta' = gamma s xi - sigma theta,  K^' = gamma_k |s| - sigma (K^ - K^0)   (projected)
// The leaks (sigma-modification) are ours: without them a joint whose error stops responding to
// its own motion keeps what I, theta and K^ hold and drives on. Joint 5 does after a wall contact
// (its column of J is zero, so e_5 = -tau_d, zero outside the wall): the held torque ran it across
// its range; and K^ drifted to its limit over the endurance scenario (docs/control.md).
#pragma once

#include <array>
#include <cmath>

#include "exo/control/feedforward.hpp"
#include "exo/control/model_based_controller.hpp"

namespace exo::control {

template <typename Scalar>
struct AfsmcParams {
  Scalar lambda{0.75};  // [1/s]
  Scalar integral_limit_nms{50};
  Scalar boundary_layer_nm{0.2};  // phi
  Scalar rate_approximator{5};    // gamma [1/(N m s) per unit firing]
  Scalar rate_gain{2};            // gamma_k [1/s]
  Scalar gain_initial{0.5};       // K^ at reset [N m]
  Scalar gain_max{10};            // [N m]
  Scalar approximator_max_nm{5};  // |theta_j| bound
  Scalar rate_scale_rad_s{1};     // sets centred at -2..2 times this, width 0.5 times it
  // w_I: I forgets a steady error over 1 / w_I = 5 s, below the scenarios' motion (0.2 Hz and
  // up): a steady error still meets a DC gain of lambda / w_I = 3.75 in I alone. Slower (0.05)
  // left joint 5 running from a soft wall (k = 1 N m/rad) after 4.5 s (docs/control.md) [1/s].
  Scalar integral_leak_per_s{0.2};
  // sigma: theta decays to 0 and K^ to its initial value over 1 / sigma = 10 s once s is 0 [1/s].
  Scalar adaptation_leak_per_s{0.1};
};

template <typename Scalar, int N>
class AfsmcController
    : public ModelBasedController<AfsmcController<Scalar, N>, Scalar, N, AfsmcParams<Scalar>> {
  using Base = ModelBasedController<AfsmcController<Scalar, N>, Scalar, N, AfsmcParams<Scalar>>;
  friend Base;
  using Base::params_;

 public:
  static constexpr int kSets = 5;

 private:
  static bool Valid(const AfsmcParams<Scalar>& p) {
    return p.lambda >= Scalar(0) && p.boundary_layer_nm > Scalar(0) &&
           p.rate_approximator >= Scalar(0) && p.rate_gain >= Scalar(0) &&
           p.gain_initial >= Scalar(0) && p.gain_max >= p.gain_initial &&
           p.approximator_max_nm >= Scalar(0) && p.rate_scale_rad_s > Scalar(0) &&
           p.integral_limit_nms > Scalar(0) && p.integral_leak_per_s >= Scalar(0) &&
           p.adaptation_leak_per_s >= Scalar(0) &&
           // leak dt <= 1 at periods up to 10 ms: each step decays, none overshoots past 0
           p.integral_leak_per_s <= Scalar(100) && p.adaptation_leak_per_s <= Scalar(100) &&
           // w_I I stays inside Q11.20's +-2048 (a product out of range saturates, not wraps)
           p.integral_leak_per_s * p.integral_limit_nms <= Scalar(1000);
  }

  void ResetLaw() {
    integral_.setZero();
    gain_.setConstant(params_.gain_initial);
    for (auto& theta : theta_) {
      theta.fill(Scalar(0));
    }
  }

  JointVector<Scalar, N> Law(const Measurements<Scalar, N>& m, const Feedforward<Scalar, N>& f,
                             Scalar dt_s, ControlOutput<Scalar, N>* out) {
    JointVector<Scalar, N> u = f.model_torque;
    for (int i = 0; i < N; ++i) {
      const Scalar e = f.error[i];
      integral_[i] =
          Clamp(integral_[i] + (e - params_.integral_leak_per_s * integral_[i]) * dt_s -
                    LeakFloor(integral_[i], params_.integral_leak_per_s * integral_[i] * dt_s),
                -params_.integral_limit_nms, params_.integral_limit_nms);
      const Scalar s = e + params_.lambda * integral_[i];
      const std::array<Scalar, kSets> xi = Firing(m.qd[i]);
      Scalar approximation(0);
      for (int j = 0; j < kSets; ++j) {
        approximation += theta_[i][j] * xi[j];
      }
      const Scalar saturation = Clamp(s / params_.boundary_layer_nm, Scalar(-1), Scalar(1));
      u[i] += params_.lambda * integral_[i] + approximation + gain_[i] * saturation;
      for (int j = 0; j < kSets; ++j) {
        const Scalar theta_leak = params_.adaptation_leak_per_s * theta_[i][j];
        theta_[i][j] =
            Clamp(theta_[i][j] + dt_s * (params_.rate_approximator * s * xi[j] - theta_leak) -
                      LeakFloor(theta_[i][j], dt_s * theta_leak),
                  -params_.approximator_max_nm, params_.approximator_max_nm);
      }
      const Scalar gain_leak = params_.adaptation_leak_per_s * (gain_[i] - params_.gain_initial);
      gain_[i] = Clamp(gain_[i] + dt_s * (params_.rate_gain * Abs(s) - gain_leak) -
                           LeakFloor(gain_[i] - params_.gain_initial, dt_s * gain_leak),
                       Scalar(0), params_.gain_max);
      out->surface[i] = s;
      out->gain1[i] = gain_[i];
      out->gain2[i] = approximation;
    }
    return u;
  }

  // The leaks' last step toward 0 in fixed point: a decrement under half an LSB rounds to nothing
  // there and the decay would stop short of 0 (in Q11.20, I stalled at -0.0024 N m s, and s =
  // lambda I then kept theta and K^ up: a held -0.069 N m on joint 5, in the runaway's direction).
  // One LSB toward 0 instead. Nothing in floating point, where the decrement itself reaches 0
  // [units of x].
  static Scalar LeakFloor(Scalar x, Scalar decrement) {
    if constexpr (kIsFloatingPoint<Scalar>) {
      (void)x;
      (void)decrement;
      return Scalar(0);
    } else {
      if (decrement != Scalar(0) || x == Scalar(0)) return Scalar(0);
      return x > Scalar(0) ? Scalar::Epsilon() : -Scalar::Epsilon();
    }
  }

  // Normalised Gaussian firing on the joint rate; at least one set always fires (the outer sets
  // are one-sided), so the normalisation never divides by zero.
  std::array<Scalar, kSets> Firing(Scalar rate) const {
    std::array<Scalar, kSets> xi{};
    Scalar sum(0);
    const Scalar width = Scalar(0.5) * params_.rate_scale_rad_s;
    for (int j = 0; j < kSets; ++j) {
      const Scalar centre = static_cast<Scalar>(j - 2) * params_.rate_scale_rad_s;
      const bool beyond = (j == 0 && rate < centre) || (j == kSets - 1 && rate > centre);
      const Scalar z = (rate - centre) / width;
      xi[j] = beyond ? Scalar(1) : Exp(Scalar(-0.5) * z * z);
      sum += xi[j];
    }
    for (auto& x : xi) {
      x = sum > Scalar(0) ? x / sum : Scalar(1) / Scalar(kSets);
    }
    return xi;
  }

  JointVector<Scalar, N> integral_ = JointVector<Scalar, N>::Zero();
  JointVector<Scalar, N> gain_ = JointVector<Scalar, N>::Zero();
  std::array<std::array<Scalar, kSets>, N> theta_{};
};

}  // namespace exo::control
