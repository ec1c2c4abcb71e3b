// Evaluation rounds measure the policy; they must not change it. The same seed with and without
// (and with differently placed) evaluation checkpoints gives the same training rounds, row for
// row, and the same Q-tables at the end.

#include <gtest/gtest.h>

#include "tests/support/files.hpp"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tools/config.hpp"
#include "tools/experiment.hpp"

namespace {
namespace fs = std::filesystem;
using pursuit::tools::ExperimentConfig;
using pursuit::tools::parse_config;
using pursuit::tools::RunOptions;

std::string read(const fs::path& p) { return pursuit::testing::read_file(p); }

// The rows of rounds.csv whose phase column says `phase`, without the two columns that carry the
// wire round number (which counts evaluation rounds too): the round itself and the state hash,
// which hashes it. What is left is what the rounds saw (start poses) and did (outcome, cycles);
// the Q-tables compared below cover the whole trajectory of learning.
std::vector<std::string> rows_of(const std::string& csv, const std::string& phase) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header: the columns are found by name
  std::vector<std::string> names;
  {
    std::stringstream cut(line);
    std::string cell;
    while (std::getline(cut, cell, ',')) names.push_back(cell);
  }
  const auto column = [&](const char* name) {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? std::size_t{0} : static_cast<std::size_t>(it - names.begin());
  };
  const std::size_t phase_at = column("phase"), hash_at = column("state_hash");
  std::vector<std::string> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream cut(line);
    std::string cell;
    while (std::getline(cut, cell, ',')) cells.push_back(cell);
    if (cells.size() != names.size() || cells[phase_at] != phase) continue;
    std::string row;
    for (std::size_t i = 1; i < cells.size(); ++i) {
      if (i == hash_at) continue;
      row += cells[i] + ",";
    }
    rows.push_back(row);
  }
  return rows;
}
std::vector<std::string> training_rows(const fs::path& csv) { return rows_of(read(csv), "train"); }

class EvaluationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pursuit-eval-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  fs::path run(const std::string& name, const std::vector<std::string>& sets) {
    std::vector<std::string> all = {"run.rounds=30", "run.seed=77", "world.max_cycles=150",
                                    "run.mode=inprocess", "run.qtable_dir=" + (dir_ / name / "q").string()};
    all.insert(all.end(), sets.begin(), sets.end());
    const ExperimentConfig config = parse_config("", "test", pursuit::tools::as_sets(all));
    RunOptions options;
    options.out_dir = (dir_ / name).string();
    options.progress = false;
    options.plot = false;
    options.print_summary = false;
    EXPECT_EQ(pursuit::tools::run_inprocess(config, options).exit_code, 0) << name;
    return dir_ / name;
  }
  fs::path dir_;
};

TEST_F(EvaluationTest, EvaluationLeavesTrainingUntouched) {
  const fs::path none = run("none", {"run.eval_rounds=0"});
  const fs::path late = run("late", {"run.eval_rounds=4", "run.checkpoints=30"});
  const fs::path early = run("early", {"run.eval_rounds=4", "run.checkpoints=5,12,30"});
  const std::vector<std::string> base = training_rows(none / "rounds.csv");
  ASSERT_EQ(base.size(), 30u);
  EXPECT_EQ(training_rows(late / "rounds.csv"), base);
  EXPECT_EQ(training_rows(early / "rounds.csv"), base);
  for (const char* table : {"chaser-1.qtable", "chaser-2.qtable", "chaser-3.qtable"}) {
    EXPECT_EQ(read(early / "q" / table), read(none / "q" / table)) << table;
  }
  // The evaluation rounds of checkpoint 30 are the same in both runs that have it.
  const std::string a = read(late / "rounds.csv");
  const std::string b = read(early / "rounds.csv");
  ASSERT_EQ(rows_of(a, "eval").size(), 4u);
  ASSERT_EQ(rows_of(b, "eval").size(), 12u);
  auto eval_at_30 = [](const std::string& csv) {
    const std::vector<std::string> rows = rows_of(csv, "eval");
    return std::vector<std::string>(rows.end() - 4, rows.end());
  };
  EXPECT_EQ(eval_at_30(a), eval_at_30(b));
}

}  // namespace
