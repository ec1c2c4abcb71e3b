#include "tests/support/shm_names.hpp"

#include <cstdio>
#include <random>

namespace pursuit::testing {

std::string pool_name(pid_t pid) {
  std::random_device rd;
  char name[96];
  std::snprintf(name, sizeof name, "fast_datasharing_01.0f.78.fd.%02x.%02x.%02x.%02x.00.00.00.00_0.0.%x.3",
                static_cast<unsigned>(pid & 0xff), static_cast<unsigned>((pid >> 8) & 0xff), rd() & 0xff,
                rd() & 0xff, rd() & 0xffff);
  return name;
}

}  // namespace pursuit::testing
