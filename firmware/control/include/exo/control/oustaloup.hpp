// SPDX-License-Identifier: MIT
// Fractional-order operators s^r by Oustaloup's recursive approximation, realised as a cascade of
// first-order sections in residual (delta) form. docs/fractional.md explains the method and the
// precision study; the short version:
//   - design: M sections with zeros and poles geometrically spaced over [wb, wh] (the paper's
//     eqs. 15-18 with FOMCON's N = 10, i.e. M = 2N + 1 = 21), gain K = wh^r;
//   - each section (s + z)/(s + p) = 1 + (z - p)/(s + p) keeps only the state v of 1/(s + p), whose
//     update is v += beta (x + x1) - delta v with delta = 2p/(c + p) stored directly, so the
//     pole at z = 1 - 1.2e-6 is not rounded away in float;
//   - float builds add Kahan compensation to the state update (error 5e-6 instead of 0.4 after
//     1000 s at 1 kHz);
//   - never an expanded high-order polynomial: rounding its coefficients puts poles outside the
//     unit circle.
// Design runs in double (once, at configuration); the realisation runs in Scalar.
#pragma once

#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "exo/core/scalar.hpp"

namespace exo::control {

enum class Discretization : std::uint8_t {
  kTustin,           // bilinear per section; exact at DC, 0.2 dB / 1.3 deg off at 1000 rad/s, 1 kHz
  kMatchedPoleZero,  // z = exp(-w Ts) per zero and pole, DC gain of each section matched
};

// Why a specification was refused.
enum class OustaloupCheck : std::uint8_t {
  kOk,
  kOrderOutOfRange,    // r must lie in the open interval (-2, 2)
  kNoSections,         // M must be at least 1
  kTooManySections,    // M exceeds the operator's compile-time capacity
  kBandInvalid,        // need 0 < wb < wh, both finite
  kSampleTimeInvalid,  // need 0 < Ts, finite
  kBandAboveNyquist,   // need wh < pi / Ts
  kOrderNotIntegral,   // the fixed-point parallel form realises integrals only: r <= 0
};

constexpr const char* OustaloupCheckMessage(OustaloupCheck check) {
  switch (check) {
    case OustaloupCheck::kOk:
      return "ok";
    case OustaloupCheck::kOrderOutOfRange:
      return "order must lie in (-2, 2)";
    case OustaloupCheck::kNoSections:
      return "at least one section is needed";
    case OustaloupCheck::kTooManySections:
      return "more sections than the operator's capacity";
    case OustaloupCheck::kBandInvalid:
      return "band must satisfy 0 < wb < wh (finite)";
    case OustaloupCheck::kSampleTimeInvalid:
      return "sample time must be positive and finite";
    case OustaloupCheck::kBandAboveNyquist:
      return "wh must lie below the Nyquist frequency pi/Ts";
    case OustaloupCheck::kOrderNotIntegral:
      return "the fixed-point parallel form needs an integral (order <= 0)";
  }
  return "unknown";
}

struct OustaloupSpec {
  double order = -0.5;           // r; r < 0 is a fractional integral
  int sections = 21;             // M first-order sections
  double band_low_rad_s = 1e-3;  // wb
  double band_high_rad_s = 1e3;  // wh
  double sample_time_s = 1e-3;   // Ts
  Discretization discretization = Discretization::kTustin;
};

// FOMCON's oustafod(r, N, ...) (and the paper's "N = 10") builds 2N + 1 sections; Xue's
// ousta_fod(r, N, ...) builds N. Both are the same family; this converts the former.
constexpr int SectionsFromFomconN(int fomcon_n) {
  return 2 * fomcon_n + 1;
}

constexpr double kPi = 3.14159265358979323846;

// Usable in static_assert when the specification is a compile-time constant.
constexpr OustaloupCheck CheckOustaloupSpec(const OustaloupSpec& spec, int capacity) {
  // Comparisons are written so that NaN fails them.
  if (!(spec.order > -2.0 && spec.order < 2.0)) {
    return OustaloupCheck::kOrderOutOfRange;
  }
  if (spec.sections < 1) {
    return OustaloupCheck::kNoSections;
  }
  if (spec.sections > capacity) {
    return OustaloupCheck::kTooManySections;
  }
  if (!(spec.band_low_rad_s > 0.0 && spec.band_high_rad_s > spec.band_low_rad_s &&
        spec.band_high_rad_s < 1e300)) {
    return OustaloupCheck::kBandInvalid;
  }
  if (!(spec.sample_time_s > 0.0 && spec.sample_time_s < 1e300)) {
    return OustaloupCheck::kSampleTimeInvalid;
  }
  if (!(spec.band_high_rad_s < kPi / spec.sample_time_s)) {
    return OustaloupCheck::kBandAboveNyquist;
  }
  return OustaloupCheck::kOk;
}

// The continuous approximation K * prod_k (s + zero_k) / (s + pole_k), sections slow to fast.
template <int kMaxSections>
struct OustaloupDesign {
  int sections = 0;
  double gain = 1.0;  // K = wh^r
  std::array<double, kMaxSections> zeros_rad_s{};
  std::array<double, kMaxSections> poles_rad_s{};

  // Frequency response at s = j w.
  std::complex<double> Response(double w_rad_s) const {
    std::complex<double> h(gain, 0.0);
    const std::complex<double> s(0.0, w_rad_s);
    for (int k = 0; k < sections; ++k) {
      h *= (s + zeros_rad_s[k]) / (s + poles_rad_s[k]);
    }
    return h;
  }
};

// zero_k = wb (wh/wb)^((2k - 1 - r) / 2M), pole_k = wb (wh/wb)^((2k - 1 + r) / 2M), k = 1..M.
template <int kMaxSections>
OustaloupCheck DesignOustaloup(const OustaloupSpec& spec, OustaloupDesign<kMaxSections>* design) {
  const OustaloupCheck check = CheckOustaloupSpec(spec, kMaxSections);
  if (check != OustaloupCheck::kOk) {
    return check;
  }
  const double log_low = std::log(spec.band_low_rad_s);
  const double log_span = std::log(spec.band_high_rad_s / spec.band_low_rad_s);
  const double m = spec.sections;
  design->sections = spec.sections;
  design->gain = std::pow(spec.band_high_rad_s, spec.order);
  for (int k = 1; k <= spec.sections; ++k) {
    design->zeros_rad_s[k - 1] =
        std::exp(log_low + log_span * (2.0 * k - 1.0 - spec.order) / (2.0 * m));
    design->poles_rad_s[k - 1] =
        std::exp(log_low + log_span * (2.0 * k - 1.0 + spec.order) / (2.0 * m));
  }
  return OustaloupCheck::kOk;
}

// One discretised section in residual form, in double (the firmware rounds it to Scalar).
//   Tustin: v[n] = v[n-1] + beta (x[n] + x[n-1]) - delta v[n-1],  y[n] = x[n] + residue v[n]
//           beta = 1/(c + p), delta = 2p/(c + p), residue = z - p, c = 2/Ts.
//   MPZ:    v[n] = v[n-1] + x[n-1] - delta v[n-1],                y[n] = x[n] + residue v[n]
//           delta = 1 - exp(-p Ts), residue = exp(-p Ts) - exp(-z Ts); the section gain
//           dc_match = (z/p)(1 - exp(-p Ts))/(1 - exp(-z Ts)) is folded into the input gain.
// b0, b1, a1 give the same section in the first-order direct form y = b0 x + b1 x1 - a1 y1, for
// tables and comparisons only.
struct SectionCoefficients {
  double beta;
  double delta;
  double zero_delta;  // the same for the zero: Tustin 2z/(c + z), MPZ 1 - exp(-z Ts)
  double residue;
  double dc_match;
  double b0;
  double b1;
  double a1;
};

inline SectionCoefficients DiscretizeSection(double zero_rad_s, double pole_rad_s,
                                             double sample_time_s, Discretization method) {
  SectionCoefficients c{};
  if (method == Discretization::kTustin) {
    const double bilinear = 2.0 / sample_time_s;
    const double denominator = bilinear + pole_rad_s;
    c.beta = 1.0 / denominator;
    c.delta = 2.0 * pole_rad_s / denominator;
    c.zero_delta = 2.0 * zero_rad_s / (bilinear + zero_rad_s);
    c.residue = zero_rad_s - pole_rad_s;
    c.dc_match = 1.0;
    c.b0 = (bilinear + zero_rad_s) / denominator;
    c.b1 = (zero_rad_s - bilinear) / denominator;
    c.a1 = (pole_rad_s - bilinear) / denominator;
  } else {
    // expm1 keeps 1 - exp(-w Ts) exact to the last bit for the slow sections (w Ts ~ 1e-6).
    const double one_minus_pole = -std::expm1(-pole_rad_s * sample_time_s);
    const double one_minus_zero = -std::expm1(-zero_rad_s * sample_time_s);
    c.beta = 1.0;
    c.delta = one_minus_pole;
    c.zero_delta = one_minus_zero;
    c.residue = one_minus_zero - one_minus_pole;  // exp(-p Ts) - exp(-z Ts)
    c.dc_match = (zero_rad_s / pole_rad_s) * one_minus_pole / one_minus_zero;
    c.b0 = c.dc_match;
    c.b1 = -c.dc_match * (1.0 - one_minus_zero);
    c.a1 = -(1.0 - one_minus_pole);
  }
  return c;
}

// Designs the operator and discretises every section, slow to fast: `store(k, coefficients)` keeps
// section k in the realisation's own number format and returns false if that format cannot hold
// it (then kBandInvalid). On success *input_gain = K times the sections' DC matches.
template <int kMaxSections, typename Store>
OustaloupCheck DiscretizeOustaloup(const OustaloupSpec& spec, double* input_gain, Store&& store) {
  OustaloupDesign<kMaxSections> design;
  const OustaloupCheck check = DesignOustaloup(spec, &design);
  if (check != OustaloupCheck::kOk) {
    return check;
  }
  double gain = design.gain;
  for (int k = 0; k < design.sections; ++k) {
    const SectionCoefficients c = DiscretizeSection(design.zeros_rad_s[k], design.poles_rad_s[k],
                                                    spec.sample_time_s, spec.discretization);
    if (!store(k, c)) {
      return OustaloupCheck::kBandInvalid;
    }
    gain *= c.dc_match;
  }
  *input_gain = gain;
  return OustaloupCheck::kOk;
}

namespace oustaloup_detail {

template <typename Realisation, typename Value, typename Coefficients, typename States,
          int... kSection>
Value StepInline(Value x, const Coefficients& c, States& s,
                 std::integer_sequence<int, kSection...>) {
  ((x = Realisation::template StepSection<true>(c[kSection], s[kSection], x)), ...);
  return x;
}

// The cascade of both realisations, section after section on the running value x: at the
// configured capacity (the usual case) every section inline, no loop; else a loop over the
// configured count. `Realisation::StepSection<kTustin>(coefficients, state, x)` is one section.
template <typename Realisation, int kCapacity, typename Value, typename Coefficients,
          typename States>
Value StepCascade(Value x, int sections, bool tustin, const Coefficients& c, States& s) {
  if (tustin && sections == kCapacity) {
    return StepInline<Realisation>(x, c, s, std::make_integer_sequence<int, kCapacity>{});
  }
  for (int k = 0; k < sections; ++k) {
    x = tustin ? Realisation::template StepSection<true>(c[k], s[k], x)
               : Realisation::template StepSection<false>(c[k], s[k], x);
  }
  return x;
}

}  // namespace oustaloup_detail

// The realisation. Capacity kMaxSections is a compile-time bound; the section count is set at
// configuration. Compensation defaults on for float, where it is needed, and off for double,
// where it buys nothing measurable (docs/fractional.md).
template <typename Scalar, int kMaxSections, bool kCompensated = std::is_same_v<Scalar, float>>
class FractionalOperator {
  static_assert(kMaxSections >= 1, "capacity must be at least one section");

 public:
  // Designs, discretises and resets. On a refused specification the operator keeps its previous
  // configuration and state.
  OustaloupCheck Configure(const OustaloupSpec& spec) {
    std::array<Section, kMaxSections> sections{};
    double input_gain = 1.0;
    const OustaloupCheck check = DiscretizeOustaloup<kMaxSections>(
        spec, &input_gain, [&sections](int k, const SectionCoefficients& c) {
          sections[k] = {static_cast<Scalar>(c.beta), static_cast<Scalar>(c.delta),
                         static_cast<Scalar>(c.residue)};
          return true;
        });
    if (check != OustaloupCheck::kOk) {
      return check;
    }
    coefficients_ = sections;
    input_gain_ = static_cast<Scalar>(input_gain);
    sections_ = spec.sections;
    tustin_ = spec.discretization == Discretization::kTustin;
    Reset();
    return OustaloupCheck::kOk;
  }

  // Zero history: the lower terminal of the fractional integral is the instant of the reset.
  void Reset() {
    for (auto& state : states_) {
      state = SectionState{};
    }
    output_ = Scalar(0);
  }

  // One sample, O(M), no allocation. A non-finite input is refused: the state is left as it was
  // and the previous output is returned, so one bad sample cannot poison a 1000 s memory.
  Scalar Step(Scalar input) {
    if (!IsFinite(input)) {
      ++refused_inputs_;
      return output_;
    }
    Scalar x = input_gain_ * input;
    x = oustaloup_detail::StepCascade<SectionKernel, kMaxSections>(x, sections_, tustin_,
                                                                   coefficients_, states_);
    output_ = x;
    return x;
  }

  Scalar output() const { return output_; }
  int sections() const { return sections_; }
  std::uint32_t refused_inputs() const { return refused_inputs_; }

 private:
  struct Section {
    Scalar beta;
    Scalar delta;
    Scalar residue;
  };
  struct SectionState {
    Scalar previous_input{0};  // x[n-1] of this section
    Scalar v{0};               // state of 1/(s + p)
    Scalar carry{0};           // Kahan: rounding error of the last state update
  };

  // One section, a pure function of its coefficients and state (shared cascade: StepCascade).
  struct SectionKernel {
    template <bool kTustin>
    static Scalar StepSection(const Section& c, SectionState& s, Scalar x) {
      const Scalar drive = kTustin ? c.beta * (x + s.previous_input) : s.previous_input;
      const Scalar increment = drive - c.delta * s.v;
      if constexpr (kCompensated) {
        const Scalar corrected = increment - s.carry;
        const Scalar sum = s.v + corrected;
        s.carry = (sum - s.v) - corrected;
        s.v = sum;
      } else {
        s.v = s.v + increment;
      }
      s.previous_input = x;
      return x + c.residue * s.v;
    }
  };

  std::array<Section, kMaxSections> coefficients_{};
  std::array<SectionState, kMaxSections> states_{};
  Scalar input_gain_{1};
  Scalar output_{0};
  int sections_ = 0;
  bool tustin_ = true;
  std::uint32_t refused_inputs_ = 0;
};

}  // namespace exo::control

// The fixed-point realisation (64-bit states) specialises FractionalOperator for Fixed<F>.
#include "exo/control/oustaloup_fixed.hpp"
