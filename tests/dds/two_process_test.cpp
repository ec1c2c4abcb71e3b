// DdsBus between two real processes: this test and pursuit-dds-probe. Every message type crosses
// intact over every transport setting; a late joiner gets the experiment; SIGTERM leaves none of
// the probe's /dev/shm files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <string>

#include "bus/dds/dds_bus.hpp"
#include "tests/dds/process.hpp"
#include "tests/dds/samples.hpp"

namespace pursuit::bus {
namespace {

using namespace testing;

struct Setting {
  const char* transport;
  bool data_sharing;
};

std::string name_of(const ::testing::TestParamInfo<Setting>& info) {
  return std::string(info.param.transport) + (info.param.data_sharing ? "_DataSharing" : "_NoDataSharing");
}

DdsOptions options(int domain, const Setting& s) {
  DdsOptions o;
  o.domain = domain;
  o.self_id = kWorldId;
  o.transport = s.transport;
  o.data_sharing = s.data_sharing;
  return o;
}

std::vector<std::string> probe_argv(int domain, const Setting& s, const char* mode) {
  return {PURSUIT_DDS_PROBE, "--domain", std::to_string(domain), "--transport", s.transport,
          "--data-sharing", s.data_sharing ? "1" : "0", "--mode", mode, "--seconds", "30"};
}

// What the probe answers: the mark of tests/dds/probe_main.cpp.
struct Echoes {
  std::optional<Experiment> experiment;
  std::optional<RobotStatus> status;
  std::optional<Observation> observation;
  std::optional<TeamReport> report;
  std::optional<Action> action;
  std::optional<WorldState> state;
  std::optional<RoundResult> round;
  std::optional<Control> control;
  std::optional<HumanInput> human;
  int count() const {
    return experiment.has_value() + status.has_value() + observation.has_value() + report.has_value() +
           action.has_value() + state.has_value() + round.has_value() + control.has_value() +
           human.has_value();
  }
};

void subscribe_echoes(DdsBus& bus, Echoes& e) {
  bus.subscribe([&e](const Experiment& m) { if (m.experiment_id % 2) e.experiment = m; });
  bus.subscribe([&e](const RobotStatus& m) { if (m.robot_id == 3) e.status = m; });
  bus.subscribe(3, [&e](const Observation& m) { e.observation = m; });
  bus.subscribe(3, [&e](const TeamReport& m) { e.report = m; });
  bus.subscribe(3, [&e](const Action& m) { e.action = m; });
  bus.subscribe([&e](const WorldState& m) { if (m.round % 2) e.state = m; });
  bus.subscribe([&e](const RoundResult& m) { if (m.round % 2) e.round = m; });
  bus.subscribe([&e](const Control& m) { if (m.sequence % 2) e.control = m; });
  bus.subscribe([&e](const HumanInput& m) { if (m.sequence % 2) e.human = m; });
}

bool spin_until(DdsBus& bus, const std::function<bool()>& cond, int ms) {
  const Nanos end = bus.now() + ms * kMillis;
  bus.spin([&] { return cond() || bus.now() > end; });
  return cond();
}

class TwoProcessTest : public ::testing::TestWithParam<Setting> {};

TEST_P(TwoProcessTest, EveryMessageTypeCrossesIntact) {
  const int domain = random_domain();
  DdsBus bus(options(domain, GetParam()));
  Echoes echoes;
  subscribe_echoes(bus, echoes);
  Child probe(probe_argv(domain, GetParam(), "echo"));
  ASSERT_GT(probe.pid(), 0);
  const std::string ready = probe.read_line(15000);
  ASSERT_EQ(ready.rfind("ready", 0), 0u) << "probe said '" << ready << "'";
  ASSERT_TRUE(spin_until(bus, [&] {
    for (Topic t : {Topic::kExperiment, Topic::kStatus, Topic::kObservation, Topic::kReport,
                    Topic::kAction, Topic::kState, Topic::kRound, Topic::kControl, Topic::kHuman}) {
      if (bus.matched_readers(t, 2) < 1) return false;
    }
    return true;
  }, 10000));

  // Best-effort topics may lose a first sample: send again what has not come back yet.
  std::function<void()> send = [&] {
    if (!echoes.experiment) bus.publish(sample_experiment());
    if (!echoes.status) bus.publish(sample_status());
    if (!echoes.observation) bus.publish(sample_observation());
    if (!echoes.report) bus.publish(sample_report());
    if (!echoes.action) bus.publish(sample_action());
    if (!echoes.state) bus.publish(sample_state());
    if (!echoes.round) bus.publish(sample_round());
    if (!echoes.control) bus.publish(sample_control());
    if (!echoes.human) bus.publish(sample_human());
    bus.set_timer(100 * kMillis, send);
  };
  send();
  ASSERT_TRUE(spin_until(bus, [&] { return echoes.count() == 9; }, 10000)) << echoes.count() << " of 9";

  Experiment experiment = sample_experiment();
  experiment.experiment_id++;
  EXPECT_EQ(diff(*echoes.experiment, experiment), "");
  RobotStatus status = sample_status();
  status.robot_id = 3;
  EXPECT_EQ(diff(*echoes.status, status), "");
  Observation observation = sample_observation();
  observation.robot_id = 3;
  EXPECT_EQ(diff(*echoes.observation, observation), "");
  TeamReport report = sample_report();
  report.robot_id = 3;
  EXPECT_EQ(diff(*echoes.report, report), "");
  Action action = sample_action();
  action.robot_id = 3;
  EXPECT_EQ(diff(*echoes.action, action), "");
  WorldState state = sample_state();
  state.round++;
  EXPECT_EQ(diff(*echoes.state, state), "");
  RoundResult round = sample_round();
  round.round++;
  EXPECT_EQ(diff(*echoes.round, round), "");
  Control control = sample_control();
  control.sequence++;
  EXPECT_EQ(diff(*echoes.control, control), "");
  HumanInput human = sample_human();
  human.sequence++;
  EXPECT_EQ(diff(*echoes.human, human), "");
  EXPECT_EQ(bus.counters().rejected_total(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Transports, TwoProcessTest,
                         ::testing::Values(Setting{"default", true}, Setting{"udp", true},
                                           Setting{"shm", true}, Setting{"default", false},
                                           Setting{"udp", false}, Setting{"shm", false}),
                         name_of);

class LateJoinerTest : public ::testing::TestWithParam<Setting> {};

TEST_P(LateJoinerTest, GetsTheExperimentPublishedBeforeItStarted) {
  const int domain = random_domain();
  const Setting setting = GetParam();
  DdsBus bus(options(domain, setting));
  Echoes echoes;
  subscribe_echoes(bus, echoes);
  Experiment e = sample_experiment();
  bus.publish(e);  // once, before the probe exists: only durability can bring it to the probe
  Child probe(probe_argv(domain, setting, "echo"));
  ASSERT_GT(probe.pid(), 0);
  ASSERT_TRUE(spin_until(bus, [&] { return echoes.experiment.has_value(); }, 15000));
  e.experiment_id++;
  EXPECT_EQ(diff(*echoes.experiment, e), "");
}

INSTANTIATE_TEST_SUITE_P(Transports, LateJoinerTest,
                         ::testing::Values(Setting{"default", true}, Setting{"default", false}), name_of);

// The /dev/shm files a process has mapped.
std::set<std::string> shm_files_of(const std::string& pid) {
  std::set<std::string> files;
  std::ifstream maps("/proc/" + pid + "/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const std::size_t at = line.find("/dev/shm/");
    if (at != std::string::npos) files.insert(line.substr(at, line.find(' ', at) - at));
  }
  return files;
}

TEST(CleanExitTest, SigtermLeavesNoneOfTheProbesShmFiles) {
  const int domain = random_domain();
  Child probe(probe_argv(domain, Setting{"default", true}, "idle"));
  ASSERT_GT(probe.pid(), 0);
  ASSERT_EQ(probe.read_line(15000).rfind("ready", 0), 0u);
  const std::set<std::string> files = shm_files_of(std::to_string(probe.pid()));
  ASSERT_FALSE(files.empty()) << "the probe mapped no /dev/shm file: nothing to check";
  const std::set<std::string> ours = shm_files_of("self");

  ASSERT_EQ(kill(probe.pid(), SIGTERM), 0);
  const int status = probe.wait_exit(10000);
  ASSERT_NE(status, -1) << "probe did not exit on SIGTERM";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status;
  std::vector<std::string> left;
  for (const std::string& f : files) {
    if (!ours.count(f) && std::filesystem::exists(f)) left.push_back(f);
  }
  EXPECT_TRUE(left.empty()) << left.size() << " left, first " << left.front();
  for (const std::string& f : left) std::filesystem::remove(f);  // the probe's own, never others'
}

}  // namespace
}  // namespace pursuit::bus
