// SPDX-License-Identifier: MIT
// Fixed-point scalar for FPU-less cores (Cortex-M0+/M3): Fixed<F> is a signed 32-bit Q(31-F).F
// number, usable as an Eigen scalar (NumTraits below) and by every kernel template.
//
// Arithmetic (docs/performance.md has the per-quantity ranges):
//   + - saturate to [lowest, highest] (on the sum's overflow flag);
//   *   64-bit product, rounded to nearest, saturated (one compare of its high word);
//   /   64-bit dividend (a << F) / b, truncated toward zero, saturated; x / 0 saturates to the
//       signed end of the range (0 / 0 is 0);
//   conversions from double/float round to nearest and saturate; NaN converts to 0.
// There is no NaN or inf: IsFinite is always true, and overflow is a saturated value, which the
// supervisor's limits see as such.
//
// Math, each with its bound against the double function (tests/unit/core/fixed_test.cpp checks
// it over its domain; LSB = 2^-F):
//   Sqrt    x >= 0, integer square root of x 2^F: <= 1 LSB; negative -> 0
//   Exp     Cody-Waite reduction by ln 2, degree-7 polynomial in Q2.30: <= 2 LSB + 2e-8 relative;
//           0 below -F ln 2, saturated above ln(highest)
//   Log     x > 0: x = m 2^e, atanh series in Q2.30: <= 3 LSB; x <= 0 -> lowest
//   Sin/Cos reduction to [-pi/2, pi/2] in Q2.30, degree-13 odd/degree-12 even Taylor: <= 2 LSB
//   Tanh    from Exp: <= 3 LSB
//   Pow     a^p = Exp(p Log a), a > 0: <= 4 LSB + 4e-7 relative x |p log a| (PowAbs uses exact
//           fast paths for p = 0.5, 1, 1.5, 2)
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace exo {

// 32 x 32 -> 64-bit products, one SMULL or SMLAL on Thumb-2. Written in C, GCC proves that an
// operand (the previous product) fits in 32 bits, drops its sign extension, and multiplies 64 x 64
// bits instead: three multiplies and a sign extension (docs/performance.md, fifth round).
#if defined(__arm__) && defined(__ARM_ARCH_ISA_THUMB) && __ARM_ARCH_ISA_THUMB >= 2
inline std::int64_t WideProduct(std::int32_t a, std::int32_t b) {
  std::uint32_t low = 0;
  std::int32_t high = 0;
  asm("smull %0, %1, %2, %3" : "=r"(low), "=r"(high) : "r"(a), "r"(b));
  return static_cast<std::int64_t>(
      (static_cast<std::uint64_t>(static_cast<std::uint32_t>(high)) << 32) | low);
}
inline std::int64_t WideProductAdd(std::int32_t a, std::int32_t b, std::int64_t addend) {
  auto low = static_cast<std::uint32_t>(addend);
  auto high = static_cast<std::int32_t>(addend >> 32);
  asm("smlal %0, %1, %2, %3" : "+r"(low), "+r"(high) : "r"(a), "r"(b));
  return static_cast<std::int64_t>(
      (static_cast<std::uint64_t>(static_cast<std::uint32_t>(high)) << 32) | low);
}
#else
inline std::int64_t WideProduct(std::int32_t a, std::int32_t b) {
  return static_cast<std::int64_t>(a) * b;
}
inline std::int64_t WideProductAdd(std::int32_t a, std::int32_t b, std::int64_t addend) {
  return static_cast<std::int64_t>(a) * b + addend;
}
#endif

template <int kFrac>
class Fixed {
  static_assert(kFrac >= 8 && kFrac <= 28, "fraction bits out of the supported range");

 public:
  static constexpr int kFractionBits = kFrac;
  static constexpr std::int32_t kRawOne = std::int32_t{1} << kFrac;

  // Uninitialised, as a double is: an Eigen matrix of Fixed is then filled, not zeroed first
  // (memset calls of 36 bytes in every kinematics product). Fixed x{} is zero.
  Fixed() = default;
  template <typename Integer, std::enable_if_t<std::is_integral_v<Integer>, int> = 0>
  constexpr Fixed(Integer value)  // NOLINT: implicit, exact within the range
      : raw_(Saturate(static_cast<std::int64_t>(value) * kRawOne)) {}
  constexpr Fixed(double value) : raw_(FromDouble(value)) {}  // NOLINT
  constexpr Fixed(float value) : raw_(FromFloat(value)) {}    // NOLINT

  static constexpr Fixed FromRaw(std::int32_t raw) { return Fixed(RawTag{}, raw); }
  static constexpr Fixed Highest() { return FromRaw(std::numeric_limits<std::int32_t>::max()); }
  static constexpr Fixed Lowest() { return FromRaw(std::numeric_limits<std::int32_t>::min()); }
  static constexpr Fixed Epsilon() { return FromRaw(1); }

  constexpr std::int32_t raw() const { return raw_; }
  explicit constexpr operator double() const { return static_cast<double>(raw_) / kRawOne; }
  explicit constexpr operator float() const {
    return static_cast<float>(raw_) * (1.0F / static_cast<float>(kRawOne));
  }
  // Truncates toward zero, as for a float.
  explicit constexpr operator int() const {
    return raw_ >= 0 ? raw_ >> kFrac : -((-static_cast<std::int64_t>(raw_)) >> kFrac);
  }

  // Saturates a 64-bit raw value into the 32-bit range.
  static constexpr std::int32_t Saturate(std::int64_t raw) {
    return raw > std::numeric_limits<std::int32_t>::max() ? std::numeric_limits<std::int32_t>::max()
           : raw < std::numeric_limits<std::int32_t>::min()
               ? std::numeric_limits<std::int32_t>::min()
               : static_cast<std::int32_t>(raw);
  }

  constexpr Fixed operator-() const {
    return FromRaw(raw_ == std::numeric_limits<std::int32_t>::min()
                       ? std::numeric_limits<std::int32_t>::max()
                       : -raw_);
  }
  constexpr Fixed operator+() const { return *this; }
  // The sum's overflow flag decides the saturation (ADDS and a branch on a Cortex-M3, where a
  // 64-bit sum and two 64-bit compares took nine instructions).
  constexpr Fixed& operator+=(Fixed b) {
    std::int32_t sum = 0;
    raw_ = __builtin_expect(__builtin_add_overflow(raw_, b.raw_, &sum), 0) ? SaturatedToward(b.raw_)
                                                                           : sum;
    return *this;
  }
  constexpr Fixed& operator-=(Fixed b) {
    std::int32_t difference = 0;
    raw_ = __builtin_expect(__builtin_sub_overflow(raw_, b.raw_, &difference), 0)
               ? SaturatedToward(b.raw_ < 0 ? 1 : -1)
               : difference;
    return *this;
  }
  // round(a b 2^-F), halves up, saturated. On Thumb-2: SMULL, then the shift into 32 bits adds
  // the last bit shifted out (the rounding) through the carry, LSRS and ADC; the high word decides
  // whether that is the result: for it in [-2^(F-1), 2^(F-1) - 1), a b 2^-F + 1/2 lies inside
  // [-2^31, 2^31 - 2^(32-F) + 1], which 32 bits hold. Any other high word (a product within
  // 2^(32-2F) of the top of the range, or outside it) takes the exact 64-bit rounding and
  // saturation. Five instructions and a branch where the C form took eight.
  Fixed& operator*=(Fixed b) {
#if defined(__arm__) && defined(__ARM_ARCH_ISA_THUMB) && __ARM_ARCH_ISA_THUMB >= 2
    std::uint32_t low = 0;
    std::int32_t high = 0;
    std::int32_t rounded = 0;
    asm("smull %[low], %[high], %[a], %[b]\n\t"
        "lsrs %[low], %[low], %[frac]\n\t"
        "adc %[rounded], %[low], %[high], lsl %[left]"
        : [low] "=&r"(low), [high] "=&r"(high), [rounded] "=r"(rounded)
        : [a] "r"(raw_), [b] "r"(b.raw_), [frac] "I"(kFrac), [left] "I"(32 - kFrac)
        : "cc");
    if (__builtin_expect(static_cast<std::uint32_t>(high) + (std::uint32_t{1} << (kFrac - 1)) <
                             (std::uint32_t{1} << kFrac) - 1,
                         1)) {
      raw_ = rounded;
      return *this;
    }
#endif
    raw_ = ExactProduct(raw_, b.raw_);
    return *this;
  }
  constexpr Fixed& operator/=(Fixed b) {
    if (b.raw_ == 0) {
      raw_ = raw_ > 0 ? Highest().raw_ : (raw_ < 0 ? Lowest().raw_ : 0);
      return *this;
    }
    // The C library's 64-bit division: a 64/32-bit long division on the hardware's 32-bit one
    // measured 72 instructions against its 78 on the Cortex-M3, not worth its own code.
    raw_ = Saturate((static_cast<std::int64_t>(raw_) * kRawOne) / b.raw_);
    return *this;
  }

  friend constexpr Fixed operator+(Fixed a, Fixed b) {
    return a += b;
  }
  friend constexpr Fixed operator-(Fixed a, Fixed b) {
    return a -= b;
  }
  friend Fixed operator*(Fixed a, Fixed b) {
    return a *= b;
  }
  friend constexpr Fixed operator/(Fixed a, Fixed b) {
    return a /= b;
  }
  friend constexpr bool operator==(Fixed a, Fixed b) {
    return a.raw_ == b.raw_;
  }
  friend constexpr bool operator!=(Fixed a, Fixed b) {
    return a.raw_ != b.raw_;
  }
  friend constexpr bool operator<(Fixed a, Fixed b) {
    return a.raw_ < b.raw_;
  }
  friend constexpr bool operator<=(Fixed a, Fixed b) {
    return a.raw_ <= b.raw_;
  }
  friend constexpr bool operator>(Fixed a, Fixed b) {
    return a.raw_ > b.raw_;
  }
  friend constexpr bool operator>=(Fixed a, Fixed b) {
    return a.raw_ >= b.raw_;
  }

 private:
  static constexpr std::int32_t FromDouble(double v) {
    if (!(v == v)) return 0;
    const double scaled = v * kRawOne;
    if (scaled >= 2147483647.0) return std::numeric_limits<std::int32_t>::max();
    if (scaled <= -2147483648.0) return std::numeric_limits<std::int32_t>::min();
    return static_cast<std::int32_t>(scaled >= 0 ? scaled + 0.5 : scaled - 0.5);
  }
  static constexpr std::int32_t FromFloat(float v) {
    if (!(v == v)) return 0;
    const float scaled = v * static_cast<float>(kRawOne);
    if (scaled >= 2147483520.0F) return std::numeric_limits<std::int32_t>::max();
    if (scaled <= -2147483648.0F) return std::numeric_limits<std::int32_t>::min();
    return static_cast<std::int32_t>(scaled >= 0 ? scaled + 0.5F : scaled - 0.5F);
  }

  // round(a b 2^-F), halves up, saturated: the definition, in 64 bits. The result fits in 32 bits
  // exactly when the rounded product's high word is in [-2^(F-1), 2^(F-1)), one unsigned compare.
  static std::int32_t ExactProduct(std::int32_t a, std::int32_t b) {
    const std::int64_t product = WideProductAdd(a, b, std::int64_t{1} << (kFrac - 1));
    const auto high = static_cast<std::uint32_t>(static_cast<std::uint64_t>(product) >> 32);
    return __builtin_expect(high + (std::uint32_t{1} << (kFrac - 1)) >= (std::uint32_t{1} << kFrac),
                            0)
               ? SaturatedToward(product < 0 ? -1 : 1)
               : static_cast<std::int32_t>(static_cast<std::uint64_t>(product) >> kFrac);
  }

  // The end of the range on the side of `direction`'s sign.
  static constexpr std::int32_t SaturatedToward(std::int32_t direction) {
    return direction < 0 ? std::numeric_limits<std::int32_t>::min()
                         : std::numeric_limits<std::int32_t>::max();
  }

  struct RawTag {};
  constexpr Fixed(RawTag, std::int32_t raw) : raw_(raw) {}

  std::int32_t raw_;
};

// The firmware's fixed-point scalar: Q11.20, range +-2048, resolution 9.5e-7.
using Q20 = Fixed<20>;

template <typename T>
struct IsFixedPoint : std::false_type {};
template <int F>
struct IsFixedPoint<Fixed<F>> : std::true_type {};
template <typename T>
inline constexpr bool kIsFixedPoint = IsFixedPoint<T>::value;

}  // namespace exo

namespace Eigen {

template <int F>
struct NumTraits<exo::Fixed<F>> : GenericNumTraits<exo::Fixed<F>> {
  using Real = exo::Fixed<F>;
  using NonInteger = exo::Fixed<F>;
  using Literal = exo::Fixed<F>;
  using Nested = exo::Fixed<F>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 2,
    MulCost = 4,
  };
  static inline Real epsilon() { return Real::Epsilon(); }
  static inline Real dummy_precision() { return Real::FromRaw(16); }
  static inline Real highest() { return Real::Highest(); }
  static inline Real lowest() { return Real::Lowest(); }
  static inline int digits10() { return 6; }
};

}  // namespace Eigen

// The math (Sqrt, Exp, Log, Sin, Cos, Tanh, Pow) with its stated bounds.
#include "exo/core/fixed_math.hpp"
