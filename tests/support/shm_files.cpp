#include "tests/support/shm_files.hpp"

#include <dirent.h>

#include <cstdlib>

namespace pursuit::testing {

std::set<std::string> domain_shm_files(int domain) {
  std::set<std::string> out;
  const long lo = 7400 + 250L * domain;
  const long hi = lo + 250;
  DIR* d = opendir("/dev/shm");
  if (!d) return out;
  while (dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    for (const char* prefix : {"fastrtps_port", "sem.fastrtps_port"}) {
      const std::string p = prefix;
      if (name.rfind(p, 0) != 0) continue;
      const long port = std::strtol(name.c_str() + p.size(), nullptr, 10);
      if (port >= lo && port < hi) out.insert(name);
    }
  }
  closedir(d);
  return out;
}

}  // namespace pursuit::testing
