// The Slurm backend on a real Slurm: a single-node cluster from Debian's packages (munge,
// slurmctld, slurmd; tests/support/slurm_cluster.hpp) in a temporary folder. A sweep submitted with
// --backend slurm and collected by its dependent job gives the local backend's aggregate.csv, and
// `pursuit slurm-run` (5 tasks, discovery through a Fast DDS server) the in-process rounds.csv.
// Needs root and the packages (tools/setup installs them); skipped, saying which, otherwise.

#include <unistd.h>
#include <signal.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support/domains.hpp"
#include "tests/support/files.hpp"
#include "tests/support/polling.hpp"
#include "tests/support/processes.hpp"
#include "tools/launcher.hpp"
#include "tests/support/slurm_cluster.hpp"

namespace {
namespace fs = std::filesystem;
using pursuit::testing::read_file;

int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

class SlurmTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = pursuit::testing::SlurmCluster::unavailable();
    if (!why.empty()) GTEST_SKIP() << why;
    dir_ = fs::temp_directory_path() / ("pursuit-slurm-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const std::string err = cluster_.start(dir_ / "cluster", 8);
    ASSERT_EQ(err, "");
    started_ = true;
    // pursuit's own sbatch calls, and the jobs' srun, find this cluster through SLURM_CONF.
    setenv("SLURM_CONF", cluster_.conf().c_str(), 1);
    ASSERT_TRUE(cluster_.wait_idle(std::chrono::seconds(45))) << cluster_.logs();
  }
  void TearDown() override {
    if (!started_) return;
    cluster_.stop();
    unsetenv("SLURM_CONF");
    // Nothing of the cluster is left running: no job step, no daemon with our config.
    // (The pattern's bracket keeps pgrep's own shell, whose command line holds it, from matching.)
    const std::string pattern = "[" + dir_.string().substr(0, 1) + "]" + dir_.string().substr(1);
    EXPECT_NE(sh("pgrep -f '" + pattern + "' >/dev/null"), 0) << "processes of " << dir_ << " still run";
    for (int d : {domain_, domain2_}) {
      for (const std::string& f : pursuit::tools::domain_port_files(d)) fs::remove("/dev/shm/" + f);
    }
    if (!HasFailure()) fs::remove_all(dir_);
  }

  std::string bin(const std::string& name) const { return std::string(PURSUIT_BIN_DIR) + "/" + name; }

  // The job ids a `pursuit ... --backend slurm` printed ("job 12", "array job 12", "by job 13").
  static std::vector<std::string> job_ids(const std::string& text) {
    std::vector<std::string> ids;
    const std::regex re("job ([0-9]+)");
    for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it) {
      if (std::find(ids.begin(), ids.end(), (*it)[1].str()) == ids.end()) ids.push_back((*it)[1]);
    }
    return ids;
  }

  // Lines of `out`/rounds.csv, the header included.
  static long rows(const fs::path& out) {
    const std::string csv = read_file(out / "rounds.csv");
    return static_cast<long>(std::count(csv.begin(), csv.end(), '\n'));
  }

  // The world task of the run in `out`, found by its --out (this test's folder only); -1 if none.
  static pid_t world_process(const fs::path& out) {
    return pursuit::testing::find_process({"pursuit-world", "--out " + fs::absolute(out).string() + " "});
  }

  // Every chaser's Q-table of the run in `out` is on disk.
  static void expect_tables_saved(const fs::path& out) {
    for (const char* table : {"chaser-1.qtable", "chaser-2.qtable", "chaser-3.qtable"}) {
      EXPECT_TRUE(fs::exists(out / "q" / table)) << table;
    }
  }

  // The run in `out` was stopped in order: the world flushed a summary marked stopped, every robot
  // said bye, every chaser saved.
  static void expect_stopped_in_order(const fs::path& out) {
    const std::string world_log = read_file(out / "world.log");
    const std::string summary = read_file(out / "summary.json");
    EXPECT_NE(summary.find("\"stopped\": true"), std::string::npos) << summary << world_log;
    EXPECT_EQ(world_log.find("not every robot said bye"), std::string::npos) << world_log;
    expect_tables_saved(out);
  }

  // Submits `pursuit slurm-run` of a run that would go on for a long time (1,000,000 rounds) into
  // `out` on `domain`, and waits (bounded) until 3 rounds are on disk: the robots are in the
  // experiment. Returns its job id, or "" after a failure it has reported.
  std::string start_long_run(const fs::path& out, int domain, const std::string& more = "") {
    int rc = 0;
    const std::string submitted =
        cluster_.run(bin("pursuit") + " slurm-run --rounds 1000000 --seed 9 --eval-rounds 0 --set world.max_cycles=80 "
                                      "--fresh --no-plot --out " +
                         out.string() + " --qtable-dir " + (out / "q").string() + " --domain " + std::to_string(domain) +
                         more,
                     &rc);
    const std::vector<std::string> jobs = job_ids(submitted);
    if (rc != 0 || jobs.size() != 1) {
      ADD_FAILURE() << submitted;
      return "";
    }
    if (!pursuit::testing::wait_until([&] { return rows(out) >= 4; }, std::chrono::seconds(60))) {
      ADD_FAILURE() << "no 3 rounds within 60 s\n" << cluster_.logs();
      return "";
    }
    return jobs[0];
  }

  std::string freeze_chaser_and_kill_world(const fs::path& out);

  pursuit::testing::SlurmCluster cluster_;
  fs::path dir_;
  bool started_ = false;
  int domain_ = pursuit::testing::lease_domain();
  int domain2_ = pursuit::testing::lease_domain();
};

TEST_F(SlurmTest, SweepAsArrayJobCollectsTheLocalBackendsAggregate) {
  const fs::path sweep = dir_ / "small.toml";
  std::ofstream(sweep) << R"([sweep]
name = "slurmtest"
seeds = [1, 2]
rounds = 50
eval_rounds = 2
set = ["run.checkpoints=\"25,50\"", "world.max_cycles=40"]
[[condition]]
name = "advanced"
set = ["chaser.advanced=true"]
[[condition]]
name = "simple"
set = ["chaser.advanced=false"]
)";
  const fs::path on_slurm = dir_ / "on-slurm", local = dir_ / "local";
  int rc = 0;
  const std::string submitted =
      cluster_.run(bin("pursuit") + " sweep " + sweep.string() + " --backend slurm --throttle 3 --time 5 --out " +
                       on_slurm.string(),
                   &rc);
  ASSERT_EQ(rc, 0) << submitted;
  const std::vector<std::string> jobs = job_ids(submitted);
  ASSERT_EQ(jobs.size(), 2u) << submitted;  // the array and its collector
  EXPECT_NE(read_file(on_slurm / "slurm" / "sweep.sbatch").find("#SBATCH --array=1-4%3"), std::string::npos);
  // Seconds in a release build; the bound is for a sanitizer build on a busy machine.
  ASSERT_TRUE(cluster_.wait_jobs_done(jobs, std::chrono::seconds(150))) << cluster_.run("squeue") << cluster_.logs();

  ASSERT_EQ(sh(bin("pursuit") + " sweep " + sweep.string() + " --jobs 2 --out " + local.string() +
               " > /dev/null 2>&1"),
            0);
  const std::string expected = read_file(local / "aggregate.csv");
  ASSERT_GE(std::count(expected.begin(), expected.end(), '\n'), 5) << expected;  // header + 2 x 2 checkpoints
  // The dependent job wrote it, from the runs the array tasks made.
  EXPECT_EQ(read_file(on_slurm / "aggregate.csv"), expected) << read_file(on_slurm / "slurm" / ("collect-" + jobs[1] + ".out"));
  EXPECT_TRUE(fs::exists(on_slurm / "curves.csv"));
  for (int i = 1; i <= 4; ++i) EXPECT_EQ(read_file(on_slurm / "exit" / std::to_string(i)), "0\n") << i;

  // A run lost (its results removed): --collect names it, --resume resubmits only it.
  fs::remove(on_slurm / "simple" / "seed-2" / "summary.json");
  fs::remove(on_slurm / "exit" / "4");
  EXPECT_EQ(sh(bin("pursuit") + " sweep --collect " + on_slurm.string() + " > " + (dir_ / "collect.txt").string() +
               " 2>&1"),
            1);
  EXPECT_NE(read_file(dir_ / "collect.txt").find("task 4 (simple seed 2) has not finished"), std::string::npos)
      << read_file(dir_ / "collect.txt");
  const std::string resubmitted = cluster_.run(bin("pursuit") + " sweep " + sweep.string() +
                                                   " --backend slurm --resume --out " + on_slurm.string(),
                                               &rc);
  ASSERT_EQ(rc, 0) << resubmitted;
  EXPECT_NE(read_file(on_slurm / "slurm" / "sweep.sbatch").find("#SBATCH --array=4\n"), std::string::npos);
  ASSERT_TRUE(cluster_.wait_jobs_done(job_ids(resubmitted), std::chrono::seconds(120))) << cluster_.logs();
  EXPECT_EQ(read_file(on_slurm / "aggregate.csv"), expected);
}

TEST_F(SlurmTest, DistributedSweepTasksSharingANodeLeaseTheirOwnDomains) {
  // Two distributed runs at once on the one node: each leases its own DDS domain, so neither
  // disturbs the other, and their results are the in-process ones.
  auto write_sweep = [&](const std::string& mode) {
    const fs::path p = dir_ / (mode + ".toml");
    std::ofstream(p) << "[sweep]\nname = \"" << mode << "\"\nmode = \"" << mode << "\"\nseeds = [3, 4]\nrounds = 8\n"
                     << "eval_rounds = 2\nset = [\"run.checkpoints=\\\"4,8\\\"\", \"world.max_cycles=40\"]\n";
    return p;
  };
  const fs::path distributed = write_sweep("distributed"), inprocess = write_sweep("inprocess");
  const fs::path on_slurm = dir_ / "on-slurm", local = dir_ / "local";
  int rc = 0;
  const std::string submitted = cluster_.run(
      bin("pursuit") + " sweep " + distributed.string() + " --backend slurm --cpus-per-task 4 --out " + on_slurm.string(),
      &rc);
  ASSERT_EQ(rc, 0) << submitted;
  const std::vector<std::string> jobs = job_ids(submitted);
  ASSERT_EQ(jobs.size(), 2u) << submitted;
  ASSERT_TRUE(cluster_.wait_jobs_done(jobs, std::chrono::seconds(150))) << cluster_.logs();
  ASSERT_EQ(sh(bin("pursuit") + " sweep " + inprocess.string() + " --out " + local.string() + " > /dev/null 2>&1"), 0);
  EXPECT_EQ(read_file(on_slurm / "aggregate.csv"), read_file(local / "aggregate.csv"))
      << read_file(on_slurm / "logs" / "default-seed-3.log");
  // Both tasks ran on the node at the same time (8 CPUs, 4 each), each on its own domain.
  std::set<std::string> domains;
  const std::regex re("on domain ([0-9]+)");
  for (const char* seed : {"seed-3", "seed-4"}) {
    const std::string log = read_file(on_slurm / "default" / seed / "world.log");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(log, m, re)) << log;
    domains.insert(m[1]);
  }
  EXPECT_EQ(domains.size(), 2u);
}

TEST_F(SlurmTest, SlurmRunWithFiveTasksEqualsInProcess) {
  const std::string common = " --rounds 6 --seed 9 --eval-rounds 0 --set world.max_cycles=80 --fresh --no-progress "
                             "--no-plot";
  const fs::path inproc = dir_ / "inprocess", job = dir_ / "job";
  ASSERT_EQ(sh(bin("pursuit") + " run --mode inprocess" + common + " --out " + inproc.string() + " --qtable-dir " +
               (inproc / "q").string() + " > /dev/null 2>&1"),
            0);
  const std::string expected = read_file(inproc / "rounds.csv");
  ASSERT_GE(std::count(expected.begin(), expected.end(), '\n'), 7);

  int rc = 0;
  const std::string submitted =
      cluster_.run(bin("pursuit") + " slurm-run" + common + " --out " + job.string() + " --qtable-dir " +
                       (job / "q").string() + " --domain " + std::to_string(domain_) + " --time 5",
                   &rc);
  ASSERT_EQ(rc, 0) << submitted;
  const std::vector<std::string> jobs = job_ids(submitted);
  ASSERT_EQ(jobs.size(), 1u) << submitted;
  EXPECT_NE(read_file(job / "slurm-run.sbatch").find("#SBATCH --ntasks=5"), std::string::npos);
  ASSERT_TRUE(cluster_.wait_jobs_done(jobs, std::chrono::seconds(150))) << cluster_.logs();
  const std::string out = read_file(job / ("slurm-" + jobs[0] + ".out"));
  EXPECT_EQ(read_file(job / "rounds.csv"), expected)
      << out << read_file(job / "world.log") << read_file(job / "srun.log") << read_file(job / "discovery.log");
  // Discovery went through the server: the config the tasks ran says so.
  EXPECT_NE(read_file(job / "config.toml").find("discovery = \"server\""), std::string::npos);
  for (const char* log : {"world.log", "escapee.log", "chaser.1.log", "chaser.2.log", "chaser.3.log"}) {
    EXPECT_TRUE(fs::exists(job / log)) << log;
  }

  // Cancelled mid-run (what a time limit does too: SIGTERM to every task, SIGKILL after KillWait,
  // 30 s here): the world ends the experiment, the robots save and say bye, and the job is over
  // long before SIGKILL would come.
  const fs::path cancelled = dir_ / "cancelled";
  const std::string long_job = start_long_run(cancelled, domain2_);
  ASSERT_FALSE(long_job.empty());
  // The job's discovery server runs on domain 0 (whatever the run's domain) and maps its
  // shared-memory port files there. Found by its port, 11811 + domain (docs/cluster.md).
  const std::string pattern = "[f]ast-discovery-server .*-p " + std::to_string(11811 + domain2_) + "( |$)";
  const std::string pid_file = (dir_ / "server.pid").string();
  ASSERT_EQ(sh("pgrep -f -- '" + pattern + "' > " + pid_file), 0) << "no discovery server: " << pattern;
  const std::string pids = read_file(pid_file);
  const std::string maps = read_file("/proc/" + pids.substr(0, pids.find('\n')) + "/maps");
  std::set<std::string> server_files;
  for (const std::string& f : pursuit::tools::domain_port_files(0)) {
    if (maps.find("/dev/shm/" + f) != std::string::npos) server_files.insert(f);
  }
  EXPECT_FALSE(server_files.empty()) << "the server maps no port file of domain 0";
  cluster_.run("scancel " + long_job);
  EXPECT_TRUE(cluster_.wait_jobs_done({long_job}, std::chrono::seconds(20))) << read_file(cancelled / "world.log");
  expect_stopped_in_order(cancelled);
  // The server was stopped by a signal, which leaves its files: slurm-run removed them after it.
  const std::set<std::string> in_use = pursuit::tools::shm_files_in_use();
  for (const std::string& f : server_files) {
    EXPECT_TRUE(!fs::exists("/dev/shm/" + f) || in_use.count(f)) << "the discovery server left " << f;
  }
}

// A world killed inside the Slurm step writes no summary.json; slurm-run, seeing the step fail,
// rebuilds one from rounds.csv (as pursuit run does), marked stopped, its error saying so. The
// robots lose the world, save their tables and end.
TEST_F(SlurmTest, AWorldKilledInTheStepLeavesARebuiltSummary) {
  const fs::path out = dir_ / "killed";
  const std::set<std::string> shm_before = pursuit::tools::fastdds_shm_files();  // before the world's
  const std::string job = start_long_run(out, domain_);
  ASSERT_FALSE(job.empty());
  const pid_t world_pid = world_process(out);
  ASSERT_GT(world_pid, 0) << "no world process";
  ASSERT_EQ(kill(world_pid, SIGKILL), 0);
  ASSERT_TRUE(cluster_.wait_jobs_done({job}, std::chrono::seconds(60))) << cluster_.logs();
  // A killed world leaves its data-sharing pools in /dev/shm. slurmd, not slurm-run, started it, so
  // slurm-run takes them by their writer's pid being alive nowhere (remove_orphan_pools); the job
  // is over, so none of the world's pools may be left.
  const std::set<std::string> in_use = pursuit::tools::shm_files_in_use();
  for (const std::string& f : pursuit::tools::fastdds_shm_files()) {
    if (shm_before.count(f) || in_use.count(f)) continue;
    EXPECT_NE(pursuit::tools::pool_writer_pid16(f), static_cast<int>(world_pid & 0xffff))
        << "the killed world's pool is left: " << f;
  }
  pursuit::tools::remove_unused_shm_files(shm_before, domain_, {world_pid});  // none, if the above passed
  const std::string text = read_file(out / "summary.json");
  ASSERT_FALSE(text.empty()) << read_file(out / ("slurm-" + job + ".out"));
  const nlohmann::json summary = nlohmann::json::parse(text);
  EXPECT_TRUE(summary["stopped"].get<bool>()) << text;
  EXPECT_FALSE(summary["deterministic"].get<bool>()) << text;
  const std::string error = summary["error"].get<std::string>();
  EXPECT_NE(error.find("the Slurm step exited with"), std::string::npos) << error;
  EXPECT_NE(error.find("rebuilt by pursuit slurm-run from rounds.csv"), std::string::npos) << error;
  // What rounds.csv held when the world died: every row but the header is a training round.
  EXPECT_EQ(summary["rounds"].get<long>(), rows(out) - 1) << text;
  expect_tables_saved(out);
}

// slurm-run stopped alone (SIGTERM to the batch step, which execs it: `scancel --signal=TERM
// --batch`, or a user's kill): it passes SIGTERM to the step's tasks through Slurm, not to srun
// (which, sent SIGTERM, kills its tasks: no table was saved that way), so the world flushes its
// results and every robot saves and says bye.
TEST_F(SlurmTest, SlurmRunStoppedAloneStopsItsTasksInOrder) {
  const fs::path out = dir_ / "stopped";
  const std::string job = start_long_run(out, domain_);
  ASSERT_FALSE(job.empty());
  int rc = 0;
  const std::string said_by_scancel = cluster_.run("scancel --signal=TERM --batch " + job, &rc);
  ASSERT_EQ(rc, 0) << said_by_scancel;
  ASSERT_TRUE(cluster_.wait_jobs_done({job}, std::chrono::seconds(60))) << read_file(out / "world.log") << cluster_.logs();
  const std::string said = read_file(out / ("slurm-" + job + ".out"));
  EXPECT_NE(said.find("stopping: the world flushes its results"), std::string::npos) << said;
  EXPECT_EQ(read_file(out / "srun.log").find("forcing job termination"), std::string::npos) << read_file(out / "srun.log");
  expect_stopped_in_order(out);
}

// A robot that never sees the world end is stopped by slurm-run. A discovery-server client learns
// of a peer's end only from the server, which tells nothing to a client it has dropped: chaser 3,
// frozen until the server dropped it (its teammates say so), misses the world's end, killed
// meanwhile, for good. Without the watch it would keep the job alive to its time limit.
// The scenario of a robot that misses its world's end under a discovery server (docs/failures.md,
// "A robot that never saw its world end"): chaser 3 frozen until the server dropped it, the world
// killed and the server's word of it given out, chaser 3 resumed. Returns why it could not be set
// up ("" when it was); fails the test on a broken step.
std::string SlurmTest::freeze_chaser_and_kill_world(const fs::path& out) {
  const std::string out_abs = fs::absolute(out).string();
  const pid_t world_pid = world_process(out);
  const pid_t chaser_pid = pursuit::testing::find_process({"pursuit-chaser", "--id 3 ", out_abs + "/config.toml"});
  if (world_pid <= 0 || chaser_pid <= 0) {
    ADD_FAILURE() << "no world or no chaser 3 process";
    return "";
  }
  struct Resume {  // a frozen process must not outlive a failed step frozen
    pid_t pid;
    ~Resume() { kill(pid, SIGCONT); }
  } resume{chaser_pid};
  EXPECT_EQ(kill(chaser_pid, SIGSTOP), 0);
  const auto has = [&](const char* log, const char* text) {
    return read_file(out / log).find(text) != std::string::npos;
  };
  // Each peer hears of chaser 3's end from the server; one held up past its own lease meanwhile (a
  // loaded machine) does not, so any of them will do.
  if (!pursuit::testing::wait_until(
          [&] {
            return has("chaser.1.log", "teammate 3 lost") || has("chaser.2.log", "teammate 3 lost") ||
                   has("world.log", "chaser 3 lost");
          },
          std::chrono::seconds(30))) {
    ADD_FAILURE() << "the server did not drop the frozen chaser 3\n" << read_file(out / "world.log");
    return "";
  }
  // The escapee's word is what says the server dropped the killed world. On a loaded machine it
  // may have taken the world for lost already (held up past its lease itself, the world then
  // dropped for it): then nothing can say when the world goes, and the scenario cannot be set up.
  if (has("escapee.log", "the world was lost")) {
    return "the escapee took the world for lost before it was killed (a loaded machine): the scenario cannot be "
           "set up\n" + read_file(out / "escapee.log");
  }
  EXPECT_EQ(kill(world_pid, SIGKILL), 0);
  EXPECT_TRUE(pursuit::testing::wait_until([&] { return has("escapee.log", "the world was lost"); },
                                           std::chrono::seconds(30)))
      << read_file(out / "escapee.log");
  return "";  // and chaser 3 resumes
}

// slurm-run's own bound on a robot that missed its world's end. The bus's watch (bus.watch) lets
// robots see such an end themselves (the next test; the world's side: DiscoveryGapTest); it is off
// here, so that the discovery server's gap is what the run meets, as with a build before the watch.
TEST_F(SlurmTest, ARobotThatNeverSawTheWorldEndIsStopped) {
  const fs::path out = dir_ / "ghost";
  const std::string job = start_long_run(out, domain_, " --set bus.watch=false");
  ASSERT_FALSE(job.empty());
  const std::string skip = freeze_chaser_and_kill_world(out);
  ASSERT_FALSE(HasFailure());
  if (!skip.empty()) GTEST_SKIP() << skip;
  // 15 s after the world, SIGTERM; up to 15 s more to save. The rest is a sanitizer build's slack.
  ASSERT_TRUE(cluster_.wait_jobs_done({job}, std::chrono::seconds(90)))
      << read_file(out / "chaser.3.log") << cluster_.logs();
  const std::string chaser3 = read_file(out / "chaser.3.log");
  // The scenario held: chaser 3 did not see the world end (else this test shows nothing).
  ASSERT_EQ(chaser3.find("the world was lost"), std::string::npos) << chaser3;
  const std::string said = read_file(out / ("slurm-" + job + ".out"));
  EXPECT_NE(said.find("the world task ended"), std::string::npos) << said;
  EXPECT_NE(said.find("robot tasks still run"), std::string::npos) << said;
  EXPECT_EQ(said.find("killing the step"), std::string::npos) << said;
  // Stopped as a signal stops it: what it learned is saved.
  EXPECT_NE(chaser3.find("stopped by signal; Q-table saved"), std::string::npos) << chaser3;
  EXPECT_NE(chaser3.find("held up past the lease"), std::string::npos) << chaser3;
  EXPECT_TRUE(fs::exists(out / "q" / "chaser-3.qtable"));
}

// The same scenario with the watch on (the default): chaser 3 sees the world's end itself, from the
// world's writer liveliness that its own reader checks, and saves and ends; slurm-run need not step in.
TEST_F(SlurmTest, ARobotThatMissedTheWorldsEndInDiscoverySeesItByTheWatch) {
  const fs::path out = dir_ / "watched";
  const std::string job = start_long_run(out, domain_);
  ASSERT_FALSE(job.empty());
  const std::string skip = freeze_chaser_and_kill_world(out);
  ASSERT_FALSE(HasFailure());
  if (!skip.empty()) GTEST_SKIP() << skip;
  // Well before slurm-run's bound (15 s after the world): the watch's lease is 1.6 s.
  ASSERT_TRUE(cluster_.wait_jobs_done({job}, std::chrono::seconds(60)))
      << read_file(out / "chaser.3.log") << cluster_.logs();
  const std::string chaser3 = read_file(out / "chaser.3.log");
  EXPECT_NE(chaser3.find("asserted no liveliness for 1600 ms (bus.watch)"), std::string::npos) << chaser3;
  EXPECT_NE(chaser3.find("the world was lost"), std::string::npos) << chaser3;
  EXPECT_NE(chaser3.find("Q-table saved"), std::string::npos) << chaser3;
  EXPECT_EQ(chaser3.find("stopped by signal"), std::string::npos) << chaser3;
  const std::string said = read_file(out / ("slurm-" + job + ".out"));
  EXPECT_EQ(said.find("robot tasks still run"), std::string::npos) << said;
  EXPECT_TRUE(fs::exists(out / "q" / "chaser-3.qtable"));
}

}  // namespace
