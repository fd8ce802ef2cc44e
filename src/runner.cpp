#include "strata/runner.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>

#include "strata/device.hpp"
#include "strata/error.hpp"
#include "strata/integrator.hpp"
#include "strata/program_cache.hpp"
#include "strata/progress.hpp"
#include "strata/result.hpp"

namespace strata {
namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

ProgramCache make_cache(const RunRequest& req) {
  if (req.cache_dir == "<default>") return ProgramCache(ProgramCache::default_dir());
  return ProgramCache(req.cache_dir);
}

// Steps shared by run and check: configs, device, kernels. Returns nullopt
// (and has printed why) when the run must stop with `*status`.
struct Prepared {
  std::optional<Device> device;
  std::vector<PreparedJob> jobs;
};

bool prepare_all(const RunRequest& req, ProgramCache& cache, Prepared& p, std::ostream& out,
                 std::ostream& err, int* status, bool warm) {
  std::vector<Job> jobs;
  try {
    jobs = load_configs(req.configs, req.overrides);
  } catch (const ConfigError& e) {
    for (const auto& i : e.issues()) err << "error: " << i.str() << "\n";
    err << e.issues().size() << " config error" << (e.issues().size() == 1 ? "" : "s")
        << "; nothing was run\n";
    *status = kExitUsage;
    return false;
  }
  try {
    p.device.emplace(Device::open(req.device));
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    *status = kExitUsage;
    return false;
  }
  if (!req.quiet) out << "device: " << p.device->info().name << "\n";
  int failed = 0;
  for (const auto& j : jobs) {
    try {
      p.jobs.push_back(prepare(*p.device, cache, j));
      if (warm) warm_up(*p.device, p.jobs.back(), req.work_group_size);
    } catch (const BuildError& e) {
      ++failed;
      err << "error: " << j.file << ":" << j.integrand_line << ": job[" << j.index
          << "].integrand: " << e.what() << "; the compiler said:\n"
          << e.log() << "\n";
    } catch (const std::exception& e) {
      ++failed;
      err << "error: " << j.file << ":" << j.line << ": job '" << j.name << "': " << e.what()
          << "\n";
    }
  }
  if (failed) {
    err << failed << " job" << (failed == 1 ? "" : "s") << " could not be built; nothing was run\n";
    *status = kExitUsage;
    return false;
  }
  return true;
}

}  // namespace

int run_command(const RunRequest& req, std::ostream& out, std::ostream& err) {
  ProgramCache cache = make_cache(req);
  Prepared p;
  int status = kExitOk;
  if (!prepare_all(req, cache, p, out, err, &status, true)) return status;
  // The out dir must take files before anything runs.
  try {
    std::filesystem::create_directories(req.out_dir);
    const auto probe = req.out_dir / ".strata-write-test";
    std::FILE* f = std::fopen(probe.c_str(), "w");
    if (!f) throw std::runtime_error(std::strerror(errno));
    std::fclose(f);
    std::filesystem::remove(probe);
  } catch (const std::exception& e) {
    err << "error: cannot write results to " << req.out_dir.string() << ": " << e.what()
        << "; nothing was run\n";
    return kExitUsage;
  }
  for (const auto& pj : p.jobs) {
    try {
      ProgressBar bar(pj.job.name, req.progress && !req.quiet);
      RunOptions ro;
      ro.work_group_size = req.work_group_size;
      ro.progress = [&](std::uint64_t d, std::uint64_t t) { bar.update(d, t); };
      IntegrateOutcome o = run_integrate(*p.device, pj, ro);
      bar.finish();
      if (o.estimate.used == 0)
        throw std::runtime_error("every sample was NaN or Inf; no estimate");
      auto path = write_result(req.out_dir, pj.job.name, result_json(pj, o, p.device->info()));
      if (!req.quiet) {
        out << pj.job.name << ": " << fmt("%.10g", o.estimate.estimate) << " ± "
            << fmt("%.3g", o.estimate.stderr_);
        if (pj.job.exact)
          out << " (error " << fmt("%.3g", o.estimate.estimate - *pj.job.exact) << ", "
              << fmt("%.2f", std::abs(o.estimate.estimate - *pj.job.exact) / o.estimate.stderr_)
              << " σ)";
        out << "  " << pj.job.samples << " samples in " << fmt("%.3f", o.seconds) << " s ("
            << fmt("%.3g", pj.job.samples / o.seconds) << "/s)";
        if (o.estimate.nonfinite) out << ", " << o.estimate.nonfinite << " NaN/Inf samples left out";
        out << " -> " << path.string() << "\n";
      }
    } catch (const std::exception& e) {
      err << "error: job '" << pj.job.name << "' failed: " << e.what() << "\n";
      status = kExitJobFailed;
    }
  }
  return status;
}

int check_command(const RunRequest& req, std::ostream& out, std::ostream& err) {
  ProgramCache cache = make_cache(req);
  Prepared p;
  int status = kExitOk;
  if (!prepare_all(req, cache, p, out, err, &status, false)) return status;
  for (const auto& pj : p.jobs)
    out << pj.job.name << ": ok (" << pj.job.samples << " samples in " << pj.job.batches()
        << " batches, " << to_string(pj.job.sampler) << ", " << to_string(pj.job.precision)
        << ", " << (pj.width > 1 ? std::to_string(pj.width) + " lanes" : std::string("scalar"))
        << ")\n";
  return kExitOk;
}

int devices_command(std::ostream& out, std::ostream& err) {
  try {
    auto all = list_devices();
    if (all.empty()) {
      err << "no OpenCL devices found: install an OpenCL driver (on Debian: apt-get install "
             "pocl-opencl-icd)\n";
      return kExitJobFailed;
    }
    for (const auto& d : all)
      out << d.id() << "  " << d.type << "  " << d.name << "  [" << d.platform_name << ", "
          << d.version << ", driver " << d.driver << (d.fp64 ? ", fp64" : "") << ", "
          << d.compute_units << " compute units]\n";
    return kExitOk;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return kExitJobFailed;
  }
}

}  // namespace strata
