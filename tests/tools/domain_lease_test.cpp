// pursuit run's DDS domain lease: runs side by side on one node (a local sweep's J, Slurm array
// tasks sharing a node) each hold a domain no other holds, until the process ends.

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "tools/launcher.hpp"

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

TEST(DomainLeaseTest, EveryLeaseIsAnotherDomainAndAnotherProcessGetsNoneOfThem) {
  // A private lock folder, so this test takes no domain from the tests running beside it.
  const fs::path dir = fs::temp_directory_path() / ("pursuit-lease-test-" + std::to_string(getpid()));
  fs::remove_all(dir);
  setenv("PURSUIT_DOMAIN_LOCKS", dir.c_str(), 1);
  std::set<int32_t> held;
  for (int i = 0; i < 199; ++i) {
    const int32_t d = lease_domain();
    ASSERT_GE(d, 1);
    ASSERT_LE(d, 200);
    EXPECT_TRUE(held.insert(d).second) << "domain " << d << " leased twice";
  }
  int free_domain = 0;
  for (int d = 1; d <= 200; ++d) {
    if (!held.count(d)) free_domain = d;
  }
  // Another process (a second run on the node) can only get the one domain left.
  const pid_t child = fork();
  if (child == 0) _exit(lease_domain() == free_domain ? 0 : 1);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  unsetenv("PURSUIT_DOMAIN_LOCKS");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pursuit::tools
