// pursuit run's DDS domain lease: runs side by side on one node (a local sweep's J, Slurm array
// tasks sharing a node) each hold a domain no other holds, until the process ends.

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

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

// `pursuit bench` and a local sweep run experiment after experiment: each holds its domain while
// it runs and gives it back, so that a long bench or sweep never runs out of domains.
TEST(DomainLeaseTest, ADomainLeaseIsGivenBackWhenItGoes) {
  const fs::path dir = fs::temp_directory_path() / ("pursuit-lease-test-back-" + std::to_string(getpid()));
  fs::remove_all(dir);
  setenv("PURSUIT_DOMAIN_LOCKS", dir.c_str(), 1);
  std::vector<DomainLease> leases;
  std::set<int32_t> held;
  for (int i = 0; i < 200; ++i) {
    leases.emplace_back();
    ASSERT_TRUE(leases.back().held());
    EXPECT_TRUE(held.insert(leases.back().domain()).second) << "domain " << leases.back().domain() << " leased twice";
  }
  // Every domain is held: another process gets none ...
  const auto other_gets = [] {
    const pid_t child = fork();
    if (child == 0) {
      const auto d = try_lease_domain(std::chrono::milliseconds(200));
      _exit(d ? *d : 0);
    }
    int status = 0;
    waitpid(child, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  EXPECT_EQ(other_gets(), 0);
  // ... until one lease goes: then that very domain, and a moved-from lease gives nothing back.
  const int32_t freed = leases[17].domain();
  DomainLease moved = std::move(leases[17]);
  EXPECT_EQ(other_gets(), 0) << "a move gave the domain back";
  { const DomainLease gone = std::move(moved); }
  EXPECT_EQ(other_gets(), freed);
  leases.clear();
  unsetenv("PURSUIT_DOMAIN_LOCKS");
  fs::remove_all(dir);
}

// pursuit run's domain: --domain as given; else the config's bus.domain if no other process holds
// it (then held), else a leased one; 0 means lease one.
TEST(DomainLeaseTest, ARunTakesItsConfiguredDomainIfItIsFreeAndLeasesAnotherIfNot) {
  const fs::path dir = fs::temp_directory_path() / ("pursuit-lease-test-run-" + std::to_string(getpid()));
  fs::remove_all(dir);
  setenv("PURSUIT_DOMAIN_LOCKS", dir.c_str(), 1);
  EXPECT_EQ(run_domain(9, 42), 9) << "--domain wins";
  const int32_t leased = run_domain(-1, 0);
  EXPECT_GE(leased, 1);
  EXPECT_LE(leased, 200);
  EXPECT_EQ(run_domain(-1, 42), 42) << "a free configured domain is taken";
  // ... and held: another process configured for it gets another one, and so does one whose
  // domain a lease already holds.
  const auto in_other_process = [](int32_t configured) {
    const pid_t child = fork();
    if (child == 0) _exit(run_domain(-1, configured));
    int status = 0;
    waitpid(child, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  const int other = in_other_process(42);
  EXPECT_NE(other, 42);
  EXPECT_GE(other, 1);
  const int other_of_lease = in_other_process(leased);
  EXPECT_NE(other_of_lease, leased);
  EXPECT_GE(other_of_lease, 1);
  unsetenv("PURSUIT_DOMAIN_LOCKS");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pursuit::tools
