// SPDX-License-Identifier: MIT
// The parallel-form fractional operator (oustaloup_parallel.hpp) in fixed point: Q(F + 31) states
// in 64 bits, every coefficient a 32-bit mantissa with its own shift, one exact product and one
// floor per section. Included by oustaloup_parallel.hpp after the primary template; include that.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

#include "exo/control/oustaloup_parallel.hpp"
#include "exo/core/fixed.hpp"

namespace exo::control {

namespace parallel_fixed {

// value = mantissa 2^-(32 + shift), an unsigned 32-bit mantissa, normalised to [2^31, 2^32)
// unless the shift would exceed 31; 0 is {0, 0}.
struct Coefficient {
  std::uint32_t mantissa = 0;
  std::int32_t shift = 0;      // [0, 31]
  std::uint32_t top_mask = 0;  // all ones when the mantissa's top bit is set (MulShift)
};

// Makes a coefficient for MulShift whose product comes out in units of 2^extra. Refuses (false) a
// value that is negative, not finite, or too large for the shift (shift < 0). Below 2^-(63 -
// extra) the mantissa is shifted down instead (shift 31): its absolute error stays 2^-(63 - extra),
// at most 2^-52 here, which moves the output by less than 2^-40 of its range.
inline bool MakeCoefficient(double value, int extra, Coefficient* c) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    return false;
  }
  if (value == 0.0) {
    *c = {0, 0};
    return true;
  }
  int exponent = 0;
  (void)std::frexp(value, &exponent);  // value in [2^(exponent - 1), 2^exponent)
  int shift = extra - exponent;
  if (shift < 0) {
    return false;
  }
  shift = shift > 31 ? 31 : shift;
  double mantissa = std::nearbyint(std::ldexp(value, 32 + shift - extra));
  if (mantissa >= 4294967296.0) {  // rounded up to 2^32: value is 2^exponent, one shift less
    if (shift == 0) {
      return false;
    }
    mantissa = 2147483648.0;
    --shift;
  }
  const auto bits = static_cast<std::uint32_t>(mantissa);
  *c = {bits, shift, (bits >> 31) != 0U ? ~std::uint32_t{0} : 0U};
  return true;
}

// floor(v mantissa 2^-(32 + shift)), exact for any 64-bit v: the two 32 x 32 -> 64 products of
// v's halves (signed high, unsigned low), one carry, and a shift of at most 31, which Thumb-2
// does in five instructions (the compiler's general 64-bit shift takes nine). The signed x
// unsigned product is a signed one, high (mantissa - 2^32 t) for the top bit t, with high t 2^32
// and the low product's high word as its accumulator: UMULL, AND, SMLAL (the C form took six).
// No overflow: |high mantissa| is below 2^63 - 2^32 and the low product's high word below 2^32.
inline std::int64_t MulShift(std::int64_t v, Coefficient c) {
  const auto high = static_cast<std::int32_t>(v >> 32);
  const auto low = static_cast<std::uint32_t>(v);
  const std::uint64_t low_product = static_cast<std::uint64_t>(low) * c.mantissa;
  const std::int64_t carried_in = static_cast<std::int64_t>(static_cast<std::int32_t>(
                                      static_cast<std::uint32_t>(high) & c.top_mask)) *
                                      (std::int64_t{1} << 32) +
                                  static_cast<std::int64_t>(low_product >> 32);
  const std::int64_t product =
      WideProductAdd(high, static_cast<std::int32_t>(c.mantissa), carried_in);
  const auto product_high = static_cast<std::int32_t>(product >> 32);
  const auto product_low = static_cast<std::uint32_t>(product);
  // (high << 1) << (31 - shift): the bits that cross into the low word, defined for shift 0 too.
  const std::uint32_t carried = (static_cast<std::uint32_t>(product_high) << 1) << (31 - c.shift);
  const std::uint32_t result_low = (product_low >> c.shift) | carried;
  const std::int32_t result_high = product_high >> c.shift;
  return static_cast<std::int64_t>(
      (static_cast<std::uint64_t>(static_cast<std::uint32_t>(result_high)) << 32) | result_low);
}

}  // namespace parallel_fixed

// Fixed point, for integrals (r <= 0: every coefficient positive). Formats, for Fixed<F>:
//   the input x in Q(F + 31) and the states v_k in Q(F + 31), 64-bit: |x| < 2^(31 - F) and each
//     v_k is a convex combination of past inputs, so |v_k| < 2^(31 - F) too and |x - v_k| < 2^63
//     (one LSB of rounding aside, which the floor of a negative step adds and never repeats);
//   the output sum in Q(F + 20): |y| <= H(0) 2^(31 - F) < 2^(43 - F) when H(0) < 2^12, which
//     Configure checks (the paper's D^-0.8 on [1e-3, 1e3] has H(0) = 251);
//   every coefficient a 32-bit mantissa with its own shift, so the slowest delta (2e-6) keeps 32
//     significant bits. A product is exact and floored once: no saturation anywhere but the output.
template <int F, int kMaxSections, bool kCompensated>
class ParallelFractionalOperator<Fixed<F>, kMaxSections, kCompensated> {
  static_assert(kMaxSections >= 1, "capacity must be at least one section");
  using Scalar = Fixed<F>;
  using Coefficient = parallel_fixed::Coefficient;
  static constexpr int kStateShift = 31;   // input raw Q F -> state Q(F + 31)
  static constexpr int kOutputExtra = 20;  // output sum in Q(F + 20)
  static constexpr double kMaxDcGain = 4096.0;

 public:
  static OustaloupCheck Check(const OustaloupSpec& spec) {
    ParallelOustaloup<kMaxSections> design;
    Coefficients coefficients;
    return Prepare(spec, &design, &coefficients);
  }

  OustaloupCheck Configure(const OustaloupSpec& spec) {
    ParallelOustaloup<kMaxSections> design;
    Coefficients coefficients;
    const OustaloupCheck check = Prepare(spec, &design, &coefficients);
    if (check != OustaloupCheck::kOk) {
      return check;
    }
    coefficients_ = coefficients;
    sections_ = design.sections;
    Reset();
    return OustaloupCheck::kOk;
  }

  void Reset() {
    states_.fill(0);
    output_ = Scalar(0);
  }

  // One sample, O(capacity). Fixed-point inputs are always finite: nothing is refused.
  [[gnu::noinline]] Scalar Step(Scalar input) {
    const std::int64_t x =
        static_cast<std::int64_t>(input.raw()) * (std::int64_t{1} << kStateShift);
    // d0 x in Q(F + 20): x raw (Q F) times the direct gain, whose shift includes the 2^-31 of x.
    std::int64_t y = parallel_fixed::MulShift(x, coefficients_.direct);
    parallel_detail::StepAll<Kernel>(x, coefficients_.sections, states_, y,
                                     std::make_index_sequence<kMaxSections>{});
    const std::int64_t rounded = (y + (std::int64_t{1} << (kOutputExtra - 1))) >> kOutputExtra;
    output_ = Scalar::FromRaw(Scalar::Saturate(rounded));
    return output_;
  }

  Scalar output() const { return output_; }
  int sections() const { return sections_; }
  std::uint32_t refused_inputs() const { return 0; }

 private:
  struct Section {
    Coefficient delta;  // state update, Q(F + 31) in and out
    Coefficient gain;   // state Q(F + 31) to output Q(F + 20)
  };
  // One section on the Q(F + 31) input x: its state, and its share of the output sum y.
  struct Kernel {
    [[gnu::always_inline]] static void Section(const Section& c, std::int64_t& v, std::int64_t x,
                                               std::int64_t& y) {
      v += parallel_fixed::MulShift(x - v, c.delta);
      y += parallel_fixed::MulShift(v, c.gain);
    }
  };
  struct Coefficients {
    Coefficient direct;  // input Q(F + 31) to output Q(F + 20)
    std::array<Section, kMaxSections> sections{};
  };

  // Decomposes and converts; refuses what the formats above cannot hold.
  static OustaloupCheck Prepare(const OustaloupSpec& spec, ParallelOustaloup<kMaxSections>* design,
                                Coefficients* out) {
    const OustaloupCheck check = DecomposeOustaloup(spec, design);
    if (check != OustaloupCheck::kOk) {
      return check;
    }
    if (!(spec.order <= 0.0)) {
      return OustaloupCheck::kOrderNotIntegral;
    }
    // Shifts after MulShift's 2^-32: a state or the input, Q(F + 31), to the output Q(F + 20)
    // is 2^-11; a state to a state is 2^0.
    constexpr int kToOutput = kStateShift - kOutputExtra;
    double dc_gain = design->direct_gain;
    bool representable =
        parallel_fixed::MakeCoefficient(design->direct_gain, kToOutput, &out->direct);
    for (int k = 0; k < kMaxSections; ++k) {
      const bool used = k < design->sections;
      representable = representable &&
                      parallel_fixed::MakeCoefficient(used ? design->delta[k] : 0.0, 0,
                                                      &out->sections[k].delta) &&
                      parallel_fixed::MakeCoefficient(used ? design->gain[k] : 0.0, kToOutput,
                                                      &out->sections[k].gain);
      dc_gain += used ? design->gain[k] : 0.0;
    }
    if (!representable || !(dc_gain < kMaxDcGain)) {
      return OustaloupCheck::kBandInvalid;
    }
    return OustaloupCheck::kOk;
  }

  Coefficients coefficients_{};
  std::array<std::int64_t, kMaxSections> states_{};  // Q(F + 31)
  Scalar output_{0};
  int sections_ = 0;
};

}  // namespace exo::control
