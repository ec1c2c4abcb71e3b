// Every file under examples/ is one a user is told to run (by the README, docs/results*.md or its
// own header): each sweep file's every condition must check out (`pursuit sweep --dry-run`), and
// each experiment file must play a round. A key renamed or a value range narrowed fails here, not
// in a user's cluster job.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/support/files.hpp"

namespace {
namespace fs = std::filesystem;

std::vector<fs::path> example_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(PURSUIT_SOURCE_DIR) / "examples")) {
    if (e.is_regular_file() && e.path().extension() == ".toml") files.push_back(e.path());
  }
  return files;
}

bool is_sweep(const fs::path& file) { return pursuit::testing::read_file(file).find("[sweep]") != std::string::npos; }

int run(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(PURSUIT_BIN_DIR) + "/pursuit " + args + " > " + log.string() + " 2>&1";
  return std::system(cmd.c_str());
}

TEST(ExamplesTest, EverySweepFileChecksOut) {
  const pursuit::testing::TempFolder dir("pursuit-examples");
  int sweeps = 0;
  for (const fs::path& file : example_files()) {
    if (!is_sweep(file)) continue;
    ++sweeps;
    const fs::path log = dir.path() / "log";
    EXPECT_EQ(run("sweep --dry-run " + file.string() + " --out " + (dir.path() / "sweep").string(), log), 0)
        << file << ":\n" << pursuit::testing::read_file(log);
  }
  EXPECT_GE(sweeps, 10) << "the examples' sweep files were not found";
}

TEST(ExamplesTest, EveryExperimentFilePlaysARound) {
  const pursuit::testing::TempFolder dir("pursuit-examples");
  int configs = 0;
  for (const fs::path& file : example_files()) {
    if (is_sweep(file)) continue;
    ++configs;
    const fs::path log = dir.path() / "log";
    const fs::path out = dir.path() / ("run-" + std::to_string(configs));
    EXPECT_EQ(run("run --mode inprocess --config " + file.string() + " --rounds 1 --eval-rounds 0 --record none --fresh " +
                      "--no-progress --no-plot --out " + out.string() + " --qtable-dir " + (out / "q").string(),
                  log),
              0)
        << file << ":\n" << pursuit::testing::read_file(log);
    EXPECT_TRUE(fs::exists(out / "summary.json")) << file;
  }
  EXPECT_GE(configs, 3) << "the examples' experiment files were not found";
}

}  // namespace
