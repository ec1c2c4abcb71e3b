// The system's central promise: the same config and seed give byte-identical rounds.csv whether the
// robots run in one process over LocalBus or as five processes over Fast DDS, with or without
// injected faults; and a distributed run leaves no Fast DDS files behind.

#include <gtest/gtest.h>

#include "tests/support/files.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include <sqlite3.h>

#include "tests/support/cpu.hpp"
#include "tests/support/domains.hpp"
#include "tools/launcher.hpp"

namespace {
namespace fs = std::filesystem;

std::string read(const fs::path& p) { return pursuit::testing::read_file(p); }

// Every row of a recording's tables as text, in key order ("" if there is no recording); not the
// config and experiment id, which name the mode.
std::string dump_recording(const fs::path& file) {
  if (!fs::exists(file)) return "";
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    return "cannot open " + file.string();
  }
  std::string out;
  for (const char* sql : {"SELECT * FROM rounds ORDER BY round", "SELECT * FROM robots ORDER BY round, cycle, robot",
                          "SELECT key, value FROM meta WHERE key NOT IN ('config', 'experiment_id') ORDER BY key"}) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, sql, -1, &st, nullptr) != SQLITE_OK) {
      out += std::string("bad query: ") + sqlite3_errmsg(db);
      continue;
    }
    while (sqlite3_step(st) == SQLITE_ROW) {
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        const unsigned char* t = sqlite3_column_text(st, c);
        out += t ? reinterpret_cast<const char*>(t) : "NULL";
        out += c + 1 < sqlite3_column_count(st) ? "," : "\n";
      }
    }
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return out;
}

class ModesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pursuit-modes-" + std::to_string(::getpid()) + "-" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  // Runs `pursuit run` with `args` in `mode` into dir_/mode; returns its exit code.
  int run(const std::string& mode, const std::string& args) {
    const int domain = domain_;
    const fs::path out = dir_ / mode;
    const std::string env = mode == "distributed" ? distributed_env_ : "";
    const std::string cmd = env + std::string(PURSUIT_BIN_DIR) + "/pursuit run --mode " + mode + " --out " +
                            out.string() + " --qtable-dir " + (out / "q").string() + " --domain " +
                            std::to_string(domain) + " --no-progress --no-plot " + args + " > " +
                            (dir_ / (mode + ".out")).string() + " 2>&1";
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
  }
  nlohmann::json summary(const std::string& mode) {
    return nlohmann::json::parse(read(dir_ / mode / "summary.json"));
  }
  void expect_same_rounds(const std::string& args) {
    domain_ = pursuit::testing::lease_domain();
    const auto shm_before = pursuit::tools::domain_port_files(domain_);
    ASSERT_EQ(run("inprocess", args), 0) << read(dir_ / "inprocess.out");
    ASSERT_EQ(run("distributed", args), 0) << read(dir_ / "distributed.out");
    const std::string a = read(dir_ / "inprocess" / "rounds.csv");
    const std::string b = read(dir_ / "distributed" / "rounds.csv");
    ASSERT_GT(std::count(a.begin(), a.end(), '\n'), 3) << "the run must have rounds";
    EXPECT_EQ(a, b) << "rounds.csv differs between the modes (see " << dir_ << ")";
    EXPECT_EQ(read(dir_ / "inprocess" / "q" / "chaser-1.qtable"), read(dir_ / "distributed" / "q" / "chaser-1.qtable"))
        << "the learned Q-tables differ";
    const std::string rec = dump_recording(dir_ / "inprocess" / "recording.sqlite");
    EXPECT_EQ(rec, dump_recording(dir_ / "distributed" / "recording.sqlite")) << "the recordings differ";
    if (expect_recording_) {
      EXPECT_GT(std::count(rec.begin(), rec.end(), '\n'), 100) << "nothing was recorded";
    }
    // Nothing of this run's domain may remain (other tests may be running beside this one).
    for (const std::string& f : pursuit::tools::domain_port_files(domain_)) {
      EXPECT_TRUE(shm_before.count(f)) << "left in /dev/shm: " << f;
    }
  }
  fs::path dir_;
  int domain_ = 0;
  bool expect_recording_ = true;
  std::string distributed_env_;  // "NAME=VALUE " before the distributed run's command
};

TEST_F(ModesTest, DistributedEqualsInProcess) {
  expect_same_rounds("--rounds 6 --seed 11 --eval-rounds 2 --set world.max_cycles=120 --set run.checkpoints=\\\"3,6\\\"");
}

TEST_F(ModesTest, DistributedEqualsInProcessUnderInjectedFaults) {
  expect_same_rounds("--rounds 5 --seed 12 --eval-rounds 0 --record all --set world.max_cycles=100 --loss report=0.3 "
                     "--dup action=0.1 --loss obs:0-2=0.1 --delay report:1-3=2");
  for (const char* mode : {"inprocess", "distributed"}) {
    const nlohmann::json s = summary(mode);
    EXPECT_TRUE(s["deterministic"].get<bool>()) << mode << ": injected faults must never wait for a deadline";
    EXPECT_GT(s["counters"]["faults"]["dropped"].get<uint64_t>(), 50u) << mode;
    EXPECT_GT(s["counters"]["faults"]["delayed"].get<uint64_t>(), 50u) << mode;
    EXPECT_GT(s["counters"]["faults"]["duplicated"].get<uint64_t>(), 10u) << mode;
  }
  EXPECT_EQ(summary("inprocess")["counters"]["faults"], summary("distributed")["counters"]["faults"])
      << "the same faults, decided by the same hash, in one process or five";
}

// Fast DDS data-sharing serves the best-effort per-cycle topics of one host from the writer's shared
// memory (bus.data_sharing, on by default): a volatile reader skips whatever the writer's pool held
// when the reader matched it, so a sample written before both ends had matched is never delivered
// (ReaderPool::init_shared_segment in 2.9.1). The hand-shake waits for both ends; then nothing may be
// lost, and the run equals the in-process one.
TEST_F(ModesTest, DistributedBestEffortWithDataSharingEqualsInProcess) {
  expect_same_rounds("--rounds 6 --seed 13 --eval-rounds 2 --set world.max_cycles=120 --set run.checkpoints=\\\"3,6\\\" "
                     "--set bus.profile=best_effort --set bus.data_sharing=true");
  EXPECT_TRUE(summary("distributed")["deterministic"].get<bool>()) << "a deadline expired: a sample was lost";
}

// Robots on computers of other CPUs: the world and every robot of the distributed run take the libm
// code of a CPU without FMA and AVX2 (GLIBC_TUNABLES), the in-process run this CPU's. With libm's
// trigonometry the two differed from round 9 on; the run's math is bus/portable_math.hpp now.
TEST_F(ModesTest, DistributedOnCpusWithoutFmaEqualsInProcess) {
  if (!pursuit::testing::cpu_has_fma()) GTEST_SKIP() << "this CPU has no FMA: both runs would take the same libm code";
  distributed_env_ = pursuit::testing::kWithoutFmaEnv;
  expect_recording_ = false;
  expect_same_rounds("--rounds 12 --seed 3 --eval-rounds 0 --record none");
  for (int chaser = 2; chaser <= 3; ++chaser) {
    const std::string table = "chaser-" + std::to_string(chaser) + ".qtable";
    EXPECT_EQ(read(dir_ / "inprocess" / "q" / table), read(dir_ / "distributed" / "q" / table)) << table << " differs";
  }
}

}  // namespace
