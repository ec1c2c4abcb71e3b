// bus::guarded, the one guard around every node's handlers and timers: nothing escapes, and what
// was thrown reaches the node as one line naming the handler.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "bus/bus.hpp"

namespace pursuit::bus {
namespace {

TEST(GuardedTest, ABodyThatThrowsIsReportedAsOneLineNamingTheHandler) {
  std::vector<std::string> failures;
  const HandlerFailed failed = [&](const std::string& why) { failures.push_back(why); };
  int ran = 0;
  guarded(failed, "observation", [&] { ++ran; });
  EXPECT_EQ(ran, 1);
  EXPECT_TRUE(failures.empty());
  EXPECT_NO_THROW(guarded(failed, "round", [] { throw std::runtime_error("rounds.csv: disk full"); }));
  EXPECT_NO_THROW(guarded(failed, "control", [] { throw 42; }));
  ASSERT_EQ(failures.size(), 2u);
  EXPECT_EQ(failures[0], "round handler: rounds.csv: disk full");
  EXPECT_EQ(failures[1], "control handler: an exception that is not a std::exception");
}

}  // namespace
}  // namespace pursuit::bus
