#pragma once
// The parts of the config reader. Each reads its own keys of a [[job]] table
// into the Job; resolve_job then fills the defaults and checks what takes
// several parts at once. Problems go to the Ctx in the order they are found,
// which is the order the user sees them in.
#include <toml++/toml.h>

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "config/toml_util.hpp"
#include "strata/config.hpp"

namespace strata::cfg {

// One [[job]] table being read.
struct JobInput {
  Ctx& c;
  const toml::table& t;
  std::string_view text;  // the whole file, to find where the integrand is written
  const Overrides& ov;
  std::string where;  // "job[i]"

  std::string key(std::string_view k) const { return where + "." + std::string(k); }
  // The string at `k`; nullopt if it is absent or (reported) not a string.
  std::optional<std::string> get_string(const char* k) const;
};

// OpenCL C from the config (an integrand, an importance expression):
// whether it is within kMaxSourceBytes and free of directives that read
// files (c_text.hpp); reports at file_line(k), the config's line of the
// text's line k, when not.
bool check_user_code(Ctx& c, const std::string& key, std::string_view text,
                     const std::function<int(int)>& file_line);

// Why `name` cannot name a parameter (of params or a grid), or "" when it
// can: it becomes a C name in the kernel.
std::string param_name_problem(const std::string& name);
// [job.grid] and common_random_numbers (grid_keys.cpp), after params: the
// grid's parameters join them, at the first point's values.
void read_grid_keys(const JobInput& in, Job& job);
// components and covariance (component_keys.cpp), before the integrand,
// whose reading depends on them.
void read_component_keys(const JobInput& in, Job& job);
struct CText;
// A string integrand of `components` > 1 values: the body of `void f(const
// real *x, real *out)`, that returns no value and writes out[0] ..
// out[components - 1] (every literal subscript within them and, where all
// are literal, each of them). Reports at line(k), the config's line of the
// text's line k.
void check_vector_body(const JobInput& in, const CText& code, const std::function<int(int)>& line,
                       int components);

// The keys every type of job shares but name and type: seed.
void read_seed(const JobInput& in, Job& job);

// The keys of a job of type "integrate" (importance and sweep included).
const std::vector<std::string>& integrate_key_names();
void read_integrate_keys(const JobInput& in, Job& job);
// importance = { method = ..., ... }
void read_importance_keys(Ctx& c, const toml::node* n, const std::string& key, Job& job);
// [job.sweep]
void read_sweep_keys(Ctx& c, const toml::node* n, const std::string& key, Job& job);
// iterations, warmup, bins, warmup_fraction, alpha, beta
void read_vegas_keys(const JobInput& in, Job& job);
// Whether the table itself says sampler = "vegas" (an override may not).
bool says_vegas(const toml::table& t);

// After the keys are read: the defaults that depend on several of them (the
// batch, a vegas job's split, the tabulated pilot) and the checks across
// them. The vegas keys are read here too.
void resolve_job(const JobInput& in, Job& job);

// The keys of a job of type "render" (render_keys.cpp), its scene's
// included (scene_input.hpp): the image, its samples and paths, and the
// scene, inline or from a scene file; meshes are read here.
const std::vector<std::string>& render_key_names();
void read_render_keys(const JobInput& in, Job& job);
// The pass size and min_spp, once spp is known.
void resolve_render(const JobInput& in, Job& job);

}  // namespace strata::cfg
