// `pursuit bench --cell`: one distributed cell, Pursuit and both bare Fast DDS baselines, and
// nothing else. The figures themselves are the machine's; what is checked is that each was measured
// and that the parts not asked for were skipped. (The bench picks its own random free domains.)

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support/files.hpp"

namespace {
namespace fs = std::filesystem;

TEST(BenchTest, ACellIsMeasuredAgainstBothBaselinesAndNothingElse) {
  const pursuit::testing::TempFolder dir("pursuit-bench");
  const fs::path out = dir.path() / "json";
  const std::string cmd = std::string(PURSUIT_BIN_DIR) + "/pursuit bench --cell 3:best_effort --seconds 0.3 " +
                          "--repeats 2 --json --out " + (dir.path() / "runs").string() + " > " + out.string() +
                          " 2> " + (dir.path() / "err").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << pursuit::testing::read_file(dir.path() / "err");
  const nlohmann::json j = nlohmann::json::parse(pursuit::testing::read_file(out));
  ASSERT_EQ(j["distributed"].size(), 1u) << j.dump(2);
  const nlohmann::json& row = j["distributed"][0];
  EXPECT_EQ(row["chasers"], 3);
  EXPECT_EQ(row["profile"], "best_effort");
  EXPECT_EQ(row["repeats"], 2);
  for (const char* k : {"cycles_per_s", "baseline_cycles_per_s", "lean_cycles_per_s", "data_sharing_flipped_cycles_per_s"}) {
    ASSERT_TRUE(row[k].is_number()) << k << ": " << row.dump(2);
    EXPECT_GT(row[k].get<double>(), 0.0) << k;
  }
  // The lean baseline is the faster of the two, and the ratio is Pursuit's rate over it.
  EXPECT_GE(row["lean_cycles_per_s"].get<double>(), row["baseline_cycles_per_s"].get<double>() * 0.999);
  ASSERT_EQ(row["to_lean_range"].size(), 2u);
  EXPECT_LE(row["to_lean_range"][0].get<double>(), row["to_lean"].get<double>());
  EXPECT_GE(row["to_lean_range"][1].get<double>(), row["to_lean"].get<double>());
  EXPECT_TRUE(row["deterministic"].get<bool>());
  // Not asked for: no in-process measurement, no packet loss part.
  EXPECT_TRUE(!j.contains("inprocess_cycles_per_s") || j["inprocess_cycles_per_s"].is_null()) << j.dump(2);
  EXPECT_FALSE(j.contains("loss")) << j.dump(2);
}

TEST(BenchTest, ABadCellIsOneLineNamingIt) {
  const pursuit::testing::TempFolder dir("pursuit-bench");
  const std::string cmd = std::string(PURSUIT_BIN_DIR) + "/pursuit bench --cell 4:reliable > /dev/null 2> " +
                          (dir.path() / "err").string();
  EXPECT_NE(std::system(cmd.c_str()), 0);
  const std::string err = pursuit::testing::read_file(dir.path() / "err");
  EXPECT_NE(err.find("--cell"), std::string::npos) << err;
}

}  // namespace
