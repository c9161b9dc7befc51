// SPDX-License-Identifier: MIT
// The model's 3-vector and 3 x 3 products with their sums of products written out
// (SumOfProducts, DifferenceOfProducts): in float each term after the first is one fused
// multiply-add (one instruction and one rounding on the Cortex-M4F, the same bits from any host's
// fmaf); in double and fixed point the plain products and sums. The build forbids the compiler to
// fuse on its own (-ffp-contract=off), so Eigen's expressions pay a multiply and an add per term:
// these are the hot ones.
#pragma once

#include "exo/core/scalar.hpp"
#include "exo/model/chain.hpp"

namespace exo::model {

template <typename Scalar>
Scalar Dot(const Vector3<Scalar>& a, const Vector3<Scalar>& b) {
  return SumOfProducts(a[0], b[0], a[1], b[1], a[2], b[2]);
}

template <typename Scalar>
[[gnu::always_inline]] inline Vector3<Scalar> Cross(const Vector3<Scalar>& a,
                                                    const Vector3<Scalar>& b) {
  return Vector3<Scalar>(DifferenceOfProducts(a[1], b[2], a[2], b[1]),
                         DifferenceOfProducts(a[2], b[0], a[0], b[2]),
                         DifferenceOfProducts(a[0], b[1], a[1], b[0]));
}

// m v
template <typename Scalar>
Vector3<Scalar> Product(const Matrix3<Scalar>& m, const Vector3<Scalar>& v) {
  Vector3<Scalar> out;
  for (int row = 0; row < 3; ++row) {
    out[row] = SumOfProducts(m(row, 0), v[0], m(row, 1), v[1], m(row, 2), v[2]);
  }
  return out;
}

// m^T v: v in the frame whose orientation m is, from the base.
template <typename Scalar>
Vector3<Scalar> TransposedProduct(const Matrix3<Scalar>& m, const Vector3<Scalar>& v) {
  Vector3<Scalar> out;
  for (int col = 0; col < 3; ++col) {
    out[col] = SumOfProducts(m(0, col), v[0], m(1, col), v[1], m(2, col), v[2]);
  }
  return out;
}

// a b
template <typename Scalar>
Matrix3<Scalar> Product(const Matrix3<Scalar>& a, const Matrix3<Scalar>& b) {
  Matrix3<Scalar> out;
  for (int col = 0; col < 3; ++col) {
    out.col(col) = Product(a, Vector3<Scalar>(b.col(col)));
  }
  return out;
}

}  // namespace exo::model
