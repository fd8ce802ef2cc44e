#include "strata/engine.hpp"

#include "cl/device.hpp"
#include "cl/program_cache.hpp"
#include "run/batch_loop.hpp"
#include "run/kinds.hpp"

namespace strata {

struct Session::Impl {
  Device device;
  ProgramCache cache;
  std::size_t work_group_size;
};

Session::Session(const SessionOptions& o)
    : impl_(new Impl{Device::open(o.device),
                     ProgramCache(o.cache_dir ? *o.cache_dir : ProgramCache::default_dir()),
                     o.work_group_size}) {}
Session::~Session() = default;
Session::Session(Session&&) noexcept = default;
Session& Session::operator=(Session&&) noexcept = default;

std::string Session::device_name() const { return impl_->device.info().name; }

Prepared Session::prepare(const Job& job) {
  Prepared p;
  p.job_ = prepare_job(impl_->device, impl_->cache, job, impl_->work_group_size);
  return p;
}

Result Session::run(Prepared& p, const RunControl& c) {
  if (!p.warm_) {
    p.job_->warm_up();
    p.warm_ = true;
  }
  LoopOptions lo;
  lo.first = c.first_batch;
  lo.end = c.end_batch;
  lo.progress = c.progress;
  lo.stop = c.stop;
  return run_batches(*p.job_, lo).result;
}

const Job& Prepared::job() const { return job_->job(); }
std::uint64_t Prepared::batches() const { return job_->batches(); }
int Prepared::lanes() const { return job_->build().lanes; }
double Prepared::build_seconds() const { return job_->build().seconds; }
std::string Prepared::describe() const { return job_->describe(); }

std::vector<Job> jobs_from_toml(std::string_view text, const std::string& file,
                                const Overrides& overrides) {
  std::vector<ConfigIssue> issues;
  std::vector<Job> jobs = parse_config(text, file, overrides, issues);
  if (!issues.empty()) throw ConfigError(std::move(issues));
  return jobs;
}

}  // namespace strata
