// SPDX-License-Identifier: MIT
// The model's 3-vector and 3 x 3 products with their sums of products written out
// (SumOfProducts, DifferenceOfProducts): in float each term after the first is one fused
// multiply-add (one instruction and one rounding on the Cortex-M4F, the same bits from any host's
// fmaf); in double and fixed point the plain products and sums. The build forbids the compiler to
// fuse on its own (-ffp-contract=off), so Eigen's expressions pay a multiply and an add per term:
// these are the hot ones.
#pragma once

#include <type_traits>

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

// a + b x c. float: each component's sum of products continues from a's (two fused multiply-
// adds, where the cross product and the sum took a multiply, a fused multiply-add and an add);
// double and fixed point: a + Cross(b, c), the same bits as before.
template <typename Scalar>
[[gnu::always_inline]] inline Vector3<Scalar> CrossAdd(const Vector3<Scalar>& a,
                                                       const Vector3<Scalar>& b,
                                                       const Vector3<Scalar>& c) {
  if constexpr (std::is_same_v<Scalar, float>) {
    return Vector3<Scalar>(MulAdd(b[1], c[2], MulAdd(-b[2], c[1], a[0])),
                           MulAdd(b[2], c[0], MulAdd(-b[0], c[2], a[1])),
                           MulAdd(b[0], c[1], MulAdd(-b[1], c[0], a[2])));
  } else {
    return a + Cross(b, c);
  }
}

// a + b x c + d x e, the same way (in double and fixed point the expression as it was written).
template <typename Scalar>
[[gnu::always_inline]] inline Vector3<Scalar> CrossAdd(const Vector3<Scalar>& a,
                                                       const Vector3<Scalar>& b,
                                                       const Vector3<Scalar>& c,
                                                       const Vector3<Scalar>& d,
                                                       const Vector3<Scalar>& e) {
  if constexpr (std::is_same_v<Scalar, float>) {
    return CrossAdd(CrossAdd(a, b, c), d, e);
  } else {
    return a + Cross(b, c) + Cross(d, e);
  }
}

// m v. Always inlined, as m^T v below: in fixed point GCC left both out of line, about 30 calls
// a step, each with its call and its spills.
template <typename Scalar>
[[gnu::always_inline]] inline Vector3<Scalar> Product(const Matrix3<Scalar>& m,
                                                      const Vector3<Scalar>& v) {
  Vector3<Scalar> out;
  for (int row = 0; row < 3; ++row) {
    out[row] = SumOfProducts(m(row, 0), v[0], m(row, 1), v[1], m(row, 2), v[2]);
  }
  return out;
}

// a + m v. float: each row's sum of products continues from a's (three fused multiply-adds where
// the product and the sum took a multiply, two fused multiply-adds and an add); double and fixed
// point: a + Product(m, v), the same bits as before.
template <typename Scalar>
[[gnu::always_inline]] inline Vector3<Scalar> ProductAdd(const Vector3<Scalar>& a,
                                                         const Matrix3<Scalar>& m,
                                                         const Vector3<Scalar>& v) {
  if constexpr (std::is_same_v<Scalar, float>) {
    Vector3<Scalar> out;
    for (int row = 0; row < 3; ++row) {
      out[row] = MulAdd(m(row, 2), v[2], MulAdd(m(row, 1), v[1], MulAdd(m(row, 0), v[0], a[row])));
    }
    return out;
  } else {
    return a + Product(m, v);
  }
}

// m^T v: v in the frame whose orientation m is, from the base.
template <typename Scalar>
[[gnu::always_inline]] inline Vector3<Scalar> TransposedProduct(const Matrix3<Scalar>& m,
                                                                const Vector3<Scalar>& v) {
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
