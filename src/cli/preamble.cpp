#include "cli/preamble.hpp"

#include <ostream>

#include "run/kinds.hpp"
#include "strata/error.hpp"

namespace strata {

std::optional<LoadedConfigs> read_request_configs(const RunRequest& req, const Overrides& overrides,
                                                  const std::string& verb, bool hint,
                                                  std::ostream& err) {
  LoadedConfigs lc = read_configs(req.configs, overrides);
  for (const auto& i : lc.issues) err << "error: " << i.str() << "\n";
  if (lc.issues.empty()) return lc;
  err << lc.issues.size() << " config error" << (lc.issues.size() == 1 ? "" : "s");
  if (!req.keep_going || lc.jobs.empty()) {
    err << "; nothing was run"
        << (req.keep_going || !hint ? "" : " (--keep-going runs the valid jobs)") << "\n";
    return std::nullopt;
  }
  err << "; " << verb << " the " << lc.jobs.size() << " valid job"
      << (lc.jobs.size() == 1 ? "" : "s") << " (--keep-going)\n";
  return lc;
}

std::optional<Device> open_request_device(const RunRequest& req, std::ostream& out,
                                          std::ostream& err) {
  try {
    Device d = Device::open(req.device);
    if (!req.quiet) out << "device: " << d.info().name << "\n";
    return d;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << "\n";
    return std::nullopt;
  }
}

std::unique_ptr<PreparedJob> build_job(Device& device, ProgramCache& cache, const Job& j,
                                       const RunRequest& req, bool warm, std::ostream& err,
                                       const std::string& what, std::string* refused) {
  try {
    auto pj = prepare_job(device, cache, j, req.work_group_size);
    if (warm) pj->warm_up();
    return pj;
  } catch (const BuildError& e) {
    if (j.is_render()) {
      err << "error: the render kernel does not compile for job '" << j.name << "': " << e.what()
          << "; the compiler said:\n"
          << e.log() << "\n";
      return nullptr;
    }
    err << "error: " << j.file << ":" << j.integral().integrand_line << ": job[" << j.index
        << "].integrand: " << e.what() << "; the compiler said:\n"
        << e.log() << "\n";
  } catch (const std::exception& e) {
    if (refused) {
      *refused = what + e.what();
      return nullptr;
    }
    err << "error: " << j.file << ":" << j.line << ": job '" << j.name << "': " << what << e.what()
        << "\n";
  }
  return nullptr;
}

}  // namespace strata
