// SPDX-License-Identifier: MIT
// The parameters of the sliding-mode family (sliding_mode.hpp), the paper's values by default, and
// the parts' parameters derived from them; the wearable AFITSMC's own choices are explained in
// docs/control.md, "The wearable law".
#pragma once

#include "exo/control/adaptive_gain_params.hpp"
#include "exo/control/controller_types.hpp"
#include "exo/control/it2_rule_base.hpp"
#include "exo/control/oscillation_monitor.hpp"
#include "exo/control/oustaloup.hpp"
#include "exo/control/port_tank.hpp"
#include "exo/model/force_weighting.hpp"

namespace exo::control {

template <typename Scalar>
struct SlidingModeParams {
  // Surface (paper section 4: a1 = 0.75, a2 = 1.45, q1 = -0.5, q2 = -0.8, gamma = 1.5).
  Scalar alpha1{0.75};
  Scalar alpha2{1.45};
  double order1 = -0.5;
  double order2 = -0.8;
  Scalar gamma{1.5};
  int sections = 21;  // FOMCON N = 10
  double band_low_rad_s = 1e-3;
  double band_high_rad_s = 1e3;
  double sample_time_s = 1e-3;  // control period the operators are designed for
  // Reaching law (K1 = 10, K2 = 5, K3 = 2). SMC uses K1 only.
  Scalar k1{10};
  Scalar k2{5};
  Scalar k3{2};
  // Integer integral of SMC: clamped to +/- this [N m s].
  Scalar integral_limit_nms{50};
  // Anti-windup of SMC, FITSMC and the wearable AFITSMC (not of afitsmc-paper): the integral or
  // fractional feedback term a1 I[e] (SMC), a1 D^q1[e] + a2 D^q2[...] (FITSMC family) never exceeds
  // this [N m]; while it is at the limit, the operators integrate only what brings it back
  // (conditional integration). Below every joint's torque limit; 1e3 gives the paper's law.
  Scalar feedback_limit_nm{6};
  // The wearable AFITSMC only (docs/control.md):
  //   boundary layer phi [N m]: the switching uses sat(s / phi) instead of sgn(s);
  //   memory band edge [rad/s]: the fractional operators are designed on [this, band_high], so
  //     they forget a push within about 1 / this seconds instead of 1000 s;
  //   feedback scale: a1 and a2 are multiplied by it, because a boundary layer lowers the
  //     switching term's gain near s = 0 and the fractional term takes over that work;
  //   dead zone [N m] and leak [1/s] of the gain adaptation: the gains grow only with the part of
  //     |s| above the dead zone and relax towards their initial value at the leak rate;
  //   initial K1 and K2 (the gains at reset, where the leak takes them back; the paper's 0.5):
  //     with phi they set the small-signal force gain K1 / phi (4.35). A wider layer with a
  //     proportionally larger K1 keeps that gain and answers the start of a motion harder, and a
  //     wider one alone buzzes less but feels heavier; both were measured and not shipped
  //     (docs/control.md, "The wearable law, re-derived", items 9 and 11).
  Scalar boundary_layer_nm{0.115};
  double memory_band_low_rad_s = 1.0;
  Scalar feedback_scale{1.33};
  Scalar adapt_dead_zone_nm{0.05};
  Scalar adapt_leak_per_s{0.2};
  Scalar wearable_k1_initial{0.5};
  Scalar wearable_k2_initial{0.5};
  //   force weighting mu and lambda [m] and its limit [N m] (model/force_weighting.hpp): the
  //     operators integrate e + (mu^2 - lambda^2) J^T (J J^T + lambda^2 I)^-1 f_c, scaled down as a
  //     whole until no joint's share exceeds the limit, which raises the part of a light cuff force
  //     that a near-singular pose hides from J^T f_c; mu = 0 switches it off.
  double force_weighting_m = 0.2;
  double force_weighting_damping_m = 0.02;
  Scalar force_weighting_limit_nm{0.05};
  // AFITSMC: adaptation of K1 (p = 1) and K2 (p = 1.5), and the FIS on e.
  AdaptiveGainParams<Scalar> adapt_k1{Scalar(5), Scalar(1), Scalar(0), Scalar(20), Scalar(0.5)};
  AdaptiveGainParams<Scalar> adapt_k2{Scalar(5), Scalar(1.5), Scalar(0), Scalar(10), Scalar(0.5)};
  Scalar fis_error_scale_nm{1};
  TypeReducer reducer = TypeReducer::kPaper;
  // The wearable AFITSMC's interaction-stability choices (docs/control.md, "The wearable law,
  // re-derived"):
  //   inertia factor: kappa of the model feed-forward for this law; the acceleration fed back
  //     through the inertia is what made the cuff's mode unstable with a lightly damped cuff, so 0;
  //   joint damping [N m s/rad]: -b q' added to the law, a passive term that damps the
  //     exoskeleton-cuff mode the boundary layer's gain excites;
  //   null-space damping [N m s/rad]: -b_n (q' - J^T (J J^T + lambda^2 I)^-1 J q'), on the joint
  //     motion the cuff does not move with: the wearer cannot feel it and nothing else holds it
  //     (five joints, three force directions), so without it the arm drifts through the elbow's
  //     singularity at the joints' speed limit;
  //   force gain limit [1]: inside the boundary layer the switching is a proportional gain
  //     K1 / phi on s; the layer widens as K1 adapts so that this gain never exceeds the limit;
  //   exponential limit [N m]: the term (K3^|s| - 1) never exceeds it on joints 1-4, nor a fifth
  //     of it on joint 5 (JointGainScale; alone the term would saturate a motor at |s| = 4.25 N m).
  //     The cap binds only where |s| >= ln(1 + cap) / ln K3 (2.8 N m at 6, 1.1 on joint 5), far
  //     outside the boundary layer, so it sets the law's answer to a large error (the start of a
  //     motion) and nothing of its small-signal gain;
  //   force cutoff [Hz] and two-sample mean: the filter on the cuff force (FeedforwardParams::
  //     force_cutoff_hz, force_two_sample_mean) for this law, the mean then a 120 Hz low-pass:
  //     the sensor's noise through K1 / phi is what the motors buzz with (item 11). With
  //     `oscillation_fades_force_filter` the monitor fades the filter out as the largest joint
  //     level goes from `force_filter_fade_threshold_nm` [N m] to twice it, because its delay
  //     (about 10 degrees at the 16 Hz cuff mode) is what a lightly damped cuff's growing mode
  //     cannot spare;
  //   port: the passivity layer on the interaction port (port_tank.hpp).
  Scalar wearable_inertia_factor{0};
  Scalar wearable_force_cutoff_hz{120};
  bool wearable_force_two_sample_mean = true;
  bool oscillation_fades_force_filter = true;
  Scalar force_filter_fade_threshold_nm{0.03};
  Scalar joint_damping_nms{0.02};
  Scalar null_space_damping_nms{0.5};
  Scalar force_gain_limit{60};
  Scalar exponential_limit_nm{6};  // the feedback limit, a third of an AK80-9's torque
  //   outside-layer gain [1] and width [N m]: beyond the boundary layer the switching adds
  //     g (|s| - phi), the excess clamped to the width (at most g times it, 5 N m), on joints 1-4
  //     (JointGainScale of it on joint 5). Without it the switching's secant gain falls as
  //     K1 / |s| outside the layer, and the start of a motion (|s| of 0.3-1.5 N m) is answered
  //     at a fraction of the layer's gain that falls with |s|. Inside the layer it adds nothing,
  //     so the small-signal gain, the linearisation, the sensor noise's path and the felt mass
  //     are those without it;
  //   oscillation monitor (oscillation_monitor.hpp): while the mean |s| above the corner exceeds
  //     the threshold [N m] on a joint, that joint's layer widens, and from twice the threshold
  //     on its gain inside the layer, K1 / layer, is at most K1(0) / phi times threshold / level
  //     (ReachingLaw::LayerWidth). The cuff mode a lightly damped cuff leaves unstable then stops
  //     growing where its level is about the threshold instead of at the motors' limits; below
  //     the threshold nothing changes. Without it the outside-layer gain makes those cases worse.
  Scalar outside_layer_gain{5};
  Scalar outside_layer_width_nm{1};
  bool oscillation_monitor = true;
  Scalar oscillation_threshold_nm{0.05};
  double oscillation_corner_hz = OscillationMonitorSpec{}.corner_hz;
  double oscillation_time_constant_s = OscillationMonitorSpec{}.time_constant_s;
  PortTankParams<Scalar> port{true, Scalar(0.5), Scalar(0.1), Scalar(0.5)};
  // AFITSMC: the FIS and the adaptation run every `gain_update_divider` ticks (integrating the
  // time since their last run) and the gains are held in between; 1 = every tick (the paper). A
  // divider of 4 cuts the Cortex-M4F cost of a step by about 40 % (docs/performance.md).
  int gain_update_divider = 1;
};

// The wearable law's oscillation monitor for these parameters.
template <typename Scalar>
OscillationMonitorSpec OscillationSpec(const SlidingModeParams<Scalar>& params) {
  return OscillationMonitorSpec{params.oscillation_corner_hz, params.oscillation_time_constant_s,
                                params.sample_time_s};
}

// Whether a parameter set is one the family can run (before the parts' own checks).
template <typename Scalar>
bool ValidParams(const SlidingModeParams<Scalar>& params) {
  return params.alpha1 >= Scalar(0) && params.alpha2 >= Scalar(0) && params.gamma > Scalar(0) &&
         params.gamma < Scalar(2) && params.k1 >= Scalar(0) && params.k2 >= Scalar(0) &&
         params.k3 >= Scalar(1) && params.integral_limit_nms > Scalar(0) &&
         params.fis_error_scale_nm > Scalar(0) && params.gain_update_divider >= 1 &&
         params.feedback_limit_nm > Scalar(0) && params.boundary_layer_nm > Scalar(0) &&
         params.memory_band_low_rad_s > 0 && params.feedback_scale > Scalar(0) &&
         params.memory_band_low_rad_s < params.band_high_rad_s &&
         params.adapt_dead_zone_nm >= Scalar(0) && params.adapt_leak_per_s >= Scalar(0) &&
         params.wearable_inertia_factor >= Scalar(0) &&
         params.wearable_force_cutoff_hz >= Scalar(0) && params.joint_damping_nms >= Scalar(0) &&
         params.null_space_damping_nms >= Scalar(0) && params.force_gain_limit > Scalar(0) &&
         params.exponential_limit_nm > Scalar(0) && params.outside_layer_gain >= Scalar(0) &&
         params.outside_layer_width_nm >= Scalar(0) &&
         params.oscillation_threshold_nm > Scalar(0) && params.wearable_k1_initial > Scalar(0) &&
         params.force_filter_fade_threshold_nm > Scalar(0) &&
         OscillationSpec(params).Valid(1) &&  // at N joints a turn, with the monitor on: the law's
         (params.force_weighting_m == 0.0 ||
          (model::ForceWeighting<Scalar>::Valid(params.force_weighting_m,
                                                params.force_weighting_damping_m) &&
           params.force_weighting_limit_nm > Scalar(0)));
}

// The parts' parameters as a law of the family uses them (kind: smc, fitsmc, afitsmc or
// afitsmc-paper). The wearable law adapts with a dead zone and a leak from its own initial gain
// (wearable_initial_gain); the paper's with neither, from the paper's.
template <typename Scalar>
AdaptiveGainParams<Scalar> WearableAdaptation(const SlidingModeParams<Scalar>& params,
                                              ControllerKind kind, AdaptiveGainParams<Scalar> p,
                                              Scalar wearable_initial_gain) {
  if (kind == ControllerKind::kAfitsmc) {
    p.dead_zone = params.adapt_dead_zone_nm;
    p.leak_per_s = params.adapt_leak_per_s;
    p.initial_gain = wearable_initial_gain;
  }
  return p;
}

// A fractional operator of order `order`: the wearable law's on its memory band.
template <typename Scalar>
OustaloupSpec OperatorSpec(const SlidingModeParams<Scalar>& params, ControllerKind kind,
                           double order) {
  return OustaloupSpec{
      order,
      params.sections,
      kind == ControllerKind::kAfitsmc ? params.memory_band_low_rad_s : params.band_low_rad_s,
      params.band_high_rad_s,
      params.sample_time_s,
      Discretization::kTustin};
}

}  // namespace exo::control
