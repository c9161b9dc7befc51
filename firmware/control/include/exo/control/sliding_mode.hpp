// SPDX-License-Identifier: MIT
// The paper's sliding-mode family, per joint, on the interaction error e = J^T f_c:
//   SMC     s = e + a1 I[e]                                    (eq. 22, I = integer integral)
//           u = M q''^ + C q' + G + a1 I[e] + K1 sgn(s)
//   FITSMC  s = e + a1 D^q1[e] + a2 D^q2[|e|^g sgn e]          (eq. 24)
//           u = M q''^ + C q' + G + a1 D^q1[e] + a2 D^q2[|e|^g sgn e]
//               + K1 sgn s + K2 |s|^0.5 sgn s + (K3^|s| - 1) sgn s      (eqs. 29-32)
//   AFITSMC-PAPER  FITSMC with K1, K2 adapted per joint by the IT2 FIS on e (eqs. 60-72)
//   AFITSMC  the wearable variant: the same surface, reaching law and FIS, with the feedback term
//            limited (conditional integration; SMC and FITSMC get the limit too), operators with a
//            finite memory, sat(s / phi) for sgn(s) with a bounded gain inside the layer and a
//            proportional share beyond it (reaching_law.hpp), a layer that widens and a cuff force
//            filter that fades while s oscillates (the oscillation monitor), a capped exponential
//            term, joint damping, gains that relax when |s| is inside a dead zone, operators fed e
//            plus the limited weak-direction boost of the cuff force, no inertia feed-forward, and
//            the passivity layer on the interaction port (docs/control.md)
// docs/control.md maps every term to the paper and lists the errata (the exponential term is read
// as (K3^|s| - 1) sgn(s); the printed (K3|s| - 1) is not odd and does not vanish at s = 0).
#pragma once

#include <array>
#include <cmath>

#include "exo/control/adaptive_gain.hpp"
#include "exo/control/feedforward.hpp"
#include "exo/control/gain_fis.hpp"
#include "exo/control/model_based_controller.hpp"
#include "exo/control/oscillation_monitor.hpp"
#include "exo/control/oustaloup_parallel.hpp"
#include "exo/control/reaching_law.hpp"
#include "exo/control/sliding_mode_params.hpp"
#include "exo/model/force_weighting.hpp"

namespace exo::control {

template <typename Scalar, int N, int kSections = 21, ReducerSet kReducers = kAllReducers>
class SlidingModeController
    : public ModelBasedController<SlidingModeController<Scalar, N, kSections, kReducers>, Scalar, N,
                                  SlidingModeParams<Scalar>> {
  using Base = ModelBasedController<SlidingModeController<Scalar, N, kSections, kReducers>, Scalar,
                                    N, SlidingModeParams<Scalar>>;
  friend Base;
  using Base::feedforward_;
  using Base::params_;

 public:
  Status Configure(ControllerKind kind, const model::Chain<Scalar, N>& nominal,
                   const FeedforwardParams<Scalar, N>& feedforward,
                   const SlidingModeParams<Scalar>& params) {
    if (kind != ControllerKind::kSmc && kind != ControllerKind::kFitsmc &&
        kind != ControllerKind::kAfitsmc && kind != ControllerKind::kAfitsmcPaper) {
      return Status::kInvalidArgument;
    }
    next_kind_ = kind;
    return Base::Configure(nominal, feedforward, params);
  }

 private:
  static bool Valid(const SlidingModeParams<Scalar>& params) { return ValidParams(params); }

  // The wearable law feeds forward its own inertia factor, filters the cuff force its own way and
  // runs behind the passivity layer.
  FeedforwardParams<Scalar, N> AdjustFeedforward(const FeedforwardParams<Scalar, N>& p,
                                                 const SlidingModeParams<Scalar>& params) const {
    FeedforwardParams<Scalar, N> adjusted = p;
    if (next_kind_ == ControllerKind::kAfitsmc) {
      adjusted.inertia_factor = params.wearable_inertia_factor;
      adjusted.force_cutoff_hz = params.wearable_force_cutoff_hz;
      adjusted.force_two_sample_mean = params.wearable_force_two_sample_mean;
      adjusted.port = params.port;
    }
    return adjusted;
  }

  // The parts' checks for next_kind_, before anything is changed.
  bool LawConfigurable(const SlidingModeParams<Scalar>& params) const {
    if (next_kind_ == ControllerKind::kAfitsmc && params.oscillation_monitor &&
        !OscillationSpec(params).Valid(N)) {
      return false;  // its N joints sample in turn: the spec must hold at N periods a sample
    }
    if (next_kind_ != ControllerKind::kSmc) {
      for (const double order : {params.order1, params.order2}) {
        if (Operator::Check(OperatorSpec(params, next_kind_, order)) != OustaloupCheck::kOk) {
          return false;
        }
      }
    }
    if (IsAdaptive(next_kind_)) {
      for (const auto& input_sets : MakeGainFisSets<Scalar>(params.fis_error_scale_nm)) {
        for (const auto& set : input_sets) {
          if (!set.Valid()) {
            return false;
          }
        }
      }
      if (!Gain::Valid(
              WearableAdaptation(params, next_kind_, params.adapt_k1, params.wearable_k1_initial),
              params.reducer) ||
          !Gain::Valid(
              WearableAdaptation(params, next_kind_, params.adapt_k2, params.wearable_k2_initial),
              params.reducer)) {
        return false;
      }
    }
    return true;
  }

  // The commit: every part was checked by LawConfigurable.
  void ConfigureLaw() {
    kind_ = next_kind_;
    for (int k = 0; k < kMaxCatchUpPeriods - 1; ++k) {
      catch_up_threshold_s_[k] = static_cast<Scalar>(params_.sample_time_s * (k + 1.5));
    }
    // Per-tick constants: no division in Law().
    const Scalar scale = Wearable() ? params_.feedback_scale : Scalar(1);
    alpha1_ = params_.alpha1 * scale;
    alpha2_ = params_.alpha2 * scale;
    reaching_.Configure(kind_ == ControllerKind::kSmc ? ReachingForm::kSign
                        : Wearable()                  ? ReachingForm::kWearable
                                                      : ReachingForm::kFractional,
                        params_);
    monitored_ = Wearable() && params_.oscillation_monitor;
    gamma_three_halves_ = params_.gamma == Scalar(1.5);
    filter_faded_ =
        monitored_ && params_.oscillation_fades_force_filter &&
        (params_.wearable_force_two_sample_mean || params_.wearable_force_cutoff_hz > Scalar(0));
    fade_.Configure(params_.force_filter_fade_threshold_nm);
    (void)monitor_.Configure(OscillationSpec(params_));
    weighted_ = Wearable() && params_.force_weighting_m > 0.0;
    if (weighted_) {
      weighting_ = model::ForceWeighting<Scalar>::Make(params_.force_weighting_m,
                                                       params_.force_weighting_damping_m);
    }
    const bool limited = kind_ != ControllerKind::kAfitsmcPaper;
    const Scalar wearable_bound = params_.alpha1 > Scalar(0)
                                      ? params_.feedback_limit_nm / params_.alpha1
                                      : params_.feedback_limit_nm;
    integral_bound_nms_ = limited && wearable_bound < params_.integral_limit_nms
                              ? wearable_bound
                              : params_.integral_limit_nms;
    // The exponential term's |s| capped where the term alone reaches the joint's torque limit (the
    // wearable law's: its exponential limit, scaled per joint as the baselines' joint-space gains:
    // joint 5 has a tenth of the others' inertia), and the outside-layer gain scaled the same way.
    const JointVector<Scalar, N> joint_scale = JointGainScale<Scalar, N>();
    for (int i = 0; i < N; ++i) {
      Scalar ceiling = feedforward_.params().torque_limit_nm[i];
      const Scalar wearable_ceiling = params_.exponential_limit_nm * joint_scale[i];
      if (Wearable() && wearable_ceiling < ceiling) {
        ceiling = wearable_ceiling;
      }
      exponential_cap_[i] = reaching_.ExponentialCap(ceiling);
      outside_layer_gain_[i] = Wearable() ? params_.outside_layer_gain * joint_scale[i] : Scalar(0);
    }
    if (kind_ != ControllerKind::kSmc) {
      for (int i = 0; i < N; ++i) {
        (void)operator1_[i].Configure(OperatorSpec(params_, kind_, params_.order1));
        (void)operator2_[i].Configure(OperatorSpec(params_, kind_, params_.order2));
      }
    }
    if (Adaptive()) {
      (void)firing_.Configure(params_.fis_error_scale_nm);
      for (int i = 0; i < N; ++i) {
        (void)gain1_[i].Configure(
            WearableAdaptation(params_, kind_, params_.adapt_k1, params_.wearable_k1_initial),
            params_.reducer);
        (void)gain2_[i].Configure(
            WearableAdaptation(params_, kind_, params_.adapt_k2, params_.wearable_k2_initial),
            params_.reducer);
      }
    }
  }

  JointVector<Scalar, N> PassiveTorque() const { return passive_nm_; }

  void ResetLaw() {
    passive_nm_.setZero();
    integral_.setZero();
    feedback_.setZero();
    saturation_sign_.setZero();
    null_space_damping_nm_.setZero();
    tick_ = 0;
    adaptation_elapsed_s_ = Scalar(0);
    monitor_.Reset();
    for (int i = 0; i < N; ++i) {
      operator1_[i].Reset();
      operator2_[i].Reset();
      (void)gain1_[i].Reset();
      (void)gain2_[i].Reset();
    }
  }

  JointVector<Scalar, N> Law(const Measurements<Scalar, N>& m, const Feedforward<Scalar, N>& f,
                             Scalar dt_s, ControlOutput<Scalar, N>* out) {
    JointVector<Scalar, N> u = f.model_torque;
    int periods = 1;  // operator samples this step covers: dt / sample time, rounded
    while (periods < kMaxCatchUpPeriods && dt_s > catch_up_threshold_s_[periods - 1]) {
      ++periods;
    }
    const bool limited = kind_ != ControllerKind::kAfitsmcPaper;
    const Scalar limit = params_.feedback_limit_nm;
    // What the integral and fractional operators integrate: e, or for the wearable law e with
    // the weak directions of a light cuff force raised. The surface and the FIS see e itself.
    JointVector<Scalar, N> integrated = f.error;
    JointVector<Scalar, N> damping_nm = JointVector<Scalar, N>::Zero();
    if (weighted_) {  // the wearable law with the force weighting
      const model::WeightedGram<Scalar, N> gram(feedforward_.jacobian(), weighting_);
      integrated += model::ScaledWithin(gram.Boost(f.force_base), params_.force_weighting_limit_nm);
      // The self-motion it damps builds over tenths of a second: computed with the gains (every
      // gain_update_divider ticks) and held in between.
      if (tick_ == 0) {
        null_space_damping_nm_ = params_.null_space_damping_nms * gram.NullSpaceVelocity(m.qd);
      }
      for (int i = 0; i < N; ++i) {  // b q' + the held null-space damping, fused in float
        damping_nm[i] = MulAdd(params_.joint_damping_nms, m.qd[i], null_space_damping_nm_[i]);
      }
    } else if (Wearable()) {
      damping_nm = params_.joint_damping_nms * m.qd;
    }
    passive_nm_ = -damping_nm;
    // Behind a faded passivity layer the law's output does not reach the joints: it integrates
    // and adapts nothing meanwhile, so the tank's refill does not release a wound-up push.
    const bool faded = f.active_scale < Scalar(1);
    const bool update_gains = Adaptive() && tick_ == 0;
    adaptation_elapsed_s_ += dt_s;
    const Scalar adaptation_period_s = adaptation_elapsed_s_;  // since the gains last moved
    if (update_gains) {
      adaptation_elapsed_s_ = Scalar(0);
    }
    for (int i = 0; i < N; ++i) {
      const Scalar e = f.error[i];
      Scalar feedback(0);
      if (kind_ == ControllerKind::kSmc) {
        integral_[i] = Clamp(integral_[i] + e * dt_s, -integral_bound_nms_, integral_bound_nms_);
        feedback = alpha1_ * integral_[i];
      } else {
        // Conditional integration: at the limit, an input that would push further is not fed; for
        // the wearable law also while the last command was saturated in the input's direction,
        // so the switching term's share of a saturated command winds nothing up either.
        const bool hold =
            limited &&
            (faded || (Abs(feedback_[i]) >= limit && integrated[i] * feedback_[i] > Scalar(0)) ||
             integrated[i] * saturation_sign_[i] > Scalar(0));
        const Scalar input = hold ? Scalar(0) : integrated[i];
        // After skipped ticks the operators advance every period since their last sample, with
        // this sample held (zero-order hold): their time is the loop's, not the step count.
        const Scalar shaped =
            gamma_three_halves_ ? SignedThreeHalves(input) : SignedPow(input, params_.gamma);
        Scalar integral1(0), integral2(0);
        for (int r = 0; r < periods; ++r) {
          integral1 = operator1_[i].Step(input);
          integral2 = operator2_[i].Step(shaped);
        }
        feedback = MulAdd(alpha2_, integral2, alpha1_ * integral1);  // fused in float
        if (limited) {
          feedback = Clamp(feedback, -limit, limit);
        }
        feedback_[i] = feedback;
      }
      const Scalar s = e + feedback;
      Scalar k1 = params_.k1;
      Scalar k2 = params_.k2;
      if (update_gains) {
        // The grid's firing is ordered (PrepareOrdered), and fired into place.
        typename Gain::PreparedFiring firing;
        firing_.Fire(e, &firing.lower, &firing.upper);
        Gain::CompleteOrdered(&firing);
        gain1_[i].Evaluate(firing);
        gain2_[i].Evaluate(firing);
      }
      if (Adaptive()) {
        k1 = gain1_[i].gain();
        k2 = gain2_[i].gain();
      }
      // The oscillation monitor's level as of the last step (its joints sample in turn, below).
      const Scalar level_nm = monitored_ ? monitor_.level_nm(i) : Scalar(0);
      const Scalar layer_nm = Wearable() ? reaching_.LayerWidth(k1, level_nm) : Scalar(0);
      u[i] += feedback +
              reaching_.Switching(s, k1, k2, exponential_cap_[i], layer_nm, outside_layer_gain_[i]);
      if (Wearable()) {
        u[i] -= damping_nm[i];
        const Scalar torque_limit = feedforward_.params().torque_limit_nm[i];
        saturation_sign_[i] =
            u[i] >= torque_limit ? Scalar(1) : (u[i] <= -torque_limit ? Scalar(-1) : Scalar(0));
      }
      if (update_gains && !faded) {  // the period is a sum of checked ones
        gain1_[i].AdaptFinite(s, adaptation_period_s);
        gain2_[i].AdaptFinite(s, adaptation_period_s);
      }
      out->surface[i] = s;
      out->gain1[i] = k1;
      out->gain2[i] = k2;
    }
    if (monitored_) {
      monitor_.SampleInTurn(out->surface, periods);
      if (filter_faded_) {  // for the next tick's cuff force
        feedforward_.set_force_filter_weight(fade_.Share(monitor_.largest_level_nm()));
      }
    }
    tick_ = tick_ + 1 >= params_.gain_update_divider ? 0 : tick_ + 1;
    return u;
  }

  using Gain = AdaptiveGain<Scalar, kGainFisRules, kReducers>;
  // The parallel form: the cascade's transfer function at two thirds of its cost on the M4F and
  // half on the M3 (docs/fractional.md).
  using Operator = ParallelFractionalOperator<Scalar, kSections>;

  static bool IsAdaptive(ControllerKind kind) {
    return kind == ControllerKind::kAfitsmc || kind == ControllerKind::kAfitsmcPaper;
  }
  bool Adaptive() const { return IsAdaptive(kind_); }
  bool Wearable() const { return kind_ == ControllerKind::kAfitsmc; }

  // A step after skipped ticks advances the operators by up to this many samples (the supervisor
  // trips long before: 3 consecutive misses by default).
  static constexpr int kMaxCatchUpPeriods = 8;

  // The per-tick scalars first and the large arrays last: Thumb-2 loads reach 1 KiB from a base
  // register, and the arrays take about 8 KiB.
  ControllerKind kind_ = ControllerKind::kFitsmc;
  ControllerKind next_kind_ = ControllerKind::kFitsmc;  // the kind being configured
  bool weighted_ = false;                               // the wearable law with the force weighting
  bool monitored_ = false;           // the wearable law with its oscillation monitor
  bool gamma_three_halves_ = false;  // gamma = 1.5 (the paper's)
  bool filter_faded_ = false;        // the monitor fades the cuff force's filter
  int tick_ = 0;
  Scalar adaptation_elapsed_s_{0};  // since the gains last adapted [s]
  Scalar alpha1_{0}, alpha2_{0};    // a1, a2 of the law in use
  Scalar integral_bound_nms_{0};    // SMC's integral clamp [N m s]
  std::array<Scalar, kMaxCatchUpPeriods - 1> catch_up_threshold_s_{};  // (k + 1.5) sample times [s]
  ReachingLaw<Scalar> reaching_{};
  model::ForceWeighting<Scalar> weighting_{};
  GainFisFiring<Scalar> firing_;  // the FIS's firing; the gains reduce it with their centres
  JointVector<Scalar, N> integral_ = JointVector<Scalar, N>::Zero();
  JointVector<Scalar, N> feedback_ = JointVector<Scalar, N>::Zero();  // last fractional term [N m]
  JointVector<Scalar, N> exponential_cap_ = JointVector<Scalar, N>::Zero();
  JointVector<Scalar, N> outside_layer_gain_ = JointVector<Scalar, N>::Zero();     // per joint [1]
  JointVector<Scalar, N> null_space_damping_nm_ = JointVector<Scalar, N>::Zero();  // held [N m]
  JointVector<Scalar, N> passive_nm_ = JointVector<Scalar, N>::Zero();  // -damping of the tick
  // The wearable law's last command per joint: +1 or -1 at its torque limit, else 0.
  JointVector<Scalar, N> saturation_sign_ = JointVector<Scalar, N>::Zero();
  OscillationMonitor<Scalar, N> monitor_{};  // per tick: before the large arrays
  CuffForceFilterFade<Scalar> fade_{};
  std::array<Operator, N> operator1_{};
  std::array<Operator, N> operator2_{};
  std::array<Gain, N> gain1_{};
  std::array<Gain, N> gain2_{};
};

}  // namespace exo::control
