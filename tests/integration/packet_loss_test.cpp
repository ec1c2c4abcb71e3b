// Real packet loss (issue 11, "Loss"): the world, the escapee and the three chasers each on a
// network host of its own (NetHosts: network namespaces on a bridge, UDP only), every host dropping
// 10 % of the UDP packets it receives (nftables). Under both reliable per-cycle profiles the run
// completes, is deterministic and its rounds.csv equals the in-process run's: no sample is lost for
// good, not even the first of a link (the hand-shake waits for both ends of every link: over a lossy
// network discovery stays one-sided for a while). How fast it goes is `pursuit bench --loss`'s
// business, not a test's. Needs root, iproute2 and nftables; skipped otherwise.

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/support/domains.hpp"
#include "tests/support/files.hpp"
#include "tools/launcher.hpp"
#include "tools/config.hpp"
#include "tools/experiment.hpp"
#include "tools/net_hosts.hpp"

namespace {
namespace fs = std::filesystem;
using pursuit::tools::NetHosts;

class PacketLossTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (const std::string why = NetHosts::unavailable(); !why.empty()) GTEST_SKIP() << why;
    dir_ = fs::temp_directory_path() / ("pursuit-loss-" + std::to_string(getpid()) + "-" + GetParam());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    for (const std::string& f : pursuit::tools::domain_port_files(domain_)) fs::remove("/dev/shm/" + f);
    if (!HasFailure() && !dir_.empty()) fs::remove_all(dir_);
  }

  pursuit::tools::ExperimentConfig config(const std::string& mode, const fs::path& out) const {
    pursuit::tools::ExperimentConfig c = pursuit::tools::load_config("");
    c.run.seed = 21;
    c.run.rounds = 4;
    c.run.eval_rounds = 0;
    c.world.max_cycles = 80;
    c.chaser.save_every = 0;
    c.launch.mode = mode;
    c.launch.fresh = true;
    c.launch.qtable_dir = (out / "q").string();
    c.bus.domain = domain_;
    c.bus.profile = GetParam();
    c.bus.transport = "udp";  // hosts share no memory
    c.bus.data_sharing = false;
    return c;
  }
  static pursuit::tools::RunOptions options(const fs::path& out) {
    pursuit::tools::RunOptions o;
    o.out_dir = out.string();
    o.progress = false;
    o.plot = false;
    o.print_summary = false;
    o.record = "none";
    return o;
  }

  fs::path dir_;
  int domain_ = pursuit::testing::lease_domain();
};

TEST_P(PacketLossTest, TenPercentLossBetweenHostsEqualsInProcess) {
  const fs::path in = dir_ / "inprocess";
  ASSERT_EQ(pursuit::tools::run_experiment(config("inprocess", in), options(in)).exit_code, 0);
  const std::string expected = pursuit::testing::read_file(in / "rounds.csv");
  ASSERT_EQ(std::count(expected.begin(), expected.end(), '\n'), 5) << expected;

  NetHosts hosts(5, (dir_ / "hosts.log").string());
  hosts.set_loss_permille(100);
  const fs::path out = dir_ / "distributed";
  pursuit::tools::RunOptions o = options(out);
  o.wrap = [&hosts](const std::string& process, const std::vector<std::string>& argv) {
    return hosts.wrap_run_process(process, argv);
  };
  const pursuit::tools::RunResult r = pursuit::tools::run_experiment(config("distributed", out), o);
  const std::string logs = pursuit::testing::read_file(out / "world.log") + pursuit::testing::read_file(out / "chaser.1.log");
  ASSERT_EQ(r.exit_code, 0) << logs;
  EXPECT_EQ(pursuit::testing::read_file(out / "rounds.csv"), expected) << logs;
  ASSERT_TRUE(r.summary.is_object());
  EXPECT_TRUE(r.summary.value("deterministic", false)) << r.summary.value("reproducible", std::string());
  // The loss was real: several hundred packets of a few thousand.
  EXPECT_GT(hosts.dropped(), 100u);
}

INSTANTIATE_TEST_SUITE_P(Profiles, PacketLossTest, ::testing::Values("reliable", "lossy"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
