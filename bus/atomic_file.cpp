#include "bus/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace pursuit::bus {
namespace {

std::string sys_error(const std::string& path, const char* what) {
  return path + ": " + what + ": " + std::strerror(errno);
}

std::string dir_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

bool write_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

std::string atomic_temp_path(const std::string& path) { return path + ".tmp"; }

std::string write_file_atomically(const std::string& path, std::string_view bytes) {
  const std::string temp = atomic_temp_path(path);
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return sys_error(temp, "cannot create");
  if (!write_all(fd, bytes.data(), bytes.size())) {
    const std::string err = sys_error(temp, "cannot write");
    ::close(fd);
    ::unlink(temp.c_str());
    return err;
  }
  if (::fsync(fd) != 0) {
    const std::string err = sys_error(temp, "cannot fsync");
    ::close(fd);
    ::unlink(temp.c_str());
    return err;
  }
  if (::close(fd) != 0) {
    const std::string err = sys_error(temp, "cannot close");
    ::unlink(temp.c_str());
    return err;
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string err = sys_error(path, "cannot rename temp file over");
    ::unlink(temp.c_str());
    return err;
  }
  // The rename is durable only once the folder's entry is on disk.
  const std::string dir = dir_of(path);
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return sys_error(dir, "cannot open folder to fsync");
  const bool synced = ::fsync(dfd) == 0;
  const std::string err = synced ? "" : sys_error(dir, "cannot fsync folder");
  ::close(dfd);
  return err;
}

}  // namespace pursuit::bus
