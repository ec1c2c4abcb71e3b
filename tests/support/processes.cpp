#include "tests/support/processes.hpp"

#include "tools/launcher.hpp"

namespace pursuit::testing {

pid_t find_process(const std::vector<std::string>& parts) {
  return tools::find_process([&](const std::vector<std::string>& args) {
    if (args.empty()) return false;
    // As /proc shows it: every argument followed by one space (the NUL that ends it).
    std::string line;
    for (const std::string& a : args) line += a + " ";
    for (const std::string& p : parts) {
      if (line.find(p) == std::string::npos) return false;
    }
    return true;
  });
}

}  // namespace pursuit::testing
