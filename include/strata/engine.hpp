#pragma once
// strata as a library: open a session on a device, prepare jobs (their
// kernels built through the session's one program cache), run them, and get
// their results back as values. This is what a Python module or an MPI
// driver calls; the strata executable is one such caller, which adds
// checkpoints, result files and printing on top.
//
//   strata::Session session;                        // the first CPU device
//   auto jobs = strata::jobs_from_toml(text);       // ConfigError on bad input
//   strata::Prepared p = session.prepare(jobs[0]);  // BuildError on bad code
//   strata::Result r = session.run(p);
//   r.estimate.estimate, r.estimate.standard_error, r.warnings, ...
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "strata/config.hpp"
#include "strata/job.hpp"
#include "strata/result.hpp"

namespace strata {

class PreparedJob;

struct SessionOptions {
  // "" (the first CPU device, else the first device), "P:D", "cpu", "gpu",
  // or part of a device name.
  std::string device;
  // Where compiled kernels are kept: nullopt for the user's default cache
  // ($STRATA_CACHE_DIR, $XDG_CACHE_HOME/strata or ~/.cache/strata), "" for
  // memory only.
  std::optional<std::filesystem::path> cache_dir;
  // 0: strata's choice. Results never depend on it.
  std::size_t work_group_size = 0;
};

// One run's range and hooks.
struct RunControl {
  // The batches to run, [first_batch, end_batch) of the job's (a shard's
  // share, say). The result is of those batches alone; its `complete` says
  // whether the range ran to its end (or the job met its target), and
  // `next_batch` where a stopped run would go on.
  std::uint64_t first_batch = 0;
  std::uint64_t end_batch = UINT64_MAX;
  // After each launch, with samples done and in all.
  std::function<void(std::uint64_t done, std::uint64_t total)> progress;
  // Polled after each launch: true stops the run there (complete = false).
  std::function<bool()> stop;
};

// A job with its kernels built, ready to run (any number of times).
class Prepared {
 public:
  const Job& job() const;
  // Its batches: sample batches, or a vegas job's iterations.
  std::uint64_t batches() const;
  int lanes() const;  // samples per work-item step: 1 scalar, 8 or 16 vector
  double build_seconds() const;
  std::string describe() const;

 private:
  friend class Session;
  std::shared_ptr<PreparedJob> job_;
  bool warm_ = false;
};

class Session {
 public:
  // Throws std::runtime_error naming the devices there are when none fits.
  explicit Session(const SessionOptions& options = {});
  ~Session();
  Session(Session&&) noexcept;
  Session& operator=(Session&&) noexcept;

  std::string device_name() const;
  // Builds the job's kernels; throws BuildError (with the compiler's log) for
  // an integrand that does not compile.
  Prepared prepare(const Job& job);
  Result run(Prepared& job, const RunControl& control = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The jobs of a config's text (`file` names it in messages); throws
// ConfigError listing every problem.
std::vector<Job> jobs_from_toml(std::string_view text, const std::string& file = "<string>",
                                const Overrides& overrides = {});

}  // namespace strata
