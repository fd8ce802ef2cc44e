#include "run/result_json.hpp"

#include <cmath>
#include <cstdio>

#include "core/atomic_file.hpp"
#include "core/hash.hpp"
#include "run/grid_output.hpp"
#include "run/image_output.hpp"
#include "strata/version.hpp"

namespace strata {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

void component_fields(const ComponentEstimates& c, nlohmann::json& r) {
  // Per component, in the order the integrand writes them.
  nlohmann::json est = nlohmann::json::array(), se = nlohmann::json::array(),
                 var = nlohmann::json::array(), ci = nlohmann::json::array();
  for (const Estimate& k : c.components) {
    est.push_back(num(k.estimate));
    se.push_back(num(k.standard_error));
    var.push_back(num(k.variance));
    ci.push_back({num(k.ci95_lo), num(k.ci95_hi)});
  }
  r["components"] = c.components.size();
  r["estimate"] = est;
  r["stderr"] = se;
  r["variance"] = var;
  r["ci95"] = ci;
  r["ci95_factor"] = num(c.components[0].ci95_factor);
  if (c.covariance.empty()) return;
  const std::size_t k = c.components.size();
  nlohmann::json m = nlohmann::json::array();
  for (std::size_t i = 0; i < k; ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (std::size_t j = 0; j < k; ++j) row.push_back(num(c.covariance[i * k + j]));
    m.push_back(row);
  }
  r["covariance"] = m;
}

namespace {

nlohmann::json rgb(const std::array<double, 3>& v) { return {num(v[0]), num(v[1]), num(v[2])}; }

nlohmann::json warnings_json(const Result& res) {
  nlohmann::json warnings = nlohmann::json::array();
  for (const auto& w : res.warnings) warnings.push_back(w);
  return warnings;
}

// Where a result came from, for every kind: its kernel, device, resumes,
// seed, version and config.
nlohmann::json provenance(const Result& res) {
  return {{"kernel_build_seconds", res.build_seconds},
          {"kernel_lanes", res.lanes},
          {"kernel_cache", res.cache},
          {"device", res.device},
          {"resumes", res.resumes},
          {"seed", res.job.seed},
          {"strata_version", kVersion},
          {"config", res.job.file},
          {"config_hash", res.job.hash()}};
}

// A render's fields: what it drew, how fast, and the image's mean radiance
// with its standard error, per channel and averaged.
nlohmann::json render_json(const Result& res) {
  const Job& job = res.job;
  const Render& rd = job.render();
  const Estimate& e = res.estimate;
  const Image& img = *res.image;
  nlohmann::json outputs = nlohmann::json::object();
  for (const auto& [what, file] : image_output_names(job)) outputs[what] = file;
  nlohmann::json r = {
      {"name", job.name},
      {"type", job.type},
      {"width", rd.width},
      {"height", rd.height},
      {"sampler", job.sampler == Sampler::Plain ? "independent" : to_string(job.sampler)},
      {"spp", job.samples},
      {"spp_per_pass", job.batch},
      {"passes", e.batches},
      {"max_depth", rd.max_depth},
      {"nee", rd.nee},
      {"paths", img.paths},
      {"nonfinite", img.nonfinite},
      {"seconds", res.seconds},
      {"paths_per_second",
       res.seconds > 0 ? num(static_cast<double>(img.paths) / res.seconds) : nlohmann::json()},
      {"mean_radiance", rgb(img.mean_rgb)},
      {"mean_radiance_stderr", rgb(img.standard_error_rgb)},
      {"estimate", num(e.estimate)},
      {"stderr", num(e.standard_error)},
      {"outputs", outputs},
  };
  r.update(provenance(res));
  if (job.target_rel) {
    r["max_spp"] = job.samples;
    r["mean_spp"] = num(static_cast<double>(img.paths) / static_cast<double>(img.spp.size()));
    r["target_rel_error"] = *job.target_rel;
    r["min_spp"] = rd.min_spp;
    r["converged_pixels"] = img.converged;
    r["converged"] = res.converged;
  }
  r["warnings"] = warnings_json(res);
  return r;
}

}  // namespace

nlohmann::json result_json(const Result& res) {
  if (res.image) return render_json(res);
  const Job& job = res.job;
  const Estimate& e = res.estimate;
  nlohmann::json r = {
      {"name", job.name},
      {"type", job.type},
      {"sampler", to_string(job.sampler)},
      {"precision", to_string(job.integral().precision)},
      {"dims", job.integral().dims},
      {"domain", to_string(job.integral().domain)},
      {"samples", job.samples},
      {"batch", job.batch},
      {"batches", e.batches},
      {"estimate", num(e.estimate)},
      {"stderr", num(e.standard_error)},
      {"variance", num(e.variance)},
      {"ci95", {num(e.ci95_lo), num(e.ci95_hi)}},
      {"ci95_factor", num(e.ci95_factor)},
      {"used", e.used},
      {"nonfinite", e.nonfinite},
      {"seconds", res.seconds},
      {"samples_per_second", res.seconds > 0
                                 ? num(static_cast<double>(e.used + e.nonfinite) / res.seconds)
                                 : nlohmann::json()},
      // Comparable across samplers at equal time: 1 / (stderr^2 seconds).
      {"efficiency", res.seconds > 0 && e.standard_error > 0
                         ? num(1 / (e.standard_error * e.standard_error * res.seconds))
                         : nlohmann::json()},
      {"sampler_params", res.sampler_params},
  };
  r.update(provenance(res));
  if (res.grid) {
    // Each point's estimate is in the grid's files; here, what they hold.
    const Grid& g = job.integral().grid;
    r["samples"] = e.used + e.nonfinite;
    r["samples_per_point"] = g.point_samples;
    r["grid"] = {{"parameters", g.names},
                 {"points", g.size()},
                 {"common_random_numbers", g.common_random_numbers},
                 {"csv", grid_csv_name(job)},
                 {"json", grid_json_name(job)}};
    r.erase("efficiency");
  }
  if (res.components) {
    component_fields(*res.components, r);
    nlohmann::json eff = nlohmann::json::array();
    for (const Estimate& k : res.components->components)
      eff.push_back(res.seconds > 0 && k.standard_error > 0
                        ? num(1 / (k.standard_error * k.standard_error * res.seconds))
                        : nlohmann::json());
    r["efficiency"] = eff;
  }
  if (job.has_target()) {
    // samples is what ran; max_samples the ceiling it had.
    r["samples"] = e.used + e.nonfinite;
    r["max_samples"] = job.samples;
    r["converged"] = res.converged;
    if (job.target_rel) r["target_rel_error"] = *job.target_rel;
    if (job.target_abs) r["target_abs_error"] = *job.target_abs;
    r["min_batches"] = kMinTargetBatches;
  }
  if (job.integral().importance.method == Importance::Method::Tabulated) {
    r["pilot_samples"] = job.integral().importance.pilot;
    r["importance"] = {{"method", "tabulated"},
                       {"bins", job.integral().importance.bins},
                       {"floor", job.integral().importance.floor}};
  }
  if (job.integral().importance.method == Importance::Method::Rejection) {
    // Samples kept per candidate drawn: 1 / (max * measure of the domain)
    // when pdf is normalized and below max.
    r["attempts"] = e.attempts;
    r["acceptance"] =
        e.attempts ? num(static_cast<double>(e.used + e.nonfinite) / e.attempts) : nlohmann::json();
  }
  if (res.components && !job.integral().exact_components.empty()) {
    nlohmann::json err = nlohmann::json::array();
    for (std::size_t k = 0; k < res.components->components.size(); ++k)
      err.push_back(num(res.components->components[k].estimate - job.integral().exact_components[k]));
    r["exact"] = job.integral().exact_components;
    r["error"] = err;
  }
  if (job.integral().exact) {
    r["exact"] = *job.integral().exact;
    r["error"] = num(e.estimate - *job.integral().exact);
  }
  r["warnings"] = warnings_json(res);
  if (res.vegas) {
    const VegasSummary& v = *res.vegas;
    r["batches"] = v.iterations.size();
    r["chi2_dof"] = num(v.chi2_dof);
    r["chi2_p"] = num(v.chi2_p);
    r["reliable"] = v.reliable;
    nlohmann::json its = nlohmann::json::array();
    for (const auto& it : v.iterations)
      its.push_back({{"estimate", num(it.estimate)},
                     {"stderr", num(it.standard_error)},
                     {"samples", it.samples},
                     {"nonfinite", it.nonfinite},
                     {"averaged", it.averaged}});
    r["iterations"] = its;
  }
  return r;
}

std::filesystem::path write_result(const std::filesystem::path& out_dir, const std::string& name,
                                   const nlohmann::json& result) {
  const auto path = out_dir / (name + ".json");
  if (result.value("partial", false)) {
    // What merge replays is sealed: a partial whose content changed after
    // this is refused there.
    nlohmann::json sealed = result;
    seal_json(sealed);
    write_file_atomic(path, sealed.dump(2) + "\n");
    return path;
  }
  write_file_atomic(path, result.dump(2) + "\n");
  return path;
}

}  // namespace strata
