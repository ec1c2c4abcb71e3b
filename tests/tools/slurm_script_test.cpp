// The Slurm backend's pure parts: the --array value, the checks of the flags, sbatch's job id, the
// sweep folder's plan.tsv and exit codes, and the array script itself, run by bash as Slurm would
// run one task (SLURM_ARRAY_TASK_ID set), with no Slurm at all.

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tools/slurm.hpp"
#include "tools/sweep.hpp"

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class SlurmScriptTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pursuit-slurm-script-" + std::to_string(getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "logs");
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  // Runs the array script for task `task` as a Slurm task would; returns its exit code.
  int run_task(const std::string& script, int task) {
    const fs::path path = dir_ / "sweep.sbatch";
    std::ofstream(path) << script;
    const std::string cmd =
        "SLURM_ARRAY_TASK_ID=" + std::to_string(task) + " bash " + path.string() + " 2>" + (dir_ / "err").string();
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
  }
  fs::path dir_;
};

TEST(SlurmArrayTest, ArraySpecCompressesRunsAndAddsTheThrottle) {
  EXPECT_EQ(array_spec({1, 2, 3, 4}, 2), "1-4%2");
  EXPECT_EQ(array_spec({2, 5, 6, 7}, 0), "2,5-7");
  EXPECT_EQ(array_spec({3}, 0), "3");
  EXPECT_EQ(array_spec({1, 3, 4, 9}, 1), "1,3-4,9%1");
}

TEST(SlurmArrayTest, BadFlagsAreNamed) {
  SlurmOptions o;
  EXPECT_EQ(check_slurm_options(o), "");
  for (const char* t : {"30", "1:00:00", "2-12", "2-12:30:00", "10:00"}) {
    o.time = t;
    EXPECT_EQ(check_slurm_options(o), "") << t;
  }
  o.time = "1h";
  EXPECT_EQ(check_slurm_options(o), "--time 1h: expected Slurm's MINUTES, H:M:S or D-H:M:S");
  o.time = "";
  o.partition = "two words";
  EXPECT_EQ(check_slurm_options(o).rfind("--partition two words:", 0), 0u);
}

TEST(SlurmArrayTest, JobIdComesFromParsableOutputOnly) {
  EXPECT_EQ(parse_job_id("1234\n"), "1234");
  EXPECT_EQ(parse_job_id("1234;cluster-a\n"), "1234");
  EXPECT_EQ(parse_job_id("sbatch: warning: something\n77\n"), "77");
  EXPECT_EQ(parse_job_id("sbatch: error: Batch job submission failed: Invalid partition name specified\n"), "");
  EXPECT_EQ(parse_job_id(""), "");
}

TEST(SlurmArrayTest, ScriptsCarryOnlyTheFlagsGiven) {
  SlurmOptions o;
  std::string s = sweep_array_script(o, "/runs/x", "pursuit-x", "1-4");
  EXPECT_NE(s.find("#SBATCH --array=1-4\n"), std::string::npos);
  EXPECT_NE(s.find("#SBATCH --output=/runs/x/slurm/%A_%a.out\n"), std::string::npos);
  EXPECT_NE(s.find("#SBATCH --requeue\n"), std::string::npos);
  EXPECT_EQ(s.find("--partition"), std::string::npos);
  EXPECT_EQ(s.find("--time"), std::string::npos);
  o.partition = "short";
  o.time = "0:30:00";
  o.cpus_per_task = 2;
  s = sweep_array_script(o, "/runs/x", "pursuit-x", "1-4%2");
  EXPECT_NE(s.find("#SBATCH --partition=short\n"), std::string::npos);
  EXPECT_NE(s.find("#SBATCH --time=0:30:00\n"), std::string::npos);
  EXPECT_NE(s.find("#SBATCH --cpus-per-task=2\n"), std::string::npos);
  const std::string c = sweep_collect_script(o, "/runs/x", "pursuit-x", "/opt/pursuit");
  EXPECT_NE(c.find("exec /opt/pursuit sweep --collect /runs/x\n"), std::string::npos);
  EXPECT_EQ(c.find("--cpus-per-task"), std::string::npos);  // collecting needs one CPU
  const std::string r = slurm_run_script(o, "/runs/y", "pursuit-run-1", 5, "/opt/pursuit slurm-run --seed 1");
  EXPECT_NE(r.find("#SBATCH --ntasks=5\n"), std::string::npos);
  EXPECT_NE(r.find("exec /opt/pursuit slurm-run --seed 1\n"), std::string::npos);
}

TEST(SlurmArrayTest, MultiProgFileQuotesEachCommand) {
  EXPECT_EQ(multi_prog_file({{0, {"/b/pursuit-world", "--out", "/r/a b"}}, {1, {"/b/pursuit-escapee"}}}),
            "# srun --multi-prog: task number, then its command line\n"
            "0 /b/pursuit-world --out '/r/a b'\n"
            "1 /b/pursuit-escapee\n");
}

TEST_F(SlurmScriptTest, PlanRoundTripsAndExitCodesSayHowTasksEnded) {
  std::vector<SweepRun> plan(3);
  for (int i = 0; i < 3; ++i) {
    plan[i].condition = i < 2 ? "a" : "b";
    plan[i].seed = static_cast<uint64_t>(10 + i);
    plan[i].dir = (dir_ / ("run" + std::to_string(i))).string();
    plan[i].log = (dir_ / "logs" / ("run" + std::to_string(i) + ".log")).string();
  }
  write_plan_tsv((dir_ / "plan.tsv").string(), plan, {50, 50, 0});
  const std::vector<PlannedTask> tasks = read_plan_tsv((dir_ / "plan.tsv").string());
  ASSERT_EQ(tasks.size(), 3u);
  EXPECT_EQ(tasks[2].task, 3u);
  EXPECT_EQ(tasks[2].condition, "b");
  EXPECT_EQ(tasks[2].seed, 12u);
  EXPECT_EQ(tasks[0].rounds, 50u);
  EXPECT_EQ(tasks[1].dir, plan[1].dir);
  EXPECT_EQ(tasks[1].log, plan[1].log);

  EXPECT_EQ(task_exit_code(dir_.string(), tasks[0]), -1);  // nothing yet
  fs::create_directories(plan[0].dir);
  std::ofstream(fs::path(plan[0].dir) / "summary.json") << "{}";
  EXPECT_EQ(task_exit_code(dir_.string(), tasks[0]), 0);  // a local run's results
  fs::create_directories(dir_ / "exit");
  std::ofstream(dir_ / "exit" / "1") << "3\n";
  EXPECT_EQ(task_exit_code(dir_.string(), tasks[0]), 3);  // the task's own word wins
  // A run stopped part-way keeps its results but has not finished: by its summary's word (a
  // stop that exited 0, as older builds did), or by its exit code 130 (a signal's stop).
  std::ofstream(dir_ / "exit" / "1", std::ios::trunc) << "0\n";
  std::ofstream(fs::path(plan[0].dir) / "summary.json", std::ios::trunc) << R"({"stopped": true, "rounds": 7})";
  EXPECT_FALSE(run_finished(plan[0].dir));
  EXPECT_EQ(task_exit_code(dir_.string(), tasks[0]), -1);
  std::ofstream(fs::path(plan[0].dir) / "summary.json", std::ios::trunc) << R"({"stopped": false, "rounds": 50})";
  EXPECT_TRUE(run_finished(plan[0].dir));
  EXPECT_EQ(task_exit_code(dir_.string(), tasks[0]), 0);
  std::ofstream(dir_ / "exit" / "1", std::ios::trunc) << "130\n";
  EXPECT_EQ(task_exit_code(dir_.string(), tasks[0]), -1);
  // A summary cut short is no result: beside an exit code 0 it counts as done, so that reading it
  // names the bad file, but it is not finished (--resume runs it again); alone, not finished.
  std::ofstream(dir_ / "exit" / "1", std::ios::trunc) << "0\n";
  std::ofstream(fs::path(plan[0].dir) / "summary.json", std::ios::trunc) << R"({"stopped": fal)";
  EXPECT_FALSE(run_finished(plan[0].dir));
  EXPECT_EQ(task_exit_code(dir_.string(), tasks[0]), 0);
  fs::remove(dir_ / "exit" / "1");
  EXPECT_EQ(task_exit_code(dir_.string(), tasks[0]), -1);
  EXPECT_EQ(exit_file_problem(dir_.string(), 1), "");  // no exit file is no problem
  // An exit file that does not hold one code 0..255 (a task killed while writing it) is a failure,
  // and exit_file_problem says what it holds; "12abc" is not 12, nor "300" 300.
  for (const char* garbage : {"", "abc\n", "12abc\n", "300\n", "-1\n", "1 2\n"}) {
    std::ofstream(dir_ / "exit" / "1", std::ios::trunc) << garbage;
    EXPECT_EQ(task_exit_code(dir_.string(), tasks[0]), 1) << garbage;
    EXPECT_EQ(exit_file_problem(dir_.string(), 1),
              (dir_ / "exit" / "1").string() + " holds " + nlohmann::json(garbage).dump() + ", not an exit code")
        << garbage;
  }
  std::ofstream(dir_ / "exit" / "1", std::ios::trunc) << "7 \n";
  EXPECT_EQ(task_exit_code(dir_.string(), tasks[0]), 7);
  EXPECT_EQ(exit_file_problem(dir_.string(), 1), "");
  fs::remove(dir_ / "exit" / "1");

  // A copied sweep folder: its plan names the original's folders; collecting the copy reads the copy's.
  std::vector<PlannedTask> moved = tasks;
  EXPECT_TRUE(rebase_plan(&moved, (dir_ / "copy").string()));
  EXPECT_EQ(moved[2].dir, (fs::weakly_canonical(dir_) / "copy" / "b" / "seed-12").string());
  EXPECT_EQ(moved[2].log, (fs::weakly_canonical(dir_) / "copy" / "logs" / "b-seed-12.log").string());
  std::vector<PlannedTask> own = moved;
  EXPECT_FALSE(rebase_plan(&own, (dir_ / "copy").string()));

  std::ofstream(dir_ / "bad.tsv") << "task\tcondition\tseed\trounds\tdir\tlog\n1\ta\tx\t0\t/d\t/l\n";
  try {
    read_plan_tsv((dir_ / "bad.tsv").string());
    FAIL() << "a bad seed was accepted";
  } catch (const SweepError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.tsv:2:"), std::string::npos) << e.what();
  }
}

TEST_F(SlurmScriptTest, ArrayTaskRunsItsLineOfCommandsIntoItsLog) {
  // commands.txt is what the tasks run: line 2 exits 3 after writing, line 1 succeeds.
  std::ofstream(dir_ / "commands.txt") << "echo first 'quoted arg'\n"
                                       << "sh -c 'echo second; exit 3'\n";
  std::vector<SweepRun> plan(2);
  for (int i = 0; i < 2; ++i) {
    plan[i].condition = "c";
    plan[i].seed = static_cast<uint64_t>(i);
    plan[i].dir = (dir_ / ("run" + std::to_string(i))).string();
    plan[i].log = (dir_ / "logs" / ("task" + std::to_string(i + 1) + ".log")).string();
  }
  write_plan_tsv((dir_ / "plan.tsv").string(), plan, {0, 0});
  const std::string script = sweep_array_script(SlurmOptions{}, dir_.string(), "pursuit-t", "1-2");
  EXPECT_EQ(run_task(script, 1), 0) << slurp(dir_ / "err");
  EXPECT_EQ(slurp(dir_ / "logs" / "task1.log"), "first quoted arg\n");
  EXPECT_EQ(slurp(dir_ / "exit" / "1"), "0\n");
  EXPECT_EQ(run_task(script, 2), 3) << slurp(dir_ / "err");
  EXPECT_EQ(slurp(dir_ / "logs" / "task2.log"), "second\n");
  EXPECT_EQ(slurp(dir_ / "exit" / "2"), "3\n");
  // A task beyond the list says so and fails.
  EXPECT_EQ(run_task(script, 9), 2);
  EXPECT_NE(slurp(dir_ / "err").find("task 9: no line 9"), std::string::npos) << slurp(dir_ / "err");
}

}  // namespace
}  // namespace pursuit::tools
