// Fuzz target: the portable elementary functions (bus/portable_math.hpp) on arbitrary doubles.
// Input: up to 64 bytes, read as doubles, 8 bytes each (any bit pattern: NaNs with payloads,
// infinities, signed zeros, subnormals). A finding is a crash, a sanitizer report, a result outside
// its function's range, sin and cos that are not a unit vector, a broken symmetry, or a result
// further from libm's than the accuracy the header states (where libm is itself accurate).

#include <cmath>
#include <cstdint>
#include <cstring>

#include "bus/portable_math.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {
namespace pm = pursuit::bus::pmath;
using pursuit::fuzz::require;

// |a - b| in units of the last place of b (b normal or zero), with a floor of the smallest
// subnormal's scale so that results near zero compare absolutely.
double ulps(double a, double b) {
  int e = 0;
  std::frexp(b, &e);
  const double ulp = b == 0.0 ? 0x1p-1074 : std::ldexp(1.0, e - 53 < -1074 ? -1074 : e - 53);
  return std::fabs(a - b) / ulp;
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

void check_one(double x, double y) {
  // sin and cos.
  const pm::SinCos sc = pm::sin_cos(x);
  require(same(sc.sin, pm::sin(x)) && same(sc.cos, pm::cos(x)), "sin_cos = (sin, cos)");
  if (std::isfinite(x)) {
    require(std::fabs(sc.sin) <= 1.0 && std::fabs(sc.cos) <= 1.0, "|sin|, |cos| <= 1");
    require(std::fabs(sc.sin * sc.sin + sc.cos * sc.cos - 1.0) < 1e-15, "sin^2 + cos^2 = 1");
    require(same(pm::sin(-x), -sc.sin) && same(pm::cos(-x), sc.cos), "sin odd, cos even");
    if (std::fabs(x) < 0x1p25) {
      // Near a zero of sin or cos the reduction's absolute error (below 2^-90) is what remains.
      require(ulps(sc.sin, std::sin(x)) <= 4.0 || std::fabs(sc.sin - std::sin(x)) < 0x1p-90, "sin near libm's");
      require(ulps(sc.cos, std::cos(x)) <= 4.0 || std::fabs(sc.cos - std::cos(x)) < 0x1p-90, "cos near libm's");
    }
  } else {
    require(std::isnan(sc.sin) && std::isnan(sc.cos), "sin, cos of inf or NaN are NaN");
  }
  // atan2.
  const double a = pm::atan2(y, x);
  const double want = std::atan2(y, x);
  if (std::isnan(want)) {
    require(std::isnan(a), "atan2 NaN where C99 says NaN");
  } else {
    require(std::fabs(a) <= pm::kPi, "atan2 in [-pi, pi]");
    require(std::signbit(a) == std::signbit(want), "atan2's sign");
    require(ulps(a, want) <= 4.0, "atan2 near libm's");
    require(same(pm::atan2(-y, x), -a), "atan2 odd in y");
  }
  // exp, log, tanh, pow.
  const double e = pm::exp(x);
  if (std::isnan(x)) {
    require(std::isnan(e), "exp(NaN)");
  } else {
    require(e >= 0.0, "exp >= 0");
    const double want_e = std::exp(x);
    if (std::isfinite(want_e) && want_e < 0x1p1023) require(ulps(e, want_e) <= 3.0, "exp near libm's");
  }
  if (x > 0.0 && std::isfinite(x)) require(ulps(pm::log(x), std::log(x)) <= 3.0, "log near libm's");
  if (x < 0.0 || std::isnan(x)) require(std::isnan(pm::log(x)), "log of a negative or NaN is NaN");
  const double t = pm::tanh(x);
  if (!std::isnan(x)) {
    require(std::fabs(t) <= 1.0, "|tanh| <= 1");
    require(same(pm::tanh(-x), -t), "tanh odd");
    require(ulps(t, std::tanh(x)) <= 4.0, "tanh near libm's");
  }
  if (x > 0.0 && std::isfinite(x) && std::isfinite(y)) {
    const double p = pm::pow(x, y);
    const double want_p = std::pow(x, y);
    if (want_p > 0x1p-1000 && want_p < 0x1p1000) {
      require(ulps(p, want_p) <= 3.0 * (1.0 + std::fabs(y * std::log(x))), "pow near libm's");
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  double v[8] = {};
  const size_t n = size / 8 < 8 ? size / 8 : 8;
  for (size_t i = 0; i < n; ++i) std::memcpy(&v[i], data + 8 * i, 8);
  for (size_t i = 0; i < n; ++i) check_one(v[i], v[(i + 1) % n]);
  return 0;
}
