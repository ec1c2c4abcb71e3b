#include "bus/atomic_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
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

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);
}

FileLock::FileLock(FileLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }

FileLock& FileLock::operator=(FileLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

std::string FileLock::take(const std::string& path, bool create) {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC | (create ? O_CREAT : 0), 0644);
  if (fd < 0) return "";  // nothing to take: a missing file (no holder ever made it) or an unwritable folder
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char buf[32] = {};
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    ::close(fd);
    if (err != EWOULDBLOCK) return "";  // no locks on this file system
    std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    return pid.empty() ? "held by another process" : "held by pid " + pid;
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) == 0) {
    [[maybe_unused]] const ssize_t w = ::pwrite(fd, pid.data(), pid.size(), 0);
  }
  fd_ = fd;
  return "";
}

}  // namespace pursuit::bus
