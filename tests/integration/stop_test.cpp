// Ctrl-C on a distributed `pursuit run` ends the experiment through the world: rounds on disk,
// summary.json written and marked stopped, every chaser's Q-table saved, every robot's bye
// received, exit code 130, and no Fast DDS file of the run left in /dev/shm. An in-process run
// stopped by Ctrl-C ends the same way, also with 130.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "tests/support/files.hpp"
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "tests/support/domains.hpp"
#include "tools/launcher.hpp"

namespace {
namespace fs = std::filesystem;

std::string read(const fs::path& p) { return pursuit::testing::read_file(p); }

// How a stop reaches the run: SIGINT to `pursuit run` (Ctrl-C on its own), or SIGTERM to its whole
// process group (a batch system's kill, or Ctrl-C at a terminal: every process gets it, and the
// world gets it twice, once from the group and once passed on by `pursuit run`), or SIGHUP to
// `pursuit run` (its terminal or ssh session closed).
// The in-process mode stops the same way, with the same exit code.
struct StopCase {
  const char* name;
  int signal;
  bool group;
  const char* mode = "distributed";
};

class StopTest : public ::testing::TestWithParam<StopCase> {};

TEST_P(StopTest, AnyStopLeavesCompleteResultsMarkedStopped) {
  const StopCase how = GetParam();
  const fs::path dir = fs::temp_directory_path() / ("pursuit-stop-" + std::to_string(::getpid()) + "-" + how.name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int domain_id = pursuit::testing::lease_domain();
  const std::string domain = std::to_string(domain_id);
  const auto shm_before = pursuit::tools::domain_port_files(domain_id);
  const std::string exe = std::string(PURSUIT_BIN_DIR) + "/pursuit";
  const std::string out = (dir / "run").string();
  const std::string q = (dir / "q").string();
  const std::string log = (dir / "pursuit.out").string();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    setpgid(0, 0);  // its own process group, which its robots join
    signal(SIGHUP, SIG_DFL);  // as in a terminal session (the test's runner may ignore it, as nohup does)
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execl(exe.c_str(), exe.c_str(), "run", "--mode", how.mode, "--rounds", "100000", "--seed", "4", "--eval-rounds", "0",
          "--out", out.c_str(), "--qtable-dir", q.c_str(), "--domain", domain.c_str(), "--no-progress",
          "--no-plot", "--set", "world.max_cycles=50", static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(pid, pid);  // also here, so the group exists before we signal it
  // Wait (bounded) until a few rounds are on disk: the experiment is really running.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  auto rows = [&] {
    const std::string csv = read(fs::path(out) / "rounds.csv");
    return std::count(csv.begin(), csv.end(), '\n');
  };
  while (rows() < 4 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // polling the file, not ordering
  }
  ASSERT_GE(rows(), 4) << read(log);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(how.group ? kill(-pid, how.signal) : kill(pid, how.signal), 0);
  int status = 0;
  // Bounded: if the clean stop hangs, kill the group and fail.
  for (;;) {
    if (waitpid(pid, &status, WNOHANG) == pid) break;
    if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(45)) {
      kill(-pid, SIGKILL);
      waitpid(pid, &status, 0);
      FAIL() << "pursuit run did not stop within 45 s of the signal\n" << read(log);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const double stop_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(WIFEXITED(status)) << read(log);
  EXPECT_EQ(WEXITSTATUS(status), 130) << read(log);
  if (!how.group) {
    EXPECT_LT(stop_s, 10.0) << "a stop should not wait for any timeout (every bye must arrive)";
  }

  // The results are complete: summary.json says stopped, and rounds.csv has every round it counts.
  const nlohmann::json s = nlohmann::json::parse(read(fs::path(out) / "summary.json"));
  EXPECT_TRUE(s["stopped"].get<bool>()) << s.dump();
  EXPECT_GE(s["rounds"].get<int>(), 3);
  EXPECT_EQ(rows() - 1, s["rounds"].get<int>() + s["eval_rounds"].get<int>()) << "rounds.csv and summary.json disagree";
  if (!how.group) {
    for (const auto& r : s["robots"]) EXPECT_TRUE(r["said_bye"].get<bool>()) << "robot " << r["id"];
  }
  for (int id = 1; id <= 3; ++id) {
    EXPECT_TRUE(fs::exists(fs::path(q) / ("chaser-" + std::to_string(id) + ".qtable"))) << id;
  }
  // Every process of the group is gone.
  EXPECT_NE(kill(-pid, 0), 0) << "processes of the run are still alive";
  // Only this run's domain: other tests may be running beside this one.
  for (const std::string& f : pursuit::tools::domain_port_files(domain_id)) {
    EXPECT_TRUE(shm_before.count(f)) << "left in /dev/shm: " << f;
  }
  if (!HasFailure()) fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Signals, StopTest,
                         ::testing::Values(StopCase{"interrupt", SIGINT, false}, StopCase{"group_term", SIGTERM, true},
                                           StopCase{"interrupt_inprocess", SIGINT, false, "inprocess"},
                                           StopCase{"hangup", SIGHUP, false}),
                         [](const ::testing::TestParamInfo<StopCase>& i) { return std::string(i.param.name); });

}  // namespace
