#include "run/kinds.hpp"

#include <stdexcept>

#include "integrate/integrate_job.hpp"
#include "render/render_job.hpp"

namespace strata {

std::unique_ptr<PreparedJob> prepare_job(Device& device, ProgramCache& cache, const Job& job,
                                         std::size_t work_group_size) {
  if (job.type == "integrate") return prepare_integrate(device, cache, job, work_group_size);
  if (job.type == "render") return prepare_render(device, cache, job, work_group_size);
  throw std::logic_error("no kind of job named '" + job.type + "'");
}

std::unique_ptr<Reduction> start_reduction(const Job& job) {
  if (job.type == "integrate") return integrate_reduction(job);
  if (job.type == "render") return render_reduction(job);
  throw std::logic_error("no kind of job named '" + job.type + "'");
}

std::unique_ptr<Reduction> join_tally_shards(const Job& job,
                                             const std::vector<nlohmann::json>& saved) {
  if (job.type == "render") return render_join(job, saved);
  throw std::runtime_error("a job of type '" + job.type + "' shards over its batches");
}

Result result_of(const Job& job, const Reduction& r) {
  if (job.type == "integrate") return integrate_result(job, r);
  if (job.type == "render") return render_result(job, r);
  throw std::logic_error("no kind of job named '" + job.type + "'");
}

}  // namespace strata
