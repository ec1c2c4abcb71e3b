#include "agents/q_table_file.hpp"

#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <limits>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "tests/support/files.hpp"

namespace pursuit::agents {
namespace {

namespace fs = std::filesystem;

std::vector<char> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A fresh folder per test, removed afterwards.
class QTableFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = (fs::temp_directory_path() /
            ("pursuit-qtable-" + std::to_string(::getpid()) + "-" + std::to_string(rd())))
               .string();
    fs::create_directories(dir_);
    table_ = QTable(20, 9);
    table_.randomize(11, 1, 0.5);
    table_.at(3, 4) = -1.25e-7;
    table_.set_rounds_trained(1234);
    path_ = qtable_path(dir_, 1);
    ASSERT_EQ(save_qtable(path_, table_, kSignature, 99), "");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Loads path_ with a wrong table shape or a damaged file; checks the error and the file.
  void expect_load_error(const QTableShape& shape, const std::string& reason) {
    const std::vector<char> before = read_bytes(path_);
    QTable out(1, 1);
    out.at(0, 0) = 42.0;
    const std::string err = load_qtable(path_, shape, &out);
    EXPECT_NE(err.find(path_), std::string::npos) << err;
    EXPECT_NE(err.find(reason), std::string::npos) << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
    EXPECT_EQ(read_bytes(path_), before);  // a failed load never touches the file
    EXPECT_EQ(out.states(), 1u);           // nor the table
    EXPECT_EQ(out.at(0, 0), 42.0);
  }

  static constexpr uint64_t kSignature = 0x1234abcd5678ef00ULL;
  const QTableShape shape_{kSignature, 9, 20};
  std::string dir_;
  std::string path_;
  QTable table_;
};

TEST_F(QTableFileTest, RoundTripKeepsEveryBitAndHeader) {
  QTable out;
  QTableFileInfo info;
  ASSERT_EQ(load_qtable(path_, shape_, &out, &info), "");
  EXPECT_EQ(out.values(), table_.values());
  EXPECT_EQ(out.rounds_trained(), 1234u);
  EXPECT_EQ(info.version, kQTableFormatVersion);
  EXPECT_EQ(info.signature, kSignature);
  EXPECT_EQ(info.seed, 99u);
  EXPECT_EQ(info.action_count, 9u);
  EXPECT_EQ(info.state_count, 20u);
  EXPECT_EQ(fs::file_size(path_), kQTableHeaderBytes + 20u * 9u * 8u);
  EXPECT_FALSE(fs::exists(qtable_temp_path(path_)));
  EXPECT_EQ(path_, dir_ + "/chaser-1.qtable");
}

TEST_F(QTableFileTest, BodyIsLittleEndianDoubles) {
  const std::vector<char> bytes = read_bytes(path_);
  double first = 0.0;
  uint64_t bits = 0;
  for (int i = 0; i < 8; ++i) {
    bits |= static_cast<uint64_t>(static_cast<unsigned char>(bytes[kQTableHeaderBytes + i]))
            << (8 * i);
  }
  std::memcpy(&first, &bits, 8);
  EXPECT_EQ(first, table_.at(0, 0));
  EXPECT_EQ(std::string(bytes.data(), 8), "PURSUITQ");
}

TEST_F(QTableFileTest, TruncatedFileIsAnError) {
  std::vector<char> bytes = read_bytes(path_);
  bytes.resize(bytes.size() - 5);
  write_bytes(path_, bytes);
  expect_load_error(shape_, "truncated");
  bytes.resize(20);
  write_bytes(path_, bytes);
  expect_load_error(shape_, "truncated");
}

TEST_F(QTableFileTest, EmptyFileIsAnError) {
  write_bytes(path_, {});
  expect_load_error(shape_, "empty");
}

TEST_F(QTableFileTest, FlippedByteIsAChecksumError) {
  std::vector<char> bytes = read_bytes(path_);
  bytes[kQTableHeaderBytes + 77] = static_cast<char>(bytes[kQTableHeaderBytes + 77] ^ 0x10);
  write_bytes(path_, bytes);
  expect_load_error(shape_, "checksum");
}

TEST_F(QTableFileTest, FlippedHeaderByteIsAChecksumError) {
  std::vector<char> bytes = read_bytes(path_);
  bytes[20] = static_cast<char>(bytes[20] ^ 0x01);  // rounds trained
  write_bytes(path_, bytes);
  expect_load_error(shape_, "checksum");
}

TEST_F(QTableFileTest, WrongMagicIsAnError) {
  std::vector<char> bytes = read_bytes(path_);
  bytes[0] = 'X';
  write_bytes(path_, bytes);
  expect_load_error(shape_, "magic");
}

TEST_F(QTableFileTest, WrongVersionIsAnError) {
  std::vector<char> bytes = read_bytes(path_);
  bytes[8] = 7;
  write_bytes(path_, bytes);
  expect_load_error(shape_, "version 7");
}

TEST_F(QTableFileTest, WrongSignatureIsAnError) {
  expect_load_error({kSignature ^ 1, 9, 20}, "signature");
}

TEST_F(QTableFileTest, WrongActionCountIsAnError) {
  expect_load_error({kSignature, 7, 20}, "9 actions");
}

TEST_F(QTableFileTest, WrongStateCountIsAnError) {
  expect_load_error({kSignature, 9, 21}, "20 states");
}

TEST_F(QTableFileTest, MissingFileIsAnErrorNamingIt) {
  QTable out;
  const std::string err = load_qtable(dir_ + "/chaser-9.qtable", shape_, &out);
  EXPECT_NE(err.find("chaser-9.qtable"), std::string::npos) << err;
}

TEST_F(QTableFileTest, CrashBetweenWriteAndRenameLeavesTheOldTable) {
  // A save that died after writing its temp file: a half-written temp, never renamed.
  const std::vector<char> half(100, '\x5a');
  write_bytes(qtable_temp_path(path_), half);
  QTable out;
  ASSERT_EQ(load_qtable(path_, shape_, &out), "");
  EXPECT_EQ(out.values(), table_.values());
  // And the next save replaces the stale temp file.
  table_.at(0, 0) = 5.0;
  ASSERT_EQ(save_qtable(path_, table_, kSignature, 99), "");
  ASSERT_EQ(load_qtable(path_, shape_, &out), "");
  EXPECT_EQ(out.at(0, 0), 5.0);
  EXPECT_FALSE(fs::exists(qtable_temp_path(path_)));
}

TEST_F(QTableFileTest, SaveIntoAMissingFolderIsAnError) {
  const std::string err = save_qtable(dir_ + "/no/such/chaser-1.qtable", table_, kSignature, 1);
  EXPECT_NE(err.find("no/such"), std::string::npos) << err;
}

TEST_F(QTableFileTest, StoreLoadsAnExistingTable) {
  const QTableStore store(dir_, false);
  QTable out;
  ASSERT_EQ(store.open(1, shape_, 5, 0.01, &out), "");
  EXPECT_EQ(out.values(), table_.values());
  EXPECT_EQ(out.rounds_trained(), 1234u);
}

TEST_F(QTableFileTest, StoreStartsNewWhenNoFile) {
  const QTableStore store(dir_ + "/sub", false);
  QTable out;
  ASSERT_EQ(store.open(2, shape_, 5, 0.01, &out), "");
  QTable expected(20, 9);
  expected.randomize(5, 2, 0.01);
  EXPECT_EQ(out.values(), expected.values());
  EXPECT_EQ(out.rounds_trained(), 0u);
  ASSERT_EQ(store.save(2, out, kSignature, 5), "");
  EXPECT_TRUE(fs::exists(dir_ + "/sub/chaser-2.qtable"));
}

TEST_F(QTableFileTest, StoreFreshBacksUpAndNeverDeletes) {
  const QTableStore store(dir_, true);
  const std::vector<char> original = read_bytes(path_);
  QTable out;
  ASSERT_EQ(store.open(1, shape_, 5, 0.01, &out), "");
  EXPECT_EQ(out.rounds_trained(), 0u);
  EXPECT_FALSE(fs::exists(path_));
  EXPECT_EQ(read_bytes(path_ + ".bak-1"), original);
  ASSERT_EQ(store.save(1, out, kSignature, 5), "");
  ASSERT_EQ(store.open(1, shape_, 5, 0.01, &out), "");
  EXPECT_TRUE(fs::exists(path_ + ".bak-2"));
  EXPECT_EQ(read_bytes(path_ + ".bak-1"), original);
}

// One writer a table: a second store (a second chaser of the same id, another run sharing the
// folder) cannot open a table the first has open, and check() says so before a run starts; the
// table is free again once the first store is gone.
TEST_F(QTableFileTest, ATableOpenInOneStoreIsRefusedToAnother) {
  QTable out;
  std::string held;
  {
    const QTableStore first(dir_, false);
    ASSERT_EQ(first.open(1, shape_, 5, 0.01, &out), "");
    ASSERT_EQ(first.open(1, shape_, 5, 0.01, &out), "");  // the same store may open it again
    const QTableStore second(dir_, false);
    const std::string why = path_ + ": in use (held by pid " + std::to_string(::getpid()) + "): another chaser 1 on "
                            "this folder, or another run sharing it (--qtable-dir)";
    EXPECT_EQ(second.open(1, shape_, 5, 0.01, &out), why);
    EXPECT_EQ(second.check(1, shape_), why);
    EXPECT_EQ(QTableStore(dir_, true).check(1, shape_), why);  // --fresh would move it from under its writer
    EXPECT_EQ(second.open(2, shape_, 5, 0.01, &out), "");  // another id is another table
  }
  const QTableStore later(dir_, false);
  EXPECT_EQ(later.open(1, shape_, 5, 0.01, &out), "");
}

TEST_F(QTableFileTest, StoreReportsABadTable) {
  write_bytes(path_, {'x'});
  const QTableStore store(dir_, false);
  QTable out;
  const std::string err = store.open(1, shape_, 5, 0.01, &out);
  EXPECT_NE(err.find(path_), std::string::npos) << err;
}

TEST_F(QTableFileTest, StoreWithoutFolderKeepsTablesInMemory) {
  const QTableStore store("", false);
  QTable out;
  ASSERT_EQ(store.open(1, shape_, 5, 0.01, &out), "");
  EXPECT_EQ(out.states(), 20u);
  EXPECT_EQ(store.save(1, out, kSignature, 5), "");
}

TEST_F(QTableFileTest, NonFiniteValueWithAValidChecksumIsAnError) {
  // The checksum only says the bytes are the ones saved: a table of NaNs is still refused.
  table_.at(7, 2) = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(save_qtable(path_, table_, kSignature, 99), "");
  expect_load_error(shape_, "is not finite");
  table_.at(7, 2) = std::numeric_limits<double>::infinity();
  ASSERT_EQ(save_qtable(path_, table_, kSignature, 99), "");
  expect_load_error(shape_, "(state 7, action 2) is not finite");
}

TEST_F(QTableFileTest, HeaderWhoseSizeWrapsAroundIsAnError) {
  // 2^30 states x 2^31 actions x 8 bytes is 2^64, which wrapped to an empty body: the 48-byte
  // header alone "matched" (with its checksum right), and the load tried to allocate 2^61 values.
  std::vector<unsigned char> h(kQTableHeaderBytes, 0);
  std::memcpy(h.data(), "PURSUITQ", 8);
  auto put = [&](std::size_t at, uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) h[at + i] = static_cast<unsigned char>(v >> (8 * i));
  };
  put(8, kQTableFormatVersion, 4);
  put(12, 1u << 31, 4);
  put(16, 1u << 30, 4);
  put(24, kSignature, 8);
  uint64_t sum = 0xcbf29ce484222325ULL;  // FNV-1a 64 of bytes 0..39 (there is no body)
  for (std::size_t i = 0; i < 40; ++i) sum = (sum ^ h[i]) * 0x100000001b3ULL;
  put(40, sum, 8);
  QTable out(1, 1);
  const std::string err = decode_qtable(h.data(), h.size(), "huge.qtable",
                                        QTableShape{kSignature, 1u << 31, 1u << 30}, &out);
  EXPECT_EQ(err, "huge.qtable: Q-table header claims 1073741824 x 2147483648 values, more than any "
                 "file holds");
  EXPECT_EQ(out.states(), 1u);
}

TEST_F(QTableFileTest, FifoIsRefusedWithoutBlocking) {
  fs::remove(path_);
  ASSERT_EQ(::mkfifo(path_.c_str(), 0644), 0);
  QTable out;
  const std::string err = load_qtable(path_, shape_, &out);  // would block forever on a plain open
  EXPECT_NE(err.find(path_ + ": not a regular file"), std::string::npos) << err;
  EXPECT_EQ(QTableStore(dir_, false).check(1, shape_).find(path_), 0u);
}

TEST_F(QTableFileTest, StoreCheckLoadsTheTableAndLeavesNothingBehind) {
  const QTableStore store(dir_, false);
  EXPECT_EQ(store.check(1, shape_), "");
  EXPECT_EQ(store.check(2, shape_), "");  // no table yet: fine
  write_bytes(qtable_path(dir_, 2), {'x'});
  const std::string err = store.check(2, shape_);
  EXPECT_EQ(err.find(qtable_path(dir_, 2)), 0u) << err;
  EXPECT_EQ(QTableStore(dir_, true).check(2, shape_), "");  // fresh: the old file is only backed up
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"chaser-1.qtable", "chaser-2.qtable"}));  // no probe left
}

// A fresh start moves the whole team's tables to backups, and chasers without a table are skipped.
TEST_F(QTableFileTest, BackupTeamMovesEveryTableThere) {
  ASSERT_EQ(save_qtable(qtable_path(dir_, 3), table_, kSignature, 99), "");
  const std::vector<char> one = read_bytes(qtable_path(dir_, 1));
  EXPECT_EQ(backup_team(dir_, 3), "");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"chaser-1.qtable.bak-1", "chaser-3.qtable.bak-1"}));
  EXPECT_EQ(read_bytes(qtable_path(dir_, 1) + ".bak-1"), one);
  EXPECT_EQ(backup_team(dir_, 3), "");  // nothing left to move
}

// One table that cannot be moved (immutable) leaves every table where it was: a team of new and
// old tables would train on nonsense, and the error names the chaser and the file.
TEST_F(QTableFileTest, BackupTeamIsAllOrNone) {
  for (int id = 2; id <= 3; ++id) ASSERT_EQ(save_qtable(qtable_path(dir_, id), table_, kSignature, 99), "");
  const std::string stuck = qtable_path(dir_, 2);
  if (!pursuit::testing::set_immutable(stuck, true)) GTEST_SKIP() << "cannot make " << stuck << " immutable here";
  const std::vector<char> one = read_bytes(qtable_path(dir_, 1));
  const std::string err = backup_team(dir_, 3);
  pursuit::testing::set_immutable(stuck, false);
  EXPECT_EQ(err, "chaser 2: " + stuck + ": cannot back up Q-table: Operation not permitted; no table was replaced");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"chaser-1.qtable", "chaser-2.qtable", "chaser-3.qtable"}));
  EXPECT_EQ(read_bytes(qtable_path(dir_, 1)), one);  // chaser 1's, moved first, is back as it was
}

TEST_F(QTableFileTest, StoreCheckRefusesAFileAsFolder) {
  const QTableStore store(path_, false);  // a Q-table file given as the folder
  const std::string err = store.check(1, shape_);
  EXPECT_EQ(err, path_ + ": not a folder (Q-table folder)");
}

TEST_F(QTableFileTest, StoreCheckRefusesAnUnwritableFolder) {
  if (::geteuid() == 0) GTEST_SKIP() << "root writes into read-only folders";
  const std::string ro = dir_ + "/ro";
  fs::create_directories(ro);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  const std::string err = QTableStore(ro, false).check(1, shape_);
  fs::permissions(ro, fs::perms::owner_all);
  EXPECT_EQ(err.find(ro + ": Q-table folder is not writable"), 0u) << err;
}

TEST_F(QTableFileTest, StoreCheckRefusesAFolderThatCannotBeCreated) {
  const std::string err = QTableStore("/proc/pursuit-no-such/q", false).check(1, shape_);
  EXPECT_NE(err.find("/proc/pursuit-no-such: cannot create folder"), std::string::npos) << err;
}

TEST_F(QTableFileTest, StoreCheckRefusesAFullFolder) {
  // A tiny tmpfs needs root (mount); without it the full-disk case is left to /dev/full tests.
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to mount a tiny tmpfs";
  const std::string mnt = dir_ + "/full";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=4k") != 0) GTEST_SKIP() << "cannot mount tmpfs";
  const QTableShape big{kSignature, 9, 2000};  // 144 KB: more than the 4 KB folder takes
  const std::string err = QTableStore(mnt, false).check(1, big);
  ::umount(mnt.c_str());
  EXPECT_EQ(err.find(mnt + ": cannot write a Q-table into the folder"), 0u) << err;
}

// Room for one table is not room for the team, which saves together at the end: check_room asks
// for all of them at once, names the room it asked for, and leaves nothing behind.
TEST_F(QTableFileTest, StoreCheckRoomAsksForTheWholeTeam) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to mount a tiny tmpfs";
  const std::string mnt = dir_ + "/small";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=256k") != 0) GTEST_SKIP() << "cannot mount tmpfs";
  const QTableShape shape{kSignature, 9, 1500};  // 108,048 bytes a table: two fit in 256 KB, three do not
  const QTableStore store(mnt, false);
  const std::string one = store.check(1, shape);
  const std::string two = store.check_room(shape, 2);
  const std::string three = store.check_room(shape, 3);
  const bool empty_after = fs::is_empty(mnt);
  ::umount(mnt.c_str());
  EXPECT_EQ(one, "");
  EXPECT_EQ(two, "");
  EXPECT_EQ(three.find(mnt + ": cannot write a Q-table into the folder ("), 0u) << three;
  EXPECT_NE(three.find("No space left on device); the 3 chasers' tables take 3 x 108048 bytes"), std::string::npos)
      << three;
  EXPECT_TRUE(empty_after);  // no probe left
}

}  // namespace
}  // namespace pursuit::agents
