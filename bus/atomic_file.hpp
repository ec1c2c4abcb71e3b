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
/// Sets disk aside now for a later write_file_atomically(path, ...) of up to `bytes`: its temp file,
/// allocated (posix_fallocate), which that write fills and trims. A long run that fills the disk
/// still finds room for its summary. "" or one line naming the file and why not.
std::string reserve_atomic_write(const std::string& path, std::size_t bytes);

/// A file appended to in whole records (rounds.csv's rows): a record that cannot be written whole
/// (a full disk) is cut off again, so the file always ends with its last whole record.
class RecordFile {
 public:
  RecordFile() = default;
  ~RecordFile();
  RecordFile(const RecordFile&) = delete;
  RecordFile& operator=(const RecordFile&) = delete;

  /// Creates `path`, or empties it. "" or one line naming the file and why not.
  std::string open(const std::string& path);
  /// Appends `record` whole, or not at all: "" or one line naming the file and why not.
  std::string append(std::string_view record);
  /// Closes the file (also done on destruction); "" or why it failed.
  std::string close();
  bool is_open() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
  std::string path_;
  long long size_ = 0;  // bytes of whole records
};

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
  /// a file system without locks: then nothing is held and nothing refused); else who holds it:
  /// "pid N" (from the file), or "another process" if the file does not say.
  std::string take(const std::string& path, bool create = true);
  /// True while a lock is held.
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace pursuit::bus
