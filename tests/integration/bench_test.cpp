// `pursuit bench --cell`: one distributed cell, Pursuit and both bare Fast DDS baselines, and
// nothing else. The figures themselves are the machine's; what is checked is that each was measured
// and that the parts not asked for were skipped. (The bench picks its own random free domains.)

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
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
  // Every repetition had both baselines (or the lean figures would be fewer), and a baseline run
  // again after a failure is told as a note, one per retry.
  EXPECT_EQ(row["lean_repeats"], 2);
  ASSERT_TRUE(j["notes"].is_array()) << j.dump(2);
  EXPECT_EQ(row["baseline_retries"].get<std::size_t>(), j["notes"].size()) << j.dump(2);
  // Not asked for: no in-process measurement, no packet loss part.
  EXPECT_TRUE(!j.contains("inprocess_cycles_per_s") || j["inprocess_cycles_per_s"].is_null()) << j.dump(2);
  EXPECT_FALSE(j.contains("loss")) << j.dump(2);
}

// A bare baseline that fails (Fast DDS 2.9.1 aborts one now and then on an assertion of its own) is
// run once more; the retry is a note naming the first run's log, kept as *.failed.log, and the
// cell's lean figure comes from the retry. Here a stand-in for pursuit-dds-baseline fails its first
// call and hands the others to the real program, beside a copy of `pursuit` (the bench looks for
// its baseline next to itself).
TEST(BenchTest, AFailedBaselineIsRunAgainAndSaidSo) {
  const pursuit::testing::TempFolder dir("pursuit-bench");
  const fs::path bin = dir.path() / "bin";
  fs::create_directories(bin);
  const fs::path real = PURSUIT_BIN_DIR;
  fs::copy_file(real / "pursuit", bin / "pursuit");
  for (const char* p : {"pursuit-world", "pursuit-chaser", "pursuit-escapee"}) fs::create_symlink(real / p, bin / p);
  const fs::path calls = dir.path() / "calls";
  {
    std::ofstream script(bin / "pursuit-dds-baseline");
    script << "#!/bin/sh\n"
           << "echo x >> '" << calls.string() << "'\n"
           << "if [ \"$(wc -l < '" << calls.string() << "')\" -eq 1 ]; then echo 'stand-in: first call fails'; exit 3; fi\n"
           << "exec '" << (real / "pursuit-dds-baseline").string() << "' \"$@\"\n";
  }
  fs::permissions(bin / "pursuit-dds-baseline", fs::perms::owner_all);
  const fs::path out = dir.path() / "json";
  const fs::path runs = dir.path() / "runs";
  const std::string cmd = (bin / "pursuit").string() + " bench --cell 3:best_effort --seconds 0.3 --repeats 1 --json --out " +
                          runs.string() + " > " + out.string() + " 2> " + (dir.path() / "err").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << pursuit::testing::read_file(dir.path() / "err");
  const nlohmann::json j = nlohmann::json::parse(pursuit::testing::read_file(out));
  ASSERT_EQ(j["distributed"].size(), 1u) << j.dump(2);
  const nlohmann::json& row = j["distributed"][0];
  EXPECT_EQ(row["baseline_retries"], 1) << row.dump(2);
  EXPECT_EQ(row["lean_repeats"], 1) << row.dump(2);
  ASSERT_TRUE(row["lean_cycles_per_s"].is_number()) << row.dump(2);
  EXPECT_TRUE(j["problems"].empty()) << j.dump(2);
  ASSERT_EQ(j["notes"].size(), 1u) << j.dump(2);
  const std::string note = j["notes"][0];
  EXPECT_NE(note.find("run again after"), std::string::npos) << note;
  const std::size_t at = note.find("see ");
  ASSERT_NE(at, std::string::npos) << note;
  const fs::path failed_log = note.substr(at + 4);
  EXPECT_NE(failed_log.string().find(".failed.log"), std::string::npos) << note;
  EXPECT_NE(pursuit::testing::read_file(failed_log).find("stand-in: first call fails"), std::string::npos) << note;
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
