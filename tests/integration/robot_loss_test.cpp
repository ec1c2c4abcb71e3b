// A robot of a distributed `pursuit run` dies or freezes, or the world dies (issue 11, "Failures"):
// the loss is noticed within the participant lease (bus.liveliness_ms), the world cuts the round as
// degraded and waits, `pursuit run` restarts a crashed robot, which rejoins with its saved table,
// and the run completes with every training round played; a dead world makes every robot save and
// exit with one clear line. Each case runs in its own process group, on its own leased domain, and
// leaves no process and no Fast DDS file of its domain behind.

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/domains.hpp"
#include "tests/support/files.hpp"
#include "tests/support/polling.hpp"
#include "tests/support/processes.hpp"
#include "tools/launcher.hpp"

namespace {
namespace fs = std::filesystem;

std::string read(const fs::path& p) { return pursuit::testing::read_file(p); }

using pursuit::testing::find_process;
using pursuit::testing::wait_until;

// How soon a loss must be noticed. The lease is 0.8 s (0.81-0.82 s measured in the release build);
// the participant lease it replaced was 4 s, so any bound below that shows the new lease acts.
// 3.0 s was too tight for the debug (ASan) suite on two loaded cores: twice in CI a frozen chaser
// was noticed after 3.04 s, the second time beside the browser tests (2026-12-24).
constexpr double kNoticeBoundS = 3.5;

// Seconds since midnight of a log line's "[HH:MM:SS.mmm]" stamp (spdlog's pattern here), or -1.
double stamp_of(const std::string& line) {
  std::smatch m;
  if (!std::regex_search(line, m, std::regex(R"(\[(\d\d):(\d\d):(\d\d)\.(\d\d\d)\])"))) return -1;
  return std::stoi(m[1]) * 3600.0 + std::stoi(m[2]) * 60.0 + std::stoi(m[3]) + std::stoi(m[4]) / 1000.0;
}

double now_of_day() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  localtime_r(&t, &tm);
  const double frac =
      std::chrono::duration<double>(now.time_since_epoch()).count() - static_cast<double>(t);
  return tm.tm_hour * 3600.0 + tm.tm_min * 60.0 + tm.tm_sec + frac;
}

// The first line of `text` that holds `what`.
std::string line_with(const std::string& text, const std::string& what) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find(what) != std::string::npos) return line;
  }
  return "";
}

// rounds.csv: (training rows not degraded, degraded rows).
std::pair<int, int> count_rows(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream cut(line);
    std::string c;
    while (std::getline(cut, c, ',')) names.push_back(c);
  }
  const auto col = [&](const char* n) { return std::find(names.begin(), names.end(), n) - names.begin(); };
  const auto phase = col("phase"), degraded = col("degraded");
  int train = 0, cut_short = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream cut(line);
    std::string c;
    while (std::getline(cut, c, ',')) f.push_back(c);
    if (f.size() != names.size()) continue;
    if (f[degraded] == "1") {
      cut_short++;
    } else if (f[phase] == "train") {
      train++;
    }
  }
  return {train, cut_short};
}

enum class Victim { kKillChaser, kFreezeChaser, kKillWorld, kFreezeWorld, kMissedInDiscovery };

struct LossCase {
  const char* name;
  Victim victim;
  const char* transport = "udp";  // bus.transport of the run
  bool server = false;            // over a discovery server of the case's own, not multicast
};

class RobotLossTest : public ::testing::TestWithParam<LossCase> {
 protected:
  void SetUp() override {
    // One loss case at a time on this machine (ctest -j runs them side by side otherwise): each is
    // five processes killed, frozen and restarted against a 0.8 s lease, and two at once on two
    // loaded cores took healthy robots for lost (CI of 2026-12-21, debug build: the escapee lost
    // first and chaser 2 noticed after 3.04 s). Other tests still run beside them.
    lock_fd_ = ::open((fs::temp_directory_path() / "pursuit-robot-loss.lock").c_str(), O_CREAT | O_RDWR, 0666);
    ASSERT_GE(lock_fd_, 0) << "cannot open the loss tests' lock file";
    ASSERT_TRUE(wait_until([&] { return ::flock(lock_fd_, LOCK_EX | LOCK_NB) == 0; }, std::chrono::seconds(240)))
        << "another loss test held the machine for 240 s";
    dir_ = fs::temp_directory_path() /
           ("pursuit-loss-" + std::to_string(::getpid()) + "-" + GetParam().name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    domain_ = pursuit::testing::lease_domain();
    shm_before_ = pursuit::tools::domain_port_files(domain_);
    out_ = (dir_ / "run").string();
  }
  void TearDown() override {
    if (pid_ > 0) {
      kill(-pid_, SIGCONT);
      kill(-pid_, SIGKILL);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
    if (server_ > 0) {
      // Its participant is on domain 0 and leaves its shared-memory port files there when it is
      // stopped by a signal: its own ports only (another test's server may be starting).
      const std::set<long> ports = pursuit::tools::ports_owned_by(server_);
      kill(server_, SIGTERM);
      int status = 0;
      waitpid(server_, &status, 0);
      pursuit::tools::remove_unused_ports(ports);
    }
    if (!HasFailure()) fs::remove_all(dir_);
    if (lock_fd_ >= 0) ::close(lock_fd_);  // and the next loss case may start
  }

  // A discovery server for this case, on 127.0.0.1 and a port of its leased domain's own.
  void start_server() {
    const std::string port = std::to_string(11811 + domain_);
    server_address_ = "bus.server=\"127.0.0.1:" + port + "\"";
    const std::string log = (dir_ / "server.log").string();
    server_ = fork();
    ASSERT_GE(server_, 0);
    if (server_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      execlp("fast-discovery-server", "fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p", port.c_str(),
             static_cast<char*>(nullptr));
      _exit(127);
    }
    // Not waited for: its output is buffered, and the clients keep asking for it until it answers.
  }

  void start(int rounds) {
    if (GetParam().server) {
      ASSERT_NO_FATAL_FAILURE(start_server());
    }
    const std::string exe = std::string(PURSUIT_BIN_DIR) + "/pursuit";
    const std::string q = (dir_ / "q").string();
    log_ = (dir_ / "pursuit.out").string();
    const std::string domain = std::to_string(domain_);
    const std::string rounds_text = std::to_string(rounds);
    const std::string transport = std::string("bus.transport=") + GetParam().transport;
    pid_ = fork();
    ASSERT_GE(pid_, 0);
    if (pid_ == 0) {
      setpgid(0, 0);
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      // Paced (2 ms a cycle), so that the loss lands inside a round on any machine. The first
      // cases run over UDP: they test our detection and restart, not Fast DDS's shared memory. A
      // process killed while it writes into a peer's shared-memory port can wedge that port (once
      // seen in about 1 of 4 runs: the world then heard no one, or a restarted chaser never received
      // the experiment; docs/failures.md). The _shm cases run the default transport, as users do:
      // a killed chaser comes back over UDP, a thawed one announces its endpoints again.
      std::vector<const char*> argv{exe.c_str(), "run", "--rounds", rounds_text.c_str(), "--seed", "6",
                                    "--eval-rounds", "0", "--out", out_.c_str(), "--qtable-dir", q.c_str(),
                                    "--domain", domain.c_str(), "--no-progress", "--no-plot", "--record", "none",
                                    "--set", "world.max_cycles=60", "--set", "run.sleep_ms=2",
                                    "--set", transport.c_str()};
      if (GetParam().server) {
        for (const char* a : {"--set", "bus.discovery=server", "--set", server_address_.c_str()}) argv.push_back(a);
      }
      argv.push_back(nullptr);
      execv(exe.c_str(), const_cast<char* const*>(argv.data()));
      _exit(127);
    }
    setpgid(pid_, pid_);
  }

  // Waits (bounded) for pursuit run to exit; returns its exit code, or -1 after killing the group.
  int wait_exit(std::chrono::seconds limit) {
    int status = 0;
    const bool done = wait_until([&] { return waitpid(pid_, &status, WNOHANG) == pid_; }, limit);
    if (!done) {
      kill(-pid_, SIGKILL);
      waitpid(pid_, &status, 0);
      pid_ = -1;
      return -1;
    }
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

  int rows() const {
    const std::string csv = read(fs::path(out_) / "rounds.csv");
    return static_cast<int>(std::count(csv.begin(), csv.end(), '\n'));
  }

  void expect_clean() {
    EXPECT_NE(kill(-saved_group_, 0), 0) << "processes of the run are still alive";
    for (const std::string& f : pursuit::tools::domain_port_files(domain_)) {
      EXPECT_TRUE(shm_before_.count(f)) << "left in /dev/shm: " << f;
    }
  }

  fs::path dir_;
  std::string out_;
  std::string log_;
  int domain_ = 0;
  std::set<std::string> shm_before_;
  pid_t pid_ = -1;
  pid_t saved_group_ = -1;
  pid_t server_ = -1;
  std::string server_address_;
  int lock_fd_ = -1;  // holds the loss tests' lock (flock) while this case runs
};

TEST_P(RobotLossTest, IsNoticedWithinTheLeaseAndTheRunCompletes) {
  const LossCase how = GetParam();
  constexpr int kRounds = 40;
  ASSERT_NO_FATAL_FAILURE(start(kRounds));
  saved_group_ = pid_;
  ASSERT_TRUE(wait_until([&] { return rows() >= 4; }, std::chrono::seconds(90))) << read(log_);
  const std::vector<std::string> who =
      how.victim == Victim::kKillWorld || how.victim == Victim::kFreezeWorld
          ? std::vector<std::string>{"pursuit-world", out_ + "/config.toml"}
          : std::vector<std::string>{"pursuit-chaser", "--id 2 ", out_ + "/config.toml"};
  const pid_t victim = find_process(who);
  ASSERT_GT(victim, 0) << "no process " << who[0] << " of this run";
  const double hit_at = now_of_day();
  if (how.victim == Victim::kFreezeChaser) {
    ASSERT_EQ(kill(victim, SIGSTOP), 0);
    // Frozen until the world has noticed, then thawed: it must be taken back.
    const bool noticed = wait_until([&] { return read(fs::path(out_) / "world.log").find("chaser 2 lost") !=
                                                 std::string::npos; },
                                    std::chrono::seconds(20));
    kill(victim, SIGCONT);
    ASSERT_TRUE(noticed) << "a frozen chaser was not noticed within 20 s\n" << read(fs::path(out_) / "world.log");
  } else if (how.victim == Victim::kFreezeWorld) {
    ASSERT_EQ(kill(victim, SIGSTOP), 0);
    // Frozen until every robot has taken it for lost and left, then thawed: the launcher restarts
    // them and they must come back to the world that was only slow.
    const auto all_left = [&] {
      for (const std::string robot : {"chaser.1", "chaser.2", "chaser.3", "escapee"}) {
        if (read(log_).find(robot + " exited with") == std::string::npos) return false;
      }
      return true;
    };
    const bool left = wait_until(all_left, std::chrono::seconds(30));
    kill(victim, SIGCONT);
    ASSERT_TRUE(left) << "the robots did not all leave a frozen world within 30 s\n" << read(log_);
  } else {
    ASSERT_EQ(kill(victim, SIGKILL), 0);
  }
  const int rc = wait_exit(std::chrono::seconds(180));
  ASSERT_NE(rc, -1) << "pursuit run did not end within 180 s\n" << read(log_);
  const std::string world_log = read(fs::path(out_) / "world.log");

  if (how.victim == Victim::kKillWorld) {
    EXPECT_EQ(rc, 1) << read(log_);
    EXPECT_NE(read(log_).find("world exited with 137"), std::string::npos) << read(log_);
    for (const std::string robot : {"chaser.1", "chaser.2", "chaser.3", "escapee"}) {
      const std::string line = line_with(read(fs::path(out_) / (robot + ".log")), "the world was lost");
      ASSERT_FALSE(line.empty()) << robot << " did not say the world was lost\n"
                                 << read(fs::path(out_) / (robot + ".log"));
      const double latency = stamp_of(line) - hit_at;
      RecordProperty(robot + "_noticed_after_s", std::to_string(latency));
      EXPECT_LT(latency, kNoticeBoundS) << robot << ": the world's death took " << latency << " s to notice";
      if (robot != "escapee") {
        EXPECT_NE(line.find("Q-table saved"), std::string::npos) << line;
      }
    }
    for (int id = 1; id <= 3; ++id) {
      EXPECT_TRUE(fs::exists(dir_ / "q" / ("chaser-" + std::to_string(id) + ".qtable"))) << id;
    }
    // The killed world wrote no summary: pursuit run rebuilt it from rounds.csv, marked stopped.
    const nlohmann::json s = nlohmann::json::parse(read(fs::path(out_) / "summary.json"));
    EXPECT_TRUE(s["stopped"].get<bool>()) << s.dump(2);
    EXPECT_NE(s["error"].get<std::string>().find("the world exited with 137 (signal 9)"), std::string::npos)
        << s.dump(2);
    const auto [train, degraded] = count_rows(read(fs::path(out_) / "rounds.csv"));
    EXPECT_EQ(s["rounds"].get<int>(), train);
    EXPECT_EQ(degraded, 0);
    expect_clean();
    return;
  }

  EXPECT_EQ(rc, 0) << read(log_) << "\n" << world_log;
  if (how.victim == Victim::kFreezeWorld) {
    // Each robot left (on its own, or now and then on a Fast DDS 2.9.1 assertion as it dropped the
    // world: seen once in 12 debug runs) and was restarted; on the default transport over UDP: its
    // successor would listen on the old process's shared-memory port again, and once in CI such
    // an escapee never saw the experiment (docs/failures.md).
    const std::string out = read(log_);
    const auto count = [&out](const std::string& what) {
      return static_cast<int>(pursuit::testing::occurrences(out, what));
    };
    EXPECT_EQ(count("restarting it"), 4) << out;
    EXPECT_EQ(count("over UDP only"), count("restarting it")) << out;
    const nlohmann::json s = nlohmann::json::parse(read(fs::path(out_) / "summary.json"));
    EXPECT_EQ(s["rounds"].get<int>(), kRounds) << s.dump(2);
    // Every round is played (a round the freeze cut, if it fell inside one, again; between two
    // rounds it cuts none).
    const auto [train, degraded] = count_rows(read(fs::path(out_) / "rounds.csv"));
    EXPECT_EQ(train, kRounds);
    EXPECT_EQ(s["counters"]["degraded_rounds"].get<int>(), degraded);
    expect_clean();
    return;
  }
  const std::string lost = line_with(world_log, "chaser 2 lost at round");
  ASSERT_FALSE(lost.empty()) << world_log;
  const double latency = stamp_of(lost) - hit_at;
  RecordProperty("noticed_after_s", std::to_string(latency));
  EXPECT_LT(latency, kNoticeBoundS) << "the loss took " << latency << " s to notice";
  EXPECT_NE(world_log.find("chaser 2 is back"), std::string::npos) << world_log;
  if (how.victim == Victim::kFreezeChaser) {
    // Thawed, it saw its own stall and announced its endpoints again: the world had dropped them
    // with its participant, and Fast DDS 2.9.1 did not always learn its readers back on its own.
    EXPECT_NE(read(fs::path(out_) / "chaser.2.log").find("endpoint(s) again"), std::string::npos)
        << read(fs::path(out_) / "chaser.2.log");
  }
  if (how.victim == Victim::kKillChaser) {
    EXPECT_NE(read(log_).find("chaser.2 exited with 137 (signal 9): restarting it"), std::string::npos)
        << read(log_);
    if (std::string(how.transport) == "default") {
      // Its successor would reopen the dead one's shared-memory port (same participant id), which
      // may be wedged: it comes back over UDP (docs/failures.md).
      EXPECT_NE(read(log_).find("over UDP only"), std::string::npos) << read(log_);
    }
    // The restarted chaser joined again (its log is appended to) and went on to the bye.
    const std::string chaser_log = read(fs::path(out_) / "chaser.2.log");
    const auto first = chaser_log.find("joined experiment");
    ASSERT_NE(first, std::string::npos) << chaser_log;
    EXPECT_NE(chaser_log.find("joined experiment", first + 1), std::string::npos) << chaser_log;
    EXPECT_NE(chaser_log.find("bye after"), std::string::npos) << chaser_log;
  }

  const nlohmann::json s = nlohmann::json::parse(read(fs::path(out_) / "summary.json"));
  ASSERT_GE(s["robots_lost"].size(), 1u) << s.dump(2);
  // Chaser 2 was lost and came back. Over shared memory, a kill -9 while the victim held the
  // world's port lock sometimes makes the world lose every robot at once (Fast DDS 2.9.1, the
  // wedge of docs/failures.md; 1 in about 10 runs here): they are restarted and come back too, so
  // the others may be listed, even first. What this test owns is chaser 2's loss and return.
  const nlohmann::json* two = nullptr;
  for (const nlohmann::json& l : s["robots_lost"]) {
    if (l["id"] == 2 && two == nullptr) two = &l;
  }
  ASSERT_NE(two, nullptr) << s.dump(2);
  EXPECT_FALSE((*two)["back_at_s"].is_null()) << s.dump(2);
  if (s["robots_lost"].size() > 1) RecordProperty("every_robot_lost_at_once", "1");
  if (std::string(how.transport) != "default") {
    EXPECT_EQ(s["robots_lost"][0]["id"], 2) << s.dump(2);
  }
  EXPECT_FALSE(s["deterministic"].get<bool>());
  EXPECT_NE(s["reproducible"].get<std::string>().find("lost"), std::string::npos) << s["reproducible"];
  EXPECT_EQ(s["rounds"].get<int>(), kRounds) << "every training round is played, the cut one again";
  const auto [train, degraded] = count_rows(read(fs::path(out_) / "rounds.csv"));
  EXPECT_EQ(train, kRounds);
  EXPECT_GE(degraded, 1);
  EXPECT_EQ(s["counters"]["degraded_rounds"].get<int>(), degraded);
  expect_clean();
}

INSTANTIATE_TEST_SUITE_P(Failures, RobotLossTest,
                         ::testing::Values(LossCase{"kill_chaser", Victim::kKillChaser},
                                           LossCase{"freeze_chaser", Victim::kFreezeChaser},
                                           LossCase{"kill_world", Victim::kKillWorld},
                                           LossCase{"kill_chaser_shm", Victim::kKillChaser, "default"},
                                           LossCase{"freeze_chaser_shm", Victim::kFreezeChaser, "default"}),
                         [](const ::testing::TestParamInfo<LossCase>& i) { return std::string(i.param.name); });

// A world that misses a robot's end in discovery (docs/failures.md, "The watch"). Over a discovery
// server the world, the escapee and chasers 1 and 2 are frozen together until the server has
// dropped them and chaser 3 has seen the world dropped and ended (pursuit run restarts it); then
// they run on. The server told only chaser 3 of their drop, and them nothing of chaser 3's end:
// they keep its old participant matched for good. Without the watch the world then refused the
// restarted chaser 3 as a second process of the dead one and waited 2 s for the dead one every
// cycle (tests/integration/missed_robot_end_by_hand.sh, SETS="--set bus.watch=false"); with it,
// the world sees the old chaser 3's status writer lapse and takes the restart back.
class DiscoveryGapTest : public RobotLossTest {};

TEST_P(DiscoveryGapTest, AWorldThatMissedARobotsEndInDiscoverySeesItByTheWatch) {
  constexpr int kRounds = 40;
  ASSERT_NO_FATAL_FAILURE(start(kRounds));
  saved_group_ = pid_;
  ASSERT_TRUE(wait_until([&] { return rows() >= 4; }, std::chrono::seconds(90)))
      << read(log_) << read(dir_ / "server.log");
  const std::string config = out_ + "/config.toml";
  std::vector<pid_t> frozen{find_process({"pursuit-world", config}), find_process({"pursuit-escapee", config}),
                            find_process({"pursuit-chaser", "--id 1 ", config}),
                            find_process({"pursuit-chaser", "--id 2 ", config})};
  for (pid_t p : frozen) ASSERT_GT(p, 0) << "not every process of this run found";
  struct Resume {  // frozen processes must not outlive a failed assertion frozen
    std::vector<pid_t>& pids;
    ~Resume() {
      for (pid_t p : pids) kill(p, SIGCONT);
    }
  } resume{frozen};
  for (pid_t p : frozen) ASSERT_EQ(kill(p, SIGSTOP), 0);
  // Chaser 3 alone runs on: the server drops the four frozen ones and tells it so.
  ASSERT_TRUE(wait_until([&] { return read(log_).find("chaser.3 exited with") != std::string::npos; },
                         std::chrono::seconds(30)))
      << "chaser 3 did not end on its own while its world was frozen\n" << read(fs::path(out_) / "chaser.3.log");
  ASSERT_NE(read(fs::path(out_) / "chaser.3.log").find("the world was lost"), std::string::npos)
      << read(fs::path(out_) / "chaser.3.log");
  const double resumed_at = now_of_day();
  for (pid_t p : frozen) ASSERT_EQ(kill(p, SIGCONT), 0);
  const int rc = wait_exit(std::chrono::seconds(180));
  ASSERT_NE(rc, -1) << "pursuit run did not end within 180 s\n" << read(log_) << read(fs::path(out_) / "world.log");
  const std::string world_log = read(fs::path(out_) / "world.log");
  const std::string lapse =
      line_with(world_log, "writers of pursuit/action/3: their participant asserted no liveliness");
  ASSERT_FALSE(lapse.empty()) << "the world did not see chaser 3's end by the watch\n" << world_log;
  const double latency = stamp_of(lapse) - resumed_at;
  RecordProperty("noticed_after_resume_s", std::to_string(latency));
  // The watch's lease (1.6 s) and hold (0.4 s), counted from the old chaser 3's last assertion
  // (before the resume), plus a sanitizer build's slack.
  EXPECT_LT(latency, 6.0) << "the world saw chaser 3's end " << latency << " s after it ran on";
  EXPECT_NE(world_log.find("chaser 3 lost"), std::string::npos) << world_log;
  // The robots frozen with it may take it for lost as they run on, and are restarted: the run
  // completes every round either way.
  EXPECT_EQ(rc, 0) << read(log_) << "\n" << world_log;
  const nlohmann::json s = nlohmann::json::parse(read(fs::path(out_) / "summary.json"));
  EXPECT_EQ(s["rounds"].get<int>(), kRounds) << s.dump(2);
  const auto [train, degraded] = count_rows(read(fs::path(out_) / "rounds.csv"));
  EXPECT_EQ(train, kRounds);
  EXPECT_GE(degraded, 1);
  expect_clean();
}

INSTANTIATE_TEST_SUITE_P(Failures, DiscoveryGapTest,
                         ::testing::Values(LossCase{"missed_in_discovery", Victim::kMissedInDiscovery, "udp", true}),
                         [](const ::testing::TestParamInfo<LossCase>& i) { return std::string(i.param.name); });

// A frozen world is not among those: thawed after every robot had left, it died 1 time in 10 on a
// Fast DDS 2.9.1 assertion (PDP::check_remote_participant_liveliness, docs/failures.md), which no
// code of ours can avoid. By hand: --gtest_filter='DISABLED_FrozenWorld/*'
// --gtest_also_run_disabled_tests.
INSTANTIATE_TEST_SUITE_P(DISABLED_FrozenWorld, RobotLossTest,
                         ::testing::Values(LossCase{"freeze_world_shm", Victim::kFreezeWorld, "default"}),
                         [](const ::testing::TestParamInfo<LossCase>& i) { return std::string(i.param.name); });

}  // namespace
