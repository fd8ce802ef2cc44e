// [job.grid]: the parameters an integral is run over, each a list of values
// (E = [1, 2, 5]), a range (E = "1:100:x2", A = "0:1:+0.1"), or together
// the rows of a CSV file (file = "points.csv"); and common_random_numbers.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/c_text.hpp"
#include "config/parts.hpp"
#include "core/text.hpp"

namespace strata::cfg {
namespace {

// A number of the whole text, or nullopt.
std::optional<double> parse_number(std::string_view text) {
  std::string s(text);
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  if (b == std::string::npos) return std::nullopt;
  s = s.substr(b, e - b + 1);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) return std::nullopt;
  return v;
}

// "lo:hi:xF" (lo, lo F, lo F^2, ... up to hi) or "lo:hi:+S" (lo, lo + S, ...
// up to hi), hi included where a step lands on it (to rounding).
std::optional<std::vector<double>> parse_range(const std::string& text, std::string* why) {
  const auto a = text.find(':');
  const auto b = a == std::string::npos ? a : text.find(':', a + 1);
  if (b == std::string::npos || text.find(':', b + 1) != std::string::npos) {
    *why = "'" + text + "' is not a range: write \"lo:hi:xF\" (a factor) or \"lo:hi:+S\" (a step)";
    return std::nullopt;
  }
  const auto lo = parse_number(std::string_view(text).substr(0, a));
  const auto hi = parse_number(std::string_view(text).substr(a + 1, b - a - 1));
  const std::string step = text.substr(b + 1);
  const char kind = step.empty() ? 0 : step[0];
  const auto by = kind ? parse_number(std::string_view(step).substr(1)) : std::nullopt;
  if (!lo || !hi || (kind != 'x' && kind != '+') || !by) {
    *why = "'" + text +
           "' is not a range: lo and hi must be numbers and the step 'x' or '+' and a number, as "
           "in \"1:100:x2\" or \"0:1:+0.1\"";
    return std::nullopt;
  }
  if (*hi < *lo) {
    *why = "'" + text + "' is empty: hi is below lo";
    return std::nullopt;
  }
  std::vector<double> v;
  if (kind == 'x') {
    if (!(*by > 1) || !(*lo > 0)) {
      *why = "'" + text + "': a factor range needs lo > 0 and a factor above 1";
      return std::nullopt;
    }
    for (double x = *lo; x <= *hi * (1 + 1e-12) && v.size() <= kMaxGridPoints; x *= *by)
      v.push_back(x);
  } else {
    if (!(*by > 0)) {
      *why = "'" + text + "': a step range needs a step above 0";
      return std::nullopt;
    }
    // Each value from its index, so that rounding does not accumulate.
    const double slack = 1e-9 * *by;
    for (std::uint64_t k = 0; v.size() <= kMaxGridPoints; ++k) {
      const double x = *lo + static_cast<double>(k) * *by;
      if (x > *hi + slack) break;
      v.push_back(std::min(x, *hi));
    }
  }
  return v;
}

// One grid parameter's values: a list of numbers or a range string.
std::optional<std::vector<double>> read_values(Ctx& c, const toml::node& n,
                                               const std::string& key) {
  if (auto s = n.as_string()) {
    std::string why;
    auto v = parse_range(s->get(), &why);
    if (!v) c.error(line_of(n), key, why);
    return v;
  }
  const toml::array* a = n.as_array();
  if (!a) {
    c.error(line_of(n), key,
            "must be an array of numbers or a range string like \"1:100:x2\" or \"0:1:+0.1\", "
            "got " + type_name(n));
    return std::nullopt;
  }
  if (a->empty()) {
    c.error(line_of(n), key, "is empty; give the parameter at least one value");
    return std::nullopt;
  }
  std::vector<double> v;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    std::optional<double> x;
    if (auto f = e.as_floating_point()) x = f->get();
    if (auto k = e.as_integer()) x = static_cast<double>(k->get());
    if (!x || !std::isfinite(*x)) {
      c.error(line_of(e), key + "[" + std::to_string(i) + "]",
              "must be a finite number, got " + type_name(e));
      return std::nullopt;
    }
    v.push_back(*x);
  }
  return v;
}

// The rows of a CSV file: a header of parameter names, then one row of
// numbers per point. Problems name the file's line.
bool read_csv(Ctx& c, const toml::node& n, const std::string& key, const std::string& config,
              Grid& g) {
  const auto s = n.as_string();
  if (!s) {
    c.error(line_of(n), key, "must be the path of a CSV file, got " + type_name(n));
    return false;
  }
  namespace fs = std::filesystem;
  const fs::path path = fs::path(config).parent_path() / s->get();
  std::ifstream in(path);
  if (!in) {
    c.error(line_of(n), key,
            "cannot read '" + path.string() + "' (a path from the config's folder; does it exist?)");
    return false;
  }
  const auto cells = [](const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) out.push_back(cell);
    if (!line.empty() && line.back() == ',') out.emplace_back();
    return out;
  };
  std::string line;
  int at = 0;
  const auto where = [&] { return path.string() + ":" + std::to_string(at); };
  while (std::getline(in, line)) {
    ++at;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    const std::vector<std::string> row = cells(line);
    if (g.names.empty()) {
      for (std::string name : row) {
        const auto b = name.find_first_not_of(" \t"), e = name.find_last_not_of(" \t");
        name = b == std::string::npos ? "" : name.substr(b, e - b + 1);
        if (const std::string why = param_name_problem(name); !why.empty()) {
          c.error(line_of(n), key, where() + ": the header's column " + why);
          return false;
        }
        if (std::find(g.names.begin(), g.names.end(), name) != g.names.end()) {
          c.error(line_of(n), key, where() + ": the header names '" + name + "' twice");
          return false;
        }
        g.names.push_back(name);
      }
      continue;
    }
    if (row.size() != g.names.size()) {
      c.error(line_of(n), key,
              where() + ": a row of " + std::to_string(row.size()) + " values under a header of " +
                  std::to_string(g.names.size()) + " names");
      return false;
    }
    std::vector<double> point;
    for (std::size_t i = 0; i < row.size(); ++i) {
      const auto v = parse_number(row[i]);
      if (!v) {
        c.error(line_of(n), key,
                where() + ": '" + printable(row[i], 40) + "' under '" + g.names[i] +
                    "' is not a finite number");
        return false;
      }
      point.push_back(*v);
    }
    g.points.push_back(std::move(point));
    if (g.points.size() > kMaxGridPoints) {
      c.error(line_of(n), key,
              where() + ": more than " + std::to_string(kMaxGridPoints) + " rows; the limit");
      return false;
    }
  }
  if (g.names.empty() || g.points.empty()) {
    c.error(line_of(n), key,
            path.string() + " holds " + (g.names.empty() ? "no header" : "no rows") +
                ": write a header of parameter names, then a row of numbers per point");
    return false;
  }
  // Columns in name order, as the grid keeps them.
  std::vector<std::size_t> order(g.names.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return g.names[a] < g.names[b]; });
  Grid sorted;
  for (std::size_t i : order) sorted.names.push_back(g.names[i]);
  for (const auto& p : g.points) {
    std::vector<double> q;
    for (std::size_t i : order) q.push_back(p[i]);
    sorted.points.push_back(std::move(q));
  }
  g.names = std::move(sorted.names);
  g.points = std::move(sorted.points);
  return true;
}

// The Cartesian product of the axes (in name order, the last fastest).
bool product(Ctx& c, int line, const std::string& key,
             const std::vector<std::vector<double>>& axes, Grid& g) {
  std::uint64_t n = 1;
  for (const auto& a : axes) {
    n *= a.size();
    if (n > kMaxGridPoints) {
      c.error(line, key,
              "has more than " + std::to_string(kMaxGridPoints) +
                  " points (the product of its parameters' values); the limit");
      return false;
    }
  }
  g.points.assign(n, {});
  for (std::uint64_t i = 0; i < n; ++i) {
    std::uint64_t rest = i;
    std::vector<double> p(axes.size());
    for (std::size_t k = axes.size(); k-- > 0;) {
      p[k] = axes[k][rest % axes[k].size()];
      rest /= axes[k].size();
    }
    g.points[i] = std::move(p);
  }
  return true;
}

}  // namespace

void read_grid_keys(const JobInput& in, Job& job) {
  Ctx& c = in.c;
  const toml::node* crn = in.t.get("common_random_numbers");
  const toml::node* n = in.t.get("grid");
  if (crn) {
    if (!crn->as_boolean())
      c.error(line_of(*crn), in.key("common_random_numbers"),
              "must be true or false, got " + type_name(*crn));
    else if (!n)
      c.error(line_of(*crn), in.key("common_random_numbers"),
              "is a key of a job with a [job.grid]; drop it or add the grid");
    else
      job.integral().grid.common_random_numbers = crn->as_boolean()->get();
  }
  if (!n) return;
  const toml::table* t = n->as_table();
  const std::string key = in.key("grid");
  if (!t || t->empty()) {
    c.error(line_of(*n), key,
            "must be a table of parameters and their values, e.g. [job.grid] with E = [1, 2, 5] "
            "or A = \"0:1:+0.1\", or file = \"points.csv\"");
    return;
  }
  Grid g;
  g.common_random_numbers = job.integral().grid.common_random_numbers;
  int line = line_of(*n);
  if (const toml::node* f = t->get("file")) {
    if (t->size() > 1) {
      c.error(line_of(*f), key + ".file",
              "gives the grid's points as a file's rows; the other keys of the grid would be "
              "a second grid: put every parameter in the file, or drop file");
      return;
    }
    if (!read_csv(c, *f, key + ".file", job.file, g)) return;
    line = line_of(*f);
  } else {
    std::vector<std::vector<double>> axes;
    for (auto&& [k, v] : *t) {
      const std::string name(k.str());
      const std::string pkey = key + "." + printable(name, kMaxParamName);
      if (const std::string why = param_name_problem(name); !why.empty()) {
        c.error(static_cast<int>(k.source().begin.line), pkey, why);
        return;
      }
      auto values = read_values(c, v, pkey);
      if (!values) return;
      g.names.push_back(name);  // a TOML table's keys come sorted
      axes.push_back(std::move(*values));
    }
    if (!product(c, line, key, axes, g)) return;
  }
  // A grid parameter is a constant of the integrand like params', but not
  // one of them, and the integrand must use it.
  const CText code = scan_c_text(job.integral().integrand);
  for (std::size_t i = 0; i < g.names.size(); ++i) {
    const std::string& name = g.names[i];
    const toml::node* at = t->get(name);
    const int l = at ? line_of(*at) : line;
    const std::string pkey = at ? key + "." + name : key + ".file";
    for (const Param& p : job.integral().params)
      if (p.name == name) {
        c.error(l, pkey,
                "'" + name +
                    "' is also in params; a parameter is either a constant (params) or a grid "
                    "axis, not both: drop one");
        return;
      }
    if (!has_word(code, name)) {
      c.error(l, pkey,
              "the integrand does not use '" + name +
                  "', so every point of the grid would be the same integral; use it, or drop "
                  "it from the grid");
      return;
    }
  }
  if (job.integral().params.size() + g.names.size() > kMaxParams) {
    c.error(line, key,
            "brings the parameters to " +
                std::to_string(job.integral().params.size() + g.names.size()) +
                "; the limit is " + std::to_string(kMaxParams));
    return;
  }
  for (std::size_t i = 0; i < g.names.size(); ++i) {
    Param p;
    p.name = g.names[i];
    p.real = g.points[0][i];
    job.integral().params.push_back(p);
  }
  std::sort(job.integral().params.begin(), job.integral().params.end(),
            [](const Param& a, const Param& b) { return a.name < b.name; });
  job.integral().grid = std::move(g);
}

}  // namespace strata::cfg
