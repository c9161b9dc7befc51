// SPDX-License-Identifier: MIT
// One interface for the seven controllers: configure a kind from a parameter struct, reset, and
// step(measurements, dt) -> torques + diagnostics. Every controller lives in the bank (no heap, no
// virtual dispatch, no placement tricks); only the selected one runs. RAM for N = 5: about 12 KiB
// in float, dominated by the twenty fractional operators of the FITSMC family.
#pragma once

#include <type_traits>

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
// firmware image carries kFirmwareReducers only); kControllers: the controllers compiled in (a
// board image carries its production controller only).
template <typename Scalar, int N, int kSections = 21, ReducerSet kReducers = kAllReducers,
          ControllerSet kControllers = kEveryController>
class Controller {
  static constexpr ControllerSet kSlidingFamily =
      ControllerBit(ControllerKind::kSmc) | ControllerBit(ControllerKind::kFitsmc) |
      ControllerBit(ControllerKind::kAfitsmc) | ControllerBit(ControllerKind::kAfitsmcPaper);
  static constexpr bool kSliding = (kControllers & kSlidingFamily) != 0;
  static constexpr bool kPassivity = Contains(kControllers, ControllerKind::kPassivity);
  static constexpr bool kAfsmc = Contains(kControllers, ControllerKind::kAfsmc);
  static constexpr bool kGravity = Contains(kControllers, ControllerKind::kGravity);
  static constexpr bool kAdmittance = Contains(kControllers, ControllerKind::kAdmittance);
  struct Absent {};  // a controller left out: no state
  template <bool kIn, typename T>
  using Slot = std::conditional_t<kIn, T, Absent>;

 public:
  Status Configure(ControllerKind kind, const model::Chain<Scalar, N>& nominal,
                   const ControllerParams<Scalar, N>& params) {
    Status status = Status::kInvalidArgument;
    if (!Contains(kControllers, kind)) {
      return status;  // not compiled into this image
    }
    switch (kind) {
      case ControllerKind::kSmc:
      case ControllerKind::kFitsmc:
      case ControllerKind::kAfitsmc:
      case ControllerKind::kAfitsmcPaper:
        if constexpr (kSliding) {
          status = sliding_.Configure(kind, nominal, params.feedforward, params.sliding);
        }
        break;
      case ControllerKind::kPassivity:
        if constexpr (kPassivity) {
          status = passivity_.Configure(nominal, params.feedforward, params.passivity);
        }
        break;
      case ControllerKind::kAfsmc:
        if constexpr (kAfsmc) status = afsmc_.Configure(nominal, params.feedforward, params.afsmc);
        break;
      case ControllerKind::kGravity:
        if constexpr (kGravity)
          status = gravity_.Configure(nominal, params.feedforward, NoParams{});
        break;
      case ControllerKind::kAdmittance:
        if constexpr (kAdmittance) {
          status = admittance_.Configure(nominal, params.feedforward, params.admittance);
        }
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
        if constexpr (kSliding) sliding_.Reset();
        break;
      case ControllerKind::kPassivity:
        if constexpr (kPassivity) passivity_.Reset();
        break;
      case ControllerKind::kAfsmc:
        if constexpr (kAfsmc) afsmc_.Reset();
        break;
      case ControllerKind::kGravity:
        if constexpr (kGravity) gravity_.Reset();
        break;
      case ControllerKind::kAdmittance:
        if constexpr (kAdmittance) admittance_.Reset();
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
        if constexpr (kSliding) return sliding_.Step(m, dt_s);
        break;
      case ControllerKind::kPassivity:
        if constexpr (kPassivity) return passivity_.Step(m, dt_s);
        break;
      case ControllerKind::kAfsmc:
        if constexpr (kAfsmc) return afsmc_.Step(m, dt_s);
        break;
      case ControllerKind::kGravity:
        if constexpr (kGravity) return gravity_.Step(m, dt_s);
        break;
      case ControllerKind::kAdmittance:
        if constexpr (kAdmittance) return admittance_.Step(m, dt_s);
        break;
    }
    return {};
  }

  ControllerKind kind() const { return kind_; }
  bool configured() const { return configured_; }

 private:
  ControllerKind kind_ = ControllerKind::kGravity;
  bool configured_ = false;
  Slot<kSliding, SlidingModeController<Scalar, N, kSections, kReducers>> sliding_;
  Slot<kPassivity, PassivityController<Scalar, N>> passivity_;
  Slot<kAfsmc, AfsmcController<Scalar, N>> afsmc_;
  Slot<kGravity, GravityCompensation<Scalar, N>> gravity_;
  Slot<kAdmittance, AdmittanceController<Scalar, N>> admittance_;
};

}  // namespace exo::control
