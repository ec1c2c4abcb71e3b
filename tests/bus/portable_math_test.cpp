// bus/portable_math.hpp: accuracy against long double, C99's special values, exact symmetries, a
// few results pinned to the bit (what another host or compiler must also give), and no libm call
// left in the code a run's results come from.

#include "bus/portable_math.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>

#include "bus/random.hpp"

namespace {
namespace pm = pursuit::bus::pmath;
namespace fs = std::filesystem;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// |got - want| in units of the last place of the double nearest `want`.
double ulps(double got, long double want) {
  const double w = static_cast<double>(want);
  if (std::isnan(got) || std::isnan(w)) return std::isnan(got) && std::isnan(w) ? 0.0 : kInf;
  if (std::isinf(w)) return got == w ? 0.0 : kInf;
  int e = 0;
  std::frexp(w == 0.0 ? std::numeric_limits<double>::min() : w, &e);
  const long double ulp = ldexpl(1.0L, std::max(e - 53, -1074));
  return static_cast<double>(fabsl(static_cast<long double>(got) - want) / ulp);
}

// The worst error of f against the long double reference over n arguments drawn by `draw`.
template <class F, class R, class D>
double worst(int n, D draw, F f, R reference) {
  pursuit::bus::Rng rng(42);
  double worst_ulps = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = draw(rng, i);
    worst_ulps = std::max(worst_ulps, ulps(f(x), reference(x)));
  }
  return worst_ulps;
}

// Angles as a run makes them, and well beyond.
double angle(pursuit::bus::Rng& rng, int i) {
  switch (i % 4) {
    case 0: return rng.uniform(-4.0, 4.0);
    case 1: return rng.uniform(-40.0, 40.0);
    case 2: return rng.uniform(-3e7, 3e7);
    default: return std::ldexp(rng.uniform(-1.0, 1.0), -(i % 64));  // small, down to 2^-63
  }
}

TEST(PortableMathTest, SinAndCosAreWithinTwoAndAHalfUlps) {
  constexpr int n = 400000;
  EXPECT_LE(worst(n, angle, [](double x) { return pm::sin(x); }, [](double x) { return sinl(x); }), 2.5);
  EXPECT_LE(worst(n, angle, [](double x) { return pm::cos(x); }, [](double x) { return cosl(x); }), 2.5);
  // sin_cos gives the same bits as sin and cos apart.
  pursuit::bus::Rng rng(7);
  for (int i = 0; i < 10000; ++i) {
    const double x = angle(rng, i);
    const pm::SinCos sc = pm::sin_cos(x);
    ASSERT_EQ(sc.sin, pm::sin(x));
    ASSERT_EQ(sc.cos, pm::cos(x));
  }
}

TEST(PortableMathTest, Atan2IsWithinTwoAndAHalfUlpsInEveryQuadrant) {
  pursuit::bus::Rng rng(3);
  double worst_ulps = 0.0;
  for (int i = 0; i < 400000; ++i) {
    double y = rng.uniform(-700.0, 700.0);
    double x = rng.uniform(-700.0, 700.0);
    if (i % 3 == 0) y = std::ldexp(y, -(i % 50));  // near the axes
    if (i % 5 == 0) x = std::ldexp(x, -(i % 50));
    if (i % 7 == 0) x = y * (1.0 + rng.uniform(-1e-6, 1e-6));  // near the diagonals
    worst_ulps = std::max(worst_ulps, ulps(pm::atan2(y, x), atan2l(y, x)));
  }
  EXPECT_LE(worst_ulps, 2.5);
}

TEST(PortableMathTest, ExpLogPowAndTanhAreWithinTheirBounds) {
  constexpr int n = 400000;
  const auto exp_args = [](pursuit::bus::Rng& rng, int i) {
    return i % 2 ? rng.uniform(-745.0, 709.7) : rng.uniform(-20.0, 0.0);  // softmax: (q - top) / T <= 0
  };
  EXPECT_LE(worst(n, exp_args, [](double x) { return pm::exp(x); }, [](double x) { return expl(x); }), 1.5);
  const auto log_args = [](pursuit::bus::Rng& rng, int i) {
    return std::ldexp(rng.uniform(0.5, 1.0), i % 2100 - 1070);  // subnormal to huge
  };
  EXPECT_LE(worst(n, log_args, [](double x) { return pm::log(x); }, [](double x) { return logl(x); }), 2.5);
  const auto tanh_args = [](pursuit::bus::Rng& rng, int i) {
    return i % 2 ? rng.uniform(-25.0, 25.0) : std::ldexp(rng.uniform(-1.0, 1.0), -(i % 40));
  };
  EXPECT_LE(worst(n, tanh_args, [](double x) { return pm::tanh(x); }, [](double x) { return tanhl(x); }), 3.5);
  // pow through e^(y log x): the error of y log x grows with it.
  pursuit::bus::Rng rng(5);
  for (int i = 0; i < 100000; ++i) {
    const double x = rng.uniform(1e-3, 100.0);
    const double y = rng.uniform(-3.0, 3.0);
    const double bound = 2.5 * (1.0 + std::fabs(y * std::log(x)));
    ASSERT_LE(ulps(pm::pow(x, y), powl(x, y)), bound) << x << "^" << y;
  }
}

TEST(PortableMathTest, SpecialValuesAreThoseOfC99) {
  const double specials[] = {0.0, -0.0, 1.0, -1.0, kInf, -kInf, kNan, 1e-310, -1e-310};
  for (double y : specials) {
    for (double x : specials) {
      const double want = std::atan2(y, x);
      const double got = pm::atan2(y, x);
      if (std::isnan(want)) {
        EXPECT_TRUE(std::isnan(got)) << "atan2(" << y << ", " << x << ")";
      } else {
        EXPECT_EQ(got, want) << "atan2(" << y << ", " << x << ")";
        EXPECT_EQ(std::signbit(got), std::signbit(want)) << "atan2(" << y << ", " << x << ")";
      }
    }
  }
  EXPECT_TRUE(std::signbit(pm::sin(-0.0)));
  EXPECT_EQ(pm::cos(-0.0), 1.0);
  for (double x : {kInf, -kInf, kNan}) {
    EXPECT_TRUE(std::isnan(pm::sin(x)));
    EXPECT_TRUE(std::isnan(pm::cos(x)));
  }
  EXPECT_EQ(pm::exp(-kInf), 0.0);
  EXPECT_EQ(pm::exp(kInf), kInf);
  EXPECT_EQ(pm::exp(710.0), kInf);
  EXPECT_EQ(pm::exp(-746.0), 0.0);
  EXPECT_GT(pm::exp(-745.0), 0.0);  // the smallest subnormals
  EXPECT_EQ(pm::exp(0.0), 1.0);
  EXPECT_TRUE(std::isnan(pm::exp(kNan)));
  EXPECT_EQ(pm::log(1.0), 0.0);
  EXPECT_EQ(pm::log(0.0), -kInf);
  EXPECT_EQ(pm::log(kInf), kInf);
  EXPECT_TRUE(std::isnan(pm::log(-1.0)));
  EXPECT_TRUE(std::isnan(pm::log(kNan)));
  EXPECT_EQ(pm::pow(1.0, 123.0), 1.0);
  EXPECT_EQ(pm::pow(7.0, 0.0), 1.0);
  EXPECT_TRUE(std::isnan(pm::pow(-2.0, 2.0)));
  EXPECT_EQ(pm::tanh(kInf), 1.0);
  EXPECT_EQ(pm::tanh(-kInf), -1.0);
  EXPECT_TRUE(std::signbit(pm::tanh(-0.0)));
  EXPECT_TRUE(std::isnan(pm::tanh(kNan)));
}

TEST(PortableMathTest, SymmetriesHoldToTheBit) {
  pursuit::bus::Rng rng(11);
  for (int i = 0; i < 100000; ++i) {
    const double x = angle(rng, i);
    ASSERT_EQ(pm::sin(-x), -pm::sin(x)) << x;
    ASSERT_EQ(pm::cos(-x), pm::cos(x)) << x;
    ASSERT_EQ(pm::tanh(-x), -pm::tanh(x)) << x;
    const double y = rng.uniform(-10.0, 10.0);
    ASSERT_EQ(pm::atan2(-y, x), -pm::atan2(y, x)) << y << ", " << x;
  }
  // Exact where the tables are exact.
  EXPECT_EQ(pm::sin(pm::kPi / 2), 1.0);
  EXPECT_EQ(pm::cos(0.0), 1.0);
  EXPECT_EQ(pm::atan2(1.0, 1.0), pm::kPi / 4);
}

// The bits every build of this code must give, on any host: a compiler that fused a multiply and
// an add, or a changed table, shows here before it shows as a run that differs between machines.
TEST(PortableMathTest, ResultsArePinnedToTheBit) {
  EXPECT_EQ(pm::sin(1.0), 0x1.aed548f090ceep-1);
  EXPECT_EQ(pm::cos(1.0), 0x1.14a280fb5068bp-1);
  EXPECT_EQ(pm::sin(-2.5), -0x1.326af0dcfcabp-1);
  EXPECT_EQ(pm::atan2(1.0, 2.0), 0x1.dac670561bb4fp-2);
  EXPECT_EQ(pm::atan2(-3.0, -0.25), -0x1.a76873ac2bc7cp+0);
  EXPECT_EQ(pm::exp(-0.5), 0x1.368b2fc6f960ap-1);
  EXPECT_EQ(pm::exp(-10.3), 0x1.1a22859e0dc35p-15);
  EXPECT_EQ(pm::log(10.0), 0x1.26bb1bbb55516p+1);
  EXPECT_EQ(pm::tanh(0.3), 0x1.2a4dda7d914fap-2);
  EXPECT_EQ(pm::tanh(-2.0), -0x1.ed9505e1bc3d4p-1);
  EXPECT_EQ(pm::pow(0.01, 0.25), 0x1.43d136248490ep-2);
}

// Every elementary function a run's results depend on comes from portable_math: a libm call in
// the world's or the agents' code, or in the bus's geometry, would make a run depend on the host's
// CPU again (the tools' statistics and views may use libm: they do not feed a run).
TEST(PortableMathTest, NoLibmCallIsLeftInTheCores) {
  const std::regex libm(R"(std::(sin|cos|tan|asin|acos|atan|atan2|sinh|cosh|tanh|exp|exp2|expm1|log|log2|log10|log1p|pow|hypot|cbrt|erf|erfc|lgamma|tgamma)\s*\()");
  const fs::path root = PURSUIT_SOURCE_DIR;
  int files = 0;
  for (const char* dir : {"world", "agents", "bus"}) {
    for (const auto& entry : fs::recursive_directory_iterator(root / dir)) {
      const fs::path& p = entry.path();
      if (p.extension() != ".cpp" && p.extension() != ".hpp") continue;
      if (p.parent_path().filename() == "dds") continue;  // transport set-up, no run results
      std::ifstream in(p);
      std::ostringstream text;
      text << in.rdbuf();
      std::string line;
      std::istringstream lines(text.str());
      int number = 0;
      while (std::getline(lines, line)) {
        ++number;
        EXPECT_FALSE(std::regex_search(line, libm)) << p.lexically_relative(root).string() << ":" << number << ": " << line;
      }
      files++;
    }
  }
  EXPECT_GT(files, 40) << "the sources were not found under " << root;
}

}  // namespace
