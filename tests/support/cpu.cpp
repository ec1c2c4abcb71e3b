#include "tests/support/cpu.hpp"

#include <fstream>
#include <iterator>
#include <string>

namespace pursuit::testing {

bool cpu_has_fma() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  const std::string text((std::istreambuf_iterator<char>(cpuinfo)), std::istreambuf_iterator<char>());
  return text.find(" fma") != std::string::npos;
}

}  // namespace pursuit::testing
