#pragma once
// Elementary functions written out in portable C++ for every number that feeds a run's results
// (the world's physics and sensing, the chasers' and the escapee's decisions), so that one config
// and seed give the same bits on every host. glibc's libm does not: it picks its code by CPU
// (__sincos_fma with FMA and AVX2, __sincos_sse2 without; __ieee754_atan2_fma or _avx), and the
// variants differ in last bits, enough to change a run from the round where they first do (seed 3
// of the default profile, round 9: docs/notes/speed.md, "Portable math"). Here every + and * rounds
// once, as written (the build sets -ffp-contract=off), the tables are constants
// (bus/portable_math_tables.py prints them), and only IEEE-exact operations of the C library are
// used (fabs, fmod, frexp, copysign). It is also faster than libm on the bounded arguments a run
// has.
//
// Accuracy against long double (tests/bus/portable_math_test.cpp, the worst of 400,000
// arguments each): sin 2.3 ulp, cos 2.2, atan2 2.1, exp 1.0, log 2.0, tanh 3.1; pow (positive
// bases only) 2.5 ulp times (1 + |y log x|). Special values (NaN, infinities, signed zeros) are
// C99's (Annex F).

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace pursuit::bus::pmath {
namespace detail {

// pi / 32 in four parts (24, 24, 24 and 53 significant bits): k * part is exact for |k| < 2^29
constexpr double kPio32a = 0x1.921fb40000000p-4;
constexpr double kPio32b = 0x1.4442d00000000p-28;
constexpr double kPio32c = 0x1.8469880000000p-52;
constexpr double kPio32d = 0x1.8cc51701b839ap-76;
constexpr double k32OverPi = 0x1.45f306dc9c883p+3;
constexpr double kPi = 0x1.921fb54442d18p+1;  // the double nearest pi
constexpr double kPiLo = 0x1.1a62633145c07p-53;  // pi - kPi
constexpr double kPio2 = 0x1.921fb54442d18p+0;
constexpr double kPio2Lo = 0x1.1a62633145c07p-54;
// sin(j pi / 32), j = 0..63 (and cos(j pi / 32) = sin((j + 16) pi / 32))
constexpr double kSinTable[64] = {
    0x0.0p+0,
    0x1.917a6bc29b42cp-4,
    0x1.8f8b83c69a60bp-3,
    0x1.294062ed59f06p-2,
    0x1.87de2a6aea963p-2,
    0x1.e2b5d3806f63bp-2,
    0x1.1c73b39ae68c8p-1,
    0x1.44cf325091dd6p-1,
    0x1.6a09e667f3bcdp-1,
    0x1.8bc806b151741p-1,
    0x1.a9b66290ea1a3p-1,
    0x1.c38b2f180bdb1p-1,
    0x1.d906bcf328d46p-1,
    0x1.e9f4156c62ddap-1,
    0x1.f6297cff75cb0p-1,
    0x1.fd88da3d12526p-1,
    0x1.0000000000000p+0,
    0x1.fd88da3d12526p-1,
    0x1.f6297cff75cb0p-1,
    0x1.e9f4156c62ddap-1,
    0x1.d906bcf328d46p-1,
    0x1.c38b2f180bdb1p-1,
    0x1.a9b66290ea1a3p-1,
    0x1.8bc806b151741p-1,
    0x1.6a09e667f3bcdp-1,
    0x1.44cf325091dd6p-1,
    0x1.1c73b39ae68c8p-1,
    0x1.e2b5d3806f63bp-2,
    0x1.87de2a6aea963p-2,
    0x1.294062ed59f06p-2,
    0x1.8f8b83c69a60bp-3,
    0x1.917a6bc29b42cp-4,
    0x0.0p+0,
    -0x1.917a6bc29b42cp-4,
    -0x1.8f8b83c69a60bp-3,
    -0x1.294062ed59f06p-2,
    -0x1.87de2a6aea963p-2,
    -0x1.e2b5d3806f63bp-2,
    -0x1.1c73b39ae68c8p-1,
    -0x1.44cf325091dd6p-1,
    -0x1.6a09e667f3bcdp-1,
    -0x1.8bc806b151741p-1,
    -0x1.a9b66290ea1a3p-1,
    -0x1.c38b2f180bdb1p-1,
    -0x1.d906bcf328d46p-1,
    -0x1.e9f4156c62ddap-1,
    -0x1.f6297cff75cb0p-1,
    -0x1.fd88da3d12526p-1,
    -0x1.0000000000000p+0,
    -0x1.fd88da3d12526p-1,
    -0x1.f6297cff75cb0p-1,
    -0x1.e9f4156c62ddap-1,
    -0x1.d906bcf328d46p-1,
    -0x1.c38b2f180bdb1p-1,
    -0x1.a9b66290ea1a3p-1,
    -0x1.8bc806b151741p-1,
    -0x1.6a09e667f3bcdp-1,
    -0x1.44cf325091dd6p-1,
    -0x1.1c73b39ae68c8p-1,
    -0x1.e2b5d3806f63bp-2,
    -0x1.87de2a6aea963p-2,
    -0x1.294062ed59f06p-2,
    -0x1.8f8b83c69a60bp-3,
    -0x1.917a6bc29b42cp-4};
// atan(i / 16), i = 0..16
constexpr double kAtanTable[17] = {
    0x0.0p+0,
    0x1.ff55bb72cfdeap-5,
    0x1.fd5ba9aac2f6ep-4,
    0x1.7b97b4bce5b02p-3,
    0x1.f5b75f92c80ddp-3,
    0x1.362773707ebccp-2,
    0x1.6f61941e4def1p-2,
    0x1.a64eec3cc23fdp-2,
    0x1.dac670561bb4fp-2,
    0x1.0657e94db30d0p-1,
    0x1.1e00babdefeb4p-1,
    0x1.345f01cce37bbp-1,
    0x1.4978fa3269ee1p-1,
    0x1.5d58987169b18p-1,
    0x1.700a7c5784634p-1,
    0x1.819d0b7158a4dp-1,
    0x1.921fb54442d18p-1};
// ln 2 / 64 in two parts (the first of 36 significant bits): n * part is exact for |n| < 2^17
constexpr double kLn2o64a = 0x1.62e42fefa0000p-7;
constexpr double kLn2o64b = 0x1.cf79abc9e3b3ap-46;
constexpr double k64OverLn2 = 0x1.71547652b82fep+6;
// ln 2 in two parts (the first of 32 significant bits): e * part is exact for |e| < 2^21
constexpr double kLn2a = 0x1.62e42fee00000p-1;
constexpr double kLn2b = 0x1.a39ef35793c76p-33;
// 2^(j / 64), j = 0..63
constexpr double kExp2Table[64] = {
    0x1.0000000000000p+0,
    0x1.02c9a3e778061p+0,
    0x1.059b0d3158574p+0,
    0x1.0874518759bc8p+0,
    0x1.0b5586cf9890fp+0,
    0x1.0e3ec32d3d1a2p+0,
    0x1.11301d0125b51p+0,
    0x1.1429aaea92de0p+0,
    0x1.172b83c7d517bp+0,
    0x1.1a35beb6fcb75p+0,
    0x1.1d4873168b9aap+0,
    0x1.2063b88628cd6p+0,
    0x1.2387a6e756238p+0,
    0x1.26b4565e27cddp+0,
    0x1.29e9df51fdee1p+0,
    0x1.2d285a6e4030bp+0,
    0x1.306fe0a31b715p+0,
    0x1.33c08b26416ffp+0,
    0x1.371a7373aa9cbp+0,
    0x1.3a7db34e59ff7p+0,
    0x1.3dea64c123422p+0,
    0x1.4160a21f72e2ap+0,
    0x1.44e086061892dp+0,
    0x1.486a2b5c13cd0p+0,
    0x1.4bfdad5362a27p+0,
    0x1.4f9b2769d2ca7p+0,
    0x1.5342b569d4f82p+0,
    0x1.56f4736b527dap+0,
    0x1.5ab07dd485429p+0,
    0x1.5e76f15ad2148p+0,
    0x1.6247eb03a5585p+0,
    0x1.6623882552225p+0,
    0x1.6a09e667f3bcdp+0,
    0x1.6dfb23c651a2fp+0,
    0x1.71f75e8ec5f74p+0,
    0x1.75feb564267c9p+0,
    0x1.7a11473eb0187p+0,
    0x1.7e2f336cf4e62p+0,
    0x1.82589994cce13p+0,
    0x1.868d99b4492edp+0,
    0x1.8ace5422aa0dbp+0,
    0x1.8f1ae99157736p+0,
    0x1.93737b0cdc5e5p+0,
    0x1.97d829fde4e50p+0,
    0x1.9c49182a3f090p+0,
    0x1.a0c667b5de565p+0,
    0x1.a5503b23e255dp+0,
    0x1.a9e6b5579fdbfp+0,
    0x1.ae89f995ad3adp+0,
    0x1.b33a2b84f15fbp+0,
    0x1.b7f76f2fb5e47p+0,
    0x1.bcc1e904bc1d2p+0,
    0x1.c199bdd85529cp+0,
    0x1.c67f12e57d14bp+0,
    0x1.cb720dcef9069p+0,
    0x1.d072d4a07897cp+0,
    0x1.d5818dcfba487p+0,
    0x1.da9e603db3285p+0,
    0x1.dfc97337b9b5fp+0,
    0x1.e502ee78b3ff6p+0,
    0x1.ea4afa2a490dap+0,
    0x1.efa1bee615a27p+0,
    0x1.f50765b6e4540p+0,
    0x1.fa7c1819e90d8p+0};

/// x rounded to the nearest integer (ties to even), for |x| < 2^51.
inline double nearest_integer(double x) {
  constexpr double kShift = 0x1.8p52;
  return (x + kShift) - kShift;
}

/// 2^k for -1022 <= k <= 1023.
inline double two_to(int64_t k) {
  const uint64_t bits = static_cast<uint64_t>(k + 1023) << 52;
  double d;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

/// atan(t) for 0 <= t <= 1: atan(c) from the table at the nearest c = i / 16, plus the Taylor
/// series of atan(u), u = (t - c) / (1 + t c), |u| <= 1/32, to u^11 (the next term is below 2^-64).
inline double atan_unit(double t) {
  const int i = static_cast<int>(t * 16.0 + 0.5);
  const double c = i * 0.0625;
  const double u = (t - c) / (1.0 + t * c);
  const double u2 = u * u;
  constexpr double a3 = -1.0 / 3, a5 = 1.0 / 5, a7 = -1.0 / 7, a9 = 1.0 / 9, a11 = -1.0 / 11;
  return kAtanTable[i] + (u + u * u2 * (a3 + u2 * (a5 + u2 * (a7 + u2 * (a9 + u2 * a11)))));
}

/// 1 / n! for n = 0..19, each rounded once (n! itself is exact in a double up to 19!).
struct InverseFactorials {
  double of[20] = {};
  constexpr InverseFactorials() {
    double f = 1.0;
    for (int n = 0; n < 20; ++n) {
      if (n > 1) f *= n;
      of[n] = 1.0 / f;
    }
  }
};
inline constexpr InverseFactorials kInverseFactorials{};

/// e^y - 1 by its Taylor series to y^19, for |y| <= 1.1 (the next term is below 2^-58 |y|).
inline double expm1_taylor(double y) {
  double p = kInverseFactorials.of[19];
  for (int n = 18; n >= 1; --n) p = kInverseFactorials.of[n] + y * p;
  return y * p;
}

}  // namespace detail

/// The double nearest pi: the one pi of every angle in a run (bus/geometry.hpp uses it too).
using detail::kPi;

/// sin x and cos x, computed together.
struct SinCos {
  double sin = 0.0;
  double cos = 1.0;
};

/// sin and cos of x: x less k pi / 32 in four parts (k pi / 32 exact for |x| < 2^25), the table's
/// sin and cos of j pi / 32 (j = k mod 64) turned by the rest r (|r| <= pi / 64, Taylor to r^9 and
/// r^8). Beyond 2^25, x is first reduced modulo the double nearest 2 pi: exact, but that is not
/// 2 pi, so such an x keeps only the accuracy its own last bits give an angle.
inline SinCos sin_cos(double x) {
  using namespace detail;
  if (x == 0.0) return {x, 1.0};  // keeps the sign of a zero
  if (!(std::fabs(x) < 0x1p25)) {
    if (!std::isfinite(x)) {
      const double nan = x - x;  // NaN (quiet) for NaN and for +-inf
      return {nan, nan};
    }
    x = std::fmod(x, 2.0 * kPi);
  }
  const double kd = nearest_integer(x * k32OverPi);
  const double r = (((x - kd * kPio32a) - kd * kPio32b) - kd * kPio32c) - kd * kPio32d;
  const int j = static_cast<int>(static_cast<int64_t>(kd) & 63);
  const double z = r * r;
  constexpr double s3 = -1.0 / 6, s5 = 1.0 / 120, s7 = -1.0 / 5040, s9 = 1.0 / 362880;
  constexpr double c2 = -0.5, c4 = 1.0 / 24, c6 = -1.0 / 720, c8 = 1.0 / 40320;
  const double sin_r = r + r * z * (s3 + z * (s5 + z * (s7 + z * s9)));
  const double cos_r_minus_1 = z * (c2 + z * (c4 + z * (c6 + z * c8)));
  const double sj = kSinTable[j];
  const double cj = kSinTable[(j + 16) & 63];
  return {sj + (sj * cos_r_minus_1 + cj * sin_r), cj + (cj * cos_r_minus_1 - sj * sin_r)};
}

/// sin x.
inline double sin(double x) { return sin_cos(x).sin; }
/// cos x.
inline double cos(double x) { return sin_cos(x).cos; }

/// The angle of (x, y) in [-pi, pi], with C99's signed zeros and infinities.
inline double atan2(double y, double x) {
  using namespace detail;
  if (std::isnan(x) || std::isnan(y)) return x + y;
  const double ax = std::fabs(x);
  const double ay = std::fabs(y);
  double a;  // atan2(|y|, x) in [0, pi]
  if (ay == 0.0) {
    a = std::signbit(x) ? kPi : 0.0;
  } else if (std::isinf(ax) && std::isinf(ay)) {
    a = std::signbit(x) ? 3.0 * (0.5 * kPio2) : 0.5 * kPio2;
  } else if (ay <= ax) {
    const double t = atan_unit(ay / ax);
    a = std::signbit(x) ? kPi - (t - kPiLo) : t;
  } else {
    const double t = atan_unit(ax / ay);
    a = std::signbit(x) ? kPio2 + (t + kPio2Lo) : kPio2 - (t - kPio2Lo);
  }
  return std::copysign(a, y);
}

/// e^x: x = (64 k + j) ln 2 / 64 + r, |r| <= ln 2 / 128; 2^k 2^(j/64) (1 + r + ... + r^6 / 6!).
inline double exp(double x) {
  using namespace detail;
  if (std::isnan(x)) return x;
  if (x > 709.782712893384) return std::numeric_limits<double>::infinity();
  if (x < -745.2) return 0.0;
  const double nd = nearest_integer(x * k64OverLn2);
  const double r = (x - nd * kLn2o64a) - nd * kLn2o64b;
  const int64_t n = static_cast<int64_t>(nd);
  const int j = static_cast<int>(n & 63);
  const int64_t k = (n - j) / 64;
  constexpr double e2 = 1.0 / 2, e3 = 1.0 / 6, e4 = 1.0 / 24, e5 = 1.0 / 120, e6 = 1.0 / 720;
  const double expm1_r = r + r * r * (e2 + r * (e3 + r * (e4 + r * (e5 + r * e6))));
  const double t = kExp2Table[j];
  const double m = t + t * expm1_r;  // in [0.99, 2)
  if (k >= -1022) return m * two_to(k);
  return (m * two_to(k + 600)) * two_to(-600);  // a subnormal result: one rounding, at the end
}

/// The natural logarithm: x = 2^e m, m in [sqrt(1/2), sqrt(2)), log m = 2 atanh(s),
/// s = (m - 1) / (m + 1), |s| <= 0.172, by its series to s^21 (the next term is below 2^-60 s).
inline double log(double x) {
  using namespace detail;
  if (std::isnan(x) || x < 0.0) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return -std::numeric_limits<double>::infinity();
  if (std::isinf(x)) return x;
  int e = 0;
  double m = std::frexp(x, &e);  // m in [0.5, 1)
  if (m < 0.70710678118654752) {
    m *= 2.0;
    e -= 1;
  }
  const double f = m - 1.0;  // exact
  const double s = f / (2.0 + f);
  const double z = s * s;
  double p = 1.0 / 21;
  for (int n = 19; n >= 3; n -= 2) p = 1.0 / n + z * p;
  const double log_m = 2.0 * s + 2.0 * s * z * p;
  const double de = e;
  return de * kLn2a + (de * kLn2b + log_m);
}

/// x^y for x > 0 (NaN for x <= 0; 1 for x == 1): e^(y log x).
inline double pow(double x, double y) {
  if (!(x > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  if (x == 1.0 || y == 0.0) return 1.0;
  return exp(y * log(x));
}

/// tanh x: e / (e + 2), e = e^(2|x|) - 1, for |x| <= 0.55; 1 - 2 / (e^(2|x|) + 1) above; the sign
/// of x restored.
inline double tanh(double x) {
  if (std::isnan(x)) return x;
  const double a = std::fabs(x);
  double t;
  if (a < 0x1p-27) {
    return x;  // tanh x = x - x^3 / 3 + ...: the rest is below half an ulp of x
  } else if (a <= 0.55) {
    const double e = detail::expm1_taylor(2.0 * a);
    t = e / (e + 2.0);
  } else if (a < 22.0) {
    t = 1.0 - 2.0 / (exp(2.0 * a) + 1.0);
  } else {
    t = 1.0;  // 1 - tanh 22 < 2^-62
  }
  return std::copysign(t, x);
}

}  // namespace pursuit::bus::pmath
