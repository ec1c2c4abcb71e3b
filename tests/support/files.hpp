#pragma once
// Small file helpers the process-level tests share.

#include <filesystem>
#include <string>

namespace pursuit::testing {

/// The whole file at `path`, bytes as they are ("" if it cannot be read).
std::string read_file(const std::filesystem::path& path);

/// How many times `what` occurs in `text`, overlapping ones included (a log line, a table row).
std::size_t occurrences(const std::string& text, const std::string& what);

/// Sets or clears a file's immutable flag (chattr +i), under which not even root can rename or
/// remove it. False when this file system or process cannot (it needs CAP_LINUX_IMMUTABLE).
bool set_immutable(const std::filesystem::path& path, bool on);

/// A fresh folder under the system's temp folder for one test, removed with all it holds at the end.
class TempFolder {
 public:
  /// Makes <tmp>/<prefix>-<random>.
  explicit TempFolder(const std::string& prefix);
  ~TempFolder();
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace pursuit::testing
