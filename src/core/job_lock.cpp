#include "core/job_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace strata {

namespace fs = std::filesystem;

fs::path lock_path(const fs::path& out_dir, const std::string& name) {
  return out_dir / (name + ".lock");
}

std::optional<JobLock> JobLock::take(const fs::path& out_dir, const std::string& name,
                                     pid_t* holder) {
  const fs::path path = lock_path(out_dir, name);
  // A holder unlinks the file on release, so the file locked may no longer be
  // the one at the path: then lock the new one.
  for (;;) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw std::runtime_error("cannot create the lock " + path.string() + ": " +
                               std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      char buf[32] = {};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      ::close(fd);
      if (e != EWOULDBLOCK)
        throw std::runtime_error("cannot lock " + path.string() + ": " + std::strerror(e));
      *holder = n > 0 ? static_cast<pid_t>(std::strtol(buf, nullptr, 10)) : 0;
      return std::nullopt;
    }
    struct stat held {}, at {};
    if (::fstat(fd, &held) == 0 && ::stat(path.c_str(), &at) == 0 && held.st_ino == at.st_ino &&
        held.st_dev == at.st_dev) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
        // The pid is for messages only: the lock holds without it.
      }
      return JobLock(path, fd);
    }
    ::close(fd);
  }
}

JobLock::JobLock(JobLock&& o) noexcept : path_(std::move(o.path_)), fd_(o.fd_) { o.fd_ = -1; }

JobLock& JobLock::operator=(JobLock&& o) noexcept {
  if (this != &o) {
    release();
    path_ = std::move(o.path_);
    fd_ = o.fd_;
    o.fd_ = -1;
  }
  return *this;
}

JobLock::~JobLock() { release(); }

void JobLock::release() {
  if (fd_ < 0) return;
  // Unlinked while still held: whoever opens the path next makes a new file.
  ::unlink(path_.c_str());
  ::close(fd_);
  fd_ = -1;
}

std::optional<JobLock> JobLock::take_or_explain(const std::filesystem::path& out_dir,
                                                const std::string& name, std::string* why) {
  pid_t holder = 0;
  if (auto l = take(out_dir, name, &holder)) return l;
  *why = "another strata process" +
         (holder ? " (pid " + std::to_string(holder) + ")" : std::string()) +
         " is running it into " + out_dir.string() + " (its lock is " +
         lock_path(out_dir, name).string() + "); wait for it to end, or give this run another --out";
  return std::nullopt;
}

}  // namespace strata
