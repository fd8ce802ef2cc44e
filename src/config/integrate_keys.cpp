// The keys of an integrate job: where (domain, dims, lower, upper), what
// (integrand, params) and how (samples, batch, sampler, precision, seed,
// exact, targets). The importance and sweep tables have readers of their own.
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "config/c_names.hpp"
#include "config/c_text.hpp"
#include "config/parts.hpp"
#include "core/text.hpp"

namespace strata::cfg {
namespace {

const std::vector<std::string> kIntegrateKeys = {"name",
                                                 "type",
                                                 "dims",
                                                 "lower",
                                                 "upper",
                                                 "integrand",
                                                 "components",
                                                 "covariance",
                                                 "params",
                                                 "grid",
                                                 "common_random_numbers",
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
                                                 "max_warmup_fraction",
                                                 "alpha",
                                                 "beta",
                                                 "points",
                                                 "time_limit"};

// The file line of each line of a TOML string's value, given the text from
// just after its opening delimiter (and the newline TOML trims there). They
// differ from one line per line where a basic string has a \n escape (a line
// of the value, none of the file) or a line-ending backslash (lines of the
// file trimmed away).
std::vector<int> value_lines(std::string_view rest, int line, std::size_t delim, bool basic) {
  std::vector<int> lines = {line};
  const bool multi = delim == 3;
  const std::string_view close = basic ? (multi ? R"(""")" : R"(")") : (multi ? "'''" : "'");
  std::size_t i = 0;
  while (i < rest.size() && rest.substr(i, close.size()) != close) {
    const char c = rest[i];
    if (c == '\n') {
      if (!multi) break;
      ++line;
      lines.push_back(line);
      ++i;
      continue;
    }
    if (basic && c == '\\' && i + 1 < rest.size()) {
      std::size_t j = i + 1;
      while (j < rest.size() && (rest[j] == ' ' || rest[j] == '\t' || rest[j] == '\r')) ++j;
      if (multi && j < rest.size() && rest[j] == '\n') {
        // A line-ending backslash: the newlines and white space after it go.
        while (j < rest.size() &&
               (rest[j] == ' ' || rest[j] == '\t' || rest[j] == '\r' || rest[j] == '\n'))
          if (rest[j++] == '\n') ++line;
        i = j;
        continue;
      }
      if (rest[i + 1] == 'n') lines.push_back(line);  // a line of the value on the same file line
      i += 2;
      continue;
    }
    ++i;
  }
  return lines;
}

// Where the integrand's text begins in the file, and where each of its
// lines is, so that compiler messages can point at the user's own lines.
// toml++ gives the position of the opening quote; a multi-line string drops
// a newline right after its delimiter.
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
  if (this_line.substr(at, 3) == R"(""")" || this_line.substr(at, 3) == "'''") delim = 3;
  const bool basic = at < this_line.size() && this_line[at] == '"';
  std::string_view after = at + delim <= this_line.size() ? this_line.substr(at + delim) : "";
  // TOML trims only a newline that follows the delimiter at once.
  const bool newline_after = delim == 3 && (after.empty() || after == "\r");
  Integral& in = job.integral();
  std::string_view value = at + delim <= rest.size() ? rest.substr(at + delim) : "";
  if (newline_after) {
    in.integrand_line = line + 1;
    in.integrand_column = 1;
    value = value.substr(std::min(value.find('\n') + 1, value.size()));
  } else {
    in.integrand_line = line;
    in.integrand_column = col + static_cast<int>(delim);
  }
  in.integrand_lines = value_lines(value, in.integrand_line, delim, basic);
  // Kept only where it accounts for every line of the value.
  const auto newlines = std::count(in.integrand.begin(), in.integrand.end(), '\n');
  if (in.integrand_lines.size() != static_cast<std::size_t>(newlines) + 1)
    in.integrand_lines.clear();
}

// domain: directions fix dims at 3 and take no box.
void read_domain(const JobInput& in, Job& job) {
  if (auto s = in.get_string("domain")) {
    if (auto d = domain_from_string(*s))
      job.integral().domain = *d;
    else
      in.c.error(line_of(*in.t.get("domain")), in.key("domain"),
                 "unknown domain '" + printable(*s) +
                     "'; expected \"box\", \"hemisphere\", \"sphere\" or \"simplex\"");
  }
  if (job.integral().domain != Domain::Box)
    for (const char* k : {"lower", "upper"})
      if (const toml::node* n = in.t.get(k))
        in.c.error(line_of(*n), in.key(k),
                   std::string("has no meaning on the ") + to_string(job.integral().domain) +
                       " domain; leave it out (only domain = \"box\" takes bounds)");
}

// Whether job.integral().dims is known and fits the domain, so that the bounds and the
// per-axis importance expressions can be checked against it.
bool read_dims(const JobInput& in, Job& job) {
  Ctx& c = in.c;
  const bool directions =
      job.integral().domain == Domain::Hemisphere || job.integral().domain == Domain::Sphere;
  const toml::node* n = in.t.get("dims");
  bool dims_ok = false;
  if (directions && !n) {
    job.integral().dims = 3;  // x[0..2] is a unit vector
    dims_ok = true;
  } else if (n) {
    if (auto i = n->as_integer()) {
      if (i->get() < 1 || i->get() > kMaxDims)
        c.error(line_of(*n), in.key("dims"),
                "must be between 1 and " + std::to_string(kMaxDims) + ", got " +
                    std::to_string(i->get()));
      else {
        job.integral().dims = static_cast<int>(i->get());
        dims_ok = true;
      }
    } else {
      c.error(line_of(*n), in.key("dims"), "must be an integer, got " + type_name(*n));
    }
  } else {
    c.error(job.line, in.key("dims"), "is missing; say how many dimensions the integral has");
  }
  if (dims_ok && directions && job.integral().dims != 3) {
    c.error(line_of(*n), in.key("dims"),
            std::string("must be 3 on the ") + to_string(job.integral().domain) +
                " domain (x[0..2] is a unit direction); leave it out");
    return false;
  }
  if (dims_ok && job.integral().domain == Domain::Simplex && job.integral().dims + 1 > kMaxDims) {
    c.error(line_of(*n), in.key("dims"),
            "must be below " + std::to_string(kMaxDims) +
                " on the simplex (its points take dims + 1 uniforms)");
    return false;
  }
  return dims_ok;
}

// lower, upper
void read_box(const JobInput& in, bool dims_ok, Job& job) {
  const toml::table& t = in.t;
  job.integral().lower =
      bounds(in.c, t.get("lower"), in.key("lower"), job.integral().dims, 0.0, dims_ok);
  job.integral().upper =
      bounds(in.c, t.get("upper"), in.key("upper"), job.integral().dims, 1.0, dims_ok);
  if (!dims_ok || job.integral().lower.size() != job.integral().upper.size()) return;
  for (std::size_t i = 0; i < job.integral().lower.size(); ++i) {
    if (!(job.integral().lower[i] < job.integral().upper[i])) {
      std::ostringstream os;
      os << "lower must be below upper on every axis; on axis " << i
         << " lower = " << job.integral().lower[i] << " and upper = " << job.integral().upper[i];
      const toml::node* n = t.get("upper") ? t.get("upper") : t.get("lower");
      in.c.error(n ? line_of(*n) : job.line, in.key("upper"), os.str());
      return;
    }
  }
}

// The config's line of line k (from 0) of the integrand.
int integrand_file_line(const Integral& in, int k) {
  if (k >= 0 && static_cast<std::size_t>(k) < in.integrand_lines.size())
    return in.integrand_lines[static_cast<std::size_t>(k)];
  return in.integrand_line + k;
}

// integrand = ["e0", "e1", ...]: one expression per component, as the body
// `out[0] = (e0); out[1] = (e1); ...` with each line at its element's line.
void read_integrand_array(const JobInput& in, const toml::array& a, Job& job) {
  Integral& it = job.integral();
  const std::string key = in.key("integrand");
  if (a.empty()) {
    in.c.error(line_of(a), key, "is an empty array; give one expression per component");
    return;
  }
  if (a.size() > static_cast<std::size_t>(kMaxComponents)) {
    in.c.error(line_of(a), key,
               "has " + std::to_string(a.size()) + " expressions; the limit is " +
                   std::to_string(kMaxComponents) + " components");
    return;
  }
  if (in.t.get("components") && static_cast<std::size_t>(it.components) != a.size()) {
    in.c.error(line_of(*in.t.get("components")), in.key("components"),
               "is " + std::to_string(it.components) + " but the integrand is an array of " +
                   std::to_string(a.size()) + " expressions, one per component: make them agree "
                   "(or drop components)");
    return;
  }
  std::string body;
  std::vector<int> lines;
  // One expression is a scalar integrand (below, as a string's would be).
  const bool one = a.size() == 1;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const std::string ek = key + "[" + std::to_string(k) + "]";
    const auto* e = a[k].as_string();
    if (!e) {
      in.c.error(line_of(a[k]), ek, "must be a string holding an OpenCL C expression, got " +
                                        type_name(a[k]));
      return;
    }
    const std::string& text = e->get();
    const int line = line_of(a[k]);
    if (!check_user_code(in.c, ek, text, [&](int l) { return line + l; })) return;
    const CText code = scan_c_text(text);
    if (is_blank(code)) {
      in.c.error(line, ek, "is empty; write an OpenCL C expression of x");
      return;
    }
    if (code.code.find(';') != std::string::npos || has_word(code, "return")) {
      in.c.error(line, ek,
                 "must be an expression (no ';' or return): each element is one component's "
                 "value; for statements write the body of `void f(const real *x, real *out)` "
                 "as one string");
      return;
    }
    body += one ? text : "out[" + std::to_string(k) + "] = (" + text + ");\n";
    const auto newlines = std::count(text.begin(), text.end(), '\n');
    for (int l = 0; l <= newlines; ++l) lines.push_back(line + l);
  }
  it.integrand = body;
  it.integrand_line = lines.front();
  it.integrand_column = 1;
  it.integrand_lines = lines;
  if (!one) it.integrand_lines.push_back(lines.back());  // the line the last '\n' opens
  it.components = static_cast<int>(a.size());
}

void read_integrand(const JobInput& in, Job& job) {
  const toml::node* n = in.t.get("integrand");
  if (!n) {
    in.c.error(job.line, in.key("integrand"),
               "is missing; give the body of `real f(const real *x)` or an expression in x");
    return;
  }
  if (const toml::array* a = n->as_array()) {
    read_integrand_array(in, *a, job);
    return;
  }
  auto s = in.get_string("integrand");
  if (!s) return;
  Integral& it = job.integral();
  it.integrand = *s;
  locate_integrand(in.text, *n, job);
  if (!check_user_code(in.c, in.key("integrand"), *s,
                       [&](int k) { return integrand_file_line(it, k); }))
    return;
  const CText code = scan_c_text(*s);
  if (s->find_first_not_of(" \t\r\n") == std::string::npos)
    in.c.error(line_of(*n), in.key("integrand"), "is empty; write an OpenCL C expression or body");
  else if (is_blank(code))
    in.c.error(line_of(*n), in.key("integrand"),
               "holds only comments; write an OpenCL C expression or body");
  else if (it.components > 1)
    check_vector_body(in, code, [&](int k) { return integrand_file_line(it, k); },
                      it.components);
  else if (!has_word(code, "return") && code.code.find(';') != std::string::npos)
    in.c.error(line_of(*n), in.key("integrand"),
               "has statements (a ';') but no return statement: a body must `return` the "
               "integrand's value, and a bare expression has no ';'");
}

// [A-Za-z_][A-Za-z0-9_]*, by hand: std::regex recurses once per character,
// and a long enough key would overflow the stack.
bool is_identifier(const std::string& s) {
  auto letter = [](char ch) { return (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z'); };
  auto digit = [](char ch) { return ch >= '0' && ch <= '9'; };
  if (s.empty() || !(letter(s[0]) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(),
                     [&](char ch) { return letter(ch) || digit(ch) || ch == '_'; });
}

}  // namespace

std::string param_name_problem(const std::string& name) {
  if (name.size() > kMaxParamName)
    return "is " + std::to_string(name.size()) + " characters long; the limit is " +
           std::to_string(kMaxParamName);
  if (!is_identifier(name))
    return "'" + printable(name) +
           "' cannot name a parameter: use a C identifier (letters, digits and '_', not "
           "starting with a digit)";
  if (const char* what = taken_name(name))
    return "'" + name + "' is " + what +
           "; a parameter of that name would hide or break it in the kernel: choose another "
           "name";
  return "";
}

namespace {

// One parameter's value: an integer, a finite float or a boolean (as 0 or 1).
std::optional<Param> read_param(Ctx& c, const std::string& name, const toml::node& v,
                                const std::string& key) {
  Param p;
  p.name = name;
  if (auto i = v.as_integer()) {
    p.is_integer = true;
    p.integer = i->get();
    p.real = static_cast<double>(i->get());
  } else if (auto f = v.as_floating_point()) {
    p.real = f->get();
    if (!std::isfinite(p.real)) {
      c.error(line_of(v), key, "must be a finite number");
      return std::nullopt;
    }
  } else if (auto b = v.as_boolean()) {
    p.is_integer = true;
    p.integer = b->get() ? 1 : 0;
    p.real = static_cast<double>(p.integer);
  } else {
    c.error(line_of(v), key, "must be a number, got " + type_name(v));
    return std::nullopt;
  }
  return p;
}

void read_params(const JobInput& in, Job& job) {
  const toml::node* n = in.t.get("params");
  if (!n) return;
  const toml::table* pt = n->as_table();
  if (!pt) {
    in.c.error(line_of(*n), in.key("params"),
               "must be a table of named numbers, e.g. params = { A = 5.0 }");
    return;
  }
  if (pt->size() > kMaxParams) {
    in.c.error(line_of(*n), in.key("params"),
               "holds " + std::to_string(pt->size()) + " parameters; the limit is " +
                   std::to_string(kMaxParams));
    return;
  }
  for (auto&& [pk, pv] : *pt) {
    const std::string name(pk.str());
    const std::string pkey = in.key("params") + "." + printable(name, kMaxParamName);
    if (const std::string why = param_name_problem(name); !why.empty()) {
      in.c.error(static_cast<int>(pk.source().begin.line), pkey, why);
      continue;
    }
    if (auto p = read_param(in.c, name, pv, pkey)) job.integral().params.push_back(*p);
  }
  std::sort(job.integral().params.begin(), job.integral().params.end(),
            [](const Param& a, const Param& b) { return a.name < b.name; });
}

// samples, batch; a job with a sweep runs its largest point by default.
void read_samples(const JobInput& in, Job& job) {
  Ctx& c = in.c;
  if (const toml::node* n = in.t.get("samples")) {
    if (auto v = as_count(c, *n, in.key("samples"))) job.samples = *v;
  } else if (!job.sweep_samples.empty()) {
    job.samples = job.sweep_samples.back();
  } else if (!in.ov.samples) {
    c.error(job.line, in.key("samples"), "is missing; say how many samples to draw");
  }
  if (in.ov.samples) job.samples = *in.ov.samples;
  if (const toml::node* n = in.t.get("batch")) {
    if (auto v = as_count(c, *n, in.key("batch"))) {
      if (*v > kMaxBatch)
        c.error(
            line_of(*n), in.key("batch"),
            "must be at most 2^31 = " + std::to_string(kMaxBatch) + ", got " + std::to_string(*v));
      else {
        job.batch = *v;
        job.batch_given = true;
      }
    }
  } else if (job.samples > 0) {
    job.batch = 0;  // set by resolve_job, once the sampler is known
  }
}

void read_sampler(const JobInput& in, Job& job) {
  if (auto s = in.get_string("sampler")) {
    if (auto sm = sampler_from_string(*s)) {
      job.sampler = *sm;
    } else {
      std::string hint = closest_key(*s, sampler_names());
      in.c.error(line_of(*in.t.get("sampler")), in.key("sampler"),
                 "unknown sampler '" + printable(*s) + "'; expected one of " +
                     quoted_list(sampler_names()) +
                     (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
    }
  }
  if (in.ov.sampler) job.sampler = *in.ov.sampler;
}

void read_precision(const JobInput& in, Job& job) {
  if (auto s = in.get_string("precision")) {
    if (*s == "single")
      job.integral().precision = Precision::Single;
    else if (*s == "double")
      job.integral().precision = Precision::Double;
    else
      in.c.error(line_of(*in.t.get("precision")), in.key("precision"),
                 "unknown precision '" + printable(*s) + "'; expected \"single\" or \"double\"");
  }
  if (in.ov.precision) job.integral().precision = *in.ov.precision;
}

// seed, exact, target_rel_error, target_abs_error
void read_seed_and_checks(const JobInput& in, Job& job) {
  Ctx& c = in.c;
  read_seed(in, job);
  if (const toml::node* n = in.t.get("exact")) {
    if (const toml::array* a = n->as_array()) {
      // One per component (check_component_job holds it to their count).
      for (std::size_t k = 0; k < a->size(); ++k) {
        const auto v = as_number((*a)[k]);
        if (!v || !std::isfinite(*v)) {
          c.error(line_of((*a)[k]), in.key("exact") + "[" + std::to_string(k) + "]",
                  "must be a finite number, got " + type_name((*a)[k]));
          return;
        }
        job.integral().exact_components.push_back(*v);
      }
      if (a->empty()) c.error(line_of(*n), in.key("exact"), "is an empty array");
    } else if (auto v = as_number(*n); v && std::isfinite(*v)) {
      job.integral().exact = *v;
    } else {
      c.error(line_of(*n), in.key("exact"), "must be a finite number, got " + type_name(*n));
    }
  }
  for (const char* k : {"target_rel_error", "target_abs_error"})
    if (const toml::node* n = in.t.get(k)) {
      auto v = as_number(*n);
      if (!v || !(*v > 0) || !std::isfinite(*v))
        c.error(line_of(*n), in.key(k), "must be a number above 0 (a standard error to reach)");
      else
        (std::string(k) == "target_rel_error" ? job.target_rel : job.target_abs) = *v;
    }
}

// The sizes double (and, in single precision, float) must hold: each
// axis's width and the volume the estimate is scaled by, and in single
// precision every bound, width and real parameter as the kernel's float.
void check_scales(const JobInput& in, bool dims_ok, const Job& job) {
  const Integral& it = job.integral();
  if (!dims_ok || it.lower.size() != it.upper.size() ||
      it.lower.size() != static_cast<std::size_t>(it.dims))
    return;
  auto line = [&](const char* k) {
    const toml::node* n = in.t.get(k);
    return n ? line_of(*n) : job.line;
  };
  auto num = [](double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  };
  for (std::size_t i = 0; i < it.lower.size(); ++i)
    if (!std::isfinite(it.upper[i] - it.lower[i])) {
      in.c.error(line("upper"), in.key("upper"),
                 "the width upper - lower on axis " + std::to_string(i) + " (" + num(it.upper[i]) +
                     " - " + num(it.lower[i]) +
                     ") overflows double (at most ~1.8e308); narrow the box or change variables");
      return;
    }
  if (it.importance.method == Importance::Method::None) {
    const double v = job.measure();
    const bool simplex = it.domain == Domain::Simplex;
    const char* k = simplex ? "dims" : "upper";
    if (!std::isfinite(v))
      in.c.error(line(k), in.key(k),
                 "the box's volume (the product of its widths) overflows double (at most "
                 "~1.8e308); narrow the box or change variables");
    else if (!std::isnormal(v))
      in.c.error(line(k), in.key(k),
                 simplex ? "the simplex's volume 1/dims! underflows double beyond dims = 170 "
                           "(1/171! is below ~2.2e-308); use at most 170 dims"
                         : "the box's volume (the product of its widths) is " + num(v) +
                               ", below double's smallest normal number ~2.2e-308; widen the "
                               "box or change variables");
  }
  if (it.precision != Precision::Single) return;
  const std::string range = "single precision holds magnitudes from ~1.18e-38 to ~3.40e38 and 0";
  auto problem = [&](double v) -> std::string {
    const double a = std::abs(v);
    if (a > std::numeric_limits<float>::max()) return "overflows float";
    if (a != 0 && a < std::numeric_limits<float>::min())
      return "underflows float (to a denormal or 0)";
    return "";
  };
  for (const char* k : {"lower", "upper"}) {
    const std::vector<double>& b = std::string(k) == "lower" ? it.lower : it.upper;
    for (std::size_t i = 0; i < b.size(); ++i)
      if (const std::string why = problem(b[i]); !why.empty()) {
        in.c.error(line(k), in.key(k),
                   num(b[i]) + " on axis " + std::to_string(i) + " " + why + "; " + range +
                       " (use precision = \"double\")");
        return;
      }
  }
  for (std::size_t i = 0; i < it.lower.size(); ++i)
    if (const std::string why = problem(it.upper[i] - it.lower[i]); !why.empty()) {
      in.c.error(line("upper"), in.key("upper"),
                 "the width upper - lower = " + num(it.upper[i] - it.lower[i]) + " on axis " +
                     std::to_string(i) + " " + why + "; " + range +
                     " (use precision = \"double\")");
      return;
    }
  const toml::table* pt = in.t.get("params") ? in.t.get("params")->as_table() : nullptr;
  for (const Param& p : it.params) {
    if (p.is_integer) continue;
    if (const std::string why = problem(p.real); !why.empty()) {
      const toml::node* n = pt ? pt->get(p.name) : nullptr;
      in.c.error(n ? line_of(*n) : line("params"), in.key("params") + "." + p.name,
                 num(p.real) + " " + why + "; " + range + " (use precision = \"double\")");
    }
  }
}

}  // namespace

const std::vector<std::string>& integrate_key_names() { return kIntegrateKeys; }

bool check_user_code(Ctx& c, const std::string& key, std::string_view text,
                     const std::function<int(int)>& file_line) {
  if (text.size() > kMaxSourceBytes) {
    c.error(file_line(0), key,
            "is " + std::to_string(text.size()) + " bytes long; the limit is " +
                std::to_string(kMaxSourceBytes) +
                " bytes (move the work into fewer, shorter expressions or loops)");
    return false;
  }
  const CText code = scan_c_text(text);
  if (const int run = longest_prefix_run(code); run > kMaxPrefixRun) {
    c.error(file_line(0), key,
            "has " + std::to_string(run) +
                " prefix operators or casts in a row before one operand; the limit is " +
                std::to_string(kMaxPrefixRun) +
                " (the OpenCL compiler recurses on each and crashes on a few thousand)");
    return false;
  }
  if (auto d = find_file_directive(code)) {
    c.error(file_line(d->line), key,
            d->what +
                " is refused: OpenCL C given in a config may not read files of the host; write "
                "what it needs into the text itself or into params");
    return false;
  }
  return true;
}

void read_integrate_keys(const JobInput& in, Job& job) {
  read_domain(in, job);
  const bool dims_ok = read_dims(in, job);
  read_importance_keys(in.c, in.t.get("importance"), in.key("importance"), job);
  read_box(in, dims_ok, job);
  read_component_keys(in, job);
  read_integrand(in, job);
  read_params(in, job);
  read_grid_keys(in, job);
  read_sweep_keys(in.c, in.t.get("sweep"), in.key("sweep"), job);
  read_samples(in, job);
  read_sampler(in, job);
  read_precision(in, job);
  read_seed_and_checks(in, job);
  check_scales(in, dims_ok, job);
}

}  // namespace strata::cfg
