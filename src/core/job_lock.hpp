#pragma once
// The lock that keeps two processes from running one job into one out dir:
// an flock on <out>/<name>.lock, held while the job runs, with the holder's
// pid written in it for the message of the one refused. The kernel drops an
// flock when its holder dies, however it dies, so a crash leaves no stale
// lock; the file itself is removed by its holder on release.
#include <sys/types.h>

#include <filesystem>
#include <optional>
#include <string>

namespace strata {

std::filesystem::path lock_path(const std::filesystem::path& out_dir, const std::string& name);

class JobLock {
 public:
  // The lock of job `name` in out_dir (which must exist), or nullopt when
  // another process holds it (its pid in *holder, 0 when it has not written
  // it yet). Throws std::runtime_error when the file cannot be made.
  static std::optional<JobLock> take(const std::filesystem::path& out_dir, const std::string& name,
                                     pid_t* holder);
  // take(), or nullopt with why in *why: the holder's pid and the lock's
  // path, and the fix. Throws as take() does.
  static std::optional<JobLock> take_or_explain(const std::filesystem::path& out_dir,
                                                const std::string& name, std::string* why);
  JobLock(JobLock&& o) noexcept;
  JobLock& operator=(JobLock&& o) noexcept;
  JobLock(const JobLock&) = delete;
  JobLock& operator=(const JobLock&) = delete;
  ~JobLock();

 private:
  JobLock(std::filesystem::path path, int fd) : path_(std::move(path)), fd_(fd) {}
  void release();
  std::filesystem::path path_;
  int fd_ = -1;
};

}  // namespace strata
