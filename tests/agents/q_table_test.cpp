#include "agents/q_table.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace pursuit::agents {
namespace {

TEST(QTableTest, RandomInitIsSmallSeededAndPerRobot) {
  QTable a(100, 9), b(100, 9), c(100, 9), d(100, 9);
  a.randomize(5, 1, 0.01);
  b.randomize(5, 1, 0.01);
  c.randomize(5, 2, 0.01);
  d.randomize(6, 1, 0.01);
  EXPECT_EQ(a.values(), b.values());
  EXPECT_NE(a.values(), c.values());
  EXPECT_NE(a.values(), d.values());
  double lo = 1.0, hi = -1.0;
  for (double q : a.values()) {
    lo = std::min(lo, q);
    hi = std::max(hi, q);
  }
  EXPECT_GE(lo, -0.01);
  EXPECT_LT(hi, 0.01);
  EXPECT_LT(lo, -0.005);
  EXPECT_GT(hi, 0.005);
}

TEST(QTableTest, RowsAreRowMajor) {
  QTable t(3, 4);
  t.at(2, 1) = 7.0;
  EXPECT_EQ(t.values()[2 * 4 + 1], 7.0);
  EXPECT_EQ(t.row(2)[1], 7.0);
  EXPECT_EQ(t.states(), 3u);
  EXPECT_EQ(t.actions(), 4u);
}

}  // namespace
}  // namespace pursuit::agents
