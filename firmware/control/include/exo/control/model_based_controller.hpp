// SPDX-License-Identifier: MIT
// The skeleton every controller shares, in one place (CRTP, no virtual dispatch):
//   Configure: transactional: the law's parameters, the feedforward's (the law may adjust them,
//              e.g. switch friction on) and the law's own parts are checked first, without
//              touching any state; only if all are valid are they committed and everything reset,
//              so a refused reconfiguration leaves the previous one running, state and all;
//   Step:      non-finite measurements or dt give zero torque and kNotFinite; the model terms of
//              the tick are evaluated once; the law computes the torque and its diagnostics; with
//              the passivity layer on, what the law adds to the model torque passes through the
//              layer (port_tank.hpp); the command is emitted (a non-finite one is refused, the
//              rest clamped to the limits).
// A law provides: static bool Valid(const Params&); optionally
// FeedforwardParams AdjustFeedforward(FeedforwardParams, const Params&) const (called after
// Valid), bool LawConfigurable(const Params&) const (the checks of its parts, no side effect),
// void ConfigureLaw() (the commit), JointVector PassiveTorque() const, void ResetLaw(); and
// JointVector Law(const Measurements&, const Feedforward&, Scalar dt_s, ControlOutput*) [N m].
#pragma once

#include "exo/control/controller_types.hpp"
#include "exo/control/feedforward.hpp"

namespace exo::control {

// The parameters of a law that has none.
struct NoParams {};

template <typename Derived, typename Scalar, int N, typename Params>
class ModelBasedController {
 public:
  Status Configure(const model::Chain<Scalar, N>& nominal,
                   const FeedforwardParams<Scalar, N>& feedforward, const Params& params) {
    if (!Derived::Valid(params)) {
      return Status::kInvalidArgument;
    }
    const FeedforwardParams<Scalar, N> adjusted = self().AdjustFeedforward(feedforward, params);
    if (!ModelFeedforward<Scalar, N>::Valid(adjusted) || !self().LawConfigurable(params)) {
      return Status::kInvalidArgument;
    }
    (void)feedforward_.Configure(nominal, adjusted);
    params_ = params;
    self().ConfigureLaw();
    Reset();
    return Status::kOk;
  }

  void Reset() {
    feedforward_.Reset();
    self().ResetLaw();
  }

  ControlOutput<Scalar, N> Step(const Measurements<Scalar, N>& m, Scalar dt_s) {
    ControlOutput<Scalar, N> out;
    if (InvalidInput(m, dt_s, &out)) {
      return out;
    }
    const Feedforward<Scalar, N> f = feedforward_.Evaluate(m, dt_s);
    out.error = f.error;
    JointVector<Scalar, N> torque_nm = self().Law(m, f, dt_s, &out);
    // A non-finite command skips the layer (Emit refuses it) so that it cannot enter the held part.
    if (feedforward_.port().enabled() && AllElementsFinite<Scalar>(torque_nm)) {
      // The law's passive terms (its damping) pass the layer untouched.
      const JointVector<Scalar, N> kept = f.model_torque + self().PassiveTorque();
      torque_nm = kept + feedforward_.port().Limit(torque_nm - kept, dt_s);
      out.port_energy_j = feedforward_.port().level_j();
      out.active_scale = f.active_scale;
    }
    feedforward_.Emit(torque_nm, &out);
    if (out.status != Status::kOk) {
      out.surface.setZero();  // a refused command reports nothing but its status
      out.gain1.setZero();
      out.gain2.setZero();
    }
    return out;
  }

  const Params& params() const { return params_; }

 protected:
  // Defaults for laws that need no hook.
  FeedforwardParams<Scalar, N> AdjustFeedforward(const FeedforwardParams<Scalar, N>& p,
                                                 const Params&) const {
    return p;
  }
  bool LawConfigurable(const Params&) const { return true; }
  // The part of the last Law() that only dissipates [N m], which the passivity layer leaves alone.
  JointVector<Scalar, N> PassiveTorque() const { return JointVector<Scalar, N>::Zero(); }
  void ConfigureLaw() {}
  void ResetLaw() {}

  ModelFeedforward<Scalar, N> feedforward_;
  Params params_{};

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
};

}  // namespace exo::control
