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

}  // namespace pursuit::bus
