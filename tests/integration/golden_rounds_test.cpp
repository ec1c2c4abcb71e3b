// Speed work must not change results: a fixed 200-round in-process run gives exactly the
// rounds.csv and Q-tables committed under tests/data/golden. A change here means the chasers or
// the world decide differently (on purpose or not); a commit that means it says why and updates
// the files (the line to regenerate them is printed on failure).

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include "tests/support/cpu.hpp"
#include "tests/support/files.hpp"

namespace {
namespace fs = std::filesystem;

uint64_t fnv1a(const std::string& bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

class GoldenRoundsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("pursuit-golden-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // `pursuit run FLAGS` from the source folder into `out` (Q-tables in out/q), `env` before it;
  // fails the test unless it exits 0.
  void run_pursuit(const std::string& flags, const fs::path& out, const std::string& env = "") {
    const std::string cmd = std::string("cd ") + PURSUIT_SOURCE_DIR + " && " + env + PURSUIT_BIN_DIR +
                            "/pursuit run " + flags + " --out " + out.string() + " --qtable-dir " +
                            (out / "q").string() + " > " + (dir_ / "run.out").string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << pursuit::testing::read_file(dir_ / "run.out");
  }

  // Runs the fixed experiment `args` in-process and compares it with the golden files `name`.
  void expect_golden(const std::string& name, const std::string& args) {
    const fs::path out = dir_ / "run";
    const std::string flags = "--mode inprocess --rounds 200 --no-plot --no-progress " + args;
    ASSERT_NO_FATAL_FAILURE(run_pursuit(flags, out));
    const fs::path golden = fs::path(PURSUIT_SOURCE_DIR) / "tests" / "data" / "golden";
    const std::string regenerate = "regenerate: pursuit run " + flags +
                                   " --out DIR --qtable-dir DIR/q, then copy DIR/rounds.csv to " +
                                   (golden / (name + "-rounds.csv")).string() +
                                   " and the tables' FNV-1a 64 to " + name + "-qtables.txt";
    const std::string expected = pursuit::testing::read_file(golden / (name + "-rounds.csv"));
    ASSERT_FALSE(expected.empty()) << "missing golden file for " << name;
    EXPECT_EQ(pursuit::testing::read_file(out / "rounds.csv"), expected)
        << "rounds.csv changed (see " << out << "); " << regenerate;

    std::istringstream tables(pursuit::testing::read_file(golden / (name + "-qtables.txt")));
    std::string file;
    std::string hash;
    int count = 0;
    while (tables >> file >> hash) {
      const std::string bytes = pursuit::testing::read_file(out / "q" / file);
      ASSERT_FALSE(bytes.empty()) << file << " was not written";
      char got[17];
      std::snprintf(got, sizeof got, "%016llx", static_cast<unsigned long long>(fnv1a(bytes)));
      EXPECT_EQ(got, hash) << file << " changed; " << regenerate;
      count++;
    }
    EXPECT_EQ(count, 3) << "the golden list names every chaser's table";
  }

  fs::path dir_;
};

TEST_F(GoldenRoundsTest, PaperProfileSeedOneIsUnchanged) { expect_golden("paper-seed1", "--seed 1"); }

TEST_F(GoldenRoundsTest, ObstaclesSeedTwoIsUnchanged) {
  expect_golden("obstacles-seed2", "--seed 2 --config examples/obstacles.toml");
}

// A host whose CPU has no FMA and no AVX2 runs the same experiment to the same bits. glibc picks its
// libm code by CPU, and GLIBC_TUNABLES makes this machine pick the code such a host gets; with
// libm's sin, cos and atan2 the run below differed from round 9 on (bus/portable_math.hpp).
TEST_F(GoldenRoundsTest, AHostWithoutFmaGivesTheSameRun) {
  if (!pursuit::testing::cpu_has_fma()) GTEST_SKIP() << "this CPU has no FMA: both runs would take the same libm code";
  const std::string flags = "--mode inprocess --rounds 30 --seed 3 --eval-rounds 0 --record none --no-plot --no-progress";
  std::string outputs[2];
  for (int without_fma = 0; without_fma < 2; ++without_fma) {
    const fs::path out = dir_ / (without_fma ? "without-fma" : "default");
    ASSERT_NO_FATAL_FAILURE(run_pursuit(flags, out, without_fma ? pursuit::testing::kWithoutFmaEnv : ""));
    outputs[without_fma] = pursuit::testing::read_file(out / "rounds.csv");
    for (int chaser = 1; chaser <= 3; ++chaser) {
      outputs[without_fma] += pursuit::testing::read_file(out / "q" / ("chaser-" + std::to_string(chaser) + ".qtable"));
    }
  }
  ASSERT_GT(outputs[0].size(), 1000u);
  EXPECT_TRUE(outputs[0] == outputs[1]) << "rounds.csv or a Q-table differs without FMA; see " << dir_;
}

}  // namespace
