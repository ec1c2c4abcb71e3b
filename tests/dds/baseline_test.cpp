// pursuit-dds-baseline, the bare Fast DDS pattern `pursuit bench` measures Pursuit against: it runs
// its cycles across real processes (a world and forked robots) under each per-cycle profile and
// prints one JSON line the bench reads; a bad flag is one line naming it and exit 2. Each run leases
// its own domain and leaves none of its /dev/shm files.

#include <sys/wait.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

#include "tests/dds/process.hpp"
#include "tests/support/domains.hpp"
#include "tests/support/files.hpp"
#include "tools/launcher.hpp"

namespace pursuit::bus {
namespace {

using testing::Child;

class BaselineTest : public ::testing::TestWithParam<std::string> {
 protected:
  void TearDown() override {
    for (const std::string& f : pursuit::tools::domain_port_files(domain_)) {
      ADD_FAILURE() << "left in /dev/shm: " << f;
      std::remove(("/dev/shm/" + f).c_str());
    }
  }
  int domain_ = pursuit::testing::lease_domain();
};

TEST_P(BaselineTest, RunsItsCyclesAcrossProcessesAndPrintsOneJsonLine) {
  Child c({PURSUIT_DDS_BASELINE, "--robots", "3", "--reporters", "2", "--cycles", "200", "--domain",
           std::to_string(domain_), "--profile", GetParam(), "--timeout", "30"});
  std::string line;
  for (std::string l = c.read_line(60000); !l.empty(); l = c.read_line(60000)) line = l;
  const int status = c.wait_exit(30000);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status << ", last line: " << line;
  const nlohmann::json j = nlohmann::json::parse(line);
  EXPECT_EQ(j["cycles"], 200);
  EXPECT_EQ(j["robots"], 3);
  EXPECT_EQ(j["profile"], GetParam());
  EXPECT_GT(j["cycles_per_s"].get<double>(), 0.0);
  // As DdsBus with its defaults: data-sharing where the QoS profiles allow it, best effort only.
  EXPECT_EQ(j["data_sharing"], "auto");
  EXPECT_EQ(j["data_shared"], GetParam() == "best_effort") << line;
}

// `pursuit bench` measures the lean pattern with data-sharing the other way from DdsBus's: forcing
// it must override the profiles, both ways, and say so in the JSON line the bench reads.
TEST(BaselineDataSharingTest, ForcedOnOrOffOverridesTheProfiles) {
  for (const auto& [profile, setting, shared] :
       {std::tuple<std::string, std::string, bool>{"reliable", "on", true}, {"best_effort", "off", false}}) {
    const int domain = pursuit::testing::lease_domain();
    Child c({PURSUIT_DDS_BASELINE, "--robots", "2", "--reporters", "1", "--cycles", "100", "--domain",
             std::to_string(domain), "--profile", profile, "--data-sharing", setting, "--timeout", "30"});
    std::string line;
    for (std::string l = c.read_line(60000); !l.empty(); l = c.read_line(60000)) line = l;
    const int status = c.wait_exit(30000);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << profile << " " << setting << ": " << line;
    const nlohmann::json j = nlohmann::json::parse(line);
    EXPECT_EQ(j["data_sharing"], setting);
    EXPECT_EQ(j["data_shared"], shared) << profile << " with --data-sharing " << setting;
    for (const std::string& f : pursuit::tools::domain_port_files(domain)) {
      ADD_FAILURE() << "left in /dev/shm: " << f;
      std::remove(("/dev/shm/" + f).c_str());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Profiles, BaselineTest, ::testing::Values("reliable", "lossy", "best_effort"),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

TEST(BaselineFlagsTest, ABadFlagIsOneLineNamingItAndExitTwo) {
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"--robots", "99"}, {"--profile", "fast"}, {"--bogus", "1"}, {"--data-sharing", "maybe"}, {"--role", "robot", "--id", "9"}}) {
    std::vector<std::string> argv{PURSUIT_DDS_BASELINE};
    argv.insert(argv.end(), bad.begin(), bad.end());
    const std::string log = ::testing::TempDir() + "baseline-flags.log";
    Child c(argv, log);
    const int status = c.wait_exit(10000);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << bad[0] << ": status " << status;
    const std::string text = pursuit::testing::read_file(log);
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
    const std::string named = bad[0] == "--role" ? "--id" : bad[0];
    EXPECT_NE(text.find(named), std::string::npos) << text;
    std::remove(log.c_str());
  }
}

}  // namespace
}  // namespace pursuit::bus
