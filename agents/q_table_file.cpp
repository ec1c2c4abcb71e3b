#include "agents/q_table_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include "bus/atomic_file.hpp"

namespace pursuit::agents {
namespace {

constexpr char kMagic[8] = {'P', 'U', 'R', 'S', 'U', 'I', 'T', 'Q'};
constexpr uint64_t kFnvOffset = 0xcbf29ce484222325ULL;
constexpr uint64_t kFnvPrime = 0x100000001b3ULL;

uint64_t fnv1a(uint64_t h, const unsigned char* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= kFnvPrime;
  }
  return h;
}

void put_u32(unsigned char* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
void put_u64(unsigned char* p, uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
uint32_t get_u32(const unsigned char* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(p[i]) << (8 * i);
  return v;
}
uint64_t get_u64(const unsigned char* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p[i]) << (8 * i);
  return v;
}

std::string sys_error(const std::string& path, const std::string& what) {
  return path + ": " + what + ": " + std::strerror(errno);
}

std::string hex(uint64_t v) {
  std::ostringstream out;
  out << "0x" << std::hex << v;
  return out.str();
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

std::string dir_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string make_dirs(const std::string& dir) {
  struct stat st {};
  if (!dir.empty() && ::stat(dir.c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) {
    return dir + ": not a folder (Q-table folder)";
  }
  if (dir.empty() || exists(dir)) return "";
  const std::string parent = dir_of(dir);
  if (parent != dir) {
    const std::string err = make_dirs(parent);
    if (!err.empty()) return err;
  }
  if (::mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST)
    return sys_error(dir, "cannot create folder");
  return "";
}

// Writes and removes a file of `bytes` bytes in `dir`, as saves write tables: the folder takes them
// now, not only at the final save. The space is reserved with fallocate where the file system can
// (no data written: a team of large tables is probed in no time), else written in zeros, 1 MiB at a
// time (a large probe never needs its size in memory).
std::string probe_writable(const std::string& dir, std::size_t bytes) {
  std::string name = dir + "/.qtable-probe-XXXXXX";
  std::vector<char> templ(name.begin(), name.end());
  templ.push_back('\0');
  const int fd = ::mkstemp(templ.data());
  if (fd < 0) return sys_error(dir, "Q-table folder is not writable");
  name.assign(templ.data());
  std::string failed;
  const int reserved = bytes > 0 ? ::posix_fallocate(fd, 0, static_cast<off_t>(bytes)) : 0;
  if (reserved == ENOSPC || reserved == EFBIG || reserved == EDQUOT) {
    failed = name + ": cannot write: " + std::strerror(reserved);
  } else if (reserved != 0) {
    const std::vector<char> zeros(std::min<std::size_t>(bytes, std::size_t{1} << 20), '\0');
    for (std::size_t done = 0; done < bytes && failed.empty();) {
      const ssize_t n = ::write(fd, zeros.data(), std::min(zeros.size(), bytes - done));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) failed = sys_error(name, "cannot write");
      else done += static_cast<std::size_t>(n);
    }
    if (failed.empty() && ::fsync(fd) != 0) failed = sys_error(name, "cannot write");  // NFS says ENOSPC here
  }
  if (::close(fd) != 0 && failed.empty()) failed = sys_error(name, "cannot write");
  ::unlink(name.c_str());
  return failed.empty() ? "" : dir + ": cannot write a Q-table into the folder (" + failed + ")";
}

}  // namespace

std::string qtable_path(const std::string& dir, int32_t robot_id) {
  return dir + "/chaser-" + std::to_string(robot_id) + ".qtable";
}

std::string qtable_temp_path(const std::string& path) { return bus::atomic_temp_path(path); }

std::string save_qtable(const std::string& path, const QTable& table, uint64_t signature,
                        uint64_t seed) {
  const std::vector<double>& values = table.values();
  std::vector<unsigned char> bytes(kQTableHeaderBytes + values.size() * 8);
  unsigned char* h = bytes.data();
  std::memcpy(h, kMagic, 8);
  put_u32(h + 8, kQTableFormatVersion);
  put_u32(h + 12, table.actions());
  put_u32(h + 16, table.states());
  put_u32(h + 20, table.rounds_trained());
  put_u64(h + 24, signature);
  put_u64(h + 32, seed);
  for (std::size_t i = 0; i < values.size(); ++i) {
    uint64_t bits = 0;
    std::memcpy(&bits, &values[i], 8);
    put_u64(h + kQTableHeaderBytes + 8 * i, bits);
  }
  uint64_t sum = fnv1a(kFnvOffset, h, 40);
  sum = fnv1a(sum, h + kQTableHeaderBytes, bytes.size() - kQTableHeaderBytes);
  put_u64(h + 40, sum);

  return bus::write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

std::string load_qtable(const std::string& path, const QTableShape& expected, QTable* table,
                        QTableFileInfo* info) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; anything but a regular file is refused.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return sys_error(path, "cannot open Q-table");
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const std::string err = sys_error(path, "cannot stat Q-table");
    ::close(fd);
    return err;
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return path + ": not a regular file (a Q-table must be a plain file)";
  }
  std::vector<unsigned char> bytes;
  unsigned char chunk[65536];
  for (;;) {
    const ssize_t r = ::read(fd, chunk, sizeof chunk);
    if (r < 0) {
      if (errno == EINTR) continue;
      const std::string err = sys_error(path, "cannot read Q-table");
      ::close(fd);
      return err;
    }
    if (r == 0) break;
    bytes.insert(bytes.end(), chunk, chunk + r);
  }
  ::close(fd);
  return decode_qtable(bytes.data(), bytes.size(), path, expected, table, info);
}

std::string decode_qtable(const unsigned char* data, std::size_t size, const std::string& path,
                          const QTableShape& expected, QTable* table, QTableFileInfo* info) {
  const std::string where = path + ": ";
  if (size == 0) return where + "empty Q-table file";
  if (size < kQTableHeaderBytes) {
    return where + "truncated Q-table header (" + std::to_string(size) + " bytes, need " +
           std::to_string(kQTableHeaderBytes) + ")";
  }
  const unsigned char* h = data;
  if (std::memcmp(h, kMagic, 8) != 0) return where + "not a Q-table file (bad magic)";
  QTableFileInfo head;
  head.version = get_u32(h + 8);
  head.action_count = get_u32(h + 12);
  head.state_count = get_u32(h + 16);
  head.rounds_trained = get_u32(h + 20);
  head.signature = get_u64(h + 24);
  head.seed = get_u64(h + 32);
  head.checksum = get_u64(h + 40);
  if (info) *info = head;
  if (head.version != kQTableFormatVersion) {
    return where + "Q-table format version " + std::to_string(head.version) +
           ", this build reads " + std::to_string(kQTableFormatVersion);
  }
  const uint64_t cells = static_cast<uint64_t>(head.action_count) * head.state_count;
  // 2^31 x 2^30 cells of 8 bytes wrap to 0: such a header "matched" a 48-byte file, and the load
  // then tried to allocate 2^61 doubles (tests/fuzz/corpus/qtable/crash-size-overflow).
  if (cells > (std::numeric_limits<uint64_t>::max() - kQTableHeaderBytes) / 8) {
    return where + "Q-table header claims " + std::to_string(head.state_count) + " x " +
           std::to_string(head.action_count) + " values, more than any file holds";
  }
  const uint64_t want = kQTableHeaderBytes + cells * 8;
  if (size != want) {
    return where + (size < want ? "truncated Q-table (" : "Q-table has trailing bytes (") +
           std::to_string(size) + " bytes, header says " + std::to_string(want) + ")";
  }
  uint64_t sum = fnv1a(kFnvOffset, h, 40);
  sum = fnv1a(sum, h + kQTableHeaderBytes, size - kQTableHeaderBytes);
  if (sum != head.checksum) {
    return where + "Q-table checksum mismatch (file corrupted: " + hex(sum) +
           " != " + hex(head.checksum) + ")";
  }
  if (head.action_count != expected.actions) {
    return where + "Q-table has " + std::to_string(head.action_count) +
           " actions, this chaser has " + std::to_string(expected.actions) +
           " (chaser.advanced differs?)";
  }
  if (head.state_count != expected.states) {
    return where + "Q-table has " + std::to_string(head.state_count) + " states, this chaser has " +
           std::to_string(expected.states) + " (the state grid changed)";
  }
  if (head.signature != expected.signature) {
    return where + "Q-table state-space signature " + hex(head.signature) + " != this chaser's " +
           hex(expected.signature) + " (the state grid changed)";
  }
  QTable loaded(head.state_count, head.action_count);
  std::vector<double>& values = loaded.values();
  for (std::size_t i = 0; i < values.size(); ++i) {
    const uint64_t bits = get_u64(h + kQTableHeaderBytes + 8 * i);
    std::memcpy(&values[i], &bits, 8);
    if (!std::isfinite(values[i])) {
      return where + "Q-table value " + std::to_string(i) + " (state " +
             std::to_string(i / head.action_count) + ", action " +
             std::to_string(i % head.action_count) + ") is not finite";
    }
  }
  loaded.set_rounds_trained(head.rounds_trained);
  *table = std::move(loaded);
  return "";
}

std::string qtable_lock_path(const std::string& path) { return path + ".lock"; }

namespace {

std::string in_use(const std::string& path, int32_t robot_id, const std::string& holder) {
  return path + ": in use (held by " + holder + "): another chaser " + std::to_string(robot_id) +
         " on this folder, or another run sharing it (--qtable-dir)";
}

}  // namespace

std::string backup_qtable(const std::string& path, std::string* backup) {
  for (int n = 1; n < 1000000; ++n) {
    const std::string name = path + ".bak-" + std::to_string(n);
    if (exists(name)) continue;
    if (::rename(path.c_str(), name.c_str()) != 0) return sys_error(path, "cannot back up Q-table");
    if (backup) *backup = name;
    return "";
  }
  return path + ": cannot back up Q-table: no free .bak-<n> name";
}

std::string backup_team(const std::string& dir, int32_t chasers) {
  std::vector<std::pair<std::string, std::string>> moved;  // (table, its backup)
  for (int32_t id = 1; id <= chasers; ++id) {
    const std::string path = qtable_path(dir, id);
    if (!exists(path)) continue;
    std::string backup;
    std::string err = backup_qtable(path, &backup);
    if (err.empty()) {
      moved.emplace_back(path, backup);
      continue;
    }
    err = "chaser " + std::to_string(id) + ": " + err;
    for (auto it = moved.rbegin(); it != moved.rend(); ++it) {
      if (::rename(it->second.c_str(), it->first.c_str()) != 0) {
        return err + "; and " + sys_error(it->second, "cannot be moved back to " + it->first);
      }
    }
    return err + "; no table was replaced";
  }
  return "";
}

std::string QTableStore::open(int32_t robot_id, const QTableShape& shape, uint64_t seed,
                              double init_scale, QTable* table) const {
  auto start_new = [&] {
    QTable fresh_table(shape.states, shape.actions);
    fresh_table.randomize(seed, robot_id, init_scale);
    *table = std::move(fresh_table);
  };
  if (dir_.empty()) {
    start_new();
    return "";
  }
  // The folder is checked here; the table itself is checked by loading it, once, below.
  const std::string err = check_folder(shape);
  if (!err.empty()) return err;
  const std::string path = qtable_path(dir_, robot_id);
  if (!locks_.count(robot_id)) {
    bus::FileLock lock;
    const std::string holder = lock.take(qtable_lock_path(path));
    if (!holder.empty()) return in_use(path, robot_id, holder);
    locks_[robot_id] = std::move(lock);
  }
  // A save cut short by a crash leaves its temporary file (the table itself is whole: saves rename
  // over it). Nothing else writes this robot's file, so the leftover is garbage.
  if (exists(qtable_temp_path(path))) std::remove(qtable_temp_path(path).c_str());
  if (!exists(path)) {
    start_new();
    return "";
  }
  if (fresh_) {
    const std::string backup_err = backup_qtable(path, nullptr);
    if (!backup_err.empty()) return backup_err;
    start_new();
    return "";
  }
  return load_qtable(path, shape, table);
}

std::string QTableStore::check_folder(const QTableShape& shape, int32_t tables) const {
  if (dir_.empty()) return "";
  const std::string err = make_dirs(dir_);
  if (!err.empty()) return err;
  const std::size_t table = kQTableHeaderBytes + static_cast<std::size_t>(shape.states) * shape.actions * 8;
  const std::string failed = probe_writable(dir_, table * static_cast<std::size_t>(std::max(tables, 1)));
  if (failed.empty() || tables <= 1) return failed;
  return failed + "; the " + std::to_string(tables) + " chasers' tables take " + std::to_string(tables) + " x " +
         std::to_string(table) + " bytes";
}

std::string QTableStore::check_room(const QTableShape& shape, int32_t tables) const {
  return check_folder(shape, tables);
}

std::string QTableStore::check(int32_t robot_id, const QTableShape& shape) const {
  const std::string err = check_folder(shape);
  if (!err.empty() || dir_.empty()) return err;
  const std::string path = qtable_path(dir_, robot_id);
  if (!locks_.count(robot_id)) {
    bus::FileLock probe;  // taken and let go: only whether another holds it (made only by a holder)
    const std::string holder = probe.take(qtable_lock_path(path), false);
    if (!holder.empty()) return in_use(path, robot_id, holder);
  }
  if (fresh_ || !exists(path)) return "";
  QTable scratch;
  return load_qtable(path, shape, &scratch);
}

std::string QTableStore::save(int32_t robot_id, const QTable& table, uint64_t signature,
                              uint64_t seed) const {
  if (dir_.empty()) return "";
  const std::string err = make_dirs(dir_);
  if (!err.empty()) return err;
  return save_qtable(qtable_path(dir_, robot_id), table, signature, seed);
}

}  // namespace pursuit::agents
