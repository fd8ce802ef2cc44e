#include "strata/job.hpp"

#include "strata/hash.hpp"

namespace strata {

const char* to_string(Sampler s) { return s == Sampler::Plain ? "plain" : "stratified"; }
const char* to_string(Precision p) { return p == Precision::Single ? "single" : "double"; }

double Job::volume() const {
  double v = 1;
  for (std::size_t i = 0; i < lower.size(); ++i) v *= upper[i] - lower[i];
  return v;
}

bool Job::unit_box() const {
  for (std::size_t i = 0; i < lower.size(); ++i)
    if (lower[i] != 0.0 || upper[i] != 1.0) return false;
  return true;
}

std::uint32_t Job::stream() const {
  const std::uint64_t h = fnv1a64(name);
  return static_cast<std::uint32_t>(h ^ (h >> 32));
}

nlohmann::json Job::resolved() const {
  nlohmann::json params_json = nlohmann::json::object();
  for (const auto& p : params) {
    if (p.is_integer)
      params_json[p.name] = p.integer;
    else
      params_json[p.name] = p.real;
  }
  nlohmann::json j = {{"name", name},
                      {"type", type},
                      {"dims", dims},
                      {"lower", lower},
                      {"upper", upper},
                      {"integrand", integrand},
                      {"params", params_json},
                      {"samples", samples},
                      {"batch", batch},
                      {"sampler", to_string(sampler)},
                      {"precision", to_string(precision)},
                      {"seed", seed}};
  if (exact) j["exact"] = *exact;
  return j;
}

std::string Job::hash() const { return hex64(fnv1a64(resolved().dump())); }

}  // namespace strata
