// SPDX-License-Identifier: MIT
// The first kernel run on every board: a fixed-size 5x5 linear solve and a first-order recursive
// filter, each checked against a closed form that does not come from the code under test.
#pragma once

#include <Eigen/Dense>
#include <cmath>

namespace exo::test {

// A symmetric, diagonally dominant 5x5 matrix: a_ij = 1 / (1 + |i - j|) + 4 on the diagonal.
template <typename Scalar>
Eigen::Matrix<Scalar, 5, 5> SmokeMatrix() {
  Eigen::Matrix<Scalar, 5, 5> a;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      const int distance = i > j ? i - j : j - i;
      a(i, j) = Scalar(1) / Scalar(1 + distance) + (i == j ? Scalar(4) : Scalar(0));
    }
  }
  return a;
}

// Solves A x = A x_true and returns max |x - x_true| (x_true = [1, -2, 3, -4, 5]).
template <typename Scalar>
Scalar SmokeSolveError() {
  const Eigen::Matrix<Scalar, 5, 5> a = SmokeMatrix<Scalar>();
  Eigen::Matrix<Scalar, 5, 1> x_true;
  x_true << Scalar(1), Scalar(-2), Scalar(3), Scalar(-4), Scalar(5);
  const Eigen::Matrix<Scalar, 5, 1> b = a * x_true;
  const Eigen::Matrix<Scalar, 5, 1> x = a.partialPivLu().solve(b);
  return (x - x_true).cwiseAbs().maxCoeff();
}

// y[n] = p y[n-1] + (1 - p) u[n] driven by a unit step from n = 1 has y[n] = 1 - p^n.
// Returns max |y[n] - (1 - p^n)| over n = 1..samples.
template <typename Scalar>
Scalar SmokeFilterError(Scalar pole, int samples) {
  Scalar y = 0;
  Scalar worst = 0;
  for (int n = 1; n <= samples; ++n) {
    y = pole * y + (Scalar(1) - pole) * Scalar(1);
    const double exact = 1.0 - std::pow(static_cast<double>(pole), n);
    const Scalar error = static_cast<Scalar>(std::fabs(static_cast<double>(y) - exact));
    worst = error > worst ? error : worst;
  }
  return worst;
}

}  // namespace exo::test
