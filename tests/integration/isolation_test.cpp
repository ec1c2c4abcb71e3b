// Two experiments on one DDS domain (issue 11, "Experiments are isolated"): a user who gives both
// runs the same --domain must be safe. Each run lives in the DDS partition of its experiment id,
// so the two never match each other's endpoints: both complete, each rounds.csv equals its own
// in-process run, and `pursuit ctl stop --experiment X` stops X only (without --experiment, ctl
// refuses to guess). Each run is its own process group on the leased domain; none is left behind,
// and no Fast DDS file of the domain either.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <regex>
#include <set>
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

using pursuit::testing::wait_until;

// One `pursuit run` in its own process group, output in `dir`/NAME.out.
struct SharedRun {
  std::string name;
  fs::path out;
  fs::path log;
  pid_t pid = -1;
  int rc = -1;

  int rows() const {
    const std::string csv = read(out / "rounds.csv");
    return static_cast<int>(std::count(csv.begin(), csv.end(), '\n'));
  }
  // The experiment id pursuit run prints at start ("" until then).
  std::string experiment() const {
    std::smatch m;
    const std::string text = read(log);
    return std::regex_search(text, m, std::regex("experiment (0x[0-9a-f]{16})")) ? m[1].str() : "";
  }
  bool alive() const { return pid > 0 && kill(pid, 0) == 0 && rc < 0; }
  // True once it exited (rc set).
  bool reap() {
    if (rc >= 0) return true;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) != pid) return false;
    rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return true;
  }
};

class IsolationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pursuit-isolation-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    domain_ = pursuit::testing::lease_domain();
    shm_before_ = pursuit::tools::domain_port_files(domain_);
  }
  void TearDown() override {
    for (SharedRun& r : runs_) {
      if (r.pid > 0 && r.rc < 0) {
        kill(-r.pid, SIGKILL);
        int status = 0;
        waitpid(r.pid, &status, 0);
      }
    }
    if (!HasFailure()) fs::remove_all(dir_);
  }

  std::string exe() const { return std::string(PURSUIT_BIN_DIR) + "/pursuit"; }

  // Starts a distributed `pursuit run` of `seed` on the shared domain with `args` after the common ones.
  SharedRun& start(const std::string& name, int seed, const std::vector<std::string>& args) {
    runs_.push_back(SharedRun{name, dir_ / name, dir_ / (name + ".out")});
    SharedRun& r = runs_.back();
    std::vector<std::string> argv{exe(), "run", "--mode", "distributed", "--seed", std::to_string(seed),
                                  "--domain", std::to_string(domain_), "--out", r.out.string(), "--qtable-dir",
                                  (dir_ / (name + "-q")).string(), "--no-progress", "--no-plot", "--record", "none"};
    argv.insert(argv.end(), args.begin(), args.end());
    r.pid = fork();
    if (r.pid == 0) {
      setpgid(0, 0);
      const int fd = ::open(r.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> c;
      for (std::string& a : argv) c.push_back(a.data());
      c.push_back(nullptr);
      execv(c[0], c.data());
      _exit(127);
    }
    setpgid(r.pid, r.pid);
    return r;
  }

  // `pursuit` with `args`; its exit code, output in *out.
  int pursuit(const std::string& args, std::string* out) {
    const fs::path file = dir_ / "cmd.out";
    const std::string cmd = exe() + " " + args + " > " + file.string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    *out = read(file);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
  }

  // The rounds.csv of `run`'s seed with `args` in one process, alone ("" and a failure if it fails).
  std::string inprocess_rounds(const SharedRun& run, int seed, const std::vector<std::string>& args) {
    const fs::path alone = dir_ / (run.name + "-inprocess");
    std::string cmd = "run --mode inprocess --seed " + std::to_string(seed) + " --out " + alone.string() +
                      " --qtable-dir " + (dir_ / (run.name + "-iq")).string() + " --no-progress --no-plot --record none";
    for (const std::string& a : args) cmd += " " + a;
    std::string out;
    EXPECT_EQ(pursuit(cmd, &out), 0) << out;
    return read(alone / "rounds.csv");
  }

  void expect_no_files_left() {
    for (const std::string& f : pursuit::tools::domain_port_files(domain_)) {
      EXPECT_TRUE(shm_before_.count(f)) << "left in /dev/shm: " << f;
    }
  }

  fs::path dir_;
  int domain_ = 0;
  std::set<std::string> shm_before_;
  std::vector<SharedRun> runs_;
};

TEST_F(IsolationTest, TwoRunsOnOneDomainBothCompleteAndEachEqualsItsInProcessRun) {
  runs_.reserve(2);
  const std::vector<std::string> args{"--rounds", "4", "--eval-rounds", "0", "--set", "world.max_cycles=80"};
  SharedRun& a = start("a", 31, args);
  SharedRun& b = start("b", 32, args);
  ASSERT_TRUE(wait_until([&] { return a.reap() && b.reap(); }, std::chrono::seconds(240)))
      << read(a.log) << read(b.log);
  ASSERT_EQ(a.rc, 0) << read(a.log);
  ASSERT_EQ(b.rc, 0) << read(b.log);
  for (const auto& [run, seed] : {std::pair<SharedRun*, int>{&a, 31}, std::pair<SharedRun*, int>{&b, 32}}) {
    EXPECT_EQ(read(run->out / "rounds.csv"), inprocess_rounds(*run, seed, args))
        << run->name << ": the run on a shared domain differs from the same seed alone (see " << dir_ << ")";
    const nlohmann::json s = nlohmann::json::parse(read(run->out / "summary.json"));
    EXPECT_TRUE(s["deterministic"].get<bool>()) << run->name << ": " << s.dump();
  }
  expect_no_files_left();
}

// Every command of the paper's control area from `pursuit ctl`, each confirmed by what the world
// or the chasers then publish; a step of a running world is refused, not left unanswered.
TEST_F(IsolationTest, CtlConfirmsEveryCommandOfTheControlArea) {
  runs_.reserve(1);
  const std::vector<std::string> args{"--rounds", "2000", "--eval-rounds", "0", "--set", "world.max_cycles=60",
                                      "--set", "run.sleep_ms=2"};
  SharedRun& a = start("a", 43, args);
  ASSERT_TRUE(wait_until([&] { return a.rows() >= 2; }, std::chrono::seconds(120))) << read(a.log);
  const std::string where = " --domain " + std::to_string(domain_) + " --timeout-ms 20000";
  std::string out;
  const auto expect_done = [&](const std::string& command) {
    EXPECT_EQ(pursuit("ctl " + command + where, &out), 0) << command << ": " << out;
    const std::string word = command.substr(0, command.find(' '));
    EXPECT_NE(out.find(word + ": done"), std::string::npos) << command << ": " << out;
  };
  // A running world ignores a step: ctl says so and fails, rather than wait for a confirmation.
  EXPECT_EQ(pursuit("ctl step" + where, &out), 1) << out;
  EXPECT_NE(out.find("only a paused world steps"), std::string::npos) << out;
  expect_done("pause");
  expect_done("step");
  expect_done("resume");
  expect_done("sleep 3");
  expect_done("strategy random");
  expect_done("save");
  expect_done("stop");
  ASSERT_TRUE(wait_until([&] { return a.reap(); }, std::chrono::seconds(60))) << read(a.log);
  EXPECT_EQ(a.rc, 0) << read(a.log);
  const nlohmann::json s = nlohmann::json::parse(read(a.out / "summary.json"));
  EXPECT_TRUE(s["stopped"].get<bool>()) << s.dump();
  expect_no_files_left();
}

// The paper's window starts on Run: a run with run.start_paused holds, every robot ready, until
// `pursuit ctl run`, and then plays the rounds the same seed plays in one process.
TEST_F(IsolationTest, ARunStartedPausedBeginsOnCtlRunAndEqualsItsInProcessRun) {
  runs_.reserve(1);
  const std::vector<std::string> args{"--rounds", "4", "--eval-rounds", "0", "--set", "world.max_cycles=80"};
  std::vector<std::string> paused = args;
  paused.insert(paused.end(), {"--set", "run.start_paused=true"});
  SharedRun& a = start("a", 44, paused);
  ASSERT_TRUE(wait_until([&] { return read(a.out / "world.log").find("paused before the first round") !=
                                      std::string::npos; },
                         std::chrono::seconds(120)))
      << read(a.log) << read(a.out / "world.log");
  EXPECT_NE(read(a.log).find("pursuit ctl run --domain " + std::to_string(domain_)), std::string::npos)
      << "pursuit run says how to start it\n" << read(a.log);
  EXPECT_LE(a.rows(), 1) << "a round was played before run";
  EXPECT_TRUE(a.alive());
  std::string out;
  EXPECT_EQ(pursuit("ctl run --domain " + std::to_string(domain_) + " --timeout-ms 20000", &out), 0) << out;
  EXPECT_NE(out.find("run: done"), std::string::npos) << out;
  ASSERT_TRUE(wait_until([&] { return a.reap(); }, std::chrono::seconds(120))) << read(a.log);
  ASSERT_EQ(a.rc, 0) << read(a.log);
  EXPECT_EQ(read(a.out / "rounds.csv"), inprocess_rounds(a, 44, args))
      << "a run started paused differs from the same seed unpaused (see " << dir_ << ")";
  expect_no_files_left();
}

// A run waits for a lost chaser (nothing restarts it here): `pursuit ctl stop` still stops it. ctl
// once waited for every reader of pursuit/control, the dead chaser's too, and gave up. On the
// default transport: a newcomer once took the killed chaser's shared-memory port, where the world
// never reached it, about 1 time in 10 (docs/failures.md).
TEST_F(IsolationTest, CtlStopsARunThatWaitsForALostRobot) {
  runs_.reserve(1);
  SharedRun& a = start("a", 45,
                       {"--rounds", "2000", "--eval-rounds", "0", "--set", "world.max_cycles=60", "--set",
                        "run.sleep_ms=2", "--set", "run.restarts=0"});
  ASSERT_TRUE(wait_until([&] { return a.rows() >= 2; }, std::chrono::seconds(120))) << read(a.log);
  std::string out;
  const pid_t chaser = pursuit::testing::find_process({"pursuit-chaser", "--id 2 ", a.out.string() + "/config.toml"});
  ASSERT_GT(chaser, 0) << "no chaser 2 of this run";
  ASSERT_EQ(kill(chaser, SIGKILL), 0);
  ASSERT_TRUE(wait_until([&] { return read(a.out / "world.log").find("lost robot(s) to come back") != std::string::npos; },
                         std::chrono::seconds(30)))
      << read(a.out / "world.log");
  EXPECT_EQ(pursuit("ctl stop --domain " + std::to_string(domain_) + " --timeout-ms 20000", &out), 0) << out;
  EXPECT_NE(out.find("stop: done"), std::string::npos) << out;
  ASSERT_TRUE(wait_until([&] { return a.reap(); }, std::chrono::seconds(60))) << read(a.log);
  const nlohmann::json s = nlohmann::json::parse(read(a.out / "summary.json"));
  EXPECT_TRUE(s["stopped"].get<bool>()) << s.dump();
  expect_no_files_left();
}

TEST_F(IsolationTest, CtlStopsOnlyTheExperimentItNamesAndRefusesToGuess) {
  runs_.reserve(2);
  // Paced, so that both are still running when the stops come.
  const std::vector<std::string> args{"--rounds", "2000", "--eval-rounds", "0", "--set", "world.max_cycles=60",
                                      "--set", "run.sleep_ms=2"};
  SharedRun& a = start("a", 41, args);
  SharedRun& b = start("b", 42, args);
  ASSERT_TRUE(wait_until([&] { return a.rows() >= 3 && b.rows() >= 3; }, std::chrono::seconds(120)))
      << read(a.log) << read(b.log);
  const std::string id_a = a.experiment();
  const std::string id_b = b.experiment();
  ASSERT_FALSE(id_a.empty()) << read(a.log);
  ASSERT_NE(id_a, id_b);
  const std::string domain = " --domain " + std::to_string(domain_);

  // A view without --experiment watches one of them and says that the domain holds the other.
  {
    pursuit::tools::ProcessGroup view;
    const fs::path view_log = dir_ / "view.log";
    view.spawn("view", {exe(), "view", "--domain", std::to_string(domain_), "--port", "0"}, view_log.string());
    EXPECT_TRUE(wait_until([&] { return read(view_log).find("also has experiment") != std::string::npos; },
                           std::chrono::seconds(30)))
        << read(view_log);
    view.stop_all();
    view.clean_shm(domain_);
  }

  std::string out;
  EXPECT_NE(pursuit("ctl stop" + domain + " --timeout-ms 10000", &out), 0) << out;
  EXPECT_NE(out.find("2 experiments"), std::string::npos) << out;
  EXPECT_TRUE(a.alive() && b.alive()) << "a ctl without --experiment stopped a run";

  ASSERT_EQ(pursuit("ctl stop" + domain + " --experiment " + id_a + " --timeout-ms 20000", &out), 0) << out;
  EXPECT_NE(out.find("stop: done"), std::string::npos) << "the stop was not confirmed: " << out;
  ASSERT_TRUE(wait_until([&] { return a.reap(); }, std::chrono::seconds(60))) << read(a.log);
  EXPECT_EQ(a.rc, 0) << read(a.log);
  const int b_rows = b.rows();
  ASSERT_TRUE(wait_until([&] { return b.rows() > b_rows + 2; }, std::chrono::seconds(60)))
      << "b stopped or stalled when a was stopped\n" << read(b.log);
  EXPECT_FALSE(b.reap());

  ASSERT_EQ(pursuit("ctl stop" + domain + " --experiment " + id_b + " --timeout-ms 20000", &out), 0) << out;
  EXPECT_NE(out.find("stop: done"), std::string::npos) << "the stop was not confirmed: " << out;
  ASSERT_TRUE(wait_until([&] { return b.reap(); }, std::chrono::seconds(60))) << read(b.log);
  for (SharedRun* r : {&a, &b}) {
    const nlohmann::json s = nlohmann::json::parse(read(r->out / "summary.json"));
    EXPECT_TRUE(s["stopped"].get<bool>()) << r->name << ": " << s.dump();
    EXPECT_LT(r->rows(), 2000) << r->name;
  }
  expect_no_files_left();
}


TEST_F(IsolationTest, ARogueInsideTheExperimentSteersNothingAndIsCounted) {
  // Issue 11's rogue participant, as a process of its own on the run's domain and in its partition,
  // with the run's own experiment id: a stop for experiment 0, a last RoundResult claiming to be
  // the world, chaser 2's observations (round 4e9, and the current cycles before the world's),
  // chaser 1's report with a pose of 1e10, and chaser 2's action. The run must play every round
  // exactly as without it, and say that it is not reproducible, counting what it rejected.
  runs_.reserve(1);
  const std::vector<std::string> rounds{"--rounds", "6", "--eval-rounds", "0", "--set", "world.max_cycles=80"};
  std::vector<std::string> paced = rounds;  // paced, so that the rogue is there for most cycles
  paced.insert(paced.end(), {"--set", "run.sleep_ms=4"});
  SharedRun& run = start("run", 51, paced);
  ASSERT_TRUE(wait_until([&] { return !run.experiment().empty() || run.reap(); }, std::chrono::seconds(60)))
      << read(run.log);
  ASSERT_FALSE(run.experiment().empty()) << read(run.log);
  pursuit::tools::ProcessGroup rogue;
  const fs::path rogue_log = dir_ / "rogue.log";
  rogue.spawn("rogue",
              {std::string(PURSUIT_BIN_DIR) + "/pursuit-dds-probe", "--mode", "rogue", "--domain",
               std::to_string(domain_), "--id", "9", "--experiment", run.experiment().substr(2), "--seconds", "120"},
              rogue_log.string());
  ASSERT_TRUE(wait_until([&] { return read(rogue_log).find("ready") != std::string::npos; }, std::chrono::seconds(30)))
      << read(rogue_log);
  ASSERT_TRUE(wait_until([&] { return run.reap(); }, std::chrono::seconds(240))) << read(run.log);
  rogue.stop_all();
  ASSERT_EQ(run.rc, 0) << read(run.log);

  EXPECT_EQ(read(run.out / "rounds.csv"), inprocess_rounds(run, 51, rounds))
      << "the rogue changed the rounds (" << dir_ << ")";
  const nlohmann::json s = nlohmann::json::parse(read(run.out / "summary.json"));
  EXPECT_FALSE(s["deterministic"].get<bool>()) << s.dump();
  EXPECT_GT(s["counters"]["hostile_rejects"].get<uint64_t>(), 0u) << s.dump();
  RecordProperty("hostile_rejects", std::to_string(s["counters"]["hostile_rejects"].get<uint64_t>()));
  RecordProperty("rejected_by_world", s["counters"]["rejected_by_world"].dump());
  RecordProperty("links", s["counters"]["links"].dump());
  EXPECT_NE(s["reproducible"].get<std::string>().find("rejected"), std::string::npos) << s["reproducible"];
  EXPECT_FALSE(s["stopped"].get<bool>()) << "the stop for experiment 0 stopped the run";
  rogue.clean_shm(domain_);
  expect_no_files_left();
}

}  // namespace
