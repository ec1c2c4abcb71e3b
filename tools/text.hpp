#pragma once
// Text helpers the tools' readers share (rounds.csv, sweep task lists, --set keys).

#include <string>
#include <vector>

namespace pursuit::tools {

/// `text` cut at every `sep`, empty fields kept ("a,,b" -> {"a", "", "b"}; "" -> {""}).
inline std::vector<std::string> split_fields(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : text) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

/// `s` as a TOML basic string, quotes included: '"' and '\' escaped, and control characters as
/// \uXXXX (a path with a newline or a quote in it reads back as itself).
inline std::string toml_string(const std::string& s) {
  static const char kHex[] = "0123456789ABCDEF";
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      out += "\\u00";
      out += kHex[u >> 4];
      out += kHex[u & 0xf];
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace pursuit::tools
