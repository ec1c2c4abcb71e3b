#pragma once
// The paper's per-robot "Q table document": one file per chaser, <dir>/chaser-<id>.qtable.
// Layout (all little endian): 48-byte header, then states x actions doubles, row-major.
//   0  magic "PURSUITQ"     8  u32 format version  12 u32 action count  16 u32 state count
//   20 u32 rounds trained   24 u64 state-space signature   32 u64 seed
//   40 u64 FNV-1a 64 checksum of bytes 0..39 and of the body
// Writes are atomic (temp file in the same folder, fsync, rename, fsync the folder), so a crash
// leaves either the old table or the new one. A failed load names the file and the reason and
// never modifies the file.

#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "agents/q_table.hpp"
#include "bus/atomic_file.hpp"

namespace pursuit::agents {

constexpr uint32_t kQTableFormatVersion = 1;
constexpr std::size_t kQTableHeaderBytes = 48;

/// What a Q-table file's header says.
struct QTableFileInfo {
  uint32_t version = 0;
  uint32_t action_count = 0;
  uint32_t state_count = 0;
  uint32_t rounds_trained = 0;
  uint64_t signature = 0;
  uint64_t seed = 0;
  uint64_t checksum = 0;
};

/// What a table must be to be used by this chaser.
struct QTableShape {
  uint64_t signature = 0;
  uint32_t actions = 0;
  uint32_t states = 0;
};

/// `<dir>/chaser-<id>.qtable`.
std::string qtable_path(const std::string& dir, int32_t robot_id);
/// The lock file beside table `path` that its one writer holds.
std::string qtable_lock_path(const std::string& path);
/// The temp file a save writes before renaming it over `path`.
std::string qtable_temp_path(const std::string& path);

/// Writes `table` (with its rounds trained) to `path` atomically. "" on success, else a one-line
/// error naming the file.
std::string save_qtable(const std::string& path, const QTable& table, uint64_t signature,
                        uint64_t seed);
/// Reads `path` into `*table` after checking magic, version, size, checksum, action count, state
/// count and signature against `expected`. "" on success; else a one-line error naming the file
/// and the reason, with `*table` unchanged. `info` (optional) gets the header when it could be
/// read.
std::string load_qtable(const std::string& path, const QTableShape& expected, QTable* table,
                        QTableFileInfo* info = nullptr);
/// load_qtable's checks on a file's bytes already read (`path` only names it in errors): the same
/// result and messages, without touching the file system (the Q-table fuzz target calls it).
std::string decode_qtable(const unsigned char* data, std::size_t size, const std::string& path,
                          const QTableShape& expected, QTable* table, QTableFileInfo* info = nullptr);
/// Renames `path` to the first free `<path>.bak-<n>` (n = 1, 2, ...): old tables are never deleted.
/// "" on success (`*backup` = the new name), else a one-line error.
std::string backup_qtable(const std::string& path, std::string* backup);
/// Backs up the tables of chasers 1..`chasers` in `dir` that exist, all or none: when one cannot be
/// moved, those already moved are put back, so that a fresh start never leaves a team of new and
/// old tables. "" on success, else a one-line error naming the chaser and its file.
std::string backup_team(const std::string& dir, int32_t chasers);

/// Where chasers keep their tables, and whether this run starts them afresh.
class QTableStore {
 public:
  /// Tables in `dir` (created if missing); an empty `dir` keeps tables in memory only. With
  /// `fresh`, an existing table is moved to a backup and a new one started.
  QTableStore(std::string dir, bool fresh) : dir_(std::move(dir)), fresh_(fresh) {}

  /// The table of chaser `robot_id`: loaded from its file, or (no file, fresh, or no dir) a new one
  /// randomised from (seed, robot_id) with `init_scale`. "" on success, else a one-line error. The
  /// file is locked (`<table>.lock`) for as long as this store lives: a second chaser of the same
  /// id on the same folder, or another run sharing it, is refused instead of saving over it.
  std::string open(int32_t robot_id, const QTableShape& shape, uint64_t seed, double init_scale,
                   QTable* table) const;
  /// Checks before any training what open() and the final save() will need: the folder can be
  /// created and takes a table-sized file (written and removed), and without `fresh` an existing
  /// table of `robot_id` loads. "" or a one-line error naming the folder or file. Changes nothing.
  std::string check(int32_t robot_id, const QTableShape& shape) const;
  /// Checks the folder takes `tables` tables of `shape` at once, as a team saving together does
  /// (each robot's save writes its whole table before renaming it over the old one). "" or a
  /// one-line error naming the folder and the room asked for. Changes nothing.
  std::string check_room(const QTableShape& shape, int32_t tables) const;
  /// Saves chaser `robot_id`'s table atomically (a no-op without a dir). "" or a one-line error.
  std::string save(int32_t robot_id, const QTable& table, uint64_t signature, uint64_t seed) const;

  const std::string& dir() const { return dir_; }
  bool fresh() const { return fresh_; }

 private:
  /// The folder part of check(): it can be created and takes `tables` tables of `shape` now.
  std::string check_folder(const QTableShape& shape, int32_t tables = 1) const;

  std::string dir_;
  bool fresh_ = false;
  // The tables this store opened, each locked for as long as the store lives: one writer a table.
  mutable std::map<int32_t, bus::FileLock> locks_;
};

}  // namespace pursuit::agents
