#pragma once
// Small file helpers the process-level tests share.

#include <filesystem>
#include <string>

namespace pursuit::testing {

/// The whole file at `path`, bytes as they are ("" if it cannot be read).
std::string read_file(const std::filesystem::path& path);

}  // namespace pursuit::testing
