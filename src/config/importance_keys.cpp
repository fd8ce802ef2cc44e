// importance = { method = "cosine", exponent = 1 }, or
// importance = { method = "inverse_cdf", pdf = "...", inverse_cdf = "..." }
#include <algorithm>
#include <cmath>
#include <map>

#include "config/parts.hpp"
#include "core/text.hpp"

namespace strata::cfg {
namespace {

const std::vector<std::string> kImportanceKeys = {"method", "exponent", "pdf",   "inverse_cdf",
                                                  "max",    "bins",     "pilot", "floor"};
const char* kMethods = "expected \"cosine\", \"inverse_cdf\", \"rejection\" or \"tabulated\"";

// The importance table being read: its node, as a table, and its method.
struct ImportanceInput {
  Ctx& c;
  const toml::node& n;
  const toml::table& t;
  const toml::node& m;
  const std::string& key;
  std::string sub(const char* k) const { return key + "." + k; }
};

void read_cosine(const ImportanceInput& in, Job& job) {
  Importance& imp = job.integral().importance;
  imp.method = Importance::Method::Cosine;
  if (job.integral().domain != Domain::Hemisphere)
    in.c.error(line_of(in.m), in.sub("method"),
               "cosine sampling is over the hemisphere around z; set domain = \"hemisphere\"");
  if (const toml::node* e = in.t.get("exponent")) {
    auto v = as_number(*e);
    if (!v || !(*v >= 0) || *v > 1e6)
      in.c.error(line_of(*e), in.sub("exponent"), "must be a number from 0 to 1e6");
    else
      imp.exponent = *v;
  }
}

void read_tabulated(const ImportanceInput& in, Job& job) {
  Importance& imp = job.integral().importance;
  Ctx& c = in.c;
  imp.method = Importance::Method::Tabulated;
  if (job.integral().domain != Domain::Box)
    c.error(line_of(in.m), in.sub("method"),
            "tabulated builds a density on the axes of a box; it needs domain = \"box\"");
  if (const toml::node* e = in.t.get("bins")) {
    auto i = e->as_integer();
    if (!i || i->get() < 2 || i->get() > 4096)
      c.error(line_of(*e), in.sub("bins"), "must be an integer from 2 to 4096");
    else
      imp.bins = static_cast<int>(i->get());
  }
  if (const toml::node* e = in.t.get("pilot")) {
    if (auto v = as_count(c, *e, in.sub("pilot"))) {
      if (*v < 64 || *v > kMaxBatch)
        c.error(line_of(*e), in.sub("pilot"), "must be from 64 to 2^31 samples");
      else
        imp.pilot = *v;
    }
  }
  if (const toml::node* e = in.t.get("floor")) {
    auto v = as_number(*e);
    if (!v || !(*v >= 0) || !(*v <= 1))
      c.error(line_of(*e), in.sub("floor"),
              "must be a number from 0 to 1: the share of the uniform density mixed in, so "
              "that nothing the pilot missed has zero density");
    else
      imp.floor = *v;
  }
}

// pdf: one expression of the point x; max: a bound on it.
void read_rejection(const ImportanceInput& in, Job& job) {
  Importance& imp = job.integral().importance;
  Ctx& c = in.c;
  imp.method = Importance::Method::Rejection;
  const toml::node* e = in.t.get("pdf");
  if (!e || !e->as_string() ||
      e->as_string()->get().find_first_not_of(" \t\r\n") == std::string::npos) {
    c.error(e ? line_of(*e) : line_of(in.n), in.sub("pdf"),
            "must be an OpenCL C expression of the point x (x[0], x[1], ...), the density "
            "normalized over the domain");
  } else if (check_user_code(c, in.sub("pdf"), e->as_string()->get(),
                             [&](int k) { return line_of(*e) + k; })) {
    imp.pdf = {e->as_string()->get()};
    imp.pdf_lines = {line_of(*e)};
  }
  const toml::node* mx = in.t.get("max");
  auto v = mx ? as_number(*mx) : std::nullopt;
  if (!v || !(*v > 0) || !std::isfinite(*v))
    c.error(mx ? line_of(*mx) : line_of(in.n), in.sub("max"),
            "must be a number above 0: a bound on pdf over the domain (candidates are kept "
            "with probability pdf / max)");
  else
    imp.max = *v;
}

// One expression in `var` for every axis, or an array of one per axis.
void read_expressions(const ImportanceInput& in, const char* k, const char* var, int dims,
                      std::vector<std::string>& out, std::vector<int>& lines) {
  Ctx& c = in.c;
  const toml::node* e = in.t.get(k);
  const std::string ek = in.sub(k);
  if (!e) {
    c.error(line_of(in.n), ek,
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
    if (static_cast<int>(out.size()) != dims)
      c.error(line_of(*e), ek,
              "has " + std::to_string(out.size()) + " expressions but dims = " +
                  std::to_string(dims) + "; give one for all axes or one per axis");
  } else {
    c.error(line_of(*e), ek, "must be a string or an array of strings");
    return;
  }
  for (std::size_t i = 0; i < out.size(); ++i) {
    const int at = i < lines.size() ? lines[i] : line_of(*e);
    if (!check_user_code(c, ek, out[i], [&](int k) { return at + k; })) continue;
    if (out[i].find_first_not_of(" \t\r\n") == std::string::npos)
      c.error(line_of(*e), ek, "is empty");
  }
}

void read_inverse_cdf(const ImportanceInput& in, Job& job) {
  Importance& imp = job.integral().importance;
  imp.method = Importance::Method::InverseCdf;
  if (job.integral().domain != Domain::Box)
    in.c.error(line_of(in.m), in.sub("method"),
               "inverse_cdf warps the axes of a box; it needs domain = \"box\"");
  read_expressions(in, "pdf", "t", job.integral().dims, imp.pdf, imp.pdf_lines);
  read_expressions(in, "inverse_cdf", "u", job.integral().dims, imp.inverse_cdf,
                   imp.inverse_cdf_lines);
}

// Each method's own keys, and its reader.
struct Method {
  std::vector<std::string> keys;
  void (*read)(const ImportanceInput&, Job&);
};
const std::map<std::string, Method> kMethodsByName = {
    {"cosine", {{"exponent"}, read_cosine}},
    {"inverse_cdf", {{"pdf", "inverse_cdf"}, read_inverse_cdf}},
    {"rejection", {{"pdf", "max"}, read_rejection}},
    {"tabulated", {{"bins", "pilot", "floor"}, read_tabulated}}};

// A key of another method is refused by name.
void refuse_other_methods_keys(const ImportanceInput& in, const std::string& name,
                               const std::vector<std::string>& own) {
  for (auto&& [k, v] : in.t) {
    const std::string ks(k.str());
    if (ks == "method" ||
        std::find(kImportanceKeys.begin(), kImportanceKeys.end(), ks) == kImportanceKeys.end() ||
        std::find(own.begin(), own.end(), ks) != own.end())
      continue;  // (unknown keys are reported by unknown_keys)
    in.c.error(line_of(v), in.key + "." + ks, "is not a key of method = \"" + name + "\"");
  }
}

}  // namespace

void read_importance_keys(Ctx& c, const toml::node* n, const std::string& key, Job& job) {
  if (!n) return;
  const toml::table* t = n->as_table();
  if (!t) {
    c.error(line_of(*n), key, "must be a table, e.g. importance = { method = \"cosine\" }");
    return;
  }
  unknown_keys(c, *t, kImportanceKeys, key);
  const toml::node* m = t->get("method");
  const auto* name = m ? m->as_string() : nullptr;
  if (!name) {
    c.error(m ? line_of(*m) : line_of(*n), key + ".method",
            std::string("is missing or not a string; ") + kMethods);
    return;
  }
  const auto method = kMethodsByName.find(name->get());
  if (method == kMethodsByName.end()) {
    c.error(line_of(*m), key + ".method",
            "unknown method '" + printable(name->get()) + "'; " + kMethods);
    return;
  }
  const ImportanceInput in{c, *n, *t, *m, key};
  refuse_other_methods_keys(in, name->get(), method->second.keys);
  method->second.read(in, job);
}

}  // namespace strata::cfg
