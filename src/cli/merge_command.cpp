#include <cmath>
#include <cstdio>
#include <ostream>

#include "cli/commands.hpp"
#include "run/grid_output.hpp"
#include "run/image_output.hpp"
#include "run/merge.hpp"
#include "run/result_json.hpp"
#include "run/run.hpp"
#include "run/sweep.hpp"

namespace strata {

int merge_command(const MergeRequest& req, std::ostream& out, std::ostream& err) {
  const Partials parts = read_partials(req.parts);
  for (const auto& [file, why] : parts.errors) err << "error: " << file << ": " << why << "\n";
  if (!parts.errors.empty()) {
    const std::size_t bad = parts.errors.size();
    err << bad << " part" << (bad == 1 ? "" : "s") << " could not be read; nothing was merged\n";
    return kExitUsage;
  }
  if (parts.runs.empty() && parts.sweeps.empty()) {
    err << "error: no partial results among the parts given; nothing was merged\n";
    return kExitUsage;
  }
  // Every job's merge first, runs and sweeps: a refusal of any writes
  // nothing, as a bad part does.
  std::vector<std::pair<std::string, MergedRun>> merged;
  std::size_t refused = 0;
  for (const auto& [name, job_parts] : parts.runs) {
    try {
      merged.emplace_back(name, merge_run(job_parts, parts));
    } catch (const std::exception& e) {
      err << "error: job '" << name << "': " << e.what() << "\n";
      ++refused;
    }
  }
  const std::vector<JoinedSweep> sweeps = join_sweeps(parts.sweeps, err, &refused);
  if (refused) {
    err << refused << " job" << (refused == 1 ? "" : "s")
        << " could not be merged; nothing was merged\n";
    return kExitUsage;
  }
  int status = kExitOk;
  for (const auto& [name, m] : merged) {
    // `name` is the job's own, checked as a config's job name is
    // (read_partials), so the files stay inside the out dir.
    try {
      const nlohmann::json& r = m.json;
      // As a run fails a job rather than write such a result.
      if (const std::string why = nonfinite_result(m.result); !why.empty())
        throw std::runtime_error(why);
      if (m.result.image) write_image_outputs(req.out_dir, m.result.job, *m.result.image);
      if (m.result.grid) write_grid_outputs(req.out_dir, m.result.job, *m.result.grid);
      const auto path = write_result(req.out_dir, name, r);
      if (!req.quiet) {
        auto value = [&](const char* k) { return r[k].is_number() ? r[k].get<double>() : NAN; };
        char buf[96];
        if (m.result.components)
          std::snprintf(buf, sizeof buf, "%zu components", m.result.components->components.size());
        else if (m.result.grid)
          std::snprintf(buf, sizeof buf, "a grid of %zu points", m.result.grid->points.size());
        else
          std::snprintf(buf, sizeof buf, "%.10g ± %.3g", value("estimate"), value("stderr"));
        out << name << ": " << buf << " from " << parts.runs.at(name).size() << " shards -> "
            << path.string() << "\n";
      }
    } catch (const std::exception& e) {
      err << "error: job '" << name << "': " << e.what() << "\n";
      status = kExitJobFailed;
    }
  }
  for (const JoinedSweep& s : sweeps) {
    try {
      write_joined_sweep(s, req.out_dir, req.quiet, out);
    } catch (const std::exception& e) {
      err << "error: sweep of job '" << s.plan.base.name << "': " << e.what() << "\n";
      status = kExitJobFailed;
    }
  }
  return status;
}

}  // namespace strata
