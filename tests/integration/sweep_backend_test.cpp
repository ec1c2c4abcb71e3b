// pursuit sweep's backends from the command line, with no Slurm needed: bad backend flags are
// one-line errors naming the culprit, --dry-run prints the Slurm scripts and writes nothing, and
// --collect of a local sweep folder gives back the aggregate the sweep wrote. (The Slurm backend on
// a real Slurm: slurm_test.cpp.)

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "tests/support/files.hpp"
#include "tests/support/polling.hpp"
#include "tools/launcher.hpp"

namespace {
namespace fs = std::filesystem;
using pursuit::testing::read_file;

class SweepBackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pursuit-sweep-backend-" + std::to_string(getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    sweep_ = dir_ / "tiny.toml";
    std::ofstream(sweep_) << "[sweep]\nname = \"tiny\"\nseeds = [1, 2]\nrounds = 12\neval_rounds = 4\n"
                             "set = [\"run.checkpoints=\\\"6,12\\\"\", \"world.max_cycles=40\"]\n";
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  // Runs `pursuit ARGS` (with `env` before it); returns the exit code, stdout+stderr in *out.
  int pursuit(const std::string& args, std::string* out, const std::string& env = "") {
    const fs::path log = dir_ / "out.txt";
    const int rc = std::system((env + " " + PURSUIT_BIN_DIR + "/pursuit " + args + " > " + log.string() + " 2>&1").c_str());
    *out = read_file(log);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
  }
  fs::path dir_, sweep_;
};

TEST_F(SweepBackendTest, BadBackendFlagsNameTheCulprit) {
  std::string out;
  EXPECT_NE(pursuit("sweep " + sweep_.string() + " --backend foo", &out), 0);
  EXPECT_NE(out.find("foo"), std::string::npos) << out;
  EXPECT_NE(out.find("--backend"), std::string::npos) << out;

  EXPECT_EQ(pursuit("sweep " + sweep_.string() + " --partition short", &out), 2);
  EXPECT_NE(out.find("--partition: only with --backend slurm"), std::string::npos) << out;

  EXPECT_EQ(pursuit("sweep " + sweep_.string() + " --backend slurm --time 1h --dry-run", &out), 2);
  EXPECT_NE(out.find("--time 1h"), std::string::npos) << out;

  // No Slurm client on PATH: said so, before anything is written.
  const fs::path out_dir = dir_ / "never";
  EXPECT_EQ(pursuit("sweep " + sweep_.string() + " --backend slurm --out " + out_dir.string(), &out, "PATH=/nonexistent"), 2);
  EXPECT_NE(out.find("sbatch: not found on PATH"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(out_dir));
  EXPECT_NE(pursuit("slurm-run --rounds 5 --out " + out_dir.string(), &out, "env -u SLURM_JOB_ID PATH=/nonexistent"), 0);
  EXPECT_NE(out.find("sbatch: not found on PATH"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(out_dir));

  // --collect and --status run nothing: a sweep file or a flag of running beside them is refused,
  // not ignored.
  EXPECT_NE(pursuit("sweep --collect " + dir_.string() + " " + sweep_.string(), &out), 0);
  EXPECT_NE(out.find("FILE excludes --collect"), std::string::npos) << out;
  EXPECT_NE(pursuit("sweep --status " + dir_.string() + " --jobs 3", &out), 0);
  EXPECT_NE(out.find("--jobs excludes --status"), std::string::npos) << out;
  EXPECT_NE(pursuit("sweep --collect " + dir_.string() + " --status " + dir_.string(), &out), 0);
  EXPECT_NE(out.find("--collect excludes --status"), std::string::npos) << out;
  EXPECT_NE(pursuit("sweep --collect " + dir_.string() + " --resume", &out), 0);
  EXPECT_NE(out.find("--collect excludes --resume"), std::string::npos) << out;

  EXPECT_NE(pursuit("slurm-run --mode inprocess --dry-run", &out), 0);
  EXPECT_NE(out.find("--mode inprocess: pursuit slurm-run runs the distributed mode"), std::string::npos) << out;

  EXPECT_EQ(pursuit("sweep --collect " + dir_.string(), &out), 2);
  EXPECT_NE(out.find("plan.tsv: cannot read"), std::string::npos) << out;
}

TEST_F(SweepBackendTest, DryRunPrintsTheScriptsAndWritesNothing) {
  std::string out;
  const fs::path out_dir = dir_ / "sweep";
  ASSERT_EQ(pursuit("sweep " + sweep_.string() + " --backend slurm --dry-run --throttle 1 --partition short --out " +
                        out_dir.string(),
                    &out),
            0)
      << out;
  EXPECT_NE(out.find("#SBATCH --array=1-2%1\n"), std::string::npos) << out;
  EXPECT_NE(out.find("#SBATCH --partition=short\n"), std::string::npos) << out;
  EXPECT_NE(out.find("sweep --collect " + out_dir.string()), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(out_dir));

  ASSERT_EQ(pursuit("slurm-run --dry-run --chasers 4 --out " + out_dir.string(), &out, "env -u SLURM_JOB_ID"), 0) << out;
  EXPECT_NE(out.find("#SBATCH --ntasks=6\n"), std::string::npos) << out;  // world, escapee, 4 chasers
  EXPECT_NE(out.find("slurm-run --config " + out_dir.string() + "/slurm-run.toml"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(out_dir));
}

TEST_F(SweepBackendTest, CollectOfALocalSweepGivesItsAggregate) {
  std::string out;
  const fs::path out_dir = dir_ / "sweep";
  ASSERT_EQ(pursuit("sweep " + sweep_.string() + " --jobs 2 --out " + out_dir.string(), &out), 0) << out;
  const std::string aggregate = read_file(out_dir / "aggregate.csv");
  ASSERT_NE(aggregate.find("\ndefault,12,2,"), std::string::npos) << aggregate;
  EXPECT_EQ(read_file(out_dir / "exit" / "2"), "0\n");
  fs::remove(out_dir / "aggregate.csv");
  ASSERT_EQ(pursuit("sweep --collect " + out_dir.string(), &out), 0) << out;
  EXPECT_EQ(read_file(out_dir / "aggregate.csv"), aggregate);
  ASSERT_EQ(pursuit("sweep --status " + out_dir.string(), &out), 0) << out;
  EXPECT_NE(out.find("runs 2/2 done, rounds 24/24"), std::string::npos) << out;

  // A failed run (its exit code says so) is named with its log, and left out of the aggregate.
  std::ofstream(out_dir / "exit" / "2") << "1\n";
  EXPECT_EQ(pursuit("sweep --collect " + out_dir.string(), &out), 1);
  EXPECT_NE(out.find("task 2 (default seed 2) failed (exit 1): see " + (out_dir / "logs" / "default-seed-2.log").string()),
            std::string::npos)
      << out;
  EXPECT_NE(read_file(out_dir / "aggregate.csv").find("\ndefault,12,1,"), std::string::npos);
}

// A sweep stopped by Ctrl-C while its runs play: the stopped runs keep what they did, but they are
// not finished. The sweep says so and leaves them out of the aggregate, --collect names them, and
// --resume runs them again, to the aggregate an uninterrupted sweep gives. (The stopped sweep asks
// for a million rounds, so that the stop comes while its runs play; it is resumed with the tiny
// sweep's 12, the same runs in the same folders.)
TEST_F(SweepBackendTest, AStoppedSweepIsNotFinishedAndResumeRunsItsRunsAgain) {
  const fs::path long_sweep = dir_ / "long.toml";
  std::ofstream(long_sweep) << "[sweep]\nname = \"tiny\"\nseeds = [1, 2]\nrounds = 1000000\neval_rounds = 4\n"
                               "set = [\"run.checkpoints=\\\"6,12\\\"\", \"world.max_cycles=40\"]\n";
  std::string out;
  const fs::path whole = dir_ / "whole", stopped = dir_ / "stopped";
  ASSERT_EQ(pursuit("sweep " + sweep_.string() + " --jobs 2 --out " + whole.string(), &out), 0) << out;

  const fs::path log = dir_ / "stopped.txt";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = std::string("exec ") + PURSUIT_BIN_DIR + "/pursuit sweep " + long_sweep.string() +
                            " --jobs 2 --out " + stopped.string() + " > " + log.string() + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto rows = [&](const std::string& seed) {
    const std::string csv = read_file(stopped / "default" / ("seed-" + seed) / "rounds.csv");
    return std::count(csv.begin(), csv.end(), '\n');
  };
  const bool playing = pursuit::testing::wait_until([&] { return rows("1") >= 2 && rows("2") >= 2; },
                                                    std::chrono::seconds(60));
  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(playing) << read_file(log);
  EXPECT_EQ(WEXITSTATUS(status), 1) << read_file(log);
  out = read_file(log);
  EXPECT_NE(out.find("0 runs, 0 failed, 2 not finished"), std::string::npos) << out;
  for (const std::string seed : {"1", "2"}) {
    const std::string summary = read_file(stopped / "default" / ("seed-" + seed) / "summary.json");
    EXPECT_NE(summary.find("\"stopped\": true"), std::string::npos) << seed << ": " << summary;
  }
  EXPECT_EQ(read_file(stopped / "aggregate.csv").find("\ndefault,"), std::string::npos)
      << "stopped runs were aggregated: " << read_file(stopped / "aggregate.csv");

  EXPECT_EQ(pursuit("sweep --collect " + stopped.string(), &out), 1) << out;
  EXPECT_NE(out.find("task 1 (default seed 1) has not finished"), std::string::npos) << out;
  EXPECT_NE(out.find("pursuit sweep SWEEP.toml --resume --out " + stopped.string()), std::string::npos) << out;

  ASSERT_EQ(pursuit("sweep " + sweep_.string() + " --jobs 2 --resume --out " + stopped.string(), &out), 0) << out;
  EXPECT_NE(out.find("2 runs, 0 failed"), std::string::npos) << out;
  EXPECT_EQ(read_file(stopped / "aggregate.csv"), read_file(whole / "aggregate.csv"));
  for (const std::string seed : {"1", "2"}) {
    const fs::path rounds = fs::path("default") / ("seed-" + seed) / "rounds.csv";
    EXPECT_EQ(read_file(stopped / rounds), read_file(whole / rounds)) << rounds;
  }
}

// --resume keeps a finished run only while the sweep file still asks for it: after an edit (here
// world.max_cycles) the runs are run again, to what a fresh sweep of the new file gives; with no
// edit they are kept as they are.
TEST_F(SweepBackendTest, ResumeAfterTheSweepFileChangedRunsTheRunsAgain) {
  std::string out;
  const fs::path edited = dir_ / "edited", fresh = dir_ / "fresh";
  ASSERT_EQ(pursuit("sweep " + sweep_.string() + " --jobs 2 --out " + edited.string(), &out), 0) << out;
  const fs::path rounds = edited / "default" / "seed-1" / "rounds.csv";
  const auto first_write = fs::last_write_time(rounds);
  ASSERT_EQ(pursuit("sweep " + sweep_.string() + " --jobs 2 --resume --out " + edited.string(), &out), 0) << out;
  EXPECT_EQ(out.find("running it again"), std::string::npos) << out;
  EXPECT_EQ(fs::last_write_time(rounds), first_write) << "an unchanged finished run was run again";

  std::ofstream(sweep_, std::ios::trunc) << "[sweep]\nname = \"tiny\"\nseeds = [1, 2]\nrounds = 12\neval_rounds = 4\n"
                                            "set = [\"run.checkpoints=\\\"6,12\\\"\", \"world.max_cycles=30\"]\n";
  ASSERT_EQ(pursuit("sweep " + sweep_.string() + " --jobs 2 --resume --out " + edited.string(), &out), 0) << out;
  EXPECT_NE(out.find("default seed 1: finished, but its sweep-run.txt is missing or is not what the sweep file now "
                     "asks: running it again"),
            std::string::npos)
      << out;
  ASSERT_EQ(pursuit("sweep " + sweep_.string() + " --jobs 2 --out " + fresh.string(), &out), 0) << out;
  for (const std::string seed : {"1", "2"}) {
    const fs::path r = fs::path("default") / ("seed-" + seed) / "rounds.csv";
    EXPECT_EQ(read_file(edited / r), read_file(fresh / r)) << r;
  }
  EXPECT_EQ(read_file(edited / "aggregate.csv"), read_file(fresh / "aggregate.csv"));
}

// The sweep folder's copy of a sweep file with a relative sweep.config resolves it from the
// original's folder (sweep-origin.txt), also after the folder was copied: --resume of the copy
// keeps the finished runs. It looked for the config inside the sweep folder and gave up.
TEST_F(SweepBackendTest, ResumeFromTheFoldersCopyOfASweepWithARelativeConfigKeepsItsRuns) {
  std::string out;
  fs::create_directories(dir_ / "configs");
  std::ofstream(dir_ / "configs" / "base.toml") << "[world]\nmax_cycles = 40\n";
  const fs::path rel = dir_ / "configs" / "rel.toml";
  std::ofstream(rel) << "[sweep]\nname = \"rel\"\nconfig = \"base.toml\"\nseeds = [1]\nrounds = 6\neval_rounds = 0\n";
  const fs::path first = dir_ / "first", copied = dir_ / "copied";
  ASSERT_EQ(pursuit("sweep " + rel.string() + " --jobs 1 --out " + first.string(), &out), 0) << out;
  EXPECT_EQ(read_file(first / "sweep-origin.txt"), (dir_ / "configs").string() + "\n");
  fs::copy(first, copied, fs::copy_options::recursive);
  const fs::path rounds = copied / "default" / "seed-1" / "rounds.csv";
  const auto written = fs::last_write_time(rounds);
  for (const fs::path& folder : {first, copied}) {
    ASSERT_EQ(pursuit("sweep " + (folder / "sweep.toml").string() + " --jobs 1 --resume --out " + folder.string(), &out),
              0)
        << out;
    EXPECT_NE(out.find("1 runs, 0 failed"), std::string::npos) << out;
  }
  EXPECT_EQ(fs::last_write_time(rounds), written) << "the copy's finished run was run again";
  EXPECT_EQ(read_file(copied / "sweep-origin.txt"), (dir_ / "configs").string() + "\n");
}

// A local distributed sweep: the sweep leases each run's domain (two at a time, two domains), the
// runs give the rounds the in-process sweep gives, and nothing of those domains is left in /dev/shm.
TEST_F(SweepBackendTest, ADistributedSweepRunsEachRunOnADomainOfItsOwnAndCleansIt) {
  std::string out;
  ASSERT_EQ(pursuit("sweep " + sweep_.string() + " --jobs 2 --out " + (dir_ / "inprocess").string(), &out), 0) << out;
  std::ofstream(sweep_, std::ios::app) << "mode = \"distributed\"\n";
  ASSERT_EQ(pursuit("sweep " + sweep_.string() + " --jobs 2 --out " + (dir_ / "distributed").string(), &out), 0)
      << out;
  std::set<int> domains;
  for (const std::string seed : {"1", "2"}) {
    const std::string log = read_file(dir_ / "distributed" / "logs" / ("default-seed-" + seed + ".log"));
    const auto at = log.find("domain ");
    ASSERT_NE(at, std::string::npos) << log;
    domains.insert(std::atoi(log.c_str() + at + 7));
    const fs::path rounds = fs::path("default") / ("seed-" + seed) / "rounds.csv";
    EXPECT_EQ(read_file(dir_ / "distributed" / rounds), read_file(dir_ / "inprocess" / rounds)) << rounds;
  }
  EXPECT_EQ(domains.size(), 2u) << "two runs at once shared a domain";
  // The sweep gave its domains back; a domain is looked at only while this test holds it again
  // (a test or run beside this one may have leased it meanwhile, and its files are its own).
  int looked = 0;
  for (const int d : domains) {
    const auto again = pursuit::tools::DomainLease::hold(d);
    if (!again) continue;
    ++looked;
    for (const std::string& f : pursuit::tools::domain_port_files(d)) ADD_FAILURE() << "left in /dev/shm: " << f;
  }
  RecordProperty("domains_looked_at", looked);
  EXPECT_GE(looked, 1) << "both domains were taken again before they could be looked at";
}

}  // namespace
