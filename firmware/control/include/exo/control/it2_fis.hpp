// SPDX-License-Identifier: MIT
// An interval type-2 fuzzy inference system of fixed capacity: kInputs inputs with kSets IT2 sets
// each, kRules rules (one antecedent set per input), centre-of-sets consequents, and a chosen type
// reducer. Configuration checks everything once; Evaluate() is bounded and allocation-free.
#pragma once

#include <array>
#include <cstdint>

#include "exo/control/it2_membership.hpp"
#include "exo/control/it2_type_reduction.hpp"
#include "exo/status.hpp"

namespace exo::control {

template <typename Scalar, int kInputs, int kSets, int kRules, ReducerSet kReducers = kAllReducers>
class It2Fis {
 public:
  using Sets = std::array<std::array<It2Membership<Scalar>, kSets>, kInputs>;
  using Antecedents = std::array<std::array<std::uint8_t, kInputs>, kRules>;
  using Inputs = std::array<Scalar, kInputs>;
  using Firing = std::array<Scalar, kRules>;
  using Result = Reduction<Scalar, kRules>;

  Status Configure(const Sets& sets, const Antecedents& antecedents,
                   const std::array<Scalar, kRules>& consequent_lower,
                   const std::array<Scalar, kRules>& consequent_upper, TypeReducer reducer,
                   const Scalar* omega = nullptr) {
    for (const auto& input_sets : sets) {
      for (const auto& set : input_sets) {
        if (!set.Valid()) {
          return Status::kInvalidArgument;
        }
      }
    }
    for (const auto& rule : antecedents) {
      for (const std::uint8_t set_index : rule) {
        if (set_index >= kSets) {
          return Status::kOutOfRange;
        }
      }
    }
    if (!CentreOfSets<Scalar, kRules, kReducers>::Supports(reducer)) {
      return Status::kInvalidArgument;  // not compiled into this object
    }
    const Status status =
        rules_.Configure(consequent_lower.data(), consequent_upper.data(), kRules, omega);
    if (status != Status::kOk) {
      return status;
    }
    sets_ = sets;
    antecedents_ = antecedents;
    reducer_ = reducer;
    return Status::kOk;
  }

  // Firing intervals of every rule for crisp inputs (product t-norm).
  void Fire(const Inputs& inputs, Firing* lower, Firing* upper) const {
    FiringIntervals<Scalar, kInputs, kSets, kRules>(sets_, antecedents_, inputs, lower, upper);
  }

  Result Evaluate(const Inputs& inputs) const {
    Firing lower;
    Firing upper;
    Fire(inputs, &lower, &upper);
    return rules_.Reduce(reducer_, lower, upper);
  }

  TypeReducer reducer() const { return reducer_; }
  const CentreOfSets<Scalar, kRules, kReducers>& rule_base() const { return rules_; }

 private:
  Sets sets_{};
  Antecedents antecedents_{};
  CentreOfSets<Scalar, kRules, kReducers> rules_;
  TypeReducer reducer_ = TypeReducer::kPaper;
};

}  // namespace exo::control
