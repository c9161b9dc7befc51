// SPDX-License-Identifier: MIT
// Test-only companions of the Oustaloup operator: the exact step response of the continuous
// design, the discrete frequency response of its sections, and the two realisations the firmware
// must not use (plain first-order direct form, and the expanded high-order polynomial), kept here
// to show why.
#pragma once

#include <array>
#include <cmath>
#include <complex>
#include <vector>

#include "exo/control/oustaloup.hpp"

namespace exo::test {

// Step response of K prod (s + z_k)/(s + p_k) by partial fractions, in long double:
//   y(t) = H(0) + sum_k R_k exp(-p_k t),  R_k = K prod_j (z_j - p_k) / (-p_k prod_{j != k} (p_j -
//   p_k)).
template <int kMax>
double ContinuousStepResponse(const exo::control::OustaloupDesign<kMax>& design, double t) {
  using Long = long double;
  Long dc = static_cast<Long>(design.gain);
  for (int j = 0; j < design.sections; ++j) {
    dc *= static_cast<Long>(design.zeros_rad_s[j]) / static_cast<Long>(design.poles_rad_s[j]);
  }
  Long y = dc;
  for (int k = 0; k < design.sections; ++k) {
    const Long pk = static_cast<Long>(design.poles_rad_s[k]);
    Long residue = static_cast<Long>(design.gain) / -pk;
    for (int j = 0; j < design.sections; ++j) {
      residue *= (static_cast<Long>(design.zeros_rad_s[j]) - pk);
      if (j != k) {
        residue /= (static_cast<Long>(design.poles_rad_s[j]) - pk);
      }
    }
    y += residue * std::exp(-pk * static_cast<Long>(t));
  }
  return static_cast<double>(y);
}

// H(e^{j w Ts}) of the discretised sections (first-order direct-form coefficients).
inline std::complex<double> DiscreteResponse(const exo::control::OustaloupSpec& spec, double w) {
  exo::control::OustaloupDesign<21> design;
  if (exo::control::DesignOustaloup(spec, &design) != exo::control::OustaloupCheck::kOk) {
    return {std::nan(""), 0.0};
  }
  const std::complex<double> z_inv = std::exp(std::complex<double>(0.0, -w * spec.sample_time_s));
  std::complex<double> h(design.gain, 0.0);
  for (int k = 0; k < design.sections; ++k) {
    const auto c = exo::control::DiscretizeSection(design.zeros_rad_s[k], design.poles_rad_s[k],
                                                   spec.sample_time_s, spec.discretization);
    h *= (c.b0 + c.b1 * z_inv) / (1.0 + c.a1 * z_inv);
  }
  return h;
}

// Cascade of first-order direct-form sections y = b0 x + b1 x1 - a1 y1, coefficients rounded to
// Scalar: the textbook realisation. In float the slowest pole 1 + a1 = 1.18e-6 moves by 1 %.
template <typename Scalar>
class DirectFormCascade {
 public:
  bool Configure(const exo::control::OustaloupSpec& spec) {
    exo::control::OustaloupDesign<21> design;
    if (exo::control::DesignOustaloup(spec, &design) != exo::control::OustaloupCheck::kOk) {
      return false;
    }
    sections_ = design.sections;
    gain_ = static_cast<Scalar>(design.gain);
    for (int k = 0; k < sections_; ++k) {
      const auto c = exo::control::DiscretizeSection(design.zeros_rad_s[k], design.poles_rad_s[k],
                                                     spec.sample_time_s, spec.discretization);
      b0_[k] = static_cast<Scalar>(c.b0);
      b1_[k] = static_cast<Scalar>(c.b1);
      a1_[k] = static_cast<Scalar>(c.a1);
      x1_[k] = y1_[k] = Scalar(0);
    }
    return true;
  }
  Scalar Step(Scalar input) {
    Scalar x = gain_ * input;
    for (int k = 0; k < sections_; ++k) {
      const Scalar y = b0_[k] * x + b1_[k] * x1_[k] - a1_[k] * y1_[k];
      x1_[k] = x;
      y1_[k] = y;
      x = y;
    }
    return x;
  }

 private:
  int sections_ = 0;
  Scalar gain_{1};
  std::array<Scalar, 21> b0_{}, b1_{}, a1_{}, x1_{}, y1_{};
};

// The whole cascade multiplied out into one 21st-order transfer function (in long double), its
// coefficients rounded to double, run as a transposed direct form II. Rounding moves the cluster
// of poles near z = 1 outside the unit circle.
class ExpandedDirectForm {
 public:
  bool Configure(const exo::control::OustaloupSpec& spec) {
    exo::control::OustaloupDesign<21> design;
    if (exo::control::DesignOustaloup(spec, &design) != exo::control::OustaloupCheck::kOk) {
      return false;
    }
    std::vector<long double> num{static_cast<long double>(design.gain)}, den{1.0L};
    for (int k = 0; k < design.sections; ++k) {
      const auto c = exo::control::DiscretizeSection(design.zeros_rad_s[k], design.poles_rad_s[k],
                                                     spec.sample_time_s, spec.discretization);
      num = Multiply(num, {static_cast<long double>(c.b0), static_cast<long double>(c.b1)});
      den = Multiply(den, {1.0L, static_cast<long double>(c.a1)});
    }
    b_.assign(num.begin(), num.end());
    a_.assign(den.begin(), den.end());
    state_.assign(b_.size(), 0.0);
    return true;
  }
  double Step(double x) {
    const std::size_t order = b_.size() - 1;
    const double y = b_[0] * x + state_[0];
    for (std::size_t i = 0; i + 1 < order; ++i) {
      state_[i] = b_[i + 1] * x - a_[i + 1] * y + state_[i + 1];
    }
    state_[order - 1] = b_[order] * x - a_[order] * y;
    return y;
  }

 private:
  static std::vector<long double> Multiply(const std::vector<long double>& p,
                                           const std::vector<long double>& q) {
    std::vector<long double> r(p.size() + q.size() - 1, 0.0L);
    for (std::size_t i = 0; i < p.size(); ++i) {
      for (std::size_t j = 0; j < q.size(); ++j) {
        r[i + j] += p[i] * q[j];
      }
    }
    return r;
  }
  std::vector<double> b_, a_, state_;
};

}  // namespace exo::test
