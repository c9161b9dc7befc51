// SPDX-License-Identifier: MIT
// One interface for the seven controllers: configure a kind from a parameter struct, reset, and
// step(measurements, dt) -> torques + diagnostics. Every controller lives in the bank (no heap, no
// virtual dispatch, no placement tricks); only the selected one runs. RAM for N = 5: about 12 KiB
// in float, dominated by the twenty fractional operators of the FITSMC family.
#pragma once

#include "exo/control/afsmc.hpp"
#include "exo/control/controller_types.hpp"
#include "exo/control/passivity.hpp"
#include "exo/control/reference_controllers.hpp"
#include "exo/control/sliding_mode.hpp"

namespace exo::control {

template <typename Scalar, int N>
struct ControllerParams {
  FeedforwardParams<Scalar, N> feedforward{};
  SlidingModeParams<Scalar> sliding{};
  PassivityParams<Scalar, N> passivity{};
  AfsmcParams<Scalar> afsmc{};
  AdmittanceParams<Scalar, N> admittance{};
};

// kSections: the fractional operators' capacity; kReducers: the type reducers compiled in (the
// firmware image carries kFirmwareReducers only).
template <typename Scalar, int N, int kSections = 21, ReducerSet kReducers = kAllReducers>
class Controller {
 public:
  Status Configure(ControllerKind kind, const model::Chain<Scalar, N>& nominal,
                   const ControllerParams<Scalar, N>& params) {
    Status status = Status::kInvalidArgument;
    switch (kind) {
      case ControllerKind::kSmc:
      case ControllerKind::kFitsmc:
      case ControllerKind::kAfitsmc:
      case ControllerKind::kAfitsmcPaper:
        status = sliding_.Configure(kind, nominal, params.feedforward, params.sliding);
        break;
      case ControllerKind::kPassivity:
        status = passivity_.Configure(nominal, params.feedforward, params.passivity);
        break;
      case ControllerKind::kAfsmc:
        status = afsmc_.Configure(nominal, params.feedforward, params.afsmc);
        break;
      case ControllerKind::kGravity:
        status = gravity_.Configure(nominal, params.feedforward, NoParams{});
        break;
      case ControllerKind::kAdmittance:
        status = admittance_.Configure(nominal, params.feedforward, params.admittance);
        break;
    }
    if (status == Status::kOk) {
      kind_ = kind;
      configured_ = true;
    }
    return status;
  }

  void Reset() {
    switch (kind_) {
      case ControllerKind::kSmc:
      case ControllerKind::kFitsmc:
      case ControllerKind::kAfitsmc:
      case ControllerKind::kAfitsmcPaper:
        sliding_.Reset();
        break;
      case ControllerKind::kPassivity:
        passivity_.Reset();
        break;
      case ControllerKind::kAfsmc:
        afsmc_.Reset();
        break;
      case ControllerKind::kGravity:
        gravity_.Reset();
        break;
      case ControllerKind::kAdmittance:
        admittance_.Reset();
        break;
    }
  }

  // Unconfigured: zero torque and kFailedPrecondition.
  ControlOutput<Scalar, N> Step(const Measurements<Scalar, N>& m, Scalar dt_s) {
    if (!configured_) {
      ControlOutput<Scalar, N> out;
      out.status = Status::kFailedPrecondition;
      return out;
    }
    switch (kind_) {
      case ControllerKind::kSmc:
      case ControllerKind::kFitsmc:
      case ControllerKind::kAfitsmc:
      case ControllerKind::kAfitsmcPaper:
        return sliding_.Step(m, dt_s);
      case ControllerKind::kPassivity:
        return passivity_.Step(m, dt_s);
      case ControllerKind::kAfsmc:
        return afsmc_.Step(m, dt_s);
      case ControllerKind::kGravity:
        return gravity_.Step(m, dt_s);
      case ControllerKind::kAdmittance:
        return admittance_.Step(m, dt_s);
    }
    return {};
  }

  ControllerKind kind() const { return kind_; }
  bool configured() const { return configured_; }

 private:
  ControllerKind kind_ = ControllerKind::kGravity;
  bool configured_ = false;
  SlidingModeController<Scalar, N, kSections, kReducers> sliding_;
  PassivityController<Scalar, N> passivity_;
  AfsmcController<Scalar, N> afsmc_;
  GravityCompensation<Scalar, N> gravity_;
  AdmittanceController<Scalar, N> admittance_;
};

}  // namespace exo::control
