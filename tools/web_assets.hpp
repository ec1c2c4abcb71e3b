#pragma once
// The web view's page files (tools/web/*), built into the binary by tools/web/embed.cmake, so that
// the program serves them itself and the page needs nothing from the network.

#include <cstddef>
#include <string>

namespace pursuit::tools {

/// One embedded file.
struct WebAsset {
  const char* path;          // "/index.html"
  const char* content_type;  // "text/html; charset=utf-8"
  const unsigned char* data;
  std::size_t size;
};

/// The file served at `path`, or nullptr.
const WebAsset* find_web_asset(const std::string& path);

}  // namespace pursuit::tools
