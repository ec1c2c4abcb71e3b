// DDS-Security (issue 11): a run secured by `pursuit security init` completes and equals the
// in-process run, while on its domain an uncertified participant neither reads nor writes it and a
// certified chaser 2 cannot write chaser 1's topics; a broken folder stops a run before it starts.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "tests/dds/process.hpp"
#include "tests/support/domains.hpp"
#include "tests/support/files.hpp"
#include "tests/support/polling.hpp"
#include "tools/launcher.hpp"

namespace {
namespace fs = std::filesystem;
using pursuit::bus::testing::Child;

std::string read(const fs::path& p) { return pursuit::testing::read_file(p); }
std::string bin(const std::string& name) { return std::string(PURSUIT_BIN_DIR) + "/" + name; }

struct Outcome {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// Runs argv to its end, bounded by `timeout_ms` (then killed, and the test fails).
Outcome run_bounded(const std::vector<std::string>& argv, const fs::path& log, int timeout_ms) {
  int status = -1;
  {
    Child child(argv, log.string());
    status = child.wait_exit(timeout_ms);
    if (status == -1) ADD_FAILURE() << argv[0] << " " << argv[1] << " did not end within " << timeout_ms << " ms";
  }
  Outcome o;
  o.exit_code = status == -1 ? -1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  o.output = read(log);
  return o;
}

// An intruding pursuit-dds-probe: started, ready, and asked for its findings by SIGTERM.
class Intruder {
 public:
  Intruder(int domain, const std::vector<std::string>& extra) {
    argv_ = {bin("pursuit-dds-probe"), "--mode", "intrude", "--domain", std::to_string(domain), "--seconds", "120"};
    argv_.insert(argv_.end(), extra.begin(), extra.end());
    child_ = std::make_unique<Child>(argv_);
  }
  /// True once the probe has set up its endpoints.
  bool ready() { return !line_starting("ready", 20000).empty(); }
  /// ready(), starting the probe once more if its first start did not get there. Seen once in CI
  /// (debug build, loaded machine): a secured probe printed nothing for 20 s, where it is ready
  /// in 0.2 s; a hung start of Fast DDS 2.9.1's secured participant tells nothing about whether
  /// access control lets it through, which is what the tests ask. The hung start is reported.
  bool ready_or_restart() {
    if (ready()) return true;
    std::fprintf(stderr, "the intruder did not get ready within 20 s (%s): starting it once more\n",
                 describe().c_str());
    return restart();
  }
  /// Stops the probe and starts a new one; true once that one is ready.
  bool restart() {
    child_.reset();  // SIGTERM, then SIGKILL
    seen_.clear();
    child_ = std::make_unique<Child>(argv_);
    return ready();
  }
  /// True once the probe printed a line starting with `prefix` (within `timeout_ms`).
  bool said(const std::string& prefix, int timeout_ms) { return !line_starting(prefix, timeout_ms).empty(); }
  /// Every line it printed so far.
  const std::string& output() const { return seen_; }
  /// Whether the probe still runs, and what it printed (for a failure's message).
  std::string describe() {
    const int status = child_->wait_exit(1);
    const std::string state = status == -1 ? "still running" : "exited with wait status " + std::to_string(status);
    return state + "; its stdout: [" + seen_ + "]";
  }
  /// Stops it and returns what it saw: {"received", "matched", "written", "refused"}.
  nlohmann::json findings() {
    kill(child_->pid(), SIGTERM);
    const std::string line = line_starting("{", 10000);
    child_->wait_exit(5000);
    return nlohmann::json::parse(line.empty() ? "null" : line);
  }

 private:
  // The next line of its stdout that starts with `prefix`, within `timeout_ms`; Fast DDS logs its
  // refusals to stdout too, and those lines are skipped.
  std::string line_starting(const std::string& prefix, int timeout_ms) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
      const std::string line = child_->read_line(static_cast<int>(std::max<long>(1, left.count())));
      if (!line.empty()) seen_ += line + "\n";
      if (line.rfind(prefix, 0) == 0) return line;
    }
    return "";
  }

  std::vector<std::string> argv_;
  std::unique_ptr<Child> child_;
  std::string seen_;  // every line read so far
};

bool refused(const nlohmann::json& findings, const std::string& what) {
  for (const auto& r : findings["refused"]) {
    if (r.get<std::string>() == what) return true;
  }
  return false;
}

class SecurityTest : public ::testing::Test {
 protected:
  // One folder for every test: making keys takes a few seconds.
  static void SetUpTestSuite() {
    std::random_device rd;
    root_ = fs::temp_directory_path() / ("pursuit-security-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    fs::create_directories(root_);
    init_ = run_bounded({bin("pursuit"), "security", "init", (root_ / "sec").string(), "--robots", "2", "--days", "2"},
                        root_ / "init.out", 60000);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  void SetUp() override {
    ASSERT_EQ(init_.exit_code, 0) << init_.output;
    dir_ = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_);
  }

  // `pursuit run` of a short experiment in `mode` into dir_/<name>; `extra` adds flags.
  std::vector<std::string> run_argv(const std::string& name, const std::string& mode, int domain,
                                    const std::vector<std::string>& extra) const {
    std::vector<std::string> argv{bin("pursuit"), "run", "--mode", mode, "--out", (dir_ / name).string(),
                                  "--qtable-dir", (dir_ / name / "q").string(), "--domain", std::to_string(domain),
                                  "--no-progress", "--no-plot", "--chasers", "2", "--rounds", "3", "--seed", "21",
                                  "--eval-rounds", "0", "--record", "none", "--set", "world.max_cycles=60"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return argv;
  }
  Outcome pursuit_run(const std::string& name, const std::string& mode, int domain,
                      const std::vector<std::string>& extra = {}) {
    return run_bounded(run_argv(name, mode, domain, extra), dir_ / (name + ".out"), 120000);
  }

  // A secured run that starts paused (run.start_paused), every robot ready, and is let go by
  // `pursuit ctl run` once `watcher` (a probe the world does not wait for) has matched its round
  // results: a condition, where a pause between cycles only made it likely. Fast DDS 2.9.1's
  // secured hand-shake between two participants sometimes stalls for good (docs/dds.md); the
  // watcher and ctl are each a new participant, so a watcher unmatched after 15 s is started again
  // and a ctl that did not get its command done is run again, each at most twice, and counted.
  struct Retries {
    int watcher = 0;
    int ctl = 0;
  };
  Outcome secured_run_started_by_ctl(const std::string& name, int domain, Intruder& watcher, Retries* retries) {
    const fs::path log = dir_ / (name + ".out");
    std::vector<std::string> argv =
        run_argv(name, "distributed", domain,
                 {"--security", sec().string(), "--set", "run.ready_timeout_ms=15000", "--set", "run.start_paused=true",
                  // A lease of 3 s, not 0.8: twice in 37 runs on a loaded machine (release build)
                  // a secured chaser went unheard for 0.8 s, was taken for dead and its round was
                  // played again, so the run was rightly not reproducible; this test is about
                  // access control, not about deaths (docs/dds.md).
                  "--set", "bus.liveliness_ms=3000"});
    Outcome o;
    int status = -1;
    {
      Child run(argv, log.string());
      auto over = [&] { return status != -1 || (status = run.wait_exit(1)) != -1; };
      const bool held = pursuit::testing::wait_until(
          [&] { return over() || read(dir_ / name / "world.log").find("paused before the first round") != std::string::npos; },
          std::chrono::seconds(60));
      if (held && !over()) {
        bool watched = watcher.said("matched read round", 15000);
        for (int restart = 0; !watched && restart < 2 && !over(); ++restart) {
          std::fprintf(stderr, "chaser 2's probe has not matched the round results in 15 s: starting it again\n");
          retries->watcher++;
          watched = watcher.restart() && watcher.said("matched read round", 15000);
        }
        EXPECT_TRUE(watched) << "chaser 2's probe never matched the round results: " << watcher.describe();
        for (int attempt = 0; attempt < 3 && !over(); ++attempt) {
          const Outcome ctl = run_bounded({bin("pursuit"), "ctl", "run", "--domain", std::to_string(domain), "--security",
                                           sec().string(), "--timeout-ms", "20000"},
                                          dir_ / (name + ".ctl" + std::to_string(attempt) + ".out"), 40000);
          if (ctl.exit_code == 0) break;
          std::fprintf(stderr, "ctl run did not get through (%s): trying again\n", ctl.output.c_str());
          retries->ctl++;
        }
      }
      if (!pursuit::testing::wait_until(over, std::chrono::seconds(120))) ADD_FAILURE() << "the secured run did not end";
    }
    o.exit_code = status == -1 ? -1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    o.output = read(log);
    return o;
  }

  fs::path sec() const { return root_ / "sec"; }

  static fs::path root_;
  static Outcome init_;
  fs::path dir_;
};

fs::path SecurityTest::root_;
Outcome SecurityTest::init_;

TEST_F(SecurityTest, InitMakesTheFolderOfEveryIdentity) {
  for (const char* f : {"ca.pem", "governance.p7s", "ca/ca.key"}) EXPECT_TRUE(fs::exists(sec() / f)) << f;
  for (const char* id : {"world", "escapee", "chaser1", "chaser2", "tool"}) {
    EXPECT_TRUE(fs::exists(sec() / "permissions" / (std::string(id) + ".p7s"))) << id;
    EXPECT_TRUE(fs::exists(sec() / "identities" / (std::string(id) + ".pem"))) << id;
    EXPECT_TRUE(fs::exists(sec() / "identities" / (std::string(id) + ".key"))) << id;
  }
  EXPECT_FALSE(fs::exists(sec() / "identities" / "chaser3.pem")) << "--robots 2";
  // A second init over it is refused: it would replace the keys other machines hold.
  const Outcome again = run_bounded({bin("pursuit"), "security", "init", sec().string()}, dir_ / "again.out", 20000);
  EXPECT_NE(again.exit_code, 0);
  EXPECT_NE(again.output.find("already holds a security folder"), std::string::npos) << again.output;
}

TEST_F(SecurityTest, CertifiedChaserTwoCannotWriteChaserOnesTopics) {
  const int domain = pursuit::testing::lease_domain();
  Intruder chaser2(domain, {"--security", sec().string(), "--identity", "chaser2", "--seconds", "0", "--write",
                            "report:1", "--write", "action:1", "--write", "report:2", "--write", "action:2", "--read",
                            "obs:1", "--read", "obs:2", "--read", "report:1"});
  ASSERT_TRUE(chaser2.ready_or_restart()) << chaser2.describe();
  const nlohmann::json f = chaser2.findings();
  ASSERT_TRUE(f.is_object());
  EXPECT_TRUE(refused(f, "write report:1")) << f;
  EXPECT_TRUE(refused(f, "write action:1")) << f;
  EXPECT_TRUE(refused(f, "read obs:1")) << f << ": chaser 1's observations are not chaser 2's to read";
  EXPECT_EQ(f["refused"].size(), 3u) << f << ": its own topics and its teammate's reports are allowed";
}

TEST_F(SecurityTest, SecuredRunEqualsInProcessWhileIntrudersGetNothingThrough) {
  const int domain = pursuit::testing::lease_domain();
  const auto shm_before = pursuit::tools::domain_port_files(domain);
  const auto shm_all_before = pursuit::tools::fastdds_shm_files();
  ASSERT_EQ(pursuit_run("inprocess", "inprocess", domain).exit_code, 0);

  // On the run's domain before it starts: chaser 2's identity trying to speak for chaser 1, and a
  // participant with no certificate that reads and forges every kind of sample. Chaser 2's probe
  // is set up first: once in CI (debug build) it hung making its refused writers while the
  // stranger was there, and again when restarted; alone it has not (the test above, and 30 of 30
  // starts of the release build with the same flags).
  Intruder chaser2(domain, {"--security", sec().string(), "--identity", "chaser2", "--write", "report:1", "--write",
                            "action:1", "--read", "round"});
  ASSERT_TRUE(chaser2.ready_or_restart()) << chaser2.describe();
  Intruder stranger(domain, {"--read", "experiment", "--read", "status", "--read", "obs:1", "--read", "report:1",
                             "--read", "action:1", "--read", "state", "--read", "round", "--read", "control",
                             "--write", "experiment", "--write", "obs:1", "--write", "report:1", "--write",
                             "action:1", "--write", "round", "--write", "control", "--write", "status"});
  ASSERT_TRUE(stranger.ready()) << stranger.describe();

  // Known Fast DDS 2.9.1 flake, measured here: about 1 secured start in 6 never matches the world's
  // observation writers with the robots' readers (the hand-shake waits for ever). A start that
  // timed out on exactly that is tried again, at most twice, and counted; anything else fails.
  std::string secured_name = "secured";
  Outcome secured;
  int handshake_retries = 0;
  Retries retries;
  for (int attempt = 0;; ++attempt) {
    secured_name = attempt == 0 ? "secured" : "secured-retry" + std::to_string(attempt);
    // Chaser 2's probe, which the world does not wait for, must have matched the run's round
    // results before the first round: once in CI it had not when the run was over.
    secured = secured_run_started_by_ctl(secured_name, domain, chaser2, &retries);
    const bool stuck_handshake = secured.exit_code != 0 &&
                                 secured.output.find("robots never became ready") != std::string::npos;
    if (!stuck_handshake || attempt == 2) break;
    handshake_retries++;
  }
  RecordProperty("secured_handshake_retries", handshake_retries);
  RecordProperty("secured_watcher_restarts", retries.watcher);
  RecordProperty("secured_ctl_retries", retries.ctl);
  const nlohmann::json s = stranger.findings();
  const nlohmann::json c = chaser2.findings();
  // The probes outlived the run and kept announcing themselves to its participants' shared-memory
  // ports, which re-creates those files; what the probes made is theirs to clear, as the launcher
  // does for its children.
  pursuit::tools::remove_still_unused(pursuit::tools::unused_shm_files(shm_all_before, domain, {}));
  ASSERT_EQ(secured.exit_code, 0) << secured.output;

  const std::string a = read(dir_ / "inprocess" / "rounds.csv");
  EXPECT_GT(std::count(a.begin(), a.end(), '\n'), 3) << "the run must have rounds";
  EXPECT_EQ(a, read(dir_ / secured_name / "rounds.csv")) << "a secured run gives the same rounds (see " << dir_ << ")";
  const nlohmann::json summary = nlohmann::json::parse(read(dir_ / secured_name / "summary.json"));
  EXPECT_TRUE(summary["deterministic"].get<bool>()) << summary.dump();

  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s["received"], 0) << s << ": the uncertified participant read the secured run";
  EXPECT_EQ(s["matched"], 0) << s << ": a secured reader matched the uncertified writer";
  EXPECT_EQ(stranger.output().find("matched read"), std::string::npos)
      << stranger.output() << ": a secured writer matched the uncertified reader";
  EXPECT_GT(s["written"].get<int>(), 10) << s;
  ASSERT_TRUE(c.is_object());
  EXPECT_TRUE(refused(c, "write report:1")) << c;
  EXPECT_TRUE(refused(c, "write action:1")) << c;
  EXPECT_GE(c["received"].get<int>(), 1) << c << ": a certified chaser 2 reads the round results";
  for (const std::string& f : pursuit::tools::domain_port_files(domain)) {
    EXPECT_TRUE(shm_before.count(f)) << "left in /dev/shm: " << f;
  }
}

TEST_F(SecurityTest, BrokenFolderIsNamedBeforeAnythingStarts) {
  const fs::path broken = dir_ / "broken";
  fs::copy(sec(), broken, fs::copy_options::recursive);
  fs::remove(broken / "identities" / "chaser2.key");
  const int domain = pursuit::testing::lease_domain();
  Outcome o = pursuit_run("missing", "distributed", domain, {"--security", broken.string()});
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.output.find((broken / "identities" / "chaser2.key").string() + ": missing"), std::string::npos)
      << o.output;
  EXPECT_EQ(std::count(o.output.begin(), o.output.end(), '\n'), 1) << o.output;
  EXPECT_FALSE(fs::exists(dir_ / "missing")) << "nothing may start";

  std::ofstream(broken / "governance.p7s", std::ios::trunc) << "garbled\n";
  o = pursuit_run("garbled", "distributed", domain, {"--security", broken.string()});
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.output.find((broken / "governance.p7s").string() + ": not the S/MIME signed governance"),
            std::string::npos)
      << o.output;
  EXPECT_EQ(std::count(o.output.begin(), o.output.end(), '\n'), 1) << o.output;
  EXPECT_FALSE(fs::exists(dir_ / "garbled"));

  // A robot started by hand says the same, before it joins.
  const Outcome robot = run_bounded({bin("pursuit-chaser"), "--id", "1", "--domain", std::to_string(domain),
                                     "--security", (dir_ / "nowhere").string(), "--join-timeout-ms", "1000"},
                                    dir_ / "robot.out", 20000);
  EXPECT_NE(robot.exit_code, 0);
  EXPECT_NE(robot.output.find((dir_ / "nowhere").string() + " is not a folder"), std::string::npos) << robot.output;
}

}  // namespace
