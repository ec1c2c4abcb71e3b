// Finding a process by its arguments (tools/launcher.hpp), as slurm-run finds the world task it
// watches: a live child is found by program and flag value, not by another value or program, and
// is no longer "that process" once it has ended.

#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/support/polling.hpp"
#include "tools/launcher.hpp"

namespace {
namespace fs = std::filesystem;
using pursuit::tools::find_process;
using pursuit::tools::is_process;
using pursuit::tools::process_arguments;

TEST(ProcessLookupTest, AProcessIsFoundByProgramAndFlagValueUntilItEnds) {
  const std::string sleep = pursuit::tools::find_program("sleep");
  ASSERT_FALSE(sleep.empty());
  const fs::path log = fs::temp_directory_path() / ("pursuit-lookup-" + std::to_string(getpid()) + ".log");
  pursuit::tools::ProcessGroup group;
  // sleep adds up its operands: `sleep 30 0.<pid>` sleeps about 30 s, with a command line no other
  // process holds. Its first operand stands for the flag, the second for the flag's value.
  const std::string seconds = "30", flag_value = "0." + std::to_string(getpid());
  group.spawn("sleep", {sleep, seconds, flag_value}, log.string());
  const pid_t child = group.child(0).pid;

  pid_t found = -1;
  ASSERT_TRUE(pursuit::testing::wait_until(
      [&] { return (found = find_process(sleep, seconds, flag_value)) > 0; }, std::chrono::seconds(10)));
  EXPECT_EQ(found, child);
  EXPECT_EQ(process_arguments(child), (std::vector<std::string>{sleep, seconds, flag_value}));
  EXPECT_TRUE(is_process(child, sleep, seconds, flag_value));
  EXPECT_FALSE(is_process(child, sleep, seconds, flag_value + "1"));   // another value
  EXPECT_FALSE(is_process(child, "/bin/true", seconds, flag_value));  // another program
  EXPECT_FALSE(is_process(child, sleep, flag_value, seconds));        // the pair the other way round
  EXPECT_EQ(find_process(sleep, seconds, flag_value + "1"), -1);

  group.stop_all(std::chrono::milliseconds(2000));
  EXPECT_FALSE(is_process(child, sleep, seconds, flag_value));
  EXPECT_TRUE(process_arguments(child).empty());
  fs::remove(log);
}

TEST(ProcessLookupTest, AProcessThatIsGoneHasNoArguments) {
  EXPECT_TRUE(process_arguments(-1).empty());
  EXPECT_TRUE(process_arguments(0).empty());
  EXPECT_FALSE(is_process(-1, "/bin/sleep", "--out", "x"));
}

}  // namespace
