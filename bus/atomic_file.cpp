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

// Writes all `n` bytes, or as many as the file takes before an error (errno says which); returns
// how many were written.
std::size_t write_all(int fd, const char* data, std::size_t n) {
  std::size_t written = 0;
  while (written < n) {
    const ssize_t w = ::write(fd, data + written, n - written);
    if (w < 0) {
      if (errno == EINTR) continue;
      break;
    }
    written += static_cast<std::size_t>(w);
  }
  return written;
}

}  // namespace

std::string atomic_temp_path(const std::string& path) { return path + ".tmp"; }

std::string write_file_atomically(const std::string& path, std::string_view bytes) {
  const std::string temp = atomic_temp_path(path);
  // Not truncated on open: a temp file reserve_atomic_write allocated is written over from the
  // start, then trimmed, so its blocks are used instead of freed and asked for again.
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return sys_error(temp, "cannot create");
  if (write_all(fd, bytes.data(), bytes.size()) != bytes.size() || ::ftruncate(fd, static_cast<off_t>(bytes.size())) != 0) {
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

std::string reserve_atomic_write(const std::string& path, std::size_t bytes) {
  const std::string temp = atomic_temp_path(path);
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return sys_error(temp, "cannot create");
  const int e = ::posix_fallocate(fd, 0, static_cast<off_t>(bytes));
  ::close(fd);
  if (e != 0) {
    ::unlink(temp.c_str());
    errno = e;
    return sys_error(temp, ("cannot set aside " + std::to_string(bytes) + " bytes").c_str());
  }
  return "";
}

RecordFile::~RecordFile() { close(); }

std::string RecordFile::open(const std::string& path) {
  close();
  path_ = path;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) return sys_error(path, "cannot write");
  size_ = 0;
  return "";
}

std::string RecordFile::append(std::string_view record) {
  if (fd_ < 0) {
    errno = EBADF;
    return sys_error(path_, "cannot write");
  }
  const std::size_t written = write_all(fd_, record.data(), record.size());
  if (written == record.size()) {
    size_ += static_cast<long long>(record.size());
    return "";
  }
  const std::string err = sys_error(path_, "cannot write");
  if (written == 0) return err;  // nothing of it reached the file
  // Cut the part that was written off again, and go on from the last whole record.
  if (::ftruncate(fd_, static_cast<off_t>(size_)) != 0 || ::lseek(fd_, static_cast<off_t>(size_), SEEK_SET) < 0) {
    return err + " (and the cut row could not be removed: " + std::strerror(errno) + ")";
  }
  return err;
}

std::string RecordFile::close() {
  if (fd_ < 0) return "";
  const int rc = ::close(fd_);
  fd_ = -1;
  return rc == 0 ? "" : sys_error(path_, "cannot close");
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
    return pid.empty() ? "another process" : "pid " + pid;
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) == 0) {
    [[maybe_unused]] const ssize_t w = ::pwrite(fd, pid.data(), pid.size(), 0);
  }
  fd_ = fd;
  return "";
}

}  // namespace pursuit::bus
