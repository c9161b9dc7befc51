// SPDX-License-Identifier: MIT
// The weak-direction boost of a cuff force (docs/control.md, "Forces the joints cannot see"):
//   boost = (mu^2 - lambda^2) J^T (J J^T + lambda^2 I)^-1 f   [N m]
// Along a left singular vector of J with singular value sigma [m/rad], J^T f + boost is
// sigma (sigma^2 + mu^2) / (sigma^2 + lambda^2) f: unchanged where sigma >> mu, raised by up to
// mu^2 / lambda^2 near a singular pose, where J^T f alone is below the sensor's noise although
// the cuff is loaded. lambda > 0 keeps the solve bounded at the singularity itself (damped least
// squares).
// The solve is scaled by 1 / (mu^2 - lambda^2) so that no intermediate exceeds about
// |f| (mu^2 - lambda^2) / lambda^2 (100 |f| for mu = 10 lambda), and f is clipped to
// +-kWeightedForceRangeN per axis first, so that this stays inside Q11.20's +-2048 up to the
// supervisor's 50 N cuff-force limit: 100 x 8 x sqrt(3) = 1386. A push beyond 8 N is plain in
// J^T f itself; the controller clamps the boost to a small fraction of it anyway.
#pragma once

#include <cmath>
#include <type_traits>

#include "exo/model/chain.hpp"
#include "exo/model/dynamics.hpp"

namespace exo::model {

inline constexpr double kWeightedForceRangeN = 8.0;  // per axis [N]

// A symmetric positive definite 3x3 A factored as LDL^T without square roots (three reciprocals
// of the pivots, the rest products and sums; reads the lower triangle only), for solves with
// several right-hand sides. Reciprocal is the division's 1 / x, bit for bit, in fixed point by
// the hardware's 32-bit division where the library's 64-bit one took about 70 instructions.
template <typename Scalar>
class SymmetricPositive3 {
 public:
  explicit SymmetricPositive3(const Eigen::Matrix<Scalar, 3, 3>& a) {
    inverse_d1_ = Reciprocal(a(0, 0));
    l21_ = a(1, 0) * inverse_d1_;
    l31_ = a(2, 0) * inverse_d1_;
    const Scalar d2 = a(1, 1) - l21_ * a(1, 0);
    inverse_d2_ = Reciprocal(d2);
    l32_ = (a(2, 1) - l31_ * a(1, 0)) * inverse_d2_;
    const Scalar d3 = a(2, 2) - l31_ * a(2, 0) - l32_ * l32_ * d2;
    inverse_d3_ = Reciprocal(d3);
  }
  // x = A^-1 b.
  Vector3<Scalar> Solve(const Vector3<Scalar>& b) const {
    const Scalar y2 = b[1] - l21_ * b[0];
    const Scalar y3 = b[2] - l31_ * b[0] - l32_ * y2;
    Vector3<Scalar> x;
    x[2] = y3 * inverse_d3_;
    x[1] = y2 * inverse_d2_ - l32_ * x[2];
    x[0] = b[0] * inverse_d1_ - l21_ * x[1] - l31_ * x[2];
    return x;
  }

 private:
  Scalar inverse_d1_, inverse_d2_, inverse_d3_, l21_, l31_, l32_;
};

// x = A^-1 b for a symmetric positive definite 3x3 A (one right-hand side).
template <typename Scalar>
Vector3<Scalar> SolveSymmetricPositive3(const Eigen::Matrix<Scalar, 3, 3>& a,
                                        const Vector3<Scalar>& b) {
  return SymmetricPositive3<Scalar>(a).Solve(b);
}

namespace weighting_detail {

// a . b (two vector expressions of one length). float: a MulAdd chain, one fused multiply-add and
// one rounding per term after the first (a multiply and an add in Eigen's sum, which the build
// does not let the compiler fuse); double and fixed point: Eigen's sum, as before. The boost and
// the null-space velocity below keep Eigen's products outside float likewise: double and Q11.20
// give the same bits as before the float path was fused.
template <typename Scalar, typename A, typename B>
[[gnu::always_inline]] inline Scalar Dot(const A& a, const B& b) {
  if constexpr (std::is_same_v<Scalar, float>) {
    Scalar sum = a(0) * b(0);
    for (int k = 1; k < a.size(); ++k) {
      sum = MulAdd(a(k), b(k), sum);
    }
    return sum;
  } else {
    return a.dot(b);
  }
}

}  // namespace weighting_detail

// The boost's configuration-time constants, from mu > lambda > 0 [m].
template <typename Scalar>
struct ForceWeighting {
  Scalar root_inverse_span_per_m{0};  // 1 / sqrt(mu^2 - lambda^2) [1/m]
  Scalar damping_ratio{0};            // lambda^2 / (mu^2 - lambda^2) [1]
  Scalar inverse_span_per_m2{0};      // 1 / (mu^2 - lambda^2) [1/m^2]

  static bool Valid(double mu_m, double lambda_m) { return lambda_m > 0 && mu_m > lambda_m; }
  static ForceWeighting Make(double mu_m, double lambda_m) {
    const double span_m2 = mu_m * mu_m - lambda_m * lambda_m;
    return ForceWeighting{static_cast<Scalar>(1.0 / std::sqrt(span_m2)),
                          static_cast<Scalar>(lambda_m * lambda_m / span_m2),
                          static_cast<Scalar>(1.0 / span_m2)};
  }
};

// (J J^T + lambda^2 I) / (mu^2 - lambda^2) at one pose, factored once for the boost and the
// null-space velocity of a tick. The Jacobian is scaled before its rows are multiplied, not their
// products after: in Q11.20 the products' rounding then enters the solve unamplified. In float,
// where a product's rounding is relative, the Gram's six products are scaled instead (and the
// null-space velocity's right-hand side): fused, without the scaled copy of J.
template <typename Scalar, int N>
class WeightedGram {
 public:
  WeightedGram(const Jacobian<Scalar, N>& j, const ForceWeighting<Scalar>& w)
      : j_(j), scaled_j_(Scaled(j, w)), factors_(Gram(j, scaled_j_, w)), weighting_(w) {}

  // boost [N m] of the force f [N] (base frame, clipped per axis to kWeightedForceRangeN).
  Eigen::Matrix<Scalar, N, 1> Boost(const Vector3<Scalar>& force_n) const {
    const Scalar range(kWeightedForceRangeN);
    Vector3<Scalar> clipped;
    for (int r = 0; r < 3; ++r) {
      clipped[r] = Clamp(force_n[r], -range, range);
    }
    if constexpr (!std::is_same_v<Scalar, float>) {
      return j_.transpose() * factors_.Solve(clipped);
    } else {
      const Vector3<Scalar> solved = factors_.Solve(clipped);
      Eigen::Matrix<Scalar, N, 1> boost;
      for (int i = 0; i < N; ++i) {
        boost[i] = weighting_detail::Dot<Scalar>(j_.col(i), solved);
      }
      return boost;
    }
  }

  // q' less its part the cuff moves with: q' - J^T (J J^T + lambda^2 I)^-1 J q' [rad/s], the joint
  // motion the wearer cannot feel (and near a singularity, the motion a push can hardly move).
  Eigen::Matrix<Scalar, N, 1> NullSpaceVelocity(const Eigen::Matrix<Scalar, N, 1>& qd) const {
    if constexpr (!std::is_same_v<Scalar, float>) {
      const Vector3<Scalar> cuff = scaled_j_ * qd;  // J q' / sqrt(mu^2 - lambda^2)
      return qd - scaled_j_.transpose() * factors_.Solve(cuff);
    } else {  // q' - J^T A^-1 (J q' / (mu^2 - lambda^2)), A the scaled Gram
      Vector3<Scalar> cuff;
      for (int r = 0; r < 3; ++r) {
        cuff[r] = weighting_.inverse_span_per_m2 * weighting_detail::Dot<Scalar>(j_.row(r), qd);
      }
      const Vector3<Scalar> solved = factors_.Solve(cuff);
      Eigen::Matrix<Scalar, N, 1> velocity;
      for (int i = 0; i < N; ++i) {
        velocity[i] = qd[i] - weighting_detail::Dot<Scalar>(j_.col(i), solved);
      }
      return velocity;
    }
  }

 private:
  // J / sqrt(mu^2 - lambda^2); float does without it (left unset).
  static Jacobian<Scalar, N> Scaled(const Jacobian<Scalar, N>& j, const ForceWeighting<Scalar>& w) {
    if constexpr (std::is_same_v<Scalar, float>) {
      (void)w;
      return Jacobian<Scalar, N>();
    } else {
      return j * w.root_inverse_span_per_m;
    }
  }
  static Eigen::Matrix<Scalar, 3, 3> Gram(const Jacobian<Scalar, N>& j,
                                          const Jacobian<Scalar, N>& scaled_j,
                                          const ForceWeighting<Scalar>& w) {
    Eigen::Matrix<Scalar, 3, 3> scaled;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c <= r; ++c) {
        if constexpr (std::is_same_v<Scalar, float>) {
          (void)scaled_j;
          scaled(r, c) = w.inverse_span_per_m2 * weighting_detail::Dot<Scalar>(j.row(r), j.row(c));
        } else {
          (void)j;
          scaled(r, c) = scaled_j.row(r).dot(scaled_j.row(c));
        }
      }
      scaled(r, r) += w.damping_ratio;
    }
    return scaled;
  }

  const Jacobian<Scalar, N>& j_;
  Jacobian<Scalar, N> scaled_j_;  // J / sqrt(mu^2 - lambda^2), not in float
  SymmetricPositive3<Scalar> factors_;
  const ForceWeighting<Scalar>& weighting_;
};

// The weak-direction boost at one pose (WeightedGram::Boost).
template <typename Scalar, int N>
Eigen::Matrix<Scalar, N, 1> WeakDirectionBoost(const Jacobian<Scalar, N>& j,
                                               const Vector3<Scalar>& force_n,
                                               const ForceWeighting<Scalar>& w) {
  return WeightedGram<Scalar, N>(j, w).Boost(force_n);
}

// The null-space velocity at one pose (WeightedGram::NullSpaceVelocity).
template <typename Scalar, int N>
Eigen::Matrix<Scalar, N, 1> NullSpaceVelocity(const Jacobian<Scalar, N>& j,
                                              const Eigen::Matrix<Scalar, N, 1>& qd,
                                              const ForceWeighting<Scalar>& w) {
  return WeightedGram<Scalar, N>(j, w).NullSpaceVelocity(qd);
}

// v scaled down as a whole so that no element exceeds bound (> 0) in magnitude: unlike clamping
// each element, this keeps its direction.
template <typename Scalar, int N>
Eigen::Matrix<Scalar, N, 1> ScaledWithin(Eigen::Matrix<Scalar, N, 1> v, Scalar bound) {
  Scalar largest(0);
  for (int i = 0; i < N; ++i) {
    const Scalar magnitude = Abs(v[i]);
    largest = magnitude > largest ? magnitude : largest;
  }
  if (largest > bound) {
    v *= bound / largest;
  }
  return v;
}

}  // namespace exo::model
