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

#include "config/parts.hpp"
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

// What a vegas job cannot be given: a batch of its own, an importance
// method that brings its own density, or a target error.
void check_vegas_job(const JobInput& in, Job& job) {
  Ctx& c = in.c;
  const toml::table& t = in.t;
  const std::string& where = in.where;
  if (job.sampler == Sampler::Vegas) {
    const toml::node* n = t.get("batch");
    if (n && says_vegas(t))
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

std::optional<Job> parse_job(std::string_view text, Ctx& c, const toml::table& t, std::size_t index,
                             const Overrides& ov) {
  Job job;
  job.file = c.file;
  job.line = static_cast<int>(t.source().begin.line);
  job.index = static_cast<int>(index);
  const std::string where = "job[" + std::to_string(index) + "]";
  const JobInput in{c, t, text, ov, where};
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
  read_importance_keys(c, t.get("importance"), key("importance"), job);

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

  read_sweep_keys(c, t.get("sweep"), key("sweep"), job);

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

  read_vegas_keys(in, job);
  check_vegas_job(in, job);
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

namespace cfg {

std::optional<std::string> JobInput::get_string(const char* k) const {
  const toml::node* n = t.get(k);
  if (!n) return std::nullopt;
  if (auto s = n->as_string()) return s->get();
  c.error(line_of(*n), key(k), "must be a string, got " + type_name(*n));
  return std::nullopt;
}

}  // namespace cfg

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
