#include "strata/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "config/toml_util.hpp"
#include "strata/counts.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;
using namespace cfg;

const std::vector<std::string> kJobKeys = {"name",
                                           "type",
                                           "dims",
                                           "lower",
                                           "upper",
                                           "integrand",
                                           "params",
                                           "samples",
                                           "batch",
                                           "sampler",
                                           "precision",
                                           "seed",
                                           "exact",
                                           "sweep",
                                           "domain",
                                           "importance",
                                           "target_rel_error",
                                           "target_abs_error",
                                           "iterations",
                                           "warmup",
                                           "bins",
                                           "warmup_fraction",
                                           "alpha",
                                           "beta"};
const std::vector<std::string> kSweepKeys = {"samples", "samplers"};
const std::vector<std::string> kImportanceKeys = {"method", "exponent", "pdf",   "inverse_cdf",
                                                  "max",    "bins",     "pilot", "floor"};

// Names the integrand may not take for a parameter: the ones strata defines
// itself around the integrand, and C keywords.
const std::set<std::string> kReserved = {
    "DIMS",     "x",      "real",   "int",     "float",  "double",  "uint",   "long",   "char",
    "void",     "const",  "return", "if",      "else",   "for",     "while",  "do",     "break",
    "continue", "switch", "case",   "default", "struct", "typedef", "sizeof", "static", "unsigned",
    "signed",   "short",  "bool",   "half",    "true",   "false",   "goto",   "inline"};

// Where the integrand's text begins in the file, so that compiler messages
// can point at the user's own lines. toml++ gives the position of the opening
// quote; a multi-line string drops a newline right after its delimiter.
void locate_integrand(std::string_view text, const toml::node& n, Job& job) {
  const int line = line_of(n);
  const int col = static_cast<int>(n.source().begin.column);
  std::string_view rest = text;
  for (int l = 1; l < line && !rest.empty(); ++l) {
    auto nl = rest.find('\n');
    rest = nl == std::string_view::npos ? std::string_view{} : rest.substr(nl + 1);
  }
  std::string_view this_line = rest.substr(0, rest.find('\n'));
  std::size_t at = static_cast<std::size_t>(std::max(col - 1, 0));
  std::size_t delim = 1;
  if (this_line.substr(at, 3) == "\"\"\"" || this_line.substr(at, 3) == "'''") delim = 3;
  std::string_view after = at + delim <= this_line.size() ? this_line.substr(at + delim) : "";
  // TOML trims only a newline that follows the delimiter at once.
  const bool newline_after = delim == 3 && (after.empty() || after == "\r");
  if (newline_after) {
    job.integrand_line = line + 1;
    job.integrand_column = 1;
  } else {
    job.integrand_line = line;
    job.integrand_column = col + static_cast<int>(delim);
  }
}

// The vegas keys: iterations, warmup, bins, alpha, beta. Checked against
// the config's own sampler, so that `run --sampler plain` still runs a
// vegas config.
void parse_vegas(Ctx& c, const toml::table& t, const std::string& where, Job& job) {
  const toml::node* sampler = t.get("sampler");
  const bool vegas =
      sampler && sampler->as_string() && sampler->as_string()->get() == std::string("vegas");
  // The key's node, if the config has it and its sampler is vegas.
  auto vegas_key = [&](const char* k) -> const toml::node* {
    const toml::node* n = t.get(k);
    if (n && !vegas) {
      c.error(line_of(*n), where + "." + k,
              "is a key of sampler = \"vegas\"; drop it or set that sampler");
      return nullptr;
    }
    return n;
  };
  auto integer = [&](const char* k, int lo, int hi, int& out) {
    const toml::node* n = vegas_key(k);
    if (!n) return;
    const std::string key = where + "." + k;
    auto i = n->as_integer();
    if (!i || i->get() < lo || i->get() > hi)
      c.error(line_of(*n), key,
              "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi));
    else
      out = static_cast<int>(i->get());
  };
  integer("iterations", 1, 1000, job.vegas.iterations);
  integer("warmup", 0, 1000, job.vegas.warmup);
  integer("bins", 2, kMaxVegasBins, job.vegas.bins);
  auto real = [&](const char* k, double hi, double& out) {
    const toml::node* n = vegas_key(k);
    if (!n) return;
    const std::string key = where + "." + k;
    auto v = as_number(*n);
    if (!v || !(*v >= 0) || !(*v <= hi))
      c.error(line_of(*n), key, "must be a number from 0 to " + nlohmann::json(hi).dump());
    else
      out = *v;
  };
  real("alpha", 4, job.vegas.alpha);
  real("warmup_fraction", 0.9, job.vegas.warmup_fraction);
  real("beta", 1, job.vegas.beta);
  if (job.sampler == Sampler::Vegas) {
    const toml::node* n = t.get("batch");
    if (n && vegas)
      c.error(line_of(*n), where + ".batch",
              "a vegas job splits its samples evenly over its iterations; drop batch and set "
              "iterations and warmup");
    job.batch_given = false;  // a --sampler vegas override splits samples the same way
    if (job.importance.method == Importance::Method::Rejection ||
        job.importance.method == Importance::Method::Tabulated)
      c.error(line_of(*t.get("importance")), where + ".importance",
              std::string(to_string(job.importance.method)) +
                  " importance does not compose with vegas (which adapts its own density); use "
                  "another sampler");
    if (job.has_target())
      c.error(job.line, where + ".target_rel_error",
              "a vegas job runs a fixed number of iterations; a target error is not supported "
              "with it yet (drop the target, or use another sampler)");
  }
}

// importance = { method = "cosine", exponent = 1 }, or
// importance = { method = "inverse_cdf", pdf = "...", inverse_cdf = "..." }
void parse_importance(Ctx& c, const toml::node* n, const std::string& key, Job& job) {
  if (!n) return;
  const toml::table* t = n->as_table();
  if (!t) {
    c.error(line_of(*n), key, "must be a table, e.g. importance = { method = \"cosine\" }");
    return;
  }
  unknown_keys(c, *t, kImportanceKeys, key);
  const toml::node* m = t->get("method");
  const auto* name = m ? m->as_string() : nullptr;
  const char* methods = "expected \"cosine\", \"inverse_cdf\", \"rejection\" or \"tabulated\"";
  if (!name) {
    c.error(m ? line_of(*m) : line_of(*n), key + ".method",
            std::string("is missing or not a string; ") + methods);
    return;
  }
  // Each method's own keys; a key of another method is refused by name.
  static const std::map<std::string, std::vector<std::string>> kOwnKeys = {
      {"cosine", {"exponent"}},
      {"inverse_cdf", {"pdf", "inverse_cdf"}},
      {"rejection", {"pdf", "max"}},
      {"tabulated", {"bins", "pilot", "floor"}}};
  const auto own = kOwnKeys.find(name->get());
  if (own == kOwnKeys.end()) {
    c.error(line_of(*m), key + ".method", "unknown method '" + name->get() + "'; " + methods);
    return;
  }
  for (auto&& [k, v] : *t) {
    const std::string ks(k.str());
    if (ks == "method" ||
        std::find(kImportanceKeys.begin(), kImportanceKeys.end(), ks) == kImportanceKeys.end() ||
        std::find(own->second.begin(), own->second.end(), ks) != own->second.end())
      continue;  // (unknown keys are reported above)
    c.error(line_of(v), key + "." + ks, "is not a key of method = \"" + name->get() + "\"");
  }
  Importance& imp = job.importance;
  if (name->get() == "cosine") {
    imp.method = Importance::Method::Cosine;
    if (job.domain != Domain::Hemisphere)
      c.error(line_of(*m), key + ".method",
              "cosine sampling is over the hemisphere around z; set domain = \"hemisphere\"");
    if (const toml::node* e = t->get("exponent")) {
      auto v = as_number(*e);
      if (!v || !(*v >= 0) || *v > 1e6)
        c.error(line_of(*e), key + ".exponent", "must be a number from 0 to 1e6");
      else
        imp.exponent = *v;
    }
    return;
  }
  if (name->get() == "tabulated") {
    imp.method = Importance::Method::Tabulated;
    if (job.domain != Domain::Box)
      c.error(line_of(*m), key + ".method",
              "tabulated builds a density on the axes of a box; it needs domain = \"box\"");
    if (const toml::node* e = t->get("bins")) {
      auto i = e->as_integer();
      if (!i || i->get() < 2 || i->get() > 4096)
        c.error(line_of(*e), key + ".bins", "must be an integer from 2 to 4096");
      else
        imp.bins = static_cast<int>(i->get());
    }
    if (const toml::node* e = t->get("pilot")) {
      if (auto v = as_count(c, *e, key + ".pilot")) {
        if (*v < 64 || *v > kMaxBatch)
          c.error(line_of(*e), key + ".pilot", "must be from 64 to 2^31 samples");
        else
          imp.pilot = *v;
      }
    }
    if (const toml::node* e = t->get("floor")) {
      auto v = as_number(*e);
      if (!v || !(*v >= 0) || !(*v <= 1))
        c.error(line_of(*e), key + ".floor",
                "must be a number from 0 to 1: the share of the uniform density mixed in, so "
                "that nothing the pilot missed has zero density");
      else
        imp.floor = *v;
    }
    return;
  }
  if (name->get() == "rejection") {
    // pdf: one expression of the point x; max: a bound on it.
    imp.method = Importance::Method::Rejection;
    const toml::node* e = t->get("pdf");
    if (!e || !e->as_string() ||
        e->as_string()->get().find_first_not_of(" \t\r\n") == std::string::npos) {
      c.error(e ? line_of(*e) : line_of(*n), key + ".pdf",
              "must be an OpenCL C expression of the point x (x[0], x[1], ...), the density "
              "normalized over the domain");
    } else {
      imp.pdf = {e->as_string()->get()};
      imp.pdf_lines = {line_of(*e)};
    }
    const toml::node* mx = t->get("max");
    auto v = mx ? as_number(*mx) : std::nullopt;
    if (!v || !(*v > 0) || !std::isfinite(*v))
      c.error(mx ? line_of(*mx) : line_of(*n), key + ".max",
              "must be a number above 0: a bound on pdf over the domain (candidates are kept "
              "with probability pdf / max)");
    else
      imp.max = *v;
    return;
  }
  imp.method = Importance::Method::InverseCdf;
  if (job.domain != Domain::Box)
    c.error(line_of(*m), key + ".method",
            "inverse_cdf warps the axes of a box; it needs domain = \"box\"");
  // One expression for every axis, or an array of one per axis.
  auto exprs = [&](const char* k, const char* var, std::vector<std::string>& out,
                   std::vector<int>& lines) {
    const toml::node* e = t->get(k);
    const std::string ek = key + "." + k;
    if (!e) {
      c.error(line_of(*n), ek,
              std::string("is missing; give an OpenCL C expression in ") + var +
                  " (or an array of one per axis)");
      return;
    }
    if (auto str = e->as_string()) {
      out = {str->get()};
      lines = {line_of(*e)};
    } else if (auto a = e->as_array()) {
      for (std::size_t i = 0; i < a->size(); ++i) {
        auto item = a->get(i)->as_string();
        if (!item) {
          c.error(line_of(*a->get(i)), ek + "[" + std::to_string(i) + "]", "must be a string");
          return;
        }
        out.push_back(item->get());
        lines.push_back(line_of(*a->get(i)));
      }
      if (static_cast<int>(out.size()) != job.dims)
        c.error(line_of(*e), ek,
                "has " + std::to_string(out.size()) + " expressions but dims = " +
                    std::to_string(job.dims) + "; give one for all axes or one per axis");
    } else {
      c.error(line_of(*e), ek, "must be a string or an array of strings");
      return;
    }
    for (const auto& x : out)
      if (x.find_first_not_of(" \t\r\n") == std::string::npos) c.error(line_of(*e), ek, "is empty");
  };
  exprs("pdf", "t", imp.pdf, imp.pdf_lines);
  exprs("inverse_cdf", "u", imp.inverse_cdf, imp.inverse_cdf_lines);
}

// [job.sweep]: samples = [1e3, 1e4] or "1e3:1e8:x10", samplers = ["plain", ...].
void parse_sweep(Ctx& c, const toml::node* n, const std::string& key, Job& job) {
  if (!n) return;
  const toml::table* t = n->as_table();
  if (!t) {
    c.error(line_of(*n), key, "must be a table, e.g. sweep = { samples = \"1e3:1e8:x10\" }");
    return;
  }
  unknown_keys(c, *t, kSweepKeys, key);
  if (const toml::node* s = t->get("samples")) {
    std::string why;
    if (auto text = s->as_string()) {
      if (auto list = parse_count_list(text->get(), &why))
        job.sweep_samples = *list;
      else
        c.error(line_of(*s), key + ".samples", why);
    } else if (auto a = s->as_array()) {
      std::vector<std::uint64_t> list;
      for (std::size_t i = 0; i < a->size(); ++i)
        if (auto v = as_count(c, *a->get(i), key + ".samples[" + std::to_string(i) + "]"))
          list.push_back(*v);
      if (list.size() == a->size() && normalize_count_list(list, &why))
        job.sweep_samples = list;
      else if (list.size() == a->size())
        c.error(line_of(*s), key + ".samples", why);
    } else {
      c.error(line_of(*s), key + ".samples",
              "must be an array of counts or a range string like \"1e3:1e8:x10\", got " +
                  type_name(*s));
    }
  } else {
    c.error(line_of(*n), key + ".samples", "is missing; say which sample counts to sweep over");
  }
  if (const toml::node* s = t->get("samplers")) {
    const toml::array* a = s->as_array();
    if (!a) {
      c.error(line_of(*s), key + ".samplers", "must be an array of sampler names");
      return;
    }
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string k = key + ".samplers[" + std::to_string(i) + "]";
      auto name = a->get(i)->as_string();
      auto sm = name ? sampler_from_string(name->get()) : std::nullopt;
      if (sm)
        job.sweep_samplers.push_back(*sm);
      else
        c.error(line_of(*a->get(i)), k, "must be one of " + quoted_list(sampler_names()));
    }
  }
}

std::optional<Job> parse_job(std::string_view text, Ctx& c, const toml::table& t, std::size_t index,
                             const Overrides& ov) {
  Job job;
  job.file = c.file;
  job.line = static_cast<int>(t.source().begin.line);
  job.index = static_cast<int>(index);
  const std::string where = "job[" + std::to_string(index) + "]";
  const bool ok_before = c.ok;
  c.ok = true;

  unknown_keys(c, t, kJobKeys, where);

  auto key = [&](const char* k) { return where + "." + k; };
  auto get_string = [&](const char* k) -> std::optional<std::string> {
    const toml::node* n = t.get(k);
    if (!n) return std::nullopt;
    if (auto s = n->as_string()) return s->get();
    c.error(line_of(*n), key(k), "must be a string, got " + type_name(*n));
    return std::nullopt;
  };

  // name
  if (const toml::node* n = t.get("name")) {
    if (auto s = get_string("name")) {
      static const std::regex re("[A-Za-z0-9_.-]+");
      if (s->size() > 200)
        c.error(line_of(*n), key("name"), "is longer than 200 characters");
      else if (s->ends_with(".checkpoint") || s->ends_with(".sweep"))
        c.error(line_of(*n), key("name"),
                "'" + *s +
                    "' ends like a file strata writes beside results (.checkpoint, .sweep); "
                    "choose another name");
      else if (!std::regex_match(*s, re) || *s == "." || *s == "..")
        c.error(line_of(*n), key("name"),
                "'" + *s +
                    "' is not a valid job name: use letters, digits, '_', '.' and '-' only "
                    "(it names the result file inside the out dir)");
      else
        job.name = *s;
    }
  } else {
    c.error(job.line, key("name"), "is missing; every job needs a name (it names its result file)");
  }

  // type
  if (auto s = get_string("type")) {
    if (*s != "integrate")
      c.error(line_of(*t.get("type")), key("type"),
              "unknown job type '" + *s + "'; expected \"integrate\"");
  }

  // domain: directions fix dims at 3 and take no box.
  if (auto s = get_string("domain")) {
    if (auto d = domain_from_string(*s))
      job.domain = *d;
    else
      c.error(line_of(*t.get("domain")), key("domain"),
              "unknown domain '" + *s +
                  "'; expected \"box\", \"hemisphere\", \"sphere\" or \"simplex\"");
  }
  const bool directions = job.domain == Domain::Hemisphere || job.domain == Domain::Sphere;
  if (job.domain != Domain::Box)
    for (const char* k : {"lower", "upper"})
      if (const toml::node* n = t.get(k))
        c.error(line_of(*n), key(k),
                std::string("has no meaning on the ") + to_string(job.domain) +
                    " domain; leave it out (only domain = \"box\" takes bounds)");

  // dims
  bool dims_ok = false;
  if (directions && !t.get("dims")) {
    job.dims = 3;  // x[0..2] is a unit vector
    dims_ok = true;
  } else if (const toml::node* n = t.get("dims")) {
    if (auto i = n->as_integer()) {
      if (i->get() < 1 || i->get() > kMaxDims)
        c.error(line_of(*n), key("dims"),
                "must be between 1 and " + std::to_string(kMaxDims) + ", got " +
                    std::to_string(i->get()));
      else {
        job.dims = static_cast<int>(i->get());
        dims_ok = true;
      }
    } else {
      c.error(line_of(*n), key("dims"), "must be an integer, got " + type_name(*n));
    }
  } else {
    c.error(job.line, key("dims"), "is missing; say how many dimensions the integral has");
  }
  if (dims_ok && directions && job.dims != 3) {
    c.error(line_of(*t.get("dims")), key("dims"),
            std::string("must be 3 on the ") + to_string(job.domain) +
                " domain (x[0..2] is a unit direction); leave it out");
    dims_ok = false;
  }
  if (dims_ok && job.domain == Domain::Simplex && job.dims + 1 > kMaxDims) {
    c.error(line_of(*t.get("dims")), key("dims"),
            "must be below " + std::to_string(kMaxDims) +
                " on the simplex (its points take dims + 1 uniforms)");
    dims_ok = false;
  }
  parse_importance(c, t.get("importance"), key("importance"), job);

  // lower / upper
  job.lower = bounds(c, t.get("lower"), key("lower"), job.dims, 0.0, dims_ok);
  job.upper = bounds(c, t.get("upper"), key("upper"), job.dims, 1.0, dims_ok);
  if (dims_ok && job.lower.size() == job.upper.size()) {
    for (std::size_t i = 0; i < job.lower.size(); ++i) {
      if (!(job.lower[i] < job.upper[i])) {
        std::ostringstream os;
        os << "lower must be below upper on every axis; on axis " << i
           << " lower = " << job.lower[i] << " and upper = " << job.upper[i];
        const toml::node* n = t.get("upper") ? t.get("upper") : t.get("lower");
        c.error(n ? line_of(*n) : job.line, key("upper"), os.str());
        break;
      }
    }
  }

  // integrand
  if (const toml::node* n = t.get("integrand")) {
    if (auto s = get_string("integrand")) {
      if (s->find_first_not_of(" \t\r\n") == std::string::npos)
        c.error(line_of(*n), key("integrand"), "is empty; write an OpenCL C expression or body");
      job.integrand = *s;
      locate_integrand(text, *n, job);
    }
  } else {
    c.error(job.line, key("integrand"),
            "is missing; give the body of `real f(const real *x)` or an expression in x");
  }

  // params
  if (const toml::node* n = t.get("params")) {
    if (auto pt = n->as_table()) {
      static const std::regex ident("[A-Za-z_][A-Za-z0-9_]*");
      for (auto&& [pk, pv] : *pt) {
        std::string name(pk.str());
        std::string pkey = key("params") + "." + name;
        if (!std::regex_match(name, ident) || kReserved.count(name) ||
            name.rfind("strata_", 0) == 0 || name.rfind("STRATA_", 0) == 0) {
          c.error(static_cast<int>(pk.source().begin.line), pkey,
                  "'" + name +
                      "' cannot name a parameter: use a C identifier that is not a keyword, "
                      "DIMS, x, real, or starts with strata_");
          continue;
        }
        Param p;
        p.name = name;
        if (auto i = pv.as_integer()) {
          p.is_integer = true;
          p.integer = i->get();
          p.real = static_cast<double>(i->get());
        } else if (auto f = pv.as_floating_point()) {
          p.real = f->get();
          if (!std::isfinite(p.real)) {
            c.error(line_of(pv), pkey, "must be a finite number");
            continue;
          }
        } else if (auto b = pv.as_boolean()) {
          p.is_integer = true;
          p.integer = b->get() ? 1 : 0;
          p.real = static_cast<double>(p.integer);
        } else {
          c.error(line_of(pv), pkey, "must be a number, got " + type_name(pv));
          continue;
        }
        job.params.push_back(p);
      }
      std::sort(job.params.begin(), job.params.end(),
                [](const Param& a, const Param& b) { return a.name < b.name; });
    } else {
      c.error(line_of(*n), key("params"),
              "must be a table of named numbers, e.g. params = { A = 5.0 }");
    }
  }

  parse_sweep(c, t.get("sweep"), key("sweep"), job);

  // samples, batch; a job with a sweep runs its largest point by default.
  if (const toml::node* n = t.get("samples")) {
    if (auto v = as_count(c, *n, key("samples"))) job.samples = *v;
  } else if (!job.sweep_samples.empty()) {
    job.samples = job.sweep_samples.back();
  } else if (!ov.samples) {
    c.error(job.line, key("samples"), "is missing; say how many samples to draw");
  }
  if (ov.samples) job.samples = *ov.samples;
  if (const toml::node* n = t.get("batch")) {
    if (auto v = as_count(c, *n, key("batch"))) {
      if (*v > kMaxBatch)
        c.error(
            line_of(*n), key("batch"),
            "must be at most 2^31 = " + std::to_string(kMaxBatch) + ", got " + std::to_string(*v));
      else {
        job.batch = *v;
        job.batch_given = true;
      }
    }
  } else if (job.samples > 0) {
    job.batch = 0;  // set below, once the sampler is known
  }

  // sampler
  if (auto s = get_string("sampler")) {
    if (auto sm = sampler_from_string(*s)) {
      job.sampler = *sm;
    } else {
      std::string hint = closest_key(*s, sampler_names());
      c.error(line_of(*t.get("sampler")), key("sampler"),
              "unknown sampler '" + *s + "'; expected one of " + quoted_list(sampler_names()) +
                  (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
    }
  }
  if (ov.sampler) job.sampler = *ov.sampler;

  // precision
  if (auto s = get_string("precision")) {
    if (*s == "single")
      job.precision = Precision::Single;
    else if (*s == "double")
      job.precision = Precision::Double;
    else
      c.error(line_of(*t.get("precision")), key("precision"),
              "unknown precision '" + *s + "'; expected \"single\" or \"double\"");
  }

  // seed
  if (const toml::node* n = t.get("seed")) {
    if (auto i = n->as_integer(); i && i->get() >= 0)
      job.seed = static_cast<std::uint64_t>(i->get());
    else
      c.error(line_of(*n), key("seed"), "must be a non-negative integer");
  }
  if (ov.seed) job.seed = *ov.seed;

  // exact
  if (const toml::node* n = t.get("exact")) {
    if (auto v = as_number(*n); v && std::isfinite(*v))
      job.exact = *v;
    else
      c.error(line_of(*n), key("exact"), "must be a finite number, got " + type_name(*n));
  }

  for (const char* k : {"target_rel_error", "target_abs_error"})
    if (const toml::node* n = t.get(k)) {
      auto v = as_number(*n);
      if (!v || !(*v > 0) || !std::isfinite(*v))
        c.error(line_of(*n), key(k), "must be a number above 0 (a standard error to reach)");
      else
        (std::string(k) == "target_rel_error" ? job.target_rel : job.target_abs) = *v;
    }

  // The inverse_cdf expressions take t and u as their arguments.
  if (job.importance.method == Importance::Method::InverseCdf)
    for (const auto& p : job.params)
      if (p.name == "t" || p.name == "u")
        c.error(line_of(*t.get("params")), key("params") + "." + p.name,
                "'" + p.name +
                    "' is the argument of the importance expressions (t of pdf, u of "
                    "inverse_cdf); rename the parameter");

  parse_vegas(c, t, where, job);
  if (job.importance.method == Importance::Method::Tabulated && job.importance.pilot == 0)
    job.importance.pilot = default_pilot(job.samples);

  if (job.sampler == Sampler::Vegas && job.samples > 0) {
    job.split_vegas();
  } else if (!job.batch_given && job.samples > 0) {
    job.batch = default_batch(job.samples, job.sampler, job.has_target());
  }
  job.round_to_batches();
  if (c.ok && job.sampler == Sampler::Vegas && job.vegas_smallest_iteration() < kMinVegasIteration)
    c.error(job.line, key("samples"),
            "a vegas job needs at least " + std::to_string(kMinVegasIteration) +
                " samples in each iteration, and samples = " + std::to_string(job.samples) +
                " gives " + std::to_string(job.vegas.warmup_samples) + " to each of " +
                std::to_string(job.vegas.warmup) + " warm-up iterations and " +
                std::to_string(job.batch) + " to each of " + std::to_string(job.vegas.iterations) +
                "; raise samples (or lower iterations, warmup or warmup_fraction)");
  if (c.ok && job.sampler == Sampler::Vegas && job.vegas.bins > 0 &&
      static_cast<std::uint64_t>(job.vegas.bins) * 2 > job.vegas_smallest_iteration()) {
    const toml::node* n = t.get("bins");
    c.error(n ? line_of(*n) : job.line, key("bins"),
            std::to_string(job.vegas.bins) + " intervals need at least " +
                std::to_string(2 * job.vegas.bins) +
                " samples in each iteration to train them, and the smallest has " +
                std::to_string(job.vegas_smallest_iteration()) +
                "; lower bins (or leave it out: the default fits the samples) or raise samples");
  }
  if (c.ok && job.sampler == Sampler::Vegas && job.vegas_largest_iteration() > kMaxBatch)
    c.error(job.line, key("samples"),
            "a vegas iteration may hold at most 2^31 samples, and samples = " +
                std::to_string(job.samples) + " gives " +
                std::to_string(job.vegas_largest_iteration()) +
                " to one; raise iterations or warmup, or lower samples");

  // (A vegas job's error comes from each iteration itself: one is allowed,
  // and its result says that nothing checks it.)
  if (c.ok && is_replicated(job.sampler) && job.sampler != Sampler::Vegas && job.batches() < 2) {
    const toml::node* n = t.get("batch");
    c.error(n ? line_of(*n) : job.line, key("batch"),
            std::string("a ") + to_string(job.sampler) +
                " job needs at least 2 batches to estimate its error from their spread "
                "(samples = " +
                std::to_string(job.samples) + ", batch = " + std::to_string(job.batch) +
                "); lower batch or raise samples");
  }

  const bool ok = c.ok;
  c.ok = ok_before && ok;
  if (!ok) return std::nullopt;
  return job;
}

}  // namespace

std::vector<Job> parse_config(std::string_view text, const std::string& file,
                              const Overrides& overrides, std::vector<ConfigIssue>& issues) {
  Ctx c{file, issues};
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    c.error(static_cast<int>(e.source().begin.line), "", std::string(e.description()));
    return {};
  }
  for (auto&& [k, v] : root) {
    if (k.str() != "job") {
      std::string hint = closest_key(k.str(), {"job"});
      c.error(static_cast<int>(k.source().begin.line), std::string(k.str()),
              "unknown top-level key; a config holds [[job]] tables" +
                  (hint.empty() ? std::string("") : " (did you mean '[[job]]'?)"));
    }
  }
  std::vector<Job> jobs;
  const toml::node* jn = root.get("job");
  if (!jn) {
    if (c.ok) c.error(0, "job", "no [[job]] tables; nothing to run");
    return jobs;
  }
  const toml::array* arr = jn->as_array();
  if (!arr || !arr->is_array_of_tables()) {
    c.error(line_of(*jn), "job", "must be an array of tables: write each job under [[job]]");
    return jobs;
  }
  for (std::size_t i = 0; i < arr->size(); ++i) {
    if (auto j = parse_job(text, c, *arr->get(i)->as_table(), i, overrides))
      jobs.push_back(std::move(*j));
  }
  return jobs;
}

LoadedConfigs read_configs(const std::vector<std::string>& paths, const Overrides& overrides) {
  LoadedConfigs out;
  std::vector<ConfigIssue>& issues = out.issues;
  std::vector<Job> jobs;
  std::vector<std::string> files;
  for (const auto& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> found;
      for (const auto& e : fs::directory_iterator(p, ec))
        if (e.path().extension() == ".toml") found.push_back(e.path().string());
      std::sort(found.begin(), found.end());
      if (found.empty()) issues.push_back({p, 0, "", "directory holds no *.toml configs"});
      files.insert(files.end(), found.begin(), found.end());
    } else {
      files.push_back(p);
    }
  }
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) {
      issues.push_back({f, 0, "", "cannot read the config file (does it exist?)"});
      continue;
    }
    std::stringstream ss;
    ss << in.rdbuf();
    auto parsed = parse_config(ss.str(), f, overrides, issues);
    jobs.insert(jobs.end(), parsed.begin(), parsed.end());
  }
  // A name used twice: the later job is the invalid one.
  std::map<std::string, const Job*> seen;
  for (const auto& j : jobs) {
    auto [it, fresh] = seen.emplace(j.name, &j);
    if (fresh)
      out.jobs.push_back(j);
    else
      issues.push_back({j.file, j.line, "job[" + std::to_string(j.index) + "].name",
                        "job name '" + j.name + "' is also used at " + it->second->file + ":" +
                            std::to_string(it->second->line) +
                            "; both would write the same result file"});
  }
  out.files = files.size();
  return out;
}

std::vector<Job> load_configs(const std::vector<std::string>& paths, const Overrides& overrides) {
  LoadedConfigs c = read_configs(paths, overrides);
  if (!c.issues.empty()) throw ConfigError(std::move(c.issues));
  return std::move(c.jobs);
}

}  // namespace strata
