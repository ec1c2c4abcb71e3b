// Bad inputs fail before any training, naming the culprit, and never touch the results or tables
// already on disk: the checks run_experiment makes before it opens an output or starts a robot,
// and rounds.csv that cannot be written.

#include <gtest/gtest.h>

#include "tests/support/files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "agents/chaser_node.hpp"
#include "agents/q_table_file.hpp"
#include "tools/config.hpp"
#include "tools/experiment.hpp"
#include "tools/results.hpp"

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

std::string read(const fs::path& p) { return pursuit::testing::read_file(p); }

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

// A run folder holding an earlier run's results and a Q-table folder with three chasers' tables.
class PreflightTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("pursuit-preflight-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    fs::create_directories(dir_ / "run");
    fs::create_directories(dir_ / "q");
    write(dir_ / "run" / "rounds.csv", "earlier results\n");
    config_ = parse_config("", "test", {"run.rounds=5", "run.eval_rounds=0", "world.max_cycles=20"});
    config_.launch.mode = "inprocess";
    config_.launch.qtable_dir = (dir_ / "q").string();
    options_.out_dir = (dir_ / "run").string();
    options_.progress = false;
    options_.plot = false;
    options_.print_summary = false;
    const agents::QTableShape shape = agents::ChaserNode::table_shape(config_.chaser);
    for (int i = 1; i <= 3; ++i) {
      agents::QTable t(shape.states, shape.actions);
      t.randomize(7, i, 0.1);
      ASSERT_EQ(agents::save_qtable(table(i), t, shape.signature, 7), "");
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string table(int id) const { return agents::qtable_path((dir_ / "q").string(), id); }

  // Runs (in `mode`) and returns the error it threw, checking nothing was written or rewritten.
  std::string failed_start(const std::string& mode) {
    std::string before[4];
    for (int i = 1; i <= 3; ++i) before[i] = fs::is_regular_file(table(i)) ? read(table(i)) : "";
    std::string err;
    try {
      run_experiment(config_, options_);
    } catch (const ConfigError& e) {
      err = e.what();
    }
    EXPECT_NE(err, "") << mode << ": the run started";
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
    EXPECT_EQ(read(dir_ / "run" / "rounds.csv"), "earlier results\n") << mode;
    EXPECT_FALSE(fs::exists(dir_ / "run" / "config.toml")) << mode;
    for (int i = 1; i <= 3; ++i) {
      if (fs::is_regular_file(table(i))) {
        EXPECT_TRUE(read(table(i)) == before[i]) << mode << " chaser " << i;
      }
    }
    return err;
  }

  fs::path dir_;
  ExperimentConfig config_;
  RunOptions options_;
};

TEST_F(PreflightTest, OneBadTableFailsTheStartNamingItsChaserAndFile) {
  write(table(2), "not a table");
  for (const std::string mode : {"inprocess", "distributed"}) {
    // Distributed: the launcher checks every table before it starts a process.
    config_.launch.mode = mode;
    const std::string err = failed_start(mode);
    EXPECT_EQ(err, "chaser 2: " + table(2) + ": truncated Q-table header (11 bytes, need 48)");
  }
}

TEST_F(PreflightTest, FifoAsTableFailsTheStartWithoutBlocking) {
  fs::remove(table(3));
  ASSERT_EQ(::mkfifo(table(3).c_str(), 0644), 0);
  EXPECT_EQ(failed_start("inprocess"), "chaser 3: " + table(3) + ": not a regular file (a Q-table must be a plain file)");
}

TEST_F(PreflightTest, WrongTableFolderFailsTheStart) {
  config_.launch.qtable_dir = table(1);  // a file, not a folder
  EXPECT_EQ(failed_start("inprocess"), "chaser 1: " + table(1) + ": not a folder (Q-table folder)");
  config_.launch.qtable_dir = "/proc/pursuit-no-such/q";
  EXPECT_NE(failed_start("inprocess").find("/proc/pursuit-no-such: cannot create folder"), std::string::npos);
}

TEST_F(PreflightTest, FileAsRunFolderFailsTheStart) {
  options_.out_dir = (dir_ / "run" / "rounds.csv").string();
  EXPECT_EQ(failed_start("inprocess"), options_.out_dir + ": the run folder (--out) is not a folder");
}

TEST_F(PreflightTest, ValidInputsStillRun) {
  fs::remove(dir_ / "run" / "rounds.csv");
  EXPECT_EQ(run_experiment(config_, options_).exit_code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "run" / "summary.json"));
  // No probe file is left in the Q-table folder (each table's lock file stays: see QTableStore::open).
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "q")) {
    files += e.path().extension() == ".qtable" ? 1 : e.path().extension() == ".lock" ? 0 : 100;
  }
  EXPECT_EQ(files, 3);
}

// Two runs never write into one folder at once: a folder another process holds is refused before
// anything in it is touched, naming that process.
TEST_F(PreflightTest, AFolderAnotherRunHoldsIsRefusedNamingIt) {
  int ready[2], release[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(release), 0);
  const std::string lock = (dir_ / "run" / ".pursuit.lock").string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // Only system calls here: what FolderHold does in another run's process.
    ::close(ready[0]);
    ::close(release[1]);  // or the read below would never see the parent close its end
    const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT, 0644);
    const bool held = fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) == 0;
    char text[32];
    const int n = std::snprintf(text, sizeof text, "%d\n", static_cast<int>(::getpid()));
    if (held && ::pwrite(fd, text, static_cast<std::size_t>(n), 0) != n) ::_exit(2);
    const char c = held ? 'y' : 'n';
    if (::write(ready[1], &c, 1) != 1) ::_exit(2);
    char wait_for_it;
    [[maybe_unused]] const ssize_t r = ::read(release[0], &wait_for_it, 1);  // until the parent closes it
    ::_exit(0);
  }
  ::close(ready[1]);
  ::close(release[0]);
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  ASSERT_EQ(c, 'y');
  const std::string err = failed_start("inprocess");
  EXPECT_EQ(err, "--out " + options_.out_dir + ": another run or sweep is writing into this folder (pid " +
                     std::to_string(pid) + "); wait for it to end or pick another --out");
  ::close(release[1]);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  // Given back when that process ends: the run goes.
  fs::remove(dir_ / "run" / "rounds.csv");
  EXPECT_EQ(run_experiment(config_, options_).exit_code, 0);
}

// A new run into a folder (--fresh, or one without rounds.csv) first removes every result file an
// earlier run left, so none of them can pass for this run's (a finished run's summary.json beside
// the rounds.csv of one killed part-way).
TEST_F(PreflightTest, AnEarlierRunsResultsGoBeforeANewRunStarts) {
  fs::remove(dir_ / "run" / "rounds.csv");
  for (const char* f : {"summary.json", "processes.json", "capture_eval.csv", "capture_rate.png",
                        "recording.sqlite", "recording.sqlite-wal", "recording.sqlite-shm"}) {
    write(dir_ / "run" / f, "OLD");
  }
  write(dir_ / "run" / "notes.txt", "the user's own file");
  options_.record = "none";
  ASSERT_EQ(run_experiment(config_, options_).exit_code, 0);
  for (const char* f : {"capture_eval.csv", "capture_rate.png", "recording.sqlite", "recording.sqlite-wal",
                        "recording.sqlite-shm"}) {
    EXPECT_FALSE(fs::exists(dir_ / "run" / f)) << f << " of the earlier run is still there";
  }
  for (const char* f : {"summary.json", "processes.json", "rounds.csv"}) {
    EXPECT_NE(read(dir_ / "run" / f), "OLD") << f;
    EXPECT_TRUE(fs::exists(dir_ / "run" / f)) << f;
  }
  EXPECT_EQ(read(dir_ / "run" / "notes.txt"), "the user's own file");
}

// An arena with no room for its robots (here an obstacle over all of it) fails before the run
// folder is touched, naming the keys that take room, not at round 1 after the folder is written.
TEST_F(PreflightTest, AnArenaWithNoRoomForTheRobotsFailsTheStart) {
  config_ = parse_config("", "test", {"run.rounds=5", "run.eval_rounds=0", "world.max_cycles=20",
                                      "world.obstacles=[{x=0,y=0,width=600,height=600}]"});
  config_.launch.mode = "inprocess";
  config_.launch.qtable_dir = (dir_ / "q").string();
  const std::string err = failed_start("inprocess");
  EXPECT_NE(err.find("no valid start positions: world.chasers (3) robots"), std::string::npos) << err;
  EXPECT_NE(err.find("and world.obstacles (1)"), std::string::npos) << err;
}

TEST_F(PreflightTest, FullDiskForRoundsIsAnErrorNamingTheFile) {
  // /dev/full takes the open and fails every write, as a full disk does.
  const fs::path rounds = dir_ / "run" / "rounds.csv";
  fs::remove(rounds);
  fs::create_symlink("/dev/full", rounds);
  try {
    ResultsWriter writer(options_.out_dir, config_, "# config", 1);
    FAIL() << "rounds.csv on a full disk was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), rounds.string() + ": cannot write: No space left on device");
  }
}

}  // namespace
}  // namespace pursuit::tools
