// bus/atomic_file: a whole file written, replaced, no temp file left behind, and errors that name
// the path.

#include "bus/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/support/files.hpp"

namespace pursuit::bus {
namespace {
namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  pursuit::testing::TempFolder folder_{"pursuit-atomic-file-test"};
  const fs::path& dir_ = folder_.path();
};

TEST_F(AtomicFileTest, WritesTheBytes) {
  const fs::path p = dir_ / "a.json";
  const std::string bytes = std::string("{\"x\": 1}\n") + '\0' + "tail";
  EXPECT_EQ(write_file_atomically(p.string(), bytes), "");
  EXPECT_EQ(pursuit::testing::read_file(p), bytes);
}

TEST_F(AtomicFileTest, ReplacesAnOlderFileAndLeavesNoTempFile) {
  const fs::path p = dir_ / "a.json";
  ASSERT_EQ(write_file_atomically(p.string(), "a much longer first version\n"), "");
  EXPECT_EQ(write_file_atomically(p.string(), "second\n"), "");
  EXPECT_EQ(pursuit::testing::read_file(p), "second\n");
  EXPECT_FALSE(fs::exists(atomic_temp_path(p.string())));
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1u);
}

TEST_F(AtomicFileTest, AReservedWriteFillsAndTrimsTheSpaceSetAside) {
  const fs::path p = dir_ / "summary.json";
  ASSERT_EQ(reserve_atomic_write(p.string(), 1 << 20), "");
  EXPECT_EQ(fs::file_size(atomic_temp_path(p.string())), 1u << 20);
  EXPECT_FALSE(fs::exists(p)) << "nothing is written until the write";
  EXPECT_EQ(write_file_atomically(p.string(), "{}\n"), "");
  EXPECT_EQ(pursuit::testing::read_file(p), "{}\n");
  EXPECT_FALSE(fs::exists(atomic_temp_path(p.string())));
  // A stale, longer temp file (a killed writer's) is trimmed too.
  ASSERT_EQ(write_file_atomically(atomic_temp_path(p.string()), std::string(5000, 'x')), "");
  EXPECT_EQ(write_file_atomically(p.string(), "short\n"), "");
  EXPECT_EQ(pursuit::testing::read_file(p), "short\n");
}

TEST_F(AtomicFileTest, AReservationThatCannotBeMadeNamesTheFileAndLeavesNone) {
  const fs::path p = dir_ / "no-such-folder" / "summary.json";
  EXPECT_EQ(reserve_atomic_write(p.string(), 10).rfind(atomic_temp_path(p.string()) + ": cannot create: ", 0), 0u);
}

TEST_F(AtomicFileTest, ARecordFileHoldsItsRecordsInOrderAndStartsEmpty) {
  const fs::path p = dir_ / "rounds.csv";
  ASSERT_EQ(write_file_atomically(p.string(), "an earlier run\n"), "");
  RecordFile f;
  EXPECT_FALSE(f.is_open());
  ASSERT_EQ(f.open(p.string()), "");
  EXPECT_EQ(f.append("a,b\n"), "");
  EXPECT_EQ(f.append("1,2\n"), "");
  EXPECT_EQ(pursuit::testing::read_file(p), "a,b\n1,2\n") << "each record is on disk once appended";
  EXPECT_EQ(f.close(), "");
  EXPECT_FALSE(f.is_open());
  EXPECT_EQ(f.append("3,4\n"), p.string() + ": cannot write: Bad file descriptor");
  const fs::path missing = dir_ / "no-such-folder" / "rounds.csv";
  EXPECT_EQ(f.open(missing.string()), missing.string() + ": cannot write: No such file or directory");
}

TEST_F(AtomicFileTest, MissingFolderGivesAnErrorNamingThePath) {
  const fs::path p = dir_ / "no-such-folder" / "a.json";
  const std::string err = write_file_atomically(p.string(), "x");
  EXPECT_EQ(err.rfind(p.string(), 0), 0u) << err;
  EXPECT_NE(err.find("No such file or directory"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(p));
}

TEST_F(AtomicFileTest, FailedRenameLeavesTheOldFileAndNoTempFile) {
  // A folder where the file should be: the rename cannot replace it.
  const fs::path p = dir_ / "taken";
  fs::create_directories(p / "inside");
  const std::string err = write_file_atomically(p.string(), "x");
  EXPECT_NE(err.find(p.string() + ": cannot rename temp file over"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(atomic_temp_path(p.string())));
  EXPECT_TRUE(fs::is_directory(p / "inside"));
}

}  // namespace
}  // namespace pursuit::bus
