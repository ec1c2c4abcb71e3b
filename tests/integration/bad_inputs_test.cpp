// `pursuit run` with bad inputs: each fails within seconds, before any training, with one line
// naming the culprit (flag, file or key), and leaves an existing run folder as it was.

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/dds/process.hpp"
#include "tests/support/domains.hpp"
#include "tests/support/files.hpp"
#include "tools/launcher.hpp"

namespace {
namespace fs = std::filesystem;

std::string read(const fs::path& p) { return pursuit::testing::read_file(p); }

struct Outcome {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

class BadInputsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("pursuit-bad-inputs-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // `pursuit run ARGS --mode inprocess ...` into dir_/run, bounded: a run that does not fail within
  // 20 s is killed and the test fails.
  Outcome run(std::vector<std::string> args) {
    std::vector<std::string> argv{"pursuit", "run", "--no-progress", "--no-plot", "--qtable-dir", (dir_ / "q").string()};
    argv.insert(argv.end(), args.begin(), args.end());
    return exec(std::move(argv));
  }
  // Program argv[0] of the build (pursuit, pursuit-world, ...) with its arguments, bounded the
  // same way.
  Outcome exec(std::vector<std::string> argv) {
    const std::string name = argv[0];
    argv[0] = std::string(PURSUIT_BIN_DIR) + "/" + name;
    const std::string log = (dir_ / "pursuit.out").string();
    Outcome o;
    int status = 0;
    {
      pursuit::bus::testing::Child child(argv, log);
      status = child.wait_exit(20000);
      if (status == -1) ADD_FAILURE() << name << " did not fail within 20 s\n" << read(log);
    }  // a child still running is killed here
    o.exit_code = status == -1 ? -1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    o.output = read(log);
    return o;
  }

  // A failed start: non-zero, one error line holding `culprit`, and no training done.
  void expect_refused(const Outcome& o, const std::string& culprit) {
    EXPECT_NE(o.exit_code, 0) << o.output;
    EXPECT_NE(o.output.find(culprit), std::string::npos) << o.output;
    const auto lines = std::count(o.output.begin(), o.output.end(), '\n');
    EXPECT_EQ(lines, 1) << o.output;
    EXPECT_FALSE(fs::exists(dir_ / "q" / "chaser-1.qtable")) << o.output;
  }

  std::string out() const { return (dir_ / "run").string(); }

  // Makes folder `at` a tmpfs of `size` ("600k"); "" once mounted, else why a test must skip.
  static std::string small_disk(const fs::path& at, const std::string& size) {
    if (::geteuid() != 0) return "needs root to mount a small tmpfs";
    fs::create_directories(at);
    if (::mount("tmpfs", at.c_str(), "tmpfs", 0, ("size=" + size).c_str()) != 0) return "cannot mount tmpfs";
    return "";
  }

  fs::path dir_;
};

TEST_F(BadInputsTest, NegativeCountsAreErrorsNamingTheFlag) {
  for (const std::string flag : {"--rounds", "--seed", "--chasers", "--eval-rounds", "--domain"}) {
    const Outcome o = run({"--mode", "inprocess", "--out", out(), flag, "-1"});
    expect_refused(o, flag + " -1: must be 0 or more");
    EXPECT_FALSE(fs::exists(out())) << flag;
  }
  const Outcome domain = run({"--out", out(), "--domain", "5000"});
  expect_refused(domain, "--domain 5000: must be 0..232");
  EXPECT_FALSE(fs::exists(out()));
}

// A flag's value that the config refuses is named by the flag as typed, not the --set it becomes.
TEST_F(BadInputsTest, AValueTheConfigRefusesNamesTheFlag) {
  expect_refused(run({"--mode", "inprocess", "--out", out(), "--chasers", "99"}),
                 "--chasers 99: world.chasers = 99 is out of range [1, 15]");
  expect_refused(run({"--mode", "inprocess", "--out", out(), "--loss", "report=1.5"}),
                 "--loss report=1.5: faults.report.loss = 1.5 is out of range [0, 1]");
  expect_refused(run({"--mode", "inprocess", "--out", out(), "--delay", "obs:1-9=2"}),
                 "--delay obs:1-9=2: faults.links: robot 9 is not in this experiment");
  expect_refused(run({"--mode", "inprocess", "--out", out(), "--set", "chaser.alpha=2"}),
                 "--set chaser.alpha=2: unknown key chaser.alpha");
  EXPECT_FALSE(fs::exists(out()));
}

// A config value that is not UTF-8 (a Latin-1 file system's "caf\xe9") is refused naming it: a
// config is TOML, UTF-8 only, so the robots could not have read it. It used to become a folder
// named with its quotes (`"/tmp/caf\xe9"/`) under the current one, and summary.json was lost.
TEST_F(BadInputsTest, AConfigValueThatIsNotUtf8IsRefused) {
  const std::string q = (dir_ / "caf\xe9").string();
  const Outcome o = run({"--mode", "inprocess", "--out", out(), "--set", "run.qtable_dir=\"" + q + "\""});
  expect_refused(o, "--set run.qtable_dir=\"" + q + "\": not valid UTF-8 (a config is TOML text, UTF-8 only)");
  const Outcome quote = run({"--mode", "inprocess", "--out", out(), "--set", "run.qtable_dir=\"" + out()});
  expect_refused(quote, "--set run.qtable_dir=\"" + out() + ": \"" + out() + " is not a TOML value");
  EXPECT_FALSE(fs::exists(out()));
  EXPECT_FALSE(fs::exists(q));
}

// The robot programs and the bench refuse in one line what used to crash or run for hours: a --log
// that cannot be opened (spdlog threw outside any catch: abort) and a NaN length (CLI::Range let it
// through, and the bench then asked for a million rounds a measurement).
TEST_F(BadInputsTest, ALogFileThatCannotBeOpenedOrANanLengthIsOneLine) {
  for (std::vector<std::string> argv : {std::vector<std::string>{"pursuit-chaser", "--id", "1"},
                                        std::vector<std::string>{"pursuit-escapee"},
                                        std::vector<std::string>{"pursuit-world", "--out", out()}}) {
    argv.insert(argv.end(), {"--log", "/proc/pursuit-nope/x.log"});
    const Outcome o = exec(argv);
    EXPECT_EQ(o.exit_code, 1) << argv[0] << ": " << o.output;
    EXPECT_EQ(o.output.rfind("--log /proc/pursuit-nope/x.log: cannot open the log file", 0), 0u) << o.output;
    EXPECT_EQ(std::count(o.output.begin(), o.output.end(), '\n'), 1) << o.output;
  }
  // A robot takes everything but [bus] and [security] from the experiment it joins: another --set
  // was ignored in silence.
  const Outcome ignored = exec({"pursuit-chaser", "--id", "1", "--set", "chaser.learning_rate=0.9"});
  EXPECT_EQ(ignored.exit_code, 1) << ignored.output;
  EXPECT_NE(ignored.output.find("--set chaser.learning_rate=0.9: only [bus] and [security] keys apply before "
                                "joining"),
            std::string::npos)
      << ignored.output;
  const Outcome nan = exec({"pursuit", "bench", "--inprocess", "--seconds", "nan", "--out", out()});
  EXPECT_NE(nan.exit_code, 0);
  EXPECT_NE(nan.output.find("--seconds: nan is not in [0.2 - 600]"), std::string::npos) << nan.output;
  EXPECT_FALSE(fs::exists(out()));
}

// A --view port in use fails the run before its folder is touched, in both modes: in-process it
// failed after rounds.csv existed (which then refused the retry), distributed ran without a page.
TEST_F(BadInputsTest, AViewPortInUseIsRefusedBeforeAnythingIsWritten) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  const std::string port = std::to_string(ntohs(addr.sin_port));
  for (const std::string mode : {"inprocess", "distributed"}) {
    const Outcome o = run({"--mode", mode, "--out", out(), "--rounds", "2", "--eval-rounds", "0", "--view", port});
    expect_refused(o, "--view " + port + ": cannot listen on 127.0.0.1:" + port + " (in use?)");
    EXPECT_FALSE(fs::exists(out())) << mode;
  }
  ::close(fd);
}

// Counts and seeds are decimal: CLI11 alone reads "010" as octal 8 and clamps 2^64 - 1, silently.
TEST_F(BadInputsTest, CountsAreDecimalAndInRange) {
  const std::pair<const char*, const char*> cases[] = {{"010", "no leading zeros"},
                                                       {"0x10", "is not a decimal integer"},
                                                       {"18446744073709551615", "is too large"},
                                                       {"", "is not a decimal integer"}};
  for (const auto& [value, why] : cases) {
    const Outcome o = run({"--mode", "inprocess", "--out", out(), "--seed", value});
    EXPECT_NE(o.exit_code, 0) << o.output;
    EXPECT_NE(o.output.find(std::string("--seed: \"") + value + "\"" ), std::string::npos) << o.output;
    EXPECT_NE(o.output.find(why), std::string::npos) << o.output;
    EXPECT_FALSE(fs::exists(out())) << value;
  }
  const Outcome empty = run({"--mode", "inprocess", "--out", ""});
  EXPECT_NE(empty.output.find("--out: must not be empty"), std::string::npos) << empty.output;
}

TEST_F(BadInputsTest, AnInProcessRunStartedPausedWithoutItsPageIsRefused) {
  // Nothing but the page could send it the run command: it would wait for ever.
  const Outcome o = run({"--mode", "inprocess", "--out", out(), "--set", "run.start_paused=true"});
  expect_refused(o, "run.start_paused = true: an in-process run takes controls only from its web page");
  EXPECT_FALSE(fs::exists(out()));
}

TEST_F(BadInputsTest, FolderAsConfigIsAnError) {
  const Outcome o = run({"--mode", "inprocess", "--out", out(), "--config", dir_.string()});
  expect_refused(o, dir_.string() + ": not a regular file");
}

TEST_F(BadInputsTest, ConfigTooLargeForAnExperimentSampleFailsAtOnce) {
  // In-process this used to spin at 100 % CPU, deaf to SIGTERM.
  std::vector<std::string> args{"--mode", "inprocess", "--out", out(), "--chasers", "15"};
  for (int from = 1; from <= 15; ++from) {
    for (int to = 1; to <= 15; ++to) {
      if (from == to) continue;
      args.push_back("--set");
      args.push_back("faults.links.report:" + std::to_string(from) + "->" + std::to_string(to) + ".loss=0.1");
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const Outcome o = run(args);
  expect_refused(o, "more than the limit of 16384 bytes");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
  EXPECT_FALSE(fs::exists(out()));
}

TEST_F(BadInputsTest, ExistingResultsAreKeptUnlessFresh) {
  fs::create_directories(out());
  std::ofstream(fs::path(out()) / "rounds.csv") << "earlier results\n";
  const Outcome o = run({"--mode", "inprocess", "--out", out(), "--rounds", "2", "--eval-rounds", "0"});
  expect_refused(o, "--out " + out() + ": already holds rounds.csv");
  EXPECT_EQ(read(fs::path(out()) / "rounds.csv"), "earlier results\n");
  // --fresh says to start anew: the run replaces them.
  const Outcome fresh = run({"--mode", "inprocess", "--out", out(), "--rounds", "2", "--eval-rounds", "0", "--fresh",
                             "--set", "world.max_cycles=20"});
  EXPECT_EQ(fresh.exit_code, 0) << fresh.output;
  EXPECT_EQ(read(fs::path(out()) / "rounds.csv").rfind("round,", 0), 0u);
}

// The world started by hand (on its own machine) keeps an earlier run's results the same way: it
// refuses a folder holding rounds.csv before it opens a participant, unless --fresh.
TEST_F(BadInputsTest, AWorldStartedByHandKeepsExistingResultsUnlessFresh) {
  fs::create_directories(out());
  std::ofstream(fs::path(out()) / "rounds.csv") << "earlier results\n";
  const Outcome o = exec({"pursuit-world", "--out", out(), "--domain", std::to_string(pursuit::testing::lease_domain())});
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_NE(o.output.find("--out " + out() + ": already holds rounds.csv of a run; pass --fresh"), std::string::npos)
      << o.output;
  EXPECT_EQ(read(fs::path(out()) / "rounds.csv"), "earlier results\n");
}

// A world started by hand into a folder another run is writing into is refused, --fresh or not:
// it took no hold, and wiped a live run's rounds.csv (the run then said 30 rounds over a header).
// A run folder that cannot be made is refused naming --out, before anything else is done (it was
// std::filesystem's "cannot create directories: ..." after the run's plan).
TEST_F(BadInputsTest, ARunFolderThatCannotBeMadeIsRefusedNamingOut) {
  std::ofstream(dir_ / "a-file") << "not a folder";
  const std::string under_file = (dir_ / "a-file" / "run").string();
  expect_refused(run({"--mode", "inprocess", "--out", under_file}),
                 "--out " + under_file + ": cannot make the folder: " + (dir_ / "a-file").string() + " is not a folder");
  const Outcome world = exec({"pursuit-world", "--out", "/proc/pursuit-run", "--domain",
                              std::to_string(pursuit::testing::lease_domain())});
  EXPECT_EQ(world.exit_code, 1) << world.output;
  EXPECT_NE(world.output.find("--out /proc/pursuit-run: cannot make the folder: "), std::string::npos) << world.output;
}

TEST_F(BadInputsTest, AWorldStartedByHandIntoAFolderInUseIsRefused) {
  fs::create_directories(out());
  std::ofstream(fs::path(out()) / "rounds.csv") << "a live run's results\n";
  const pursuit::tools::FolderHold live(out());  // as pursuit run holds its --out
  const Outcome o = exec({"pursuit-world", "--out", out(), "--fresh", "--domain",
                          std::to_string(pursuit::testing::lease_domain())});
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_NE(o.output.find("--out " + out() + ": another run or sweep is writing into this folder (pid " +
                          std::to_string(::getpid()) + ")"),
            std::string::npos)
      << o.output;
  EXPECT_EQ(read(fs::path(out()) / "rounds.csv"), "a live run's results\n");
}

// A robot started by hand with other [bus] settings than the world's (the escapee alone on
// bus.profile=best_effort) cannot reach the world's reliable readers. It used to wait for the
// world's timeout, then say "bye after 0 rounds" and exit 0; now both name the topic and the
// policy, and the robot exits 1.
TEST_F(BadInputsTest, ARobotWithOtherBusSettingsThanTheWorldSaysSoAndFails) {
  const std::string domain = std::to_string(pursuit::testing::lease_domain());
  const std::string bin = PURSUIT_BIN_DIR;
  const std::vector<std::string> world_set{"--set", "run.rounds=2", "--set", "run.eval_rounds=0",
                                           "--set", "run.ready_timeout_ms=3000"};
  std::vector<std::string> world_argv{bin + "/pursuit-world", "--domain", domain, "--out", out()};
  world_argv.insert(world_argv.end(), world_set.begin(), world_set.end());
  pursuit::bus::testing::Child world(world_argv, (dir_ / "world.log").string());
  std::vector<std::unique_ptr<pursuit::bus::testing::Child>> chasers;
  for (int id = 1; id <= 3; ++id) {
    chasers.push_back(std::make_unique<pursuit::bus::testing::Child>(
        std::vector<std::string>{bin + "/pursuit-chaser", "--id", std::to_string(id), "--domain", domain,
                                 "--qtable-dir", (dir_ / "q").string()},
        (dir_ / ("chaser." + std::to_string(id) + ".log")).string()));
  }
  pursuit::bus::testing::Child escapee({bin + "/pursuit-escapee", "--domain", domain, "--set", "bus.profile=best_effort"},
                                       (dir_ / "escapee.log").string());
  const int escapee_status = escapee.wait_exit(30000);
  const int world_status = world.wait_exit(30000);
  const std::string escapee_log = read(dir_ / "escapee.log");
  const std::string world_log = read(dir_ / "world.log");
  ASSERT_NE(escapee_status, -1) << escapee_log;
  EXPECT_TRUE(WIFEXITED(escapee_status) && WEXITSTATUS(escapee_status) == 1) << escapee_log;
  EXPECT_NE(escapee_log.find("[error] no round played; 1 peer reader of pursuit/action/-1 not matched: its "
                             "reliability QoS is incompatible with ours (bus.profile best_effort); every process "
                             "of an experiment needs the same [bus] settings"),
            std::string::npos)
      << escapee_log;
  ASSERT_NE(world_status, -1) << world_log;
  EXPECT_TRUE(WIFEXITED(world_status) && WEXITSTATUS(world_status) == 1) << world_log;
  EXPECT_NE(world_log.find("1 peer writer of pursuit/action/-1 not matched: its reliability QoS is incompatible "
                           "with ours (bus.profile reliable)"),
            std::string::npos)
      << world_log;
  const std::string never = "robots never became ready within 3000 ms: escapee (-1)";
  const size_t first = world_log.find(never);
  EXPECT_NE(first, std::string::npos) << world_log;
  EXPECT_EQ(world_log.find(never, first + 1), std::string::npos) << "logged once\n" << world_log;
  for (auto& c : chasers) EXPECT_NE(c->wait_exit(30000), -1);
}

// The same --id started twice (here with its own Q-table folder, as on another machine): the world
// keeps the first to say ready and tells the other to leave once the first acts. The other used
// to play the whole run ignored and end saying it had trained; its leaving is not a robot lost.
TEST_F(BadInputsTest, AChaserStartedTwiceIsToldToLeaveAndTheRunGoesOn) {
  const std::string domain = std::to_string(pursuit::testing::lease_domain());
  const std::string bin = PURSUIT_BIN_DIR;
  using pursuit::bus::testing::Child;
  Child world({bin + "/pursuit-world", "--domain", domain, "--out", out(), "--set", "run.rounds=5", "--set",
               "run.eval_rounds=0", "--set", "run.sleep_ms=5", "--set", "world.max_cycles=100"},
              (dir_ / "world.log").string());
  std::vector<std::unique_ptr<Child>> robots;
  const auto chaser = [&](int id, const std::string& q, const std::string& log) {
    robots.push_back(std::make_unique<Child>(
        std::vector<std::string>{bin + "/pursuit-chaser", "--id", std::to_string(id), "--domain", domain,
                                 "--qtable-dir", (dir_ / q).string()},
        (dir_ / log).string()));
  };
  chaser(1, "q", "chaser.1.log");
  chaser(2, "q", "chaser.2.log");
  chaser(3, "q", "chaser.3.log");
  chaser(2, "q-other", "chaser.2.again.log");
  robots.push_back(std::make_unique<Child>(std::vector<std::string>{bin + "/pursuit-escapee", "--domain", domain},
                                           (dir_ / "escapee.log").string()));
  const int world_status = world.wait_exit(60000);
  const std::string world_log = read(dir_ / "world.log");
  ASSERT_NE(world_status, -1) << world_log;
  EXPECT_TRUE(WIFEXITED(world_status) && WEXITSTATUS(world_status) == 0) << world_log;
  const int first = robots[1]->wait_exit(30000);
  const int again = robots[3]->wait_exit(30000);
  const std::string first_log = read(dir_ / "chaser.2.log");
  const std::string again_log = read(dir_ / "chaser.2.again.log");
  ASSERT_NE(first, -1) << first_log;
  ASSERT_NE(again, -1) << again_log;
  // Whichever said ready second leaves; the other plays every round.
  const int left = (WIFEXITED(first) && WEXITSTATUS(first) == 1) + (WIFEXITED(again) && WEXITSTATUS(again) == 1);
  const int played = (WIFEXITED(first) && WEXITSTATUS(first) == 0) + (WIFEXITED(again) && WEXITSTATUS(again) == 0);
  EXPECT_EQ(left, 1) << first_log << again_log;
  EXPECT_EQ(played, 1) << first_log << again_log;
  const std::string told = "[error] chaser 2: the world has another process as chaser 2 (the first to say ready) and told "
                           "this one to leave: give each robot process its own --id";
  EXPECT_NE((first_log + again_log).find(told), std::string::npos) << first_log << again_log;
  EXPECT_NE(world_log.find("chaser 2: a second process said ready as it while the first acts: told it to leave"),
            std::string::npos)
      << world_log;
  EXPECT_EQ(world_log.find("lost at"), std::string::npos) << "its leaving is not chaser 2 lost\n" << world_log;
  const std::string summary = read(fs::path(out()) / "summary.json");
  EXPECT_NE(summary.find("\"duplicates_sent_away\": 1"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"rounds\": 5"), std::string::npos) << summary;
  for (const std::size_t i : {0u, 2u, 4u}) EXPECT_NE(robots[i]->wait_exit(30000), -1) << "robot " << i;  // 1, 3: above
}

TEST_F(BadInputsTest, BadTableOfOneChaserFailsADistributedStartAtOnceNamingIt) {
  fs::create_directories(dir_ / "q");
  std::ofstream(dir_ / "q" / "chaser-2.qtable") << "not a table";
  const auto t0 = std::chrono::steady_clock::now();
  const Outcome o = run({"--mode", "distributed", "--out", out(), "--rounds", "2"});
  EXPECT_NE(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("chaser 2: " + (dir_ / "q" / "chaser-2.qtable").string() + ": truncated Q-table header"),
            std::string::npos)
      << o.output;
  EXPECT_EQ(std::count(o.output.begin(), o.output.end(), '\n'), 1) << o.output;
  EXPECT_EQ(o.output.find("chaser 1"), std::string::npos) << o.output;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));  // not the 30 s ready timeout
  EXPECT_FALSE(fs::exists(dir_ / "q" / "chaser-1.qtable"));  // no chaser ran
  EXPECT_FALSE(fs::exists(out()));
}

// --fresh backs the team's tables up all or none, before any robot starts: one table that cannot be
// moved (immutable here) used to leave the others' robots on new tables beside its old one.
TEST_F(BadInputsTest, FreshWithATableThatCannotBeMovedReplacesNoTable) {
  fs::create_directories(dir_ / "q");
  for (int id = 1; id <= 3; ++id) {
    std::ofstream(dir_ / "q" / ("chaser-" + std::to_string(id) + ".qtable")) << "table " << id;
  }
  const fs::path stuck = dir_ / "q" / "chaser-2.qtable";
  if (!pursuit::testing::set_immutable(stuck, true)) GTEST_SKIP() << "cannot make " << stuck << " immutable here";
  const Outcome o = run({"--mode", "distributed", "--out", out(), "--rounds", "2", "--eval-rounds", "0", "--fresh"});
  pursuit::testing::set_immutable(stuck, false);
  EXPECT_NE(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("chaser 2: " + stuck.string() + ": cannot back up Q-table: Operation not permitted; no "
                          "table was replaced"),
            std::string::npos)
      << o.output;
  EXPECT_EQ(std::count(o.output.begin(), o.output.end(), '\n'), 1) << o.output;
  for (int id = 1; id <= 3; ++id) {
    const fs::path table = dir_ / "q" / ("chaser-" + std::to_string(id) + ".qtable");
    EXPECT_EQ(read(table), "table " + std::to_string(id)) << table;
    EXPECT_FALSE(fs::exists(table.string() + ".bak-1")) << table;
  }
  EXPECT_FALSE(fs::exists(fs::path(out()) / "rounds.csv"));
}

// A folder with room for one table but not the team's three is refused at the start in one line: it
// used to pass, train the whole run, and lose two chasers' tables at the final save.
TEST_F(BadInputsTest, AQTableFolderWithoutRoomForTheTeamIsRefusedAtTheStart) {
  const fs::path q = dir_ / "q";
  if (const std::string why = small_disk(q, "600k"); !why.empty()) GTEST_SKIP() << why;
  const Outcome o = run({"--mode", "distributed", "--out", out(), "--rounds", "2", "--eval-rounds", "0"});
  const bool left_empty = fs::is_empty(q);
  ::umount(q.c_str());
  expect_refused(o, q.string() + ": cannot write a Q-table into the folder");
  EXPECT_NE(o.output.find("the 3 chasers' tables take 3 x"), std::string::npos) << o.output;
  EXPECT_TRUE(left_empty);
  EXPECT_FALSE(fs::exists(out()));
}

// A run that fills its disk stops at the round that did not fit and keeps what it had: rounds.csv
// ends with its last whole row (it used to end in half a row, 15 of 23 fields), and summary.json,
// whose room was set aside at the start, says how far it got and why it stopped (it used to be
// lost). A disk without even that room refuses the run at the start.
TEST_F(BadInputsTest, ARunThatFillsItsDiskKeepsWholeRowsAndItsSummary) {
  if (const std::string why = small_disk(out(), "600k"); !why.empty()) GTEST_SKIP() << why;
  const Outcome o = run({"--mode", "inprocess", "--out", out(), "--rounds", "5000", "--eval-rounds", "0",
                         "--record", "none"});
  const std::string csv = read(fs::path(out()) / "rounds.csv");
  const std::string summary = read(fs::path(out()) / "summary.json");
  const std::string curve = read(fs::path(out()) / "capture_curve.csv");
  const bool no_temp = !fs::exists(fs::path(out()) / "summary.json.tmp") &&
                       !fs::exists(fs::path(out()) / "capture_curve.csv.tmp");
  ::umount(out().c_str());
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_NE(o.output.find(out() + "/rounds.csv: cannot write: No space left on device"), std::string::npos) << o.output;
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  const auto fields = std::count(line.begin(), line.end(), ',');
  int rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), fields) << "row " << rows << ": " << line;
  }
  EXPECT_GT(rows, 100);
  EXPECT_LT(rows, 5000);
  EXPECT_EQ(csv.back(), '\n');
  EXPECT_NE(summary.find("\"error\": \"round sink: " + out() + "/rounds.csv: cannot write: No space left on device (it keeps the first " +
                         std::to_string(rows) + " of the " + std::to_string(rows + 1) + " rounds played)\""),
            std::string::npos)
      << summary;
  // The summary counts every round the world played (the chasers learnt from the last one too) and
  // says how many of them rounds.csv keeps.
  EXPECT_NE(summary.find("\"rounds\": " + std::to_string(rows + 1) + ","), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"rounds_csv_rows\": " + std::to_string(rows) + ","), std::string::npos) << summary;
  EXPECT_EQ(std::count(curve.begin(), curve.end(), '\n'), rows + 1) << "the curve has a row per whole round";
  EXPECT_TRUE(no_temp);
}

TEST_F(BadInputsTest, ARunFolderWithoutRoomForTheSummaryIsRefusedAtTheStart) {
  if (const std::string why = small_disk(out(), "64k"); !why.empty()) GTEST_SKIP() << why;
  const Outcome o = run({"--mode", "inprocess", "--out", out(), "--rounds", "50", "--eval-rounds", "0",
                         "--record", "none"});
  const bool no_results = !fs::exists(fs::path(out()) / "rounds.csv") && !fs::exists(fs::path(out()) / "summary.json.tmp");
  ::umount(out().c_str());
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_NE(o.output.find(out() + "/summary.json.tmp: cannot set aside 262144 bytes: No space left on device"),
            std::string::npos)
      << o.output;
  EXPECT_EQ(std::count(o.output.begin(), o.output.end(), '\n'), 1) << o.output;
  EXPECT_TRUE(no_results);
}

}  // namespace
