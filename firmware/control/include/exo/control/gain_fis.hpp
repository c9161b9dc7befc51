// SPDX-License-Identifier: MIT
// The IT2 FIS that adapts the AFITSM switching gains (paper section 3.4: "the fuzzy input is the
// error"). The paper gives no membership functions; this is the documented choice
// (docs/control.md): one input, the joint's interaction-torque error e [N m], five Gaussian sets
// with uncertain mean (NB, NS, Z, PS, PB) centred at -2, -1, 0, 1, 2 times `error_scale_nm`, each
// mean uncertain by +/- 10 % of the scale, width 0.5 scale; rule i fires on set i.
#pragma once

#include "exo/control/it2_fis.hpp"

namespace exo::control {

constexpr int kGainFisSets = 5;
constexpr int kGainFisRules = 5;

template <typename Scalar, ReducerSet kReducers = kAllReducers>
using GainFis = It2Fis<Scalar, 1, kGainFisSets, kGainFisRules, kReducers>;

template <typename Scalar>
typename GainFis<Scalar>::Sets MakeGainFisSets(Scalar error_scale_nm) {
  typename GainFis<Scalar>::Sets sets{};
  for (int m = 0; m < kGainFisSets; ++m) {
    const Scalar centre = static_cast<Scalar>(m - 2) * error_scale_nm;
    const Scalar spread = Scalar(0.1) * error_scale_nm;
    sets[0][m] = It2Membership<Scalar>::GaussianUncertainMean(centre - spread, centre + spread,
                                                              Scalar(0.5) * error_scale_nm);
  }
  return sets;
}

inline GainFis<float>::Antecedents MakeGainFisRules() {
  GainFis<float>::Antecedents rules{};
  for (int j = 0; j < kGainFisRules; ++j) {
    rules[j][0] = static_cast<std::uint8_t>(j);
  }
  return rules;
}

}  // namespace exo::control
