// SPDX-License-Identifier: MIT
// The fractional operator in fixed point (Fixed<F> inputs and outputs): the same residual-form
// sections as oustaloup.hpp, with the precision a 1000 s memory needs. A 32-bit Q31 state loses
// tens of percent within 100 s (docs/fractional.md), so here:
//   - the cascade runs in 64-bit Q40 (resolution 9e-13, range +-8.4e6): states, section inputs
//     and outputs, from the operator's input to its output;
//   - every coefficient is a normalised 30-bit mantissa with its own shift (block floating
//     point), so delta = 2p/(c + p) ~ 1e-6 of the slowest section keeps 9 significant digits
//     where a Q1.31 constant would keep 4;
//   - a product is exact: the 64 x 30-bit product is formed from two 32 x 32-bit multiplies
//     (no 128-bit type on a 32-bit core) and floored once.
// Error against the double realisation: tests/unit/control/oustaloup_fixed_test.cpp.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

#include "exo/core/fixed.hpp"

namespace exo::control {

namespace fixed_operator {

inline constexpr int kStateFraction = 40;

// value = mantissa 2^-shift, |mantissa| in [2^29, 2^30]; 0 is {0, 0}.
struct Coefficient {
  std::int32_t mantissa = 0;
  int shift = 0;
};

// Refuses (returns false) values outside [2^-60, 2^29), which no section of a valid band needs.
inline bool MakeCoefficient(double value, Coefficient* c) {
  if (value == 0.0) {
    *c = {};
    return true;
  }
  int exponent = 0;
  const double fraction = std::frexp(value, &exponent);  // value = fraction 2^exponent
  const int shift = 30 - exponent;
  if (!(std::isfinite(value)) || shift < 1 || shift > 90) {
    return false;
  }
  c->mantissa = static_cast<std::int32_t>(std::lround(fraction * 1073741824.0));
  c->shift = shift;
  return true;
}

// floor(v c) for a Q40 value v, exact: v = high 2^32 + low, both halves times the mantissa.
constexpr std::int64_t Scale(std::int64_t v, Coefficient c) {
  const std::int64_t high = (v >> 32) * c.mantissa;
  const std::int64_t low = static_cast<std::int64_t>(static_cast<std::uint32_t>(v)) * c.mantissa;
  const std::int64_t upper = high + (low >> 32);  // v m = upper 2^32 + (low mod 2^32)
  if (c.shift >= 32) {
    return upper >> (c.shift - 32);  // shift <= 90: at most 58
  }
  const std::int64_t low_bits = low & 0xFFFFFFFFLL;
  return upper * (std::int64_t{1} << (32 - c.shift)) + (low_bits >> c.shift);
}

}  // namespace fixed_operator

template <int F, int kMaxSections, bool kCompensated>
class FractionalOperator<Fixed<F>, kMaxSections, kCompensated> {
  static_assert(kMaxSections >= 1, "capacity must be at least one section");
  using Scalar = Fixed<F>;
  using Coefficient = fixed_operator::Coefficient;
  static constexpr int kToState = fixed_operator::kStateFraction - F;

 public:
  OustaloupCheck Configure(const OustaloupSpec& spec) {
    std::array<Section, kMaxSections> sections{};
    double input_gain = 1.0;
    const OustaloupCheck check = DiscretizeOustaloup<kMaxSections>(
        spec, &input_gain, [&sections](int k, const SectionCoefficients& c) {
          return fixed_operator::MakeCoefficient(c.beta, &sections[k].beta) &&
                 fixed_operator::MakeCoefficient(c.delta, &sections[k].delta) &&
                 fixed_operator::MakeCoefficient(c.residue, &sections[k].residue);
        });
    Coefficient gain;
    if (check != OustaloupCheck::kOk) {
      return check;
    }
    if (!fixed_operator::MakeCoefficient(input_gain, &gain)) {
      return OustaloupCheck::kBandInvalid;
    }
    coefficients_ = sections;
    input_gain_ = gain;
    sections_ = spec.sections;
    tustin_ = spec.discretization == Discretization::kTustin;
    Reset();
    return OustaloupCheck::kOk;
  }

  void Reset() {
    for (auto& state : states_) {
      state = SectionState{};
    }
    output_ = Scalar(0);
  }

  // One sample, O(M). Fixed-point inputs are always finite: nothing is refused.
  Scalar Step(Scalar input) {
    std::int64_t x = fixed_operator::Scale(
        static_cast<std::int64_t>(input.raw()) * (std::int64_t{1} << kToState), input_gain_);
    x = oustaloup_detail::StepCascade<SectionKernel, kMaxSections>(x, sections_, tustin_,
                                                                   coefficients_, states_);
    const std::int64_t rounded = (x + (std::int64_t{1} << (kToState - 1))) >> kToState;
    output_ = Scalar::FromRaw(Scalar::Saturate(rounded));
    return output_;
  }

  Scalar output() const { return output_; }
  int sections() const { return sections_; }
  std::uint32_t refused_inputs() const { return 0; }

 private:
  struct Section {
    Coefficient beta;
    Coefficient delta;
    Coefficient residue;
  };
  struct SectionState {
    std::int64_t previous_input = 0;  // Q40
    std::int64_t v = 0;               // Q40
  };

  // One section on its Q40 input x, returning its Q40 output: a pure function of its coefficients
  // and state, for the cascade shared with the floating-point realisation (StepCascade).
  struct SectionKernel {
    template <bool kTustin>
    static std::int64_t StepSection(const Section& c, SectionState& s, std::int64_t x) {
      const std::int64_t drive =
          kTustin ? fixed_operator::Scale(x + s.previous_input, c.beta) : s.previous_input;
      s.v += drive - fixed_operator::Scale(s.v, c.delta);
      s.previous_input = x;
      return x + fixed_operator::Scale(s.v, c.residue);
    }
  };

  std::array<Section, kMaxSections> coefficients_{};
  std::array<SectionState, kMaxSections> states_{};
  Coefficient input_gain_{};
  Scalar output_{0};
  int sections_ = 0;
  bool tustin_ = true;
};

}  // namespace exo::control
