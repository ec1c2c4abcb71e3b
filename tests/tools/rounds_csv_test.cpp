// tools/rounds_csv: the header and a row read back by name, rows that do not match the header
// rejected naming the column, a cut last line left out, and the tail that follows a growing file.

#include "tools/rounds_csv.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/support/files.hpp"

namespace pursuit::tools {
namespace {
namespace fs = std::filesystem;

// The cells of `columns` in every row of `text`.
std::vector<std::vector<std::string>> cells_of(const std::string& text, const std::vector<std::string>& columns) {
  std::vector<std::vector<std::string>> out;
  read_rounds_csv(text, "r.csv", {}, [&](const RoundsCsvRow& r) {
    std::vector<std::string> cells;
    for (const std::string& c : columns) cells.push_back(r.cell(c));
    out.push_back(cells);
  });
  return out;
}

std::string error_of(const std::string& text, const std::vector<std::string>& required = {}) {
  try {
    read_rounds_csv(text, "r.csv", required, [](const RoundsCsvRow& r) { r.flag("captured"); });
  } catch (const RoundsCsvError& e) {
    return e.what();
  }
  return "";
}

world::RoundRecord record() {
  world::RoundRecord r;
  r.round = 7;
  r.training_round = 6;
  r.evaluation = false;
  r.captured = true;
  r.cycles = 123;
  r.captor = 2;
  r.robot_count = 3;  // escapee and two chasers
  r.start[0].pose = {1.5, 2.25, -0.125};
  r.start[1].pose = {0.1, 300.0, 3.0};
  r.start[2].pose = {599.0, 0.0, 1.0 / 3.0};
  r.state_hash = 0xabcdef0123456789ULL;
  return r;
}

TEST(RoundsCsvTest, HeaderIsTheGoldenFilesHeader) {
  const fs::path golden = fs::path(__FILE__).parent_path().parent_path() / "data" / "golden" / "paper-seed1-rounds.csv";
  const std::string text = pursuit::testing::read_file(golden);
  ASSERT_FALSE(text.empty()) << golden;
  EXPECT_EQ(rounds_csv_header(3), text.substr(0, text.find('\n') + 1));
}

TEST(RoundsCsvTest, HeaderAndRowReadBackByName) {
  const std::vector<std::string> columns = rounds_csv_columns(2);
  const std::string text = rounds_csv_header(2) + rounds_csv_row(record());
  const auto rows = cells_of(text, columns);
  ASSERT_EQ(rows.size(), 1u);
  const std::vector<std::string>& c = rows[0];
  ASSERT_EQ(c.size(), columns.size());
  EXPECT_EQ(c[0], "7");
  EXPECT_EQ(c[1], "train");
  EXPECT_EQ(c[2], "1");
  EXPECT_EQ(c[3], "123");
  EXPECT_EQ(c[10], "abcdef0123456789");
  EXPECT_EQ(columns[11], "start_x_-1");
  EXPECT_EQ(std::stod(c[11]), 1.5);
  EXPECT_EQ(columns[columns.size() - 1], "start_heading_2");
  EXPECT_EQ(std::stod(c.back()), 1.0 / 3.0);  // %.17g reads back exactly
}

TEST(RoundsCsvTest, ColumnsAreFoundByNameNotPosition) {
  // A column added in front (as `degraded` once was, in the middle) moves the others.
  const std::string text = "new,cycles,phase,captured\nx,10,train,1\ny,20,eval,0\n";
  uint64_t cycles = 0, train = 0;
  read_rounds_csv(text, "r.csv", {"phase", "captured", "cycles"}, [&](const RoundsCsvRow& r) {
    cycles += r.count("cycles");
    train += r.training() ? 1 : 0;
    EXPECT_FALSE(r.has("degraded"));
    EXPECT_FALSE(r.degraded());  // a file from before the column
  });
  EXPECT_EQ(cycles, 30u);
  EXPECT_EQ(train, 1u);
}

TEST(RoundsCsvTest, RowWithACellMissingNamesTheColumn) {
  const std::string err = error_of("round,phase,captured,cycles\n1,train,1,5\n2,train,1\n3,train,0,5\n");
  EXPECT_EQ(err, "r.csv:3: no cell for column cycles (3 cells, the header has 4)");
}

TEST(RoundsCsvTest, RowWithACellTooManyNamesTheLastColumn) {
  const std::string err = error_of("round,phase,captured,cycles\n1,train,1,5,9\n");
  EXPECT_EQ(err, "r.csv:2: a cell after the last column, cycles (5 cells, the header has 4)");
}

TEST(RoundsCsvTest, HeaderWithoutARequiredColumnNamesIt) {
  EXPECT_EQ(error_of("round,captured\n", {"phase", "captured"}), "r.csv:1: the header has no phase column");
  EXPECT_EQ(error_of(""), "r.csv: no header line");
}

TEST(RoundsCsvTest, BadCellsNameTheLineAndColumn) {
  EXPECT_EQ(error_of("round,phase,captured\n1,train,yes\n"), "r.csv:2: captured must be 0 or 1, not \"yes\"");
  try {
    read_rounds_csv("cycles\n12x\n", "r.csv", {}, [](const RoundsCsvRow& r) { r.count("cycles"); });
    FAIL() << "no error";
  } catch (const RoundsCsvError& e) {
    EXPECT_EQ(std::string(e.what()), "r.csv:2: cycles must be a whole number, not \"12x\"");
  }
}

TEST(RoundsCsvTest, CutLastLineIsIgnored) {
  // The world died (or is still writing) mid-row: that row has no newline yet.
  const std::string whole = rounds_csv_header(2) + rounds_csv_row(record());
  const std::string cut = whole + rounds_csv_row(record()).substr(0, 30);
  EXPECT_EQ(cells_of(cut, {"round"}).size(), 1u);
  // Even a cut that happens to leave every cell: the last number may be cut short.
  const std::string row = rounds_csv_row(record());
  EXPECT_EQ(cells_of(whole + row.substr(0, row.size() - 3), {"round"}).size(), 1u);
  EXPECT_EQ(cells_of(whole + row, {"round"}).size(), 2u);
  EXPECT_EQ(error_of("round,phase,captured\n1,train,1\n2,tr"), "");
}

class RoundsTailTest : public ::testing::Test {
 protected:
  void append(const std::string& text) { std::ofstream(path(), std::ios::app) << text; }
  std::string path() const { return (folder_.path() / "rounds.csv").string(); }
  pursuit::testing::TempFolder folder_{"pursuit-rounds-tail-test"};
};

TEST_F(RoundsTailTest, CountsOnlyCompleteAppendedTrainingRows) {
  RoundsTail tail(path());
  EXPECT_EQ(tail.update(), 0u);  // no file yet
  append("round,phase,captured,cycles,degraded\n1,train,1,10,0\n2,ev");
  EXPECT_EQ(tail.update(), 1u);
  append("al,0,20,0\n3,train,0,30,0\n4,train,1,40,1\n5,train");
  EXPECT_EQ(tail.update(), 2u);  // round 4 was degraded: played again
  append(",1,50,0\n");
  EXPECT_EQ(tail.update(), 3u);
  EXPECT_EQ(tail.train(), 3u);
  EXPECT_EQ(tail.captures(), 2u);
  EXPECT_EQ(tail.cycles(), 150u);  // every round's cycles, evaluation and degraded ones too
  EXPECT_EQ(tail.error(), "");
}

TEST_F(RoundsTailTest, StartsOverWhenTheFileIsReplaced) {
  RoundsTail tail(path());
  append("round,phase,captured,cycles\n1,train,1,10\n2,train,1,10\n");
  EXPECT_EQ(tail.update(), 2u);
  fs::remove(path());
  append("round,phase,captured,cycles\n1,train,0,7\n");
  EXPECT_EQ(tail.update(), 1u);
  EXPECT_EQ(tail.cycles(), 7u);
}

TEST_F(RoundsTailTest, ABadFileStopsTheCountNotTheCaller) {
  RoundsTail tail(path());
  append("round,phase,captured,cycles\n1,train,1,10\n2,train,1\n3,train,1,10\n");
  EXPECT_EQ(tail.update(), 1u);
  EXPECT_EQ(tail.error(), path() + ":3: no cell for column cycles (3 cells, the header has 4)");
  append("4,train,1,10\n");
  EXPECT_EQ(tail.update(), 1u);
}

}  // namespace
}  // namespace pursuit::tools
