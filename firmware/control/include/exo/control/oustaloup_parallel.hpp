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

}  // namespace exo::control

// The fixed-point specialisation (64-bit states, per-coefficient shifts).
#include "exo/control/oustaloup_parallel_fixed.hpp"
