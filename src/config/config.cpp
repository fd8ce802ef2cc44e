#include "strata/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "config/parts.hpp"
#include "core/files.hpp"

namespace strata {

namespace cfg {

std::optional<std::string> JobInput::get_string(const char* k) const {
  const toml::node* n = t.get(k);
  if (!n) return std::nullopt;
  if (auto s = n->as_string()) return s->get();
  c.error(line_of(*n), key(k), "must be a string, got " + type_name(*n));
  return std::nullopt;
}

}  // namespace cfg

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

// The job types, and the reader of each one's own keys.
using TypeReader = void (*)(const JobInput&, Job&);
const std::map<std::string, TypeReader> kTypes = {{"integrate", read_integrate_keys}};

// name: it names the job's result file inside the out dir.
void read_name(const JobInput& in, Job& job) {
  Ctx& c = in.c;
  const toml::node* n = in.t.get("name");
  if (!n) {
    c.error(job.line, in.key("name"),
            "is missing; every job needs a name (it names its result file)");
    return;
  }
  auto s = in.get_string("name");
  if (!s) return;
  static const std::regex re("[A-Za-z0-9_.-]+");
  if (s->size() > 200)
    c.error(line_of(*n), in.key("name"), "is longer than 200 characters");
  else if (s->ends_with(".checkpoint") || s->ends_with(".sweep"))
    c.error(line_of(*n), in.key("name"),
            "'" + *s +
                "' ends like a file strata writes beside results (.checkpoint, .sweep); "
                "choose another name");
  else if (!std::regex_match(*s, re) || *s == "." || *s == "..")
    c.error(line_of(*n), in.key("name"),
            "'" + *s +
                "' is not a valid job name: use letters, digits, '_', '.' and '-' only "
                "(it names the result file inside the out dir)");
  else
    job.name = *s;
}

// The reader of the job's type. A job of an unknown type is read as an
// integrate job all the same, so that its other problems are reported in
// the same pass.
TypeReader read_type(const JobInput& in) {
  if (auto s = in.get_string("type")) {
    if (auto it = kTypes.find(*s); it != kTypes.end()) return it->second;
    in.c.error(line_of(*in.t.get("type")), in.key("type"),
               "unknown job type '" + *s + "'; expected \"integrate\"");
  }
  return read_integrate_keys;
}

std::optional<Job> parse_job(std::string_view text, Ctx& c, const toml::table& t, std::size_t index,
                             const Overrides& ov) {
  Job job;
  job.file = c.file;
  job.line = static_cast<int>(t.source().begin.line);
  job.index = static_cast<int>(index);
  const JobInput in{c, t, text, ov, "job[" + std::to_string(index) + "]"};
  // c.ok tells this job's problems apart from the file's others.
  const bool ok_before = c.ok;
  c.ok = true;

  unknown_keys(c, t, kJobKeys, in.where);
  read_name(in, job);
  const TypeReader read_keys = read_type(in);
  read_keys(in, job);
  resolve_job(in, job);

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
      const std::vector<std::string> found = files_in(p, ".toml");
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
