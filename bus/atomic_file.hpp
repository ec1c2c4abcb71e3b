#pragma once
// Writing a whole file so that a reader, or a crash, sees the old contents or the new, never a mix:
// Q-tables (agents/) and summary.json (tools/) both write this way. Here because bus/ is the lowest
// library both sides link; it uses POSIX only, no DDS.

#include <string>
#include <string_view>

namespace pursuit::bus {

/// The temporary file write_file_atomically writes beside `path` before renaming it over `path`.
std::string atomic_temp_path(const std::string& path);
/// Writes `bytes` to `path` atomically (temp file in the same folder, fsync, rename, fsync the
/// folder); returns "" or one line naming the file and why not. A failed write leaves no temp file.
std::string write_file_atomically(const std::string& path, std::string_view bytes);

/// An exclusive lock on a file (flock), held until destroyed or moved from: one writer at a time of
/// what the file guards (a run folder, a Q-table). The file holds the holder's pid.
class FileLock {
 public:
  FileLock() = default;
  ~FileLock();
  FileLock(FileLock&& other) noexcept;
  FileLock& operator=(FileLock&& other) noexcept;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

  /// Takes the lock on `path` (created if `create`, else only if it exists). "" when taken, or
  /// when there is nothing to take (no such file without `create`, a file that cannot be opened,
  /// a file system without locks: then nothing is held and nothing refused); else why not, as
  /// "held by pid N" (or "held by another process").
  std::string take(const std::string& path, bool create = true);
  /// True while a lock is held.
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace pursuit::bus
