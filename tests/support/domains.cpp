#include "tests/support/domains.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <mutex>
#include <random>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

namespace pursuit::testing {
namespace {

// The descriptors that hold this process's leases: never closed, so the locks last until exit.
std::mutex lease_mutex;
std::vector<int>& held() {
  static std::vector<int> fds;
  return fds;
}

}  // namespace

int lease_domain() {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "pursuit-domains";
  std::error_code ec;
  fs::create_directories(dir, ec);
  fs::permissions(dir, fs::perms::all | fs::perms::sticky_bit, ec);  // shared by every user's tests
  std::random_device rd;
  std::lock_guard<std::mutex> lock(lease_mutex);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < give_up) {
    for (int attempt = 0; attempt < 400; ++attempt) {
      const int domain = 1 + static_cast<int>(rd() % 200);
      const std::string path = (dir / (std::to_string(domain) + ".lock")).string();
      const int fd = ::open(path.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      // flock needs no write access, so another user's lock file serves as well.
      // Per open file description: a second lease of the same domain in this process fails too.
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
        held().push_back(fd);
        return domain;
      }
      ::close(fd);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // every domain busy: poll again
  }
  ADD_FAILURE() << "no free DDS domain in [1, 200] within 60 s (leases under " << dir << ")";
  return 0;
}

}  // namespace pursuit::testing
