// tools::decided_exit: once a process's outcome is decided, an abort (a Fast DDS 2.9.1 assert in a
// discovery thread while peers leave) exits with that outcome; before it, an abort is an abort.

#include "tools/app.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <thread>

namespace {

TEST(DecidedExitTest, AnAbortAfterTheOutcomeIsDecidedExitsWithIt) {
  EXPECT_EXIT(
      {
        pursuit::tools::decided_exit(0);
        std::abort();
      },
      ::testing::ExitedWithCode(0), "outcome was decided");
  EXPECT_EXIT(
      {
        if (pursuit::tools::decided_exit(130) != 130) std::_Exit(1);  // it returns the code, too
        std::thread([] { std::abort(); }).join();                       // as from a Fast DDS thread
      },
      ::testing::ExitedWithCode(130), "Fast DDS 2.9.1");
}

TEST(DecidedExitTest, AnAbortBeforeTheOutcomeIsDecidedStaysAnAbort) {
  EXPECT_EXIT(std::abort(), ::testing::KilledBySignal(SIGABRT), "");
}

}  // namespace
