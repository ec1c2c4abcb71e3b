// Cleaning /dev/shm after a run never touches another run's files: the port files of the run's
// own domain go at once, any other Fast DDS file only once it is kShmQuietSeconds old and no live
// process holds it (a process that is starting creates its files a moment before it maps them).

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <ctime>
#include <filesystem>
#include <string>

#include "tools/launcher.hpp"

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

// A fake Fast DDS file in /dev/shm, `age_s` seconds old.
std::string make_file(const std::string& name, int age_s) {
  const std::string path = "/dev/shm/" + name;
  const int fd = ::open(path.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0600);
  EXPECT_GE(fd, 0) << path;
  ::close(fd);
  if (age_s > 0) {
    const timespec t[2] = {{std::time(nullptr) - age_s, 0}, {std::time(nullptr) - age_s, 0}};
    EXPECT_EQ(::utimensat(AT_FDCWD, path.c_str(), t, 0), 0);
  }
  return path;
}

TEST(ShmCleanupTest, OnlyOwnDomainsPortsOrQuietFilesAreRemoved) {
  const std::set<std::string> before = fastdds_shm_files();
  // Domain 231: ports 7400 + 250 * 231 = 65150 ... 65399; domain 230's start at 64900. Test-only
  // names (the pid) so that no real file is touched.
  const std::string pid = std::to_string(::getpid());
  const std::string own = make_file("fastrtps_port65151", 0);
  const std::string other_young = make_file("fastrtps_port64901", 0);
  const std::string segment_young = make_file("fastrtps_testseg" + pid, 0);
  const std::string segment_old = make_file("fastrtps_testold" + pid, 60);
  const int removed = remove_unused_shm_files(before, 231);
  EXPECT_FALSE(fs::exists(own)) << "the run's own domain's port file goes at once";
  EXPECT_TRUE(fs::exists(other_young)) << "another domain's fresh port file may be a starting process's";
  EXPECT_TRUE(fs::exists(segment_young)) << "a fresh segment may be a starting process's";
  EXPECT_FALSE(fs::exists(segment_old)) << "an old unused segment is garbage";
  EXPECT_GE(removed, 2);
  for (const std::string& p : {other_young, segment_young}) fs::remove(p);
}

}  // namespace
}  // namespace pursuit::tools
