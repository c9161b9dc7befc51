// SPDX-License-Identifier: MIT
// The fractional operator in parallel (modal) form: the same discrete transfer function as the
// cascade of oustaloup.hpp, split into partial fractions at configuration (in double), so that a
// sample costs one low-pass update and one product per section and no section waits for another.
// docs/fractional.md ("The parallel form") has the derivation; in short, with w = z^-1 and the
// discretised sections G_k (1 - (1 - eps_k) w) / (1 - (1 - delta_k) w):
//   H(w) = G [c0 + sum_k A_k / (1 - (1 - delta_k) w)],   G = K prod G_k,  c0 = prod
//   (1-eps)/(1-delta) A_k = (eps_k - delta_k) / (1 - delta_k) prod_{j != k} (eps_j - delta_k) /
//   (delta_j - delta_k)
// and each term runs as a unit-DC low-pass of the input:
//   v_k[n] = v_k[n-1] + delta_k (x[n] - v_k[n-1]),   y[n] = d0 x[n] + sum_k g_k v_k[n]
// with d0 = G c0 and g_k = G A_k / delta_k. Every quantity is formed from the small deltas
// themselves, never from 1 - delta, so nothing cancels in double.
// For an integral (r < 0) the poles and zeros interlace, delta_1 < eps_1 < delta_2 < ..., and then
// every A_k and g_k is positive: the sum has no cancellation, and each v_k, a convex combination of
// past inputs, stays within the input's range. That is the fixed-point range proof (below).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "exo/control/oustaloup.hpp"
#include "exo/core/fixed.hpp"
#include "exo/core/scalar.hpp"

namespace exo::control {

// The operator's partial fractions, in double, slow to fast.
template <int kMaxSections>
struct ParallelOustaloup {
  int sections = 0;
  double direct_gain = 0.0;                  // d0
  std::array<double, kMaxSections> delta{};  // delta_k, in (0, 1)
  std::array<double, kMaxSections> gain{};   // g_k
};

// Designs, discretises and decomposes. Fails as DiscretizeOustaloup does, and with kBandInvalid
// when two discrete poles coincide (no partial fractions then; no valid band gives that).
template <int kMaxSections>
OustaloupCheck DecomposeOustaloup(const OustaloupSpec& spec, ParallelOustaloup<kMaxSections>* out) {
  std::array<double, kMaxSections> delta{}, epsilon{};
  double input_gain = 1.0;
  // The cascade's input gain holds K and, for MPZ, the DC matches; a Tustin section also has the
  // gain b0 = (c + z)/(c + p) at w = 0, which the residual form gives through its residue.
  double gain = 1.0;
  const OustaloupCheck check = DiscretizeOustaloup<kMaxSections>(
      spec, &input_gain, [&](int k, const SectionCoefficients& c) {
        delta[k] = c.delta;
        epsilon[k] = c.zero_delta;
        gain *= spec.discretization == Discretization::kTustin ? c.b0 : 1.0;
        return true;
      });
  if (check != OustaloupCheck::kOk) {
    return check;
  }
  gain *= input_gain;
  double direct = 1.0;
  const int m = spec.sections;
  for (int k = 0; k < m; ++k) {
    direct *= (1.0 - epsilon[k]) / (1.0 - delta[k]);
  }
  ParallelOustaloup<kMaxSections> result;
  result.sections = m;
  result.direct_gain = gain * direct;
  for (int k = 0; k < m; ++k) {
    double residue = (epsilon[k] - delta[k]) / (1.0 - delta[k]);
    for (int j = 0; j < m; ++j) {
      if (j == k) {
        continue;
      }
      const double apart = delta[j] - delta[k];
      if (!(apart != 0.0)) {
        return OustaloupCheck::kBandInvalid;
      }
      residue *= (epsilon[j] - delta[k]) / apart;
    }
    result.delta[k] = delta[k];
    result.gain[k] = gain * residue / delta[k];
  }
  *out = result;
  return OustaloupCheck::kOk;
}

namespace parallel_detail {

// Every section inline, no loop: unused sections have zero coefficients and stay at zero, so the
// configured count never enters the step. `Kernel::Section(term, state, x, y)` is one section.
// Sections kFirst + kSection, in order.
template <typename Kernel, std::size_t kFirst = 0, typename Value, typename Terms, typename States,
          typename Sum, std::size_t... kSection>
void StepAll(Value x, const Terms& terms, States& states, Sum& y,
             std::index_sequence<kSection...>) {
  (Kernel::Section(terms[kFirst + kSection], states[kFirst + kSection], x, y), ...);
}

}  // namespace parallel_detail

// Floating point. Compensation (Kahan) defaults on for float, where the slow sections need it: a
// state moves by delta ~ 2e-6 of its distance to the input per sample, below half an ulp of itself.
// A state with delta >= kPlainDelta forgets its rounding within 1/delta samples, and its error
// stays within a few ulp of itself: the fast half of the sections (from kFirstPlain on, slow to
// fast) runs without compensation when all of its deltas reach that, as they do on the wearable
// band [1, 1000] rad/s; on the paper's [1e-3, 1e3] they do not, and every section is compensated.
template <typename Scalar, int kMaxSections, bool kCompensated = std::is_same_v<Scalar, float>>
class ParallelFractionalOperator {
  static_assert(kMaxSections >= 1, "capacity must be at least one section");
  static constexpr int kFirstPlain = kMaxSections / 2 + 1;
  static constexpr double kPlainDelta = 0.03;

 public:
  static OustaloupCheck Check(const OustaloupSpec& spec) {
    ParallelOustaloup<kMaxSections> design;
    return DecomposeOustaloup(spec, &design);
  }

  // On a refused specification the operator keeps its previous configuration and state.
  OustaloupCheck Configure(const OustaloupSpec& spec) {
    ParallelOustaloup<kMaxSections> design;
    const OustaloupCheck check = DecomposeOustaloup(spec, &design);
    if (check != OustaloupCheck::kOk) {
      return check;
    }
    for (int k = 0; k < kMaxSections; ++k) {
      const bool used = k < design.sections;
      terms_[k] = {static_cast<Scalar>(used ? design.delta[k] : 0.0),
                   static_cast<Scalar>(used ? design.gain[k] : 0.0)};
    }
    direct_gain_ = static_cast<Scalar>(design.direct_gain);
    sections_ = design.sections;
    plain_tail_ = true;  // unused sections have delta 0 and stay at 0 either way
    for (int k = kFirstPlain; k < design.sections; ++k) {
      plain_tail_ = plain_tail_ && design.delta[k] >= kPlainDelta;
    }
    Reset();
    return OustaloupCheck::kOk;
  }

  // Zero history: the lower terminal of the fractional integral is the instant of the reset.
  void Reset() {
    states_.fill(State{});
    output_ = Scalar(0);
  }

  // One sample, O(capacity), no allocation. A non-finite input is refused: the state is left as
  // it was and the previous output is returned. Out of line: inlined into the law it spilled
  // registers (docs/performance.md, fourth round); its sections are always inlined into it.
  [[gnu::noinline]] Scalar Step(Scalar input) {
    if (!IsFinite(input)) {
      ++refused_inputs_;
      return output_;
    }
    Scalar y = direct_gain_ * input;
    if constexpr (!kCompensated) {
      parallel_detail::StepAll<Kernel<false>>(input, terms_, states_, y,
                                              std::make_index_sequence<kMaxSections>{});
    } else {
      parallel_detail::StepAll<Kernel<true>>(input, terms_, states_, y,
                                             std::make_index_sequence<kFirstPlain>{});
      constexpr auto kTail = std::make_index_sequence<kMaxSections - kFirstPlain>{};
      if (plain_tail_) {
        parallel_detail::StepAll<Kernel<false>, kFirstPlain>(input, terms_, states_, y, kTail);
      } else {
        parallel_detail::StepAll<Kernel<true>, kFirstPlain>(input, terms_, states_, y, kTail);
      }
    }
    output_ = y;
    return y;
  }

  Scalar output() const { return output_; }
  int sections() const { return sections_; }
  std::uint32_t refused_inputs() const { return refused_inputs_; }
  // How many sections (the slowest) run with compensation.
  int compensated_sections() const {
    return !kCompensated ? 0 : plain_tail_ ? std::min(kFirstPlain, sections_) : sections_;
  }

 private:
  struct Term {
    Scalar delta;  // of the state's low-pass
    Scalar gain;   // of the state in the output
  };
  struct State {
    Scalar v{0};      // unit-DC low-pass of the input
    Scalar carry{0};  // Kahan: rounding error of the last update
  };

  // One section: its state's update and its share of the output y, a pure function of both.
  template <bool kCompensate>
  struct Kernel {
    [[gnu::always_inline]] static void Section(const Term& c, State& s, Scalar x, Scalar& y) {
      if constexpr (kCompensate) {
        const Scalar increment = c.delta * (x - s.v);
        const Scalar corrected = increment - s.carry;
        const Scalar sum = s.v + corrected;
        s.carry = (sum - s.v) - corrected;
        s.v = sum;
      } else {
        s.v = MulAdd(c.delta, x - s.v, s.v);  // one rounding fewer, fused in float
      }
      y = MulAdd(c.gain, s.v, y);
    }
  };

  std::array<Term, kMaxSections> terms_{};
  std::array<State, kMaxSections> states_{};
  Scalar direct_gain_{0};
  Scalar output_{0};
  int sections_ = 0;
  bool plain_tail_ = false;  // sections kFirstPlain on without compensation
  std::uint32_t refused_inputs_ = 0;
};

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
