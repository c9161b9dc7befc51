// SPDX-License-Identifier: MIT
// The parameters of an adaptive switching gain (adaptive_gain.hpp), apart from the algorithm so
// that parameter sets (sliding_mode_params.hpp) need not include it.
#pragma once

namespace exo::control {

template <typename Scalar>
struct AdaptiveGainParams {
  Scalar rate{1};           // eta [gain units / (|s|^p s)]
  Scalar surface_power{1};  // p: 1 for K1, 1.5 for K2
  Scalar gain_min{0};       // K_min >= 0
  Scalar gain_max{20};      // K_max > K_min
  Scalar initial_gain{10};  // K^ at reset: every centre starts at initial_gain / 2
  // The wearable law (0 and 0: the paper's): the drive is (eta/2) max(|s| - dead_zone, 0)^p, and
  // every centre relaxes towards initial_gain / 2 at leak_per_s (sigma-modification).
  Scalar dead_zone{0};   // [units of s]
  Scalar leak_per_s{0};  // [1/s]
};

}  // namespace exo::control
