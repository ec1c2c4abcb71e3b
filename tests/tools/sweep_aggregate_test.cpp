// The sweep on hand-made run folders: reading summary.json and rounds.csv, the checkpoint
// aggregate, the trailing-window curves and the plots.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "tests/support/files.hpp"
#include "tools/plots.hpp"
#include "tools/sweep.hpp"

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

// A fresh folder for one test, removed at the end.
class SweepFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    root_ = fs::temp_directory_path() / ("pursuit-sweep-test-" + std::to_string(rd()));
    fs::create_directories(root_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }

  static void write(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
  }

  // A run folder: summary.json with one checkpoint per entry of `cps` ({rounds, train k, eval k};
  // 100 rounds each) and rounds.csv with the given training outcomes plus one eval row.
  fs::path make_run(const std::string& cond, uint64_t seed, const std::vector<std::array<int, 3>>& cps,
                    const std::string& captured) {
    const fs::path dir = root_ / cond / ("seed-" + std::to_string(seed));
    std::ostringstream j;
    j << "{\"mode\":\"inprocess\",\"seed\":" << seed << ",\"cycles_per_second\":123456.5,\"checkpoints\":[";
    for (std::size_t i = 0; i < cps.size(); ++i) {
      j << (i ? "," : "") << "{\"rounds\":" << cps[i][0] << ",\"train\":{\"captures\":" << cps[i][1]
        << ",\"rounds\":100,\"rate\":" << cps[i][1] / 100.0 << ",\"ci\":[0.1,0.9]},\"eval\":{\"captures\":"
        << cps[i][2] << ",\"rounds\":100,\"rate\":" << cps[i][2] / 100.0 << ",\"ci\":[0.2,0.8]}}";
    }
    j << "]}";
    write(dir / "summary.json", j.str());
    std::ostringstream csv;
    csv << "round,phase,captured,cycles,captor,hash\n";
    for (std::size_t i = 0; i < captured.size(); ++i) {
      csv << i + 1 << ",train," << captured[i] << ",42,1,abc\n";
      if (i == 0) csv << "0,eval,1,17,2,def\n";  // eval rows are not training rounds
    }
    write(dir / "rounds.csv", csv.str());
    return dir;
  }

  fs::path root_;
};

TEST_F(SweepFolderTest, ReadRunTakesCheckpointsAndTrainingRows) {
  const fs::path dir = make_run("a", 1, {{500, 80, 90}, {100, 20, 30}}, "0110");
  const RunOutcome r = read_run(dir.string(), "a", 1, 0);
  EXPECT_EQ(r.error, "");
  EXPECT_DOUBLE_EQ(r.cycles_per_second, 123456.5);
  ASSERT_EQ(r.checkpoints.size(), 2u);
  EXPECT_EQ(r.checkpoints[0].rounds, 100u);  // sorted
  EXPECT_EQ(r.checkpoints[0].train.captures, 20u);
  EXPECT_DOUBLE_EQ(r.checkpoints[0].eval.rate, 0.3);
  EXPECT_DOUBLE_EQ(r.checkpoints[0].eval.lo, 0.2);
  EXPECT_TRUE(r.checkpoints[1].eval.present);
  EXPECT_EQ(r.train_captured, (std::vector<uint8_t>{0, 1, 1, 0}));
}

TEST_F(SweepFolderTest, ReadRunNotesMissingAndBadFiles) {
  const RunOutcome missing = read_run((root_ / "nothing").string(), "a", 1, 3);
  EXPECT_NE(missing.error.find("summary.json: missing"), std::string::npos);
  EXPECT_EQ(missing.exit_code, 3);
  write(root_ / "bad" / "summary.json", "{\"checkpoints\": [");
  write(root_ / "bad" / "rounds.csv", "round,phase,captured\n1,train,1\n");
  const RunOutcome bad = read_run((root_ / "bad").string(), "a", 1, 0);
  EXPECT_NE(bad.error.find("summary.json"), std::string::npos);
  EXPECT_TRUE(bad.checkpoints.empty());
  // Valid JSON of the wrong shape is no result either (it counted as a finished run with none).
  write(root_ / "bad" / "summary.json", "{\"checkpoints\": 5}");
  EXPECT_NE(read_run((root_ / "bad").string(), "a", 1, 0).error.find("checkpoints is not an array"), std::string::npos);
  write(root_ / "bad" / "summary.json", "[1, 2]");
  EXPECT_NE(read_run((root_ / "bad").string(), "a", 1, 0).error.find("not a JSON object"), std::string::npos);
}

// A rounds.csv with fewer training rounds or captures than its summary counts is cut short (a full
// disk, a copy that stopped part-way): no result, rather than a shorter capture curve.
TEST_F(SweepFolderTest, ARoundsCsvShorterThanItsSummaryIsNoResult) {
  const fs::path dir = make_run("a", 1, {{100, 20, 30}}, "0110");
  std::string text = pursuit::testing::read_file(dir / "summary.json");
  text.insert(1, "\"rounds\":4,\"captures\":2,");
  write(dir / "summary.json", text);
  EXPECT_EQ(read_run(dir.string(), "a", 1, 0).error, "");
  const std::string csv = pursuit::testing::read_file(dir / "rounds.csv");
  write(dir / "rounds.csv", csv.substr(0, csv.rfind("4,train")));  // the last row lost
  const RunOutcome cut = read_run(dir.string(), "a", 1, 0);
  EXPECT_EQ(cut.error, (dir / "rounds.csv").string() +
                           ": 3 training rounds with 2 captures, but summary.json counts 4 with 2 (cut short or not "
                           "this run's?)");
  EXPECT_TRUE(cut.checkpoints.empty());
  EXPECT_TRUE(aggregate_checkpoints({cut}).empty());
  // The same count with other captures is another run's file.
  write(dir / "rounds.csv", csv.substr(0, csv.rfind("4,train")) + "4,train,1,42,1,abc\n");
  EXPECT_NE(read_run(dir.string(), "a", 1, 0).error.find("3 captures, but summary.json counts 4 with 2"),
            std::string::npos);
}

TEST_F(SweepFolderTest, AStoppedRunIsNoResultWhateverItsExitCode) {
  // Its checkpoint is there (it was reached before the stop), but the run is not one of the seeds.
  const fs::path dir = make_run("adv", 1, {{100, 90, 90}}, "1");
  std::string text = pursuit::testing::read_file(dir / "summary.json");
  text.insert(1, "\"stopped\":true,");
  write(dir / "summary.json", text);
  const RunOutcome stopped = read_run(dir.string(), "adv", 1, 0);
  EXPECT_NE(stopped.error.find("stopped before its end"), std::string::npos) << stopped.error;
  EXPECT_TRUE(aggregate_checkpoints({stopped}).empty());
}

TEST_F(SweepFolderTest, AbsentEvalBlockIsNotARateOfZero) {
  write(root_ / "r" / "summary.json",
        "{\"checkpoints\":[{\"rounds\":100,\"train\":{\"captures\":7,\"rounds\":100},\"eval\":{\"captures\":0,"
        "\"rounds\":0}}]}");
  write(root_ / "r" / "rounds.csv", "round,phase,captured\n");
  const RunOutcome r = read_run((root_ / "r").string(), "a", 1, 0);
  ASSERT_EQ(r.checkpoints.size(), 1u);
  EXPECT_FALSE(r.checkpoints[0].eval.present);
  EXPECT_TRUE(r.checkpoints[0].train.present);
  EXPECT_DOUBLE_EQ(r.checkpoints[0].train.rate, 0.07);  // computed when "rate" is absent
  const auto [lo, hi] = wilson_interval(7, 100);
  EXPECT_DOUBLE_EQ(r.checkpoints[0].train.lo, lo);
  EXPECT_DOUBLE_EQ(r.checkpoints[0].train.hi, hi);
}

TEST(SweepRoundsTest, TrainCapturesRejectBadValuesNamingTheLine) {
  EXPECT_EQ(parse_train_captures("round,phase,captured\n1,train,1\n2,eval,0\n3,train,0\n", "x"),
            (std::vector<uint8_t>{1, 0}));
  EXPECT_EQ(parse_train_captures("round,phase,captured\n1,train,1\n2,tr", "x"), (std::vector<uint8_t>{1}));
  try {
    parse_train_captures("round,phase,captured\n1,train,yes\n", "r.csv");
    FAIL() << "no error";
  } catch (const SweepError& e) {
    EXPECT_NE(std::string(e.what()).find("r.csv:2: captured"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_train_captures("round,captured\n", "x"), SweepError);
}

TEST_F(SweepFolderTest, AggregateAveragesSeedsAndLeavesFailuresOut) {
  std::vector<RunOutcome> runs;
  runs.push_back(read_run(make_run("adv", 1, {{100, 90, 90}, {500, 99, 98}}, "1").string(), "adv", 1, 0));
  runs.push_back(read_run(make_run("adv", 2, {{100, 80, 80}, {500, 97, 96}}, "1").string(), "adv", 2, 0));
  runs.push_back(read_run(make_run("adv", 3, {{100, 70, 10}}, "1").string(), "adv", 3, 1));  // failed
  runs.push_back(read_run(make_run("simple", 1, {{100, 20, 25}}, "0").string(), "simple", 1, 0));
  const std::vector<AggregateRow> rows = aggregate_checkpoints(runs);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].condition, "adv");
  EXPECT_EQ(rows[0].checkpoint, 100u);
  EXPECT_EQ(rows[0].seeds, 2u);
  EXPECT_NEAR(rows[0].eval.mean, 0.85, 1e-12);
  EXPECT_NEAR(rows[0].train.mean, 0.85, 1e-12);
  EXPECT_NEAR(rows[0].eval.hi, std::min(1.0, 0.85 + 12.7062047 * 0.05), 1e-6);
  EXPECT_EQ(rows[0].eval_captures, 170u);
  EXPECT_EQ(rows[0].eval_rounds, 200u);
  const auto [lo, hi] = wilson_interval(170, 200);
  EXPECT_DOUBLE_EQ(rows[0].pooled_lo, lo);
  EXPECT_DOUBLE_EQ(rows[0].pooled_hi, hi);
  EXPECT_EQ(rows[1].checkpoint, 500u);
  EXPECT_NEAR(rows[1].eval.mean, 0.97, 1e-12);
  EXPECT_EQ(rows[2].condition, "simple");
  EXPECT_EQ(rows[2].seeds, 1u);
  EXPECT_TRUE(std::isnan(rows[2].eval.lo));
}

TEST_F(SweepFolderTest, CurvesAverageTheTrailingWindowOverSeeds) {
  std::vector<RunOutcome> runs;
  runs.push_back(read_run(make_run("c", 1, {}, "00111111").string(), "c", 1, 0));
  runs.push_back(read_run(make_run("c", 2, {}, "110000").string(), "c", 2, 0));
  const std::vector<CurvePoint> pts = capture_curves(runs, 4, 2);
  ASSERT_EQ(pts.size(), 4u);  // rounds 2, 4, 6, 8
  EXPECT_EQ(pts[0].round, 2u);
  EXPECT_NEAR(pts[0].rate.mean, (0.0 + 1.0) / 2, 1e-12);  // windows of 2 at the start
  EXPECT_EQ(pts[1].round, 4u);
  EXPECT_NEAR(pts[1].rate.mean, (0.5 + 0.5) / 2, 1e-12);
  EXPECT_EQ(pts[2].round, 6u);
  EXPECT_NEAR(pts[2].rate.mean, (1.0 + 0.0) / 2, 1e-12);
  EXPECT_EQ(pts[2].rate.n, 2u);
  EXPECT_EQ(pts[3].round, 8u);
  EXPECT_EQ(pts[3].rate.n, 1u);  // seed 2 stopped at 6
  EXPECT_DOUBLE_EQ(pts[3].rate.mean, 1.0);
}

TEST_F(SweepFolderTest, CurvesEndAtTheLastRoundAndDefaultStepKeepsThemSmall) {
  std::vector<RunOutcome> runs;
  runs.push_back(read_run(make_run("c", 1, {}, "1010101").string(), "c", 1, 0));
  const std::vector<CurvePoint> pts = capture_curves(runs, 100, 3);
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_EQ(pts.back().round, 7u);
  EXPECT_NEAR(pts.back().rate.mean, 4.0 / 7.0, 1e-12);
  EXPECT_EQ(default_curve_step(10000), 20u);
  EXPECT_EQ(default_curve_step(100), 1u);
  EXPECT_EQ(default_curve_step(0), 1u);
}

TEST_F(SweepFolderTest, CsvFilesHaveTheirHeadersAndEmptyFieldsForMissingValues) {
  std::vector<RunOutcome> runs;
  runs.push_back(read_run(make_run("adv", 1, {{100, 90, 95}}, "1").string(), "adv", 1, 0));
  runs.push_back(read_run((root_ / "none").string(), "adv", 2, 1));
  write_runs_csv((root_ / "runs.csv").string(), runs);
  std::ifstream in(root_ / "runs.csv");
  std::string header, row1, row2;
  std::getline(in, header);
  std::getline(in, row1);
  std::getline(in, row2);
  EXPECT_EQ(header,
            "condition,seed,checkpoint,train_rate,train_lo,train_hi,eval_rate,eval_lo,eval_hi,cycles_per_second,"
            "exit_code");
  EXPECT_EQ(row1, "adv,1,100,0.9,0.1,0.9,0.95,0.2,0.8,123456.5,0");
  EXPECT_EQ(row2, "adv,2,,,,,,,,0.0,1");
  write_aggregate_csv((root_ / "aggregate.csv").string(), aggregate_checkpoints(runs));
  std::ifstream agg(root_ / "aggregate.csv");
  std::getline(agg, header);
  std::getline(agg, row1);
  EXPECT_EQ(row1.rfind("adv,100,1,0.95,,,0.9,,,95,100,", 0), 0u) << row1;
}

TEST_F(SweepFolderTest, PlotsAreDrawnWithTheCommittedScripts) {
  const std::string plots = find_plots_dir(fs::path(__FILE__).parent_path().string());
  ASSERT_FALSE(plots.empty());
  std::vector<RunOutcome> runs;
  runs.push_back(read_run(make_run("a", 1, {{100, 50, 60}}, "0101").string(), "a", 1, 0));
  runs.push_back(read_run(make_run("a", 2, {{100, 70, 80}}, "0111").string(), "a", 2, 0));
  runs.push_back(read_run(make_run("b", 1, {{100, 10, 20}}, "0001").string(), "b", 1, 0));
  EXPECT_EQ(plot_sweep(root_.string(), capture_curves(runs), aggregate_checkpoints(runs), plots, runs), "");
  EXPECT_GT(fs::file_size(root_ / "capture_rate.png"), 1000u);
  // Each seed's curve beneath the means: condition a has two seeds (two lines), b one.
  const std::string seeds = pursuit::testing::read_file(root_ / "plots" / "seeds.dat");
  EXPECT_NE(seeds.find("# a\n"), std::string::npos) << seeds;
  EXPECT_NE(seeds.find("\n\n\n# b\n"), std::string::npos) << "blocks per condition: " << seeds;
  const std::string a = seeds.substr(0, seeds.find("# b"));
  EXPECT_NE(a.find("\n\n"), std::string::npos) << "two seeds of a, two lines: " << a;
  EXPECT_GT(fs::file_size(root_ / "checkpoints.png"), 1000u);
}

}  // namespace
}  // namespace pursuit::tools
