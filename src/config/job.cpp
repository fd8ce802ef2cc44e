#include "strata/job.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "config/render_resolved.hpp"
#include "core/hash.hpp"
#include "strata/config.hpp"

namespace strata {

const char* to_string(Sampler s) {
  switch (s) {
    case Sampler::Plain:
      return "plain";
    case Sampler::Stratified:
      return "stratified";
    case Sampler::Latin:
      return "latin";
    case Sampler::Sobol:
      return "sobol";
    case Sampler::Vegas:
      return "vegas";
  }
  return "?";
}
std::optional<Sampler> sampler_from_string(std::string_view name) {
  if (name == "plain") return Sampler::Plain;
  if (name == "stratified") return Sampler::Stratified;
  if (name == "latin") return Sampler::Latin;
  if (name == "sobol") return Sampler::Sobol;
  if (name == "vegas") return Sampler::Vegas;
  return std::nullopt;
}

const std::vector<std::string>& sampler_names() {
  static const std::vector<std::string> names = {"plain", "stratified", "latin", "sobol", "vegas"};
  return names;
}

const char* to_string(Precision p) { return p == Precision::Single ? "single" : "double"; }

void Job::split_vegas() {
  if (integral().vegas.iterations == 0)
    integral().vegas.iterations = default_vegas_iterations(point_dims());
  const auto w = static_cast<std::uint64_t>(integral().vegas.warmup);
  const auto i = static_cast<std::uint64_t>(integral().vegas.iterations);
  integral().vegas.warmup_samples =
      w ? static_cast<std::uint64_t>(static_cast<double>(samples) *
                                     integral().vegas.warmup_fraction) /
              w
        : 0;
  // The probe of an auto job comes out of the averaged samples, so that the
  // job draws no more than it was given whichever way the probe goes.
  const std::uint64_t probe_net = vegas_probe_net(integral().vegas.warmup_samples);
  integral().vegas.probe_samples = integral().vegas.points == VegasPoints::Auto && w > 0 &&
                                           i >= 2 && vegas_nets_apply() && probe_net
                                       ? 2 * kVegasProbeNets * probe_net
                                       : 0;
  const std::uint64_t averaged = samples - w * integral().vegas.warmup_samples;
  if (integral().vegas.probe_samples * 4 > averaged) integral().vegas.probe_samples = 0;
  batch = (averaged - integral().vegas.probe_samples) / i;
  const std::uint64_t total =
      w * integral().vegas.warmup_samples + integral().vegas.probe_samples + i * batch;
  if (total != samples && !requested_samples) requested_samples = samples;
  samples = total;
}

void Job::resize(std::uint64_t n, std::uint64_t b) {
  samples = n;
  requested_samples = 0;
  if (is_render()) {  // spp, and a pass of at most all of them
    batch = std::min(b, n);
    return;
  }
  if (sampler == Sampler::Vegas) {
    split_vegas();
    return;
  }
  batch = b;
  if (!integral().grid.empty()) {
    // n is each point's, in whole batches.
    Grid& g = integral().grid;
    const std::uint64_t per = n > b ? n - n % b : n;
    if (per < n) requested_samples = n * g.size();
    if (per < b) batch = per;
    g.point_samples = per;
    samples = per * g.size();
    return;
  }
  round_to_batches();
}

void Job::round_to_batches() {
  if (sampler == Sampler::Vegas) return;  // split_vegas does its own rounding
  // A grid's points follow one another in its batches: each point whole
  // batches, plain's too.
  const bool whole = is_replicated(sampler) || (!is_render() && !integral().grid.empty());
  if (!whole || batch == 0 || samples <= batch || samples % batch == 0) return;
  if (!requested_samples) requested_samples = samples;
  samples -= samples % batch;
}

const char* to_string(Domain d) {
  switch (d) {
    case Domain::Box:
      return "box";
    case Domain::Hemisphere:
      return "hemisphere";
    case Domain::Sphere:
      return "sphere";
    case Domain::Simplex:
      return "simplex";
  }
  return "?";
}

std::optional<Domain> domain_from_string(std::string_view name) {
  for (Domain d : {Domain::Box, Domain::Hemisphere, Domain::Sphere, Domain::Simplex})
    if (name == to_string(d)) return d;
  return std::nullopt;
}

std::optional<VegasPoints> vegas_points_from_string(std::string_view name) {
  for (VegasPoints p : {VegasPoints::Auto, VegasPoints::Random, VegasPoints::Sobol})
    if (name == to_string(p)) return p;
  return std::nullopt;
}

const char* to_string(VegasPoints p) {
  switch (p) {
    case VegasPoints::Auto:
      return "auto";
    case VegasPoints::Random:
      return "random";
    case VegasPoints::Sobol:
      return "sobol";
  }
  return "?";
}

const char* to_string(Importance::Method m) {
  switch (m) {
    case Importance::Method::None:
      return "none";
    case Importance::Method::Cosine:
      return "cosine";
    case Importance::Method::InverseCdf:
      return "inverse_cdf";
    case Importance::Method::Rejection:
      return "rejection";
    case Importance::Method::Tabulated:
      return "tabulated";
  }
  return "?";
}

std::uint64_t default_pilot(std::uint64_t n) {
  return std::clamp<std::uint64_t>(n / 10, std::uint64_t{1} << 14, std::uint64_t{1} << 22);
}

double Job::estimate_scale() const {
  return integral().importance.method != Importance::Method::None ? 1 : measure();
}

double Job::measure() const {
  switch (integral().domain) {
    case Domain::Hemisphere:
      return 2 * std::numbers::pi;
    case Domain::Sphere:
      return 4 * std::numbers::pi;
    case Domain::Simplex:
      return 1 / std::tgamma(integral().dims + 1.0);
    case Domain::Box:
      break;
  }
  double v = 1;
  for (std::size_t i = 0; i < integral().lower.size(); ++i)
    v *= integral().upper[i] - integral().lower[i];
  return v;
}

int Job::point_dims() const {
  switch (integral().domain) {
    case Domain::Hemisphere:
    case Domain::Sphere:
      return 2;
    case Domain::Simplex:
      return integral().dims + 1;
    case Domain::Box:
      break;
  }
  return integral().dims;
}

bool Job::unit_box() const {
  for (std::size_t i = 0; i < integral().lower.size(); ++i)
    if (integral().lower[i] != 0.0 || integral().upper[i] != 1.0) return false;
  return true;
}

std::uint32_t Job::stream() const {
  const std::uint64_t h = fnv1a64(name);
  return static_cast<std::uint32_t>(h ^ (h >> 32));
}

nlohmann::json Job::resolved() const {
  if (is_render()) return render_resolved(*this);
  nlohmann::json params_json = nlohmann::json::object();
  for (const auto& p : integral().params) {
    if (p.is_integer)
      params_json[p.name] = p.integer;
    else
      params_json[p.name] = p.real;
  }
  nlohmann::json j = {{"name", name},
                      {"type", type},
                      {"dims", integral().dims},
                      {"lower", integral().lower},
                      {"upper", integral().upper},
                      {"integrand", integral().integrand},
                      {"params", params_json},
                      {"samples", samples},
                      {"batch", batch},
                      {"sampler", to_string(sampler)},
                      {"precision", to_string(integral().precision)},
                      {"seed", seed}};
  if (integral().exact) j["exact"] = *integral().exact;
  if (target_rel) j["target_rel_error"] = *target_rel;
  if (target_abs) j["target_abs_error"] = *target_abs;
  // Only when not the default, so that box jobs keep their hashes.
  if (integral().domain != Domain::Box) j["domain"] = to_string(integral().domain);
  if (integral().importance.method == Importance::Method::Cosine)
    j["importance"] = {{"method", "cosine"}, {"exponent", integral().importance.exponent}};
  if (integral().importance.method == Importance::Method::InverseCdf)
    j["importance"] = {{"method", "inverse_cdf"},
                       {"pdf", integral().importance.pdf},
                       {"inverse_cdf", integral().importance.inverse_cdf}};
  if (integral().importance.method == Importance::Method::Rejection)
    j["importance"] = {{"method", "rejection"},
                       {"pdf", integral().importance.pdf},
                       {"max", integral().importance.max}};
  if (integral().importance.method == Importance::Method::Tabulated)
    j["importance"] = {{"method", "tabulated"},
                       {"bins", integral().importance.bins},
                       {"pilot", integral().importance.pilot},
                       {"floor", integral().importance.floor}};
  // Only with a grid, so that other jobs keep their hashes.
  if (!integral().grid.empty())
    j["grid"] = {{"names", integral().grid.names},
                 {"points", integral().grid.points},
                 {"common_random_numbers", integral().grid.common_random_numbers}};
  // Only with components, so that scalar jobs keep their hashes.
  if (integral().components > 1) {
    j["components"] = integral().components;
    j["covariance"] = integral().covariance;
    if (!integral().exact_components.empty()) j["exact"] = integral().exact_components;
  }
  if (sampler == Sampler::Vegas)
    j["vegas"] = {{"iterations", integral().vegas.iterations},
                  {"warmup", integral().vegas.warmup},
                  {"warmup_fraction", integral().vegas.warmup_fraction},
                  {"max_warmup_fraction", integral().vegas.max_warmup_fraction},
                  {"warmup_samples", integral().vegas.warmup_samples},
                  {"probe_samples", integral().vegas.probe_samples},
                  {"bins", integral().vegas.bins},
                  {"alpha", integral().vegas.alpha},
                  {"beta", integral().vegas.beta},
                  {"points", to_string(integral().vegas.points)}};
  return j;
}

std::string Job::hash() const { return hex64(fnv1a64(resolved().dump())); }

Job job_from_resolved(const nlohmann::json& r) {
  try {
    if (r.at("type") == "render") return render_from_resolved(r);
    Job j;
    j.name = r.at("name").get<std::string>();
    j.type = r.at("type").get<std::string>();
    j.integral().dims = r.at("dims").get<int>();
    j.integral().lower = r.at("lower").get<std::vector<double>>();
    j.integral().upper = r.at("upper").get<std::vector<double>>();
    j.integral().integrand = r.at("integrand").get<std::string>();
    for (const auto& [k, v] : r.at("params").items()) {
      Param p;
      p.name = k;
      p.is_integer = v.is_number_integer();
      if (p.is_integer) p.integer = v.get<std::int64_t>();
      p.real = v.get<double>();
      j.integral().params.push_back(p);
    }
    j.samples = r.at("samples").get<std::uint64_t>();
    j.batch = r.at("batch").get<std::uint64_t>();
    const auto sampler = r.at("sampler").get<std::string>();
    if (auto s = sampler_from_string(sampler))
      j.sampler = *s;
    else
      throw std::runtime_error("unknown sampler '" + sampler + "'");
    j.integral().precision =
        r.at("precision").get<std::string>() == "single" ? Precision::Single : Precision::Double;
    j.seed = r.at("seed").get<std::uint64_t>();
    if (r.contains("exact") && r.at("exact").is_array())
      j.integral().exact_components = r.at("exact").get<std::vector<double>>();
    else if (r.contains("exact"))
      j.integral().exact = r.at("exact").get<double>();
    if (r.contains("grid")) {
      const auto& g = r.at("grid");
      j.integral().grid.names = g.at("names").get<std::vector<std::string>>();
      j.integral().grid.points = g.at("points").get<std::vector<std::vector<double>>>();
      j.integral().grid.common_random_numbers = g.at("common_random_numbers").get<bool>();
      if (j.integral().grid.points.empty()) throw std::runtime_error("a grid of no points");
      for (const auto& p : j.integral().grid.points)
        if (p.size() != j.integral().grid.names.size())
          throw std::runtime_error("a grid point of " + std::to_string(p.size()) + " values for " +
                                   std::to_string(j.integral().grid.names.size()) + " names");
    }
    if (r.contains("components")) {
      j.integral().components = r.at("components").get<int>();
      j.integral().covariance = r.at("covariance").get<bool>();
      if (j.integral().components < 2 || j.integral().components > kMaxComponents)
        throw std::runtime_error("components outside 2.." + std::to_string(kMaxComponents));
    }
    if (r.contains("target_rel_error")) j.target_rel = r.at("target_rel_error").get<double>();
    if (r.contains("target_abs_error")) j.target_abs = r.at("target_abs_error").get<double>();
    if (r.contains("domain")) {
      auto d = domain_from_string(r.at("domain").get<std::string>());
      if (!d) throw std::runtime_error("unknown domain " + r.at("domain").dump());
      j.integral().domain = *d;
    }
    if (r.contains("importance")) {
      const auto& imp = r.at("importance");
      const std::string method = imp.at("method").get<std::string>();
      if (method == "cosine") {
        j.integral().importance.method = Importance::Method::Cosine;
        j.integral().importance.exponent = imp.at("exponent").get<double>();
      } else if (method == "inverse_cdf") {
        j.integral().importance.method = Importance::Method::InverseCdf;
        j.integral().importance.pdf = imp.at("pdf").get<std::vector<std::string>>();
        j.integral().importance.inverse_cdf = imp.at("inverse_cdf").get<std::vector<std::string>>();
      } else if (method == "tabulated") {
        j.integral().importance.method = Importance::Method::Tabulated;
        j.integral().importance.bins = imp.at("bins").get<int>();
        j.integral().importance.pilot = imp.at("pilot").get<std::uint64_t>();
        j.integral().importance.floor = imp.at("floor").get<double>();
      } else if (method == "rejection") {
        j.integral().importance.method = Importance::Method::Rejection;
        j.integral().importance.pdf = imp.at("pdf").get<std::vector<std::string>>();
        j.integral().importance.max = imp.at("max").get<double>();
      } else {
        throw std::runtime_error("unknown importance method '" + method + "'");
      }
    }
    if (r.contains("vegas")) {
      const auto& v = r.at("vegas");
      j.integral().vegas.iterations = v.at("iterations").get<int>();
      j.integral().vegas.warmup = v.at("warmup").get<int>();
      j.integral().vegas.warmup_fraction = v.at("warmup_fraction").get<double>();
      j.integral().vegas.max_warmup_fraction = v.value("max_warmup_fraction", 0.0);
      j.integral().vegas.warmup_samples = v.at("warmup_samples").get<std::uint64_t>();
      j.integral().vegas.probe_samples = v.value("probe_samples", std::uint64_t{0});
      j.integral().vegas.bins = v.at("bins").get<int>();
      j.integral().vegas.alpha = v.at("alpha").get<double>();
      j.integral().vegas.beta = v.at("beta").get<double>();
      const std::string points = v.value("points", "random");
      const auto p = vegas_points_from_string(points);
      if (!p) throw std::runtime_error("unknown vegas points '" + points + "'");
      j.integral().vegas.points = *p;
    }
    if (j.batch < 1 || j.samples < 1) throw std::runtime_error("samples and batch must be >= 1");
    if (!j.integral().grid.empty()) {
      Grid& g = j.integral().grid;
      g.point_samples = j.samples / g.size();
      if (g.point_samples * g.size() != j.samples || g.point_samples % j.batch != 0)
        throw std::runtime_error("a grid's samples are not whole batches at each point");
    }
    return j;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("malformed job description: ") + e.what());
  }
}

}  // namespace strata
