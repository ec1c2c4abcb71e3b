// pursuit run's DDS domain lease: runs side by side on one node (a local sweep's J, Slurm array
// tasks sharing a node) each hold a domain no other holds, until the process ends.

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "tools/launcher.hpp"

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

// The exit code of `body` run in a forked child (another process, as a second run on the node).
int in_child(const std::function<int()>& body) {
  const pid_t child = fork();
  if (child == 0) _exit(body());
  int status = 0;
  waitpid(child, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A private lock folder ($PURSUIT_DOMAIN_LOCKS) while it lives, so that a test takes no domain
// from the tests running beside it.
struct PrivateLocks {
  explicit PrivateLocks(const std::string& tag)
      : dir(fs::temp_directory_path() / ("pursuit-lease-test-" + tag + std::to_string(getpid()))) {
    fs::remove_all(dir);
    setenv("PURSUIT_DOMAIN_LOCKS", dir.c_str(), 1);
  }
  ~PrivateLocks() {
    unsetenv("PURSUIT_DOMAIN_LOCKS");
    fs::remove_all(dir);
  }
  fs::path dir;
};

TEST(DomainLeaseTest, EveryLeaseIsAnotherDomainAndAnotherProcessGetsNoneOfThem) {
  const PrivateLocks locks("");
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
  EXPECT_EQ(in_child([] { return lease_domain(); }), free_domain);
}

// `pursuit bench` and a local sweep run experiment after experiment: each holds its domain while
// it runs and gives it back, so that a long bench or sweep never runs out of domains.
TEST(DomainLeaseTest, ADomainLeaseIsGivenBackWhenItGoes) {
  const PrivateLocks locks("back-");
  std::vector<DomainLease> leases;
  std::set<int32_t> held;
  for (int i = 0; i < 200; ++i) {
    leases.emplace_back();
    ASSERT_TRUE(leases.back().held());
    EXPECT_TRUE(held.insert(leases.back().domain()).second) << "domain " << leases.back().domain() << " leased twice";
  }
  // Every domain is held: another process gets none ...
  const auto other_gets = [] {
    return in_child([] {
      const auto d = try_lease_domain(std::chrono::milliseconds(200));
      return d ? *d : 0;
    });
  };
  EXPECT_EQ(other_gets(), 0);
  // ... until one lease goes: then that very domain, and a moved-from lease gives nothing back.
  const int32_t freed = leases[17].domain();
  DomainLease moved = std::move(leases[17]);
  EXPECT_EQ(other_gets(), 0) << "a move gave the domain back";
  { const DomainLease gone = std::move(moved); }
  EXPECT_EQ(other_gets(), freed);
  // A given domain is held the same way: the free one, not one a lease holds.
  EXPECT_TRUE(DomainLease::hold(freed).has_value());
  EXPECT_FALSE(DomainLease::hold(leases[0].domain()).has_value());
  leases.clear();
}

// pursuit run's domain: --domain as given; else the config's bus.domain if no other process holds
// it (then held), else a leased one; 0 means lease one.
TEST(DomainLeaseTest, ARunTakesItsConfiguredDomainIfItIsFreeAndLeasesAnotherIfNot) {
  const PrivateLocks locks("run-");
  EXPECT_EQ(run_domain(9, 42), 9) << "--domain wins";
  const int32_t leased = run_domain(-1, 0);
  EXPECT_GE(leased, 1);
  EXPECT_LE(leased, 200);
  EXPECT_EQ(run_domain(-1, 42), 42) << "a free configured domain is taken";
  // ... and held: another process configured for it gets another one, and so does one whose
  // domain a lease already holds.
  const auto in_other_process = [](int32_t configured) {
    return in_child([configured] { return run_domain(-1, configured); });
  };
  const int other = in_other_process(42);
  EXPECT_NE(other, 42);
  EXPECT_GE(other, 1);
  const int other_of_lease = in_other_process(leased);
  EXPECT_NE(other_of_lease, leased);
  EXPECT_GE(other_of_lease, 1);
}

}  // namespace
}  // namespace pursuit::tools
