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

}  // namespace pursuit::tools
