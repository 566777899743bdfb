// sin, cos and atan2 from IEEE basic operations only (+ - * / sqrt, each correctly rounded
// everywhere), so that the frame path computes the same bits on every platform. The C library's
// versions differ in their last bit between glibc, musl (WebAssembly) and others, and the
// Baseline's history (the displayed, IK-refined pose) feeds such differences back into the
// network frame after frame. Accuracy: within a few units in the last place of the exact value
// (tests/rotation_test.cpp compares them with the C library's).
//
// sin and cos reduce the argument by multiples of pi/2 (pi/2 split in three parts, so that k
// times each of the first two is exact for |k| < 2^20) and sum their Taylor series to the 17th /
// 18th power on [-pi/4, pi/4], where the first omitted term is below 1e-19. atan halves the angle
// twice (atan x = 2 atan(x / (1 + sqrt(1 + x^2)))) to |x| <= tan(pi/16) and sums its series to
// the 29th power. Arguments beyond 1e5 rad (never a joint angle) fall back to the C library.
#pragma once

#include <cmath>

namespace frethand::portable {

namespace detail {
inline constexpr double kHalfPi = 1.5707963267948966;
inline constexpr double kPi = 3.141592653589793;
inline constexpr double kTwoOverPi = 0.6366197723675814;
// pi/2 = kHalfPi1 + kHalfPi2 + kHalfPi3: the first two have 33 significant bits.
inline constexpr double kHalfPi1 = 1.5707963267341256;
inline constexpr double kHalfPi2 = 6.077100506303966e-11;
inline constexpr double kHalfPi3 = 2.0222662487959506e-21;

// sin r and cos r for |r| <= pi/4: Taylor series in Horner form.
inline double sin_kernel(double r) {
  const double r2 = r * r;
  double p = 1.0 / 355687428096000.0; // 1/17!
  p = p * r2 - 1.0 / 1307674368000.0; // 1/15!
  p = p * r2 + 1.0 / 6227020800.0;    // 1/13!
  p = p * r2 - 1.0 / 39916800.0;      // 1/11!
  p = p * r2 + 1.0 / 362880.0;        // 1/9!
  p = p * r2 - 1.0 / 5040.0;          // 1/7!
  p = p * r2 + 1.0 / 120.0;           // 1/5!
  p = p * r2 - 1.0 / 6.0;             // 1/3!
  return r + r * (r2 * p);
}
inline double cos_kernel(double r) {
  const double r2 = r * r;
  double p = 1.0 / 6402373705728000.0; // 1/18!
  p = p * r2 - 1.0 / 20922789888000.0; // 1/16!
  p = p * r2 + 1.0 / 87178291200.0;    // 1/14!
  p = p * r2 - 1.0 / 479001600.0;      // 1/12!
  p = p * r2 + 1.0 / 3628800.0;        // 1/10!
  p = p * r2 - 1.0 / 40320.0;          // 1/8!
  p = p * r2 + 1.0 / 720.0;            // 1/6!
  p = p * r2 - 1.0 / 24.0;             // 1/4!
  p = p * r2 + 0.5;                    // 1/2!
  return 1.0 - r2 * p;
}

// x = k pi/2 + r, |r| <= pi/4 (about), k modulo 4 in `quadrant`.
inline double reduce(double x, int& quadrant) {
  const double k = std::nearbyint(x * kTwoOverPi);
  quadrant = static_cast<int>(static_cast<long long>(k) & 3);
  return ((x - k * kHalfPi1) - k * kHalfPi2) - k * kHalfPi3;
}

// atan x for |x| <= 1.
inline double atan_kernel(double x) {
  // Two halvings: |t| <= tan(pi/16) ~ 0.199, then the series.
  double t = x / (1.0 + std::sqrt(1.0 + x * x));
  t = t / (1.0 + std::sqrt(1.0 + t * t));
  const double t2 = t * t;
  double p = 1.0 / 29.0;
  for (int n = 27; n >= 3; n -= 2) p = p * -t2 + 1.0 / n;
  return 4.0 * (t - t * (t2 * p));
}
} // namespace detail

inline constexpr double kLibraryFallback = 1e5; // |x| beyond this: the C library's sin / cos

inline double sin(double x) {
  if (!(std::abs(x) <= kLibraryFallback)) return std::sin(x); // also NaN and infinities
  int q = 0;
  const double r = detail::reduce(x, q);
  switch (q) {
  case 0: return detail::sin_kernel(r);
  case 1: return detail::cos_kernel(r);
  case 2: return -detail::sin_kernel(r);
  default: return -detail::cos_kernel(r);
  }
}

inline double cos(double x) {
  if (!(std::abs(x) <= kLibraryFallback)) return std::cos(x);
  int q = 0;
  const double r = detail::reduce(x, q);
  switch (q) {
  case 0: return detail::cos_kernel(r);
  case 1: return -detail::sin_kernel(r);
  case 2: return -detail::cos_kernel(r);
  default: return detail::sin_kernel(r);
  }
}

// sin x and cos x from one argument reduction: the same bits as sin(x) and cos(x) apart (the
// rotations and the IK need both of every angle).
struct SinCos {
  double sin, cos;
};
inline SinCos sincos(double x) {
  if (!(std::abs(x) <= kLibraryFallback)) return {std::sin(x), std::cos(x)};
  int q = 0;
  const double r = detail::reduce(x, q);
  const double s = detail::sin_kernel(r), c = detail::cos_kernel(r);
  switch (q) {
  case 0: return {s, c};
  case 1: return {c, -s};
  case 2: return {-s, -c};
  default: return {-c, s};
  }
}

inline double atan(double x) {
  if (std::isnan(x)) return x;
  if (std::abs(x) <= 1.0) return detail::atan_kernel(x);
  const double outer = std::copysign(detail::kHalfPi, x);
  return std::isinf(x) ? outer : outer - detail::atan_kernel(1.0 / x);
}

// The angle of (x, y) in [-pi, pi], with the C library's signs for zeros.
inline double atan2(double y, double x) {
  if (std::isnan(x) || std::isnan(y)) return x + y;
  if (y == 0.0) return std::signbit(x) ? std::copysign(detail::kPi, y) : y;
  if (x == 0.0) return std::copysign(detail::kHalfPi, y);
  if (std::isinf(x) || std::isinf(y)) return std::atan2(y, x); // exact multiples of pi/4
  // Of y/x and x/y the one at most 1 in magnitude, so that atan's argument is accurate.
  const double a = std::abs(y) <= std::abs(x)
                       ? detail::atan_kernel(y / x)
                       : std::copysign(detail::kHalfPi, y / x) - detail::atan_kernel(x / y);
  if (x > 0.0) return a;
  return y >= 0.0 ? a + detail::kPi : a - detail::kPi;
}

} // namespace frethand::portable
