// Chasers on another machine: the world in one network namespace, the robots in another, joined by
// a veth pair (a real UDP network, no shared memory between them). With multicast discovery, with
// initial peers and with a Fast DDS discovery server (`fastdds discovery` on the world's host; both
// multicast blocked), the run's rounds.csv equals the in-process run's.
// Needs root and iproute2 (CI runs as root); skipped otherwise.

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "tests/support/files.hpp"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "tests/support/domains.hpp"
#include "tools/launcher.hpp"

namespace {
namespace fs = std::filesystem;

std::string read(const fs::path& p) { return pursuit::testing::read_file(p); }

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

class TwoHostsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0 || sh("command -v ip >/dev/null 2>&1") != 0) GTEST_SKIP() << "needs root and iproute2";
    const int n = static_cast<int>(getpid() % 200) + 20;
    tag_ = std::to_string(getpid());
    a_ = "pursuit-a-" + tag_;
    b_ = "pursuit-b-" + tag_;
    ip_a_ = "10.231." + std::to_string(n) + ".1";
    ip_b_ = "10.231." + std::to_string(n) + ".2";
    const std::string va = "pva" + tag_, vb = "pvb" + tag_;
    const std::string script =
        "set -e; ip netns add " + a_ + "; ip netns add " + b_ + "; ip link add " + va + " type veth peer name " + vb +
        "; ip link set " + va + " netns " + a_ + "; ip link set " + vb + " netns " + b_ +
        "; ip -n " + a_ + " addr add " + ip_a_ + "/24 dev " + va + "; ip -n " + b_ + " addr add " + ip_b_ +
        "/24 dev " + vb + "; for ns in " + a_ + " " + b_ + "; do ip -n $ns link set lo up; done; ip -n " + a_ +
        " link set " + va + " up; ip -n " + b_ + " link set " + vb + " up";
    if (sh("bash -c '" + script + "' >/dev/null 2>&1") != 0) GTEST_SKIP() << "cannot create network namespaces here";
    made_ = true;
    shm_before_ = pursuit::tools::fastdds_shm_files();
    va_ = va;
    vb_ = vb;
    dir_ = fs::temp_directory_path() / ("pursuit-hosts-" + tag_);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!made_) return;
    // The discovery server is a participant of domain 0, which other tests' servers share: note
    // the ports it owns before it goes, to remove those and no other.
    std::set<long> server_ports;
    if (server_started_) {
      std::string pids;
      pursuit::tools::run_program_output({pursuit::tools::find_program("ip"), "netns", "pids", a_},
                                         std::chrono::seconds(10), &pids);
      std::istringstream in(pids);
      for (pid_t pid = 0; in >> pid;) {
        const std::set<long> owned = pursuit::tools::ports_owned_by(pid);
        server_ports.insert(owned.begin(), owned.end());
      }
    }
    sh("ip netns pids " + a_ + " 2>/dev/null | xargs -r kill -9; ip netns pids " + b_ +
       " 2>/dev/null | xargs -r kill -9; ip netns del " + a_ + "; ip netns del " + b_ + " 2>/dev/null");
    // Its processes are gone: what is left of its domain's shared-memory ports is garbage.
    for (const std::string& f : pursuit::tools::domain_port_files(domain_)) fs::remove("/dev/shm/" + f);
    // The server's own ports, and the transport segments that appeared since SetUp, where no live
    // process holds them.
    if (server_started_) {
      pursuit::tools::remove_unused_ports(server_ports);
      pursuit::tools::remove_unused_shm_files(shm_before_, -1, {});
    }
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // The world in namespace a, the escapee and chasers in b; returns the world's rounds.csv.
  std::string run_two_hosts(const std::string& name, const std::string& sets) {
    const std::string bin = PURSUIT_BIN_DIR;
    const fs::path d = dir_ / name;
    fs::create_directories(d);
    const std::string cfg = (d / "cfg.toml").string();
    EXPECT_EQ(sh(bin + "/pursuit config " + sets + " | grep -v '^# experiment' > " + cfg), 0);
    std::string cmd = "ip netns exec " + a_ + " " + bin + "/pursuit-world --config " + cfg + " --out " +
                      (d / "world").string() + " > " + (d / "world.log").string() + " 2>&1 & ";
    for (int i = 1; i <= 3; ++i) {
      cmd += "ip netns exec " + b_ + " " + bin + "/pursuit-chaser --id " + std::to_string(i) + " --config " + cfg +
             " --join-timeout-ms 30000 > " + (d / ("chaser" + std::to_string(i) + ".log")).string() + " 2>&1 & ";
    }
    cmd += "ip netns exec " + b_ + " " + bin + "/pursuit-escapee --config " + cfg + " --join-timeout-ms 30000 > " +
           (d / "escapee.log").string() + " 2>&1 & wait";
    // Bounded: every process has its own join and ready timeouts, and `timeout` guards the lot.
    EXPECT_EQ(sh("timeout 120 bash -c '" + cmd + "'"), 0) << read(d / "world.log");
    return read(d / "world" / "rounds.csv");
  }
  std::string run_inprocess(const std::string& sets) {
    const fs::path d = dir_ / "inprocess";
    EXPECT_EQ(sh(std::string(PURSUIT_BIN_DIR) + "/pursuit run --mode inprocess --no-progress --no-plot --out " +
                 d.string() + " --qtable-dir " + (d / "q").string() + " " + sets + " > /dev/null 2>&1"),
              0);
    return read(d / "rounds.csv");
  }

  std::string common() const {
    return "--set run.rounds=4 --set run.eval_rounds=0 --set world.max_cycles=80 --set run.seed=21 "
           "--set run.fresh=true --set bus.domain=" + std::to_string(domain_) +
           " --set run.qtable_dir=\\\"" + (dir_ / "q").string() + "\\\"";
  }

  std::string tag_, a_, b_, ip_a_, ip_b_, va_, vb_;
  fs::path dir_;
  bool made_ = false;
  bool server_started_ = false;
  std::set<std::string> shm_before_;
  int domain_ = pursuit::testing::lease_domain();
};

TEST_F(TwoHostsTest, MulticastDiscoveryAcrossHostsEqualsInProcess) {
  // Multicast discovery needs a multicast route on each host's interface.
  ASSERT_EQ(sh("ip -n " + a_ + " route add 224.0.0.0/4 dev " + va_ + " && ip -n " + b_ + " route add 224.0.0.0/4 dev " + vb_), 0);
  const std::string expected = run_inprocess(common());
  ASSERT_GT(std::count(expected.begin(), expected.end(), '\n'), 3);
  EXPECT_EQ(run_two_hosts("multicast", common()), expected);
}

TEST_F(TwoHostsTest, InitialPeersWithoutMulticastEqualsInProcess) {
  // No multicast route at all: discovery must come from the initial peers.
  const std::string peers = " --set bus.discovery=peers --set bus.peers=\\\"" + ip_a_ + "," + ip_b_ + "\\\"";
  const std::string expected = run_inprocess(common());
  ASSERT_GT(std::count(expected.begin(), expected.end(), '\n'), 3);
  EXPECT_EQ(run_two_hosts("peers", common() + peers), expected);
}

TEST_F(TwoHostsTest, DiscoveryServerWithoutMulticastEqualsInProcess) {
  if (sh("command -v fastdds >/dev/null 2>&1") != 0) GTEST_SKIP() << "needs fastdds (Debian package fastdds-tools)";
  // No multicast route: the only way the hosts learn of each other is the server on host a. Its
  // port is private to the namespace, so tests side by side cannot collide on it.
  const fs::path log = dir_ / "discovery.log";
  server_started_ = true;
  ASSERT_EQ(sh("ip netns exec " + a_ + " fastdds discovery -i 0 -l " + ip_a_ + " -p 11811 > " + log.string() +
               " 2>&1 &"),
            0);
  const std::string server = " --set bus.discovery=server --set bus.transport=udp --set bus.server=\\\"" + ip_a_ +
                             ":11811\\\"";
  const std::string expected = run_inprocess(common());
  ASSERT_GT(std::count(expected.begin(), expected.end(), '\n'), 3);
  EXPECT_EQ(run_two_hosts("server", common() + server), expected) << read(log);
}

}  // namespace
