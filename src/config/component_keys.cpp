// components and covariance: an integrand of K values per sample point, and
// what its body must write (out[0] .. out[K-1]) for the count to be true.
#include <cctype>
#include <string>

#include "config/c_text.hpp"
#include "config/parts.hpp"

namespace strata::cfg {

void read_component_keys(const JobInput& in, Job& job) {
  Ctx& c = in.c;
  Integral& it = job.integral();
  if (const toml::node* n = in.t.get("components")) {
    const auto* v = n->as_integer();
    if (!v || v->get() < 1 || v->get() > kMaxComponents)
      c.error(line_of(*n), in.key("components"),
              "must be an integer from 1 to " + std::to_string(kMaxComponents) +
                  " (the values the integrand writes per sample), got " +
                  (v ? std::to_string(v->get()) : type_name(*n)));
    else
      it.components = static_cast<int>(v->get());
  }
  if (const toml::node* n = in.t.get("covariance")) {
    if (!n->as_boolean())
      c.error(line_of(*n), in.key("covariance"), "must be true or false, got " + type_name(*n));
    else
      it.covariance = n->as_boolean()->get();
  }
}

namespace {

// Every `out[...]` of the code: the literal subscripts with their lines,
// and whether any subscript is not a literal (a loop's index, say).
struct Writes {
  std::vector<std::pair<long, int>> literal;  // subscript, 0-based line of the text
  bool other = false;
};

Writes out_subscripts(const CText& code) {
  Writes w;
  const std::string& s = code.code;
  auto ident = [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; };
  for (std::size_t at = s.find("out"); at != std::string::npos; at = s.find("out", at + 1)) {
    if ((at > 0 && ident(s[at - 1])) || (at + 3 < s.size() && ident(s[at + 3]))) continue;
    std::size_t i = at + 3;
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i >= s.size() || s[i] != '[') {
      w.other = true;  // out passed on, or used as a pointer
      continue;
    }
    std::size_t j = i + 1;
    while (j < s.size() && std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    std::size_t k = j;
    while (k < s.size() && std::isdigit(static_cast<unsigned char>(s[k]))) ++k;
    std::size_t e = k;
    while (e < s.size() && std::isspace(static_cast<unsigned char>(s[e]))) ++e;
    if (k > j && k - j < 10 && e < s.size() && s[e] == ']')
      w.literal.emplace_back(std::stol(s.substr(j, k - j)), code.line[at]);
    else
      w.other = true;
  }
  return w;
}

}  // namespace

void check_vector_body(const JobInput& in, const CText& code, const std::function<int(int)>& line,
                       int components) {
  Ctx& c = in.c;
  const std::string key = in.key("integrand");
  const std::string k = std::to_string(components);
  const std::string signature =
      "with components = " + k + " the integrand is the body of `void f(const real *x, "
      "real *out)`, which writes out[0] .. out[" + std::to_string(components - 1) + "]";
  // `return` with a value: a scalar integrand's body.
  const std::string& s = code.code;
  for (std::size_t at = s.find("return"); at != std::string::npos; at = s.find("return", at + 1)) {
    auto ident = [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; };
    if ((at > 0 && ident(s[at - 1])) || (at + 6 < s.size() && ident(s[at + 6]))) continue;
    std::size_t i = at + 6;
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i < s.size() && s[i] != ';') {
      c.error(line(code.line[at]), key,
              "returns a value, but " + signature + " and returns nothing: set the components "
              "instead (or give an array of " + k + " expressions)");
      return;
    }
  }
  if (s.find(';') == std::string::npos) {
    c.error(line(0), key,
            "is one expression, one value, but " + signature +
                ": write that body, or an array of " + k + " expressions");
    return;
  }
  const Writes w = out_subscripts(code);
  if (w.literal.empty() && !w.other) {
    c.error(line(0), key, "never writes out[...], but " + signature);
    return;
  }
  std::vector<bool> written(static_cast<std::size_t>(components), false);
  for (const auto& [index, l] : w.literal) {
    if (index >= components) {
      c.error(line(l), key,
              "writes out[" + std::to_string(index) + "], past the last component: " +
                  signature + " (raise components, or fix the subscript)");
      return;
    }
    written[static_cast<std::size_t>(index)] = true;
  }
  if (w.other) return;  // a loop may write the rest; an unwritten one reads NaN
  for (int i = 0; i < components; ++i)
    if (!written[static_cast<std::size_t>(i)]) {
      c.error(line(0), key,
              "never writes out[" + std::to_string(i) + "], but " + signature +
                  " (lower components, or set out[" + std::to_string(i) + "])");
      return;
    }
}

}  // namespace strata::cfg
