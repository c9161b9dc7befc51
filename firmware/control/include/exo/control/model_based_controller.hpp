// SPDX-License-Identifier: MIT
// The skeleton every controller shares, in one place (CRTP, no virtual dispatch):
//   Configure: the law checks its parameters, the model feedforward is configured (the law may
//              adjust its parameters, e.g. switch friction on), the parameters are kept, the law
//              configures its own parts, then everything is reset;
//   Step:      non-finite measurements or dt give zero torque and kNotFinite; the model terms of
//              the tick are evaluated once; the law computes the torque and its diagnostics; the
//              command is emitted (a non-finite one is refused, the rest clamped to the limits).
// A law provides: static bool Valid(const Params&); optionally
// static FeedforwardParams AdjustFeedforward(FeedforwardParams), Status ConfigureLaw(),
// void ResetLaw(); and JointVector Law(const Measurements&, const Feedforward&, Scalar dt_s,
// ControlOutput*) [N m].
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
    Status status = feedforward_.Configure(nominal, Derived::AdjustFeedforward(feedforward));
    if (status != Status::kOk) {
      return status;
    }
    params_ = params;
    status = self().ConfigureLaw();
    if (status != Status::kOk) {
      return status;
    }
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
    const JointVector<Scalar, N> torque_nm = self().Law(m, f, dt_s, &out);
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
  static FeedforwardParams<Scalar, N> AdjustFeedforward(const FeedforwardParams<Scalar, N>& p) {
    return p;
  }
  Status ConfigureLaw() { return Status::kOk; }
  void ResetLaw() {}

  ModelFeedforward<Scalar, N> feedforward_;
  Params params_{};

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
};

}  // namespace exo::control
