#include "strata/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "config/parts.hpp"
#include "core/files.hpp"
#include "core/text.hpp"

namespace strata {

namespace cfg {

std::optional<std::string> JobInput::get_string(const char* k) const {
  const toml::node* n = t.get(k);
  if (!n) return std::nullopt;
  if (auto s = n->as_string()) return s->get();
  c.error(line_of(*n), key(k), "must be a string, got " + type_name(*n));
  return std::nullopt;
}

void read_seed(const JobInput& in, Job& job) {
  if (const toml::node* n = in.t.get("seed")) {
    if (auto i = n->as_integer(); i && i->get() >= 0)
      job.seed = static_cast<std::uint64_t>(i->get());
    else
      in.c.error(line_of(*n), in.key("seed"), "must be a non-negative integer");
  }
  if (in.ov.seed) job.seed = *in.ov.seed;
}

// time_limit: run policy of any type of job, kept out of its hash.
void read_time_limit(const JobInput& in, Job& job) {
  const toml::node* n = in.t.get("time_limit");
  if (!n) return;
  const std::optional<double> v = as_number(*n);
  if (v && *v > 0 && std::isfinite(*v)) {
    job.time_limit = *v;
    return;
  }
  std::ostringstream got;
  if (v)
    got << *v;
  else
    got << type_name(*n);
  in.c.error(line_of(*n), in.key("time_limit"),
             "must be a finite number of seconds above 0, got " + got.str());
}

}  // namespace cfg

std::string job_name_problem(const std::string& s) {
  // [A-Za-z0-9_.-]+ by hand: std::regex recurses once per character.
  const bool chars_ok = !s.empty() && std::all_of(s.begin(), s.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.' || ch == '-';
  });
  if (s.size() > kMaxJobName)
    return "is " + std::to_string(s.size()) + " characters long; the limit is " +
           std::to_string(kMaxJobName) + " (it names the result file)";
  if (s.ends_with(".checkpoint") || s.ends_with(".sweep"))
    return "'" + printable(s) +
           "' ends like a file strata writes beside results (.checkpoint, .sweep); "
           "choose another name";
  if (!chars_ok || s == "." || s == "..")
    return "'" + printable(s) +
           "' is not a valid job name: use letters, digits, '_', '.' and '-' only "
           "(it names the result file inside the out dir)";
  return "";
}

namespace {

namespace fs = std::filesystem;
using namespace cfg;

// The job types: each one's keys, their reader, and the step after it that
// fills the defaults and checks across keys.
struct JobType {
  const char* name;
  const std::vector<std::string>& (*keys)();
  void (*read)(const JobInput&, Job&);
  void (*resolve)(const JobInput&, Job&);
};
const std::vector<JobType> kTypes = {
    {"integrate", integrate_key_names, read_integrate_keys, resolve_job},
    {"render", render_key_names, read_render_keys, resolve_render}};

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
  if (const std::string why = job_name_problem(*s); !why.empty())
    c.error(line_of(*n), in.key("name"), why);
  else
    job.name = *s;
}

// The job's type, as the table names it. A job of an unknown (or wrongly
// written) type is read as an integrate job all the same, so that its other
// problems are reported in the same pass.
const JobType& type_of(const toml::table& t) {
  if (const toml::node* n = t.get("type"))
    if (auto s = n->as_string())
      for (const JobType& type : kTypes)
        if (s->get() == type.name) return type;
  return kTypes[0];
}

void check_type(const JobInput& in) {
  auto s = in.get_string("type");
  if (!s) return;
  std::vector<std::string> names;
  for (const JobType& type : kTypes) names.push_back(type.name);
  if (std::find(names.begin(), names.end(), *s) == names.end())
    in.c.error(line_of(*in.t.get("type")), in.key("type"),
               "unknown job type '" + printable(*s) + "'; expected " + quoted_list(names));
}

// The keys that are not the type's own, with the closest of its keys as a
// hint, and the type whose key it is when it is another's.
void check_keys(const JobInput& in, const JobType& type) {
  const std::vector<std::string>& known = type.keys();
  for (auto&& [k, v] : in.t) {
    if (std::find(known.begin(), known.end(), k.str()) != known.end()) continue;
    std::string reason = "unknown key";
    for (const JobType& other : kTypes) {
      const std::vector<std::string>& theirs = other.keys();
      if (&other != &type && std::find(theirs.begin(), theirs.end(), k.str()) != theirs.end()) {
        reason += std::string(" in a job of type \"") + type.name + "\": it is a key of " +
                  other.name + " jobs" +
                  (&type == &kTypes[0] ? std::string(" (set type = \"") + other.name + "\")" : "");
        break;
      }
    }
    std::string hint = closest_key(k.str(), known);
    // The counts of the one type under the other's names.
    static const std::map<std::string, std::string> kSameCount = {{"samples", "spp"},
                                                                  {"batch", "spp_per_pass"},
                                                                  {"spp", "samples"},
                                                                  {"spp_per_pass", "batch"}};
    if (auto it = kSameCount.find(std::string(k.str()));
        it != kSameCount.end() && std::find(known.begin(), known.end(), it->second) != known.end())
      hint = it->second;
    if (!hint.empty()) reason += "; did you mean '" + hint + "'?";
    in.c.error(static_cast<int>(k.source().begin.line), in.key(printable(k.str())), reason);
  }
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

  const JobType& type = type_of(t);
  check_keys(in, type);
  read_name(in, job);
  check_type(in);
  type.read(in, job);
  read_time_limit(in, job);
  type.resolve(in, job);

  const bool ok = c.ok;
  c.ok = ok_before && ok;
  if (!ok) return std::nullopt;
  return job;
}

}  // namespace

std::vector<Job> parse_config(std::string_view text, const std::string& file,
                              const Overrides& overrides, std::vector<ConfigIssue>& issues) {
  Ctx c{file, issues};
  if (const int line = line_of_deep_key(text)) {
    c.error(line, "", too_deep_key_reason());
    return {};
  }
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
      c.error(static_cast<int>(k.source().begin.line), printable(k.str()),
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
    if (p.size() > kMaxPathBytes) {
      issues.push_back({printable(p), 0, "",
                        "the path is " + std::to_string(p.size()) + " bytes long; the limit is " +
                            std::to_string(kMaxPathBytes)});
      continue;
    }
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
