// `pursuit shm-clean` on what a real Fast DDS participant killed with SIGKILL leaves (a robot
// started by hand on its machine): its transport segment, its data-sharing pools and its domain's
// port files go, and nothing a live process holds does. The suite holds ctest's dev_shm lock
// (tests/CMakeLists.txt), as ShmCleanupTest does, whose made-up files a sweep of the host would take.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <fcntl.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "tests/support/domains.hpp"
#include "tests/support/files.hpp"
#include "tests/support/polling.hpp"
#include "tests/support/shm_names.hpp"
#include "tools/launcher.hpp"

namespace {
namespace fs = std::filesystem;
using pursuit::testing::read_file;

std::string pursuit_cmd(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(PURSUIT_BIN_DIR) + "/pursuit shm-clean " + args + " > " + log.string() + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << read_file(log);
  return read_file(log);
}

TEST(ShmCleanCommandTest, WhatAKilledParticipantLeftGoesAndWhatIsHeldStays) {
  const pursuit::testing::TempFolder dir("pursuit-shm-clean");
  const int domain = pursuit::testing::lease_domain();
  pursuit::tools::ProcessGroup group;
  const fs::path log = dir.path() / "probe.log";
  group.spawn("probe", {std::string(PURSUIT_BIN_DIR) + "/pursuit-dds-probe", "--mode", "idle", "--domain",
                        std::to_string(domain), "--id", "2"},
              log.string());
  ASSERT_TRUE(pursuit::testing::wait_until([&] { return read_file(log).find("ready") != std::string::npos; },
                                           std::chrono::seconds(30)))
      << read_file(log);
  const pid_t pid = group.child(0).pid;
  // The probe's own files: those it has open or mapped (its segment and its lock, its ports, its
  // data-sharing pools), read from /proc while it lives.
  std::set<std::string> left;
  const std::set<std::string> fastdds = pursuit::tools::fastdds_shm_files();
  for (const std::string& f : pursuit::tools::held_shm_files(pid)) {
    if (fastdds.count(f)) left.insert(f);
  }
  int pools = 0;
  for (const std::string& f : left) pools += f.rfind("fast_datasharing_", 0) == 0;
  ASSERT_GT(pools, 0) << "the probe maps no data-sharing pool: nothing to test";
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  ASSERT_TRUE(group.wait_all(std::chrono::seconds(30)));
  for (const std::string& f : left) EXPECT_TRUE(fs::exists("/dev/shm/" + f)) << "SIGKILL left no " << f;

  // A file of a gone process's kind that a live process holds (this test) is never taken.
  const std::string held_name = pursuit::testing::pool_name(pid);
  const std::string held = "/dev/shm/" + held_name;
  const int fd = ::open(held.c_str(), O_CREAT | O_RDWR, 0600);
  ASSERT_GE(fd, 0);

  const std::string dry = pursuit_cmd("--dry-run", dir.path() / "dry.log");
  // Another test's group ending meanwhile may take the probe's segment (unheld, new since its
  // start) before this sweep does: a file is either listed or already gone. Its pools and ports
  // are no other group's to take.
  for (const std::string& f : left) {
    EXPECT_TRUE(dry.find("would remove /dev/shm/" + f + " ") != std::string::npos || !fs::exists("/dev/shm/" + f))
        << f << "\n" << dry;
    EXPECT_TRUE(f.rfind("fast_datasharing_", 0) != 0 || fs::exists("/dev/shm/" + f)) << "--dry-run removed " << f;
  }
  const std::string out = pursuit_cmd("", dir.path() / "clean.log");
  int removed = 0;
  for (const std::string& f : left) {
    EXPECT_FALSE(fs::exists("/dev/shm/" + f)) << f << " is left\n" << out;
    removed += out.find("removed /dev/shm/" + f + " ") != std::string::npos;
  }
  EXPECT_GE(removed, pools) << out;
  EXPECT_TRUE(fs::exists(held)) << "a held file was taken\n" << out;
  EXPECT_EQ(out.find(held_name), std::string::npos) << out;
  EXPECT_NE(out.find("file(s)"), std::string::npos) << out;
  ::close(fd);
  fs::remove(held);
}

}  // namespace
