// bus::check_ranges: the [lo, hi] a parameter struct's visit() declares is the one check of its
// ranges, for a struct read from a file and one built in code alike.

#include "bus/params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace {

struct Sample {
  double speed = 2.0;
  uint32_t cycles = 10;
  int32_t offset = 0;
  std::string name = "x";  // no range: never checked
  double free = -1e300;    // no range: never checked

  template <class V>
  void visit(V& v) {
    v("speed", speed, "a speed", 0.5, 4.0);
    v("cycles", cycles, "cycles", 1u, 100u);
    v("offset", offset, "an offset", -3, 3);
    v("name", name, "a name");
    v("free", free, "unbounded");
  }
};

TEST(CheckRangesTest, ValuesWithinTheirRangesPassIncludingTheBounds) {
  Sample s;
  EXPECT_EQ(pursuit::bus::check_ranges(s, "sample"), "");
  s.speed = 0.5;
  s.cycles = 100;
  s.offset = -3;
  EXPECT_EQ(pursuit::bus::check_ranges(s, "sample"), "");
}

TEST(CheckRangesTest, TheFirstValueOutsideItsRangeIsNamedWithTheRange) {
  Sample s;
  s.cycles = 0;
  EXPECT_EQ(pursuit::bus::check_ranges(s, "sample"), "sample.cycles (0) must be within [1, 100]");
  s.speed = 4.5;  // earlier in visit() order: reported first
  EXPECT_EQ(pursuit::bus::check_ranges(s, "sample"), "sample.speed (4.5) must be within [0.5, 4]");
  s = Sample{};
  s.offset = 4;
  EXPECT_EQ(pursuit::bus::check_ranges(s, "sample"), "sample.offset (4) must be within [-3, 3]");
}

TEST(CheckRangesTest, NotANumberAndInfinityAreRejectedAsNotFinite) {
  Sample s;
  s.speed = std::nan("");
  EXPECT_EQ(pursuit::bus::check_ranges(s, "sample"), "sample.speed (nan) must be a finite number");
  s.speed = std::numeric_limits<double>::infinity();
  EXPECT_EQ(pursuit::bus::check_ranges(s, "sample"), "sample.speed (inf) must be a finite number");
}

TEST(CheckRangesTest, TheStructItselfIsNotChanged) {
  Sample s;
  s.cycles = 0;
  const std::string err = pursuit::bus::check_ranges(s, "sample");
  EXPECT_FALSE(err.empty());
  EXPECT_EQ(s.cycles, 0u);
  EXPECT_EQ(s.name, "x");
}

}  // namespace
