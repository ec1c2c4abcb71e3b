#pragma once
// JSON text that never throws: every file and reply the tools write goes through json_text.

#include <string>

#include <nlohmann/json.hpp>

namespace pursuit::tools {

/// `j` as text (`indent` < 0: one line). Bytes that are not UTF-8 (a path of a Latin-1 file system,
/// a request line cut mid-character) become U+FFFD instead of throwing, as nlohmann's dump() does:
/// one such byte would otherwise lose a run's summary.json or abort the web view's server.
inline std::string json_text(const nlohmann::json& j, int indent = -1) {
  return j.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace pursuit::tools
