// Cleaning /dev/shm after a run never takes a file from a process that is starting beside it: a
// new Fast DDS file is made a moment before it is mapped, so a file is removed only if no live
// process holds it at two looks kShmSettleMs apart. (Removing such a file cut a starting robot off
// its shared-memory port, and it never joined: the CI failures of WebViewLiveTest and StopTest.)

#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "tests/support/domains.hpp"
#include "tools/launcher.hpp"

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

std::string make_file(const std::string& name) {
  const std::string path = "/dev/shm/" + name;
  const int fd = ::open(path.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0600);
  EXPECT_GE(fd, 0) << path;
  ::close(fd);
  return path;
}

// A shared-memory port file name of DDS domain `d` (`offset` past the domain's first port).
std::string port_file(int d, int offset) { return "fastrtps_port" + std::to_string(7400 + 250 * d + offset); }

// The names of `files` this test made: fastrtps_test<what><pid>.
std::set<std::string> ours(const std::set<std::string>& files, const std::string& pid) {
  std::set<std::string> out;
  for (const std::string& f : files) {
    const bool tail = f.size() >= pid.size() && f.compare(f.size() - pid.size(), pid.size(), pid) == 0;
    if (f.rfind("fastrtps_test", 0) == 0 && tail) out.insert(f);
  }
  return out;
}

TEST(ShmCleanupTest, AFileTakenUpWhileItLooksIsKeptAndGarbageGoes) {
  const std::set<std::string> before = fastdds_shm_files();
  const std::string pid = std::to_string(::getpid());
  const std::string garbage = make_file("fastrtps_testgarbage" + pid);
  const std::string held = make_file("fastrtps_testheld" + pid);
  const std::string starting = make_file("fastrtps_teststarting" + pid);
  const int held_fd = ::open(held.c_str(), O_RDONLY);
  ASSERT_GE(held_fd, 0);
  // The first look; then "a process starting beside the run" takes up its new file; the second.
  // Only this test's files are passed on: other tests' files may be new and unused right now.
  const std::set<std::string> candidates = ours(unused_shm_files(before), pid);
  EXPECT_TRUE(candidates.count("fastrtps_teststarting" + pid));
  EXPECT_FALSE(candidates.count("fastrtps_testheld" + pid)) << "held: not even a candidate";
  const int starting_fd = ::open(starting.c_str(), O_RDONLY);
  ASSERT_GE(starting_fd, 0);
  const int removed = remove_still_unused(candidates);
  EXPECT_FALSE(fs::exists(garbage)) << "a file nobody holds is removed";
  EXPECT_TRUE(fs::exists(held)) << "a file a live process holds is kept";
  EXPECT_TRUE(fs::exists(starting)) << "a file taken up between the two looks is kept";
  EXPECT_EQ(removed, 1);
  ::close(held_fd);
  ::close(starting_fd);
  for (const std::string& p : {held, starting}) fs::remove(p);
}

// Three port files made as if left by departed participants: an unused one of a leased domain, one
// of the same domain a live process (this test) holds, and an unused one of another domain. Offsets
// lie beyond any participant a test of this suite starts (10 + 2 * participant id).
struct DomainFiles {
  explicit DomainFiles(int first_offset)
      : domain(pursuit::testing::lease_domain()),
        stale(port_file(domain, first_offset)),
        held(port_file(domain, first_offset + 1)),
        elsewhere(port_file((domain + 1) % 233, first_offset + 2)) {
    for (const std::string& f : {stale, held, elsewhere}) make_file(f);
    held_fd = ::open(("/dev/shm/" + held).c_str(), O_RDONLY);
  }
  ~DomainFiles() {
    if (held_fd >= 0) ::close(held_fd);
    for (const std::string& f : {stale, held, elsewhere}) fs::remove("/dev/shm/" + f);
  }
  // What a removal by domain must leave: the stale file gone, the other two kept.
  void expect_only_stale_removed() const {
    EXPECT_FALSE(fs::exists("/dev/shm/" + stale)) << "the domain's unused port file is removed";
    EXPECT_TRUE(fs::exists("/dev/shm/" + held)) << "a port file a live process holds is kept";
    EXPECT_TRUE(fs::exists("/dev/shm/" + elsewhere)) << "another domain's file is not this process's to judge";
  }

  int domain;
  std::string stale, held, elsewhere;
  int held_fd = -1;
};

// A viewer or the last run on a shared domain outlives peers and re-creates their port files by
// writing to them, under names that were already there when it started: counted by domain, such a
// file goes once nobody holds it, while another domain's file and a held one stay.
TEST(ShmCleanupTest, PortFilesOfTheDomainGoWhenUnusedWhateverTheirAge) {
  const DomainFiles files(240);
  ASSERT_GE(files.held_fd, 0);
  const std::set<std::string> before = fastdds_shm_files();  // all three were there "at start"
  EXPECT_EQ(domain_port_files(files.domain).count(files.stale), 1u);
  EXPECT_EQ(domain_port_files(files.domain).count(files.elsewhere), 0u);

  // Judged by age alone, none of the three is a candidate; by domain, the unused one of the
  // domain is. (Only these three names are looked at: other tests' files come and go meanwhile.)
  const auto mine = [&](const std::set<std::string>& found) {
    std::set<std::string> out;
    for (const std::string& f : {files.stale, files.held, files.elsewhere}) {
      if (found.count(f)) out.insert(f);
    }
    return out;
  };
  EXPECT_TRUE(mine(unused_shm_files(before)).empty()) << "by age alone, nothing here is ours";
  const std::set<std::string> candidates = mine(unused_shm_files(before, files.domain));
  EXPECT_EQ(candidates, std::set<std::string>{files.stale}) << "held and other-domain files are no candidates";
  EXPECT_EQ(remove_still_unused(candidates), 1);
  files.expect_only_stale_removed();
}

// What `pursuit ctl`, `human` and `view` do on their way out: such a tool outlives the run it
// talked to, and the run's port files it mapped (or made again) would outlive them both. A new
// segment of another run's starting process (made, not yet mapped) is not the sweep's to judge.
TEST(ShmCleanupTest, ASweepRemovesTheDomainsUnusedPortFilesWhenItGoes) {
  const DomainFiles files(243);
  ASSERT_GE(files.held_fd, 0);
  std::string starting;
  {
    const DomainShmSweep sweep(files.domain);
    starting = make_file("fastrtps_teststarting" + std::to_string(::getpid()));  // made while it lives
    EXPECT_TRUE(fs::exists("/dev/shm/" + files.stale)) << "nothing goes while the process is on the domain";
  }
  files.expect_only_stale_removed();
  EXPECT_TRUE(fs::exists(starting)) << "a starting process's new segment was taken";
  fs::remove(starting);
}

}  // namespace
}  // namespace pursuit::tools
