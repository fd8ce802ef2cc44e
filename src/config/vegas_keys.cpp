// The vegas keys: iterations, warmup, bins, warmup_fraction,
// max_warmup_fraction, alpha, beta, points.
// Checked against the config's own sampler, so that `run --sampler plain`
// still runs a vegas config.
#include <nlohmann/json.hpp>

#include "config/parts.hpp"

namespace strata::cfg {
namespace {

// The vegas keys of one job, and whether its config says sampler = "vegas".
struct VegasInput {
  const JobInput& in;
  bool vegas;

  // The key's node, if the config has it and its sampler is vegas.
  const toml::node* get(const char* k) const {
    const toml::node* n = in.t.get(k);
    if (n && !vegas) {
      in.c.error(line_of(*n), in.key(k),
                 "is a key of sampler = \"vegas\"; drop it or set that sampler");
      return nullptr;
    }
    return n;
  }

  void integer(const char* k, int lo, int hi, int& out) const {
    const toml::node* n = get(k);
    if (!n) return;
    auto i = n->as_integer();
    if (!i || i->get() < lo || i->get() > hi)
      in.c.error(line_of(*n), in.key(k),
                 "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi));
    else
      out = static_cast<int>(i->get());
  }

  void real(const char* k, double hi, double& out) const {
    const toml::node* n = get(k);
    if (!n) return;
    auto v = as_number(*n);
    if (!v || !(*v >= 0) || !(*v <= hi))
      in.c.error(line_of(*n), in.key(k), "must be a number from 0 to " + nlohmann::json(hi).dump());
    else
      out = *v;
  }
};

}  // namespace

bool says_vegas(const toml::table& t) {
  const toml::node* sampler = t.get("sampler");
  return sampler && sampler->as_string() && sampler->as_string()->get() == std::string("vegas");
}

void read_vegas_keys(const JobInput& in, Job& job) {
  const VegasInput v{in, says_vegas(in.t)};
  v.integer("iterations", 1, 1000, job.integral().vegas.iterations);
  v.integer("warmup", 0, 1000, job.integral().vegas.warmup);
  v.integer("bins", 2, kMaxVegasBins, job.integral().vegas.bins);
  v.real("alpha", 4, job.integral().vegas.alpha);
  v.real("warmup_fraction", 0.9, job.integral().vegas.warmup_fraction);
  v.real("max_warmup_fraction", 0.9, job.integral().vegas.max_warmup_fraction);
  v.real("beta", 1, job.integral().vegas.beta);
  if (const toml::node* n = v.get("points")) {
    const auto s = n->as_string();
    const auto p = vegas_points_from_string(s ? s->get() : "");
    if (p)
      job.integral().vegas.points = *p;
    else
      in.c.error(line_of(*n), in.key("points"), "must be \"auto\", \"random\" or \"sobol\"");
  }
}

}  // namespace strata::cfg
