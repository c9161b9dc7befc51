// SPDX-License-Identifier: MIT
// The fixed-point control kernel on the target (the cm3 board's scalar, built on every board):
// the Q11.20 product bit for bit against its definition (on Thumb-2 it is inline assembly, which
// the host tests never run) and the reciprocal against the division, the Q11.20 Oustaloup operator
// against the reference step samples, and AFITSMC in Q11.20 against the double controller on the
// same measurement sequence (open loop, 500 ticks), torque by torque. On the Cortex-M3 the double
// reference runs in software floating point.
#include <cstdint>
#include <limits>

#include "exo/control/controller.hpp"
#include "exo/core/fixed.hpp"
#include "exo/model/exo_model.hpp"
#include "oustaloup_reference.hpp"
#include "target_check.hpp"

namespace {

using exo::Q20;

exo::control::Controller<Q20, 5> g_fixed;
exo::control::Controller<double, 5> g_double;

void CheckOperator(double order, const exo::test::StepSample* samples) {
  exo::control::FractionalOperator<Q20, 21> op;
  EXO_CHECK(op.Configure(exo::control::OustaloupSpec{order, 21, 1e-3, 1e3, 1e-3}) ==
            exo::control::OustaloupCheck::kOk);
  int next = 0;
  for (int n = 1; n <= 1000 && next < 7; ++n) {
    const Q20 y = op.Step(Q20(1));
    if (n == samples[next].n) {
      EXO_CHECK_NEAR(static_cast<double>(y), samples[next].y,
                     3e-6);  // 2 LSB + the table's rounding
      ++next;
    }
  }
  EXO_CHECK(next == 7);
}

// round(a b 2^-20), halves up, saturated to 32 bits: Fixed's product as its comment defines it,
// in plain 64-bit arithmetic.
std::int32_t DefinedProductRaw(std::int32_t a, std::int32_t b) {
  const std::int64_t scaled = (static_cast<std::int64_t>(a) * b + (std::int64_t{1} << 19)) >> 20;
  if (scaled > std::numeric_limits<std::int32_t>::max())
    return std::numeric_limits<std::int32_t>::max();
  if (scaled < std::numeric_limits<std::int32_t>::min())
    return std::numeric_limits<std::int32_t>::min();
  return static_cast<std::int32_t>(scaled);
}

// Edge operands (zero, one LSB, one, the rounding half, the ends of the range) pairwise, then
// pseudo-random pairs of random magnitude, most of them inside the range, many at its edge.
void CheckExactArithmetic() {
  constexpr std::int32_t kEdges[] = {0,
                                     1,
                                     -1,
                                     2,
                                     -2,
                                     1 << 19,
                                     -(1 << 19),
                                     (1 << 19) + 1,
                                     1 << 20,
                                     -(1 << 20),
                                     (1 << 20) + 1,
                                     3 << 19,
                                     0x7FFFFFFF,
                                     -0x7FFFFFFF,
                                     std::numeric_limits<std::int32_t>::min(),
                                     46341 << 10,
                                     -(46341 << 10),
                                     0x16A09E66};
  int mismatches = 0;
  for (const std::int32_t a : kEdges) {
    for (const std::int32_t b : kEdges) {
      mismatches += (Q20::FromRaw(a) * Q20::FromRaw(b)).raw() != DefinedProductRaw(a, b);
    }
  }
  // Around the ends of the range: products a b within an LSB of 2^(31 + 20), where the rounding
  // carries the result out of 32 bits or just keeps it in, for many b and both signs.
  constexpr std::int64_t kTop = std::int64_t{1} << 51;
  for (const std::int32_t base : {1 << 20, 3 << 19, (1 << 21) + 12345, (1 << 25) + 1, 46341}) {
    for (std::int32_t step = -300; step <= 300; ++step) {
      const std::int32_t b = base + step;
      const std::int64_t nearest =
          (kTop - (1 << 19) + b - 1) / b;  // first a with a b >= 2^51 - 2^19
      for (std::int64_t a = nearest - 2; a <= nearest + 2; ++a) {
        if (a > std::numeric_limits<std::int32_t>::max()) continue;
        for (const std::int32_t signed_a :
             {static_cast<std::int32_t>(a), static_cast<std::int32_t>(-a)}) {
          mismatches +=
              (Q20::FromRaw(signed_a) * Q20::FromRaw(b)).raw() != DefinedProductRaw(signed_a, b);
        }
      }
    }
  }
  std::uint32_t state = 0x2545F491U;
  const auto next = [&state] {  // xorshift32
    state ^= state << 13;
    state ^= state >> 17;
    state ^= state << 5;
    return state;
  };
  for (int i = 0; i < 20000; ++i) {
    const std::uint32_t shifts = next();
    const auto a = static_cast<std::int32_t>(next()) >> (shifts & 31U);
    const auto b = static_cast<std::int32_t>(next()) >> ((shifts >> 5) & 31U);
    mismatches += (Q20::FromRaw(a) * Q20::FromRaw(b)).raw() != DefinedProductRaw(a, b);
  }
  EXO_CHECK(mismatches == 0);
  // Reciprocal's 32-bit long division (UDIV here) against the 64-bit one, over its fast path's
  // magnitudes and past both of its ends.
  int reciprocal_mismatches = 0;
  for (int i = 0; i < 20000; ++i) {
    const auto raw = static_cast<std::int32_t>(next() >> (7 + i % 16));
    for (const std::int32_t x : {raw, -raw}) {
      reciprocal_mismatches +=
          exo::Reciprocal(Q20::FromRaw(x)).raw() != (Q20(1) / Q20::FromRaw(x)).raw();
    }
  }
  EXO_CHECK(reciprocal_mismatches == 0);
}

// Largest |tau_fixed - tau_double| [N m] over the sequence, both on the same quantised inputs,
// away from the switching surface (|s| >= 1e-3): on it, sgn(s) of a surface that is 0 in fixed
// point and +-1e-17 in double legitimately differs by the whole switching term.
double CompareAfitsmc() {
  const auto chain = exo::model::MakeExoChain<double>();
  EXO_CHECK(g_fixed.Configure(exo::control::ControllerKind::kAfitsmc, chain.Cast<Q20>(), {}) ==
            exo::Status::kOk);
  EXO_CHECK(g_double.Configure(exo::control::ControllerKind::kAfitsmc, chain, {}) ==
            exo::Status::kOk);
  exo::control::Measurements<Q20, 5> mf;
  exo::control::Measurements<double, 5> md;
  double worst = 0;
  for (int k = 0; k < 500; ++k) {
    const double t = k * 1e-3;
    for (int j = 0; j < 5; ++j) {
      mf.q[j] = Q20(0.3 * __builtin_sin(2.0 * t + j));
      mf.qd[j] = Q20(0.6 * __builtin_cos(2.0 * t + j));
    }
    mf.cuff_force << Q20(2.0 * __builtin_sin(3.0 * t)), Q20(-1.0 + t), Q20(0.5);
    md.q = mf.q.cast<double>();
    md.qd = mf.qd.cast<double>();
    md.cuff_force = mf.cuff_force.cast<double>();
    const auto out_fixed = g_fixed.Step(mf, Q20(1e-3));
    const auto out_double = g_double.Step(md, 1e-3);
    for (int j = 0; j < 5; ++j) {
      const double d =
          __builtin_fabs(static_cast<double>(out_fixed.torque[j]) - out_double.torque[j]);
      if (__builtin_fabs(out_double.surface[j]) >= 1e-3 && d > worst) worst = d;
    }
  }
  return worst;
}

}  // namespace

int main() {
  CheckExactArithmetic();
  CheckOperator(-0.5, exo::test::kOustaloupStepSamples);
  CheckOperator(-0.8, exo::test::kOustaloupStepSamples + 7);
  const double worst = CompareAfitsmc();
  exo::target::Print("fixed-step: AFITSMC Q11.20 vs double, 500 ticks, |s| >= 1e-3: max |dtau| = ");
  exo::target::PrintDouble(worst, 4);
  exo::target::Print(" N m\n");
  EXO_CHECK_NEAR(worst, 0.0, 0.01);
  return exo::test::Finish("fixed-step");
}
