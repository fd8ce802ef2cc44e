#include "config/toml_util.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "core/counts.hpp"
#include "core/text.hpp"
#include "strata/config.hpp"

namespace strata {

std::string closest_key(std::string_view key, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& k : known) {
    // Levenshtein distance, two rows.
    std::vector<std::size_t> prev(k.size() + 1), cur(k.size() + 1);
    for (std::size_t j = 0; j <= k.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= key.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= k.size(); ++j) {
        std::size_t sub =
            prev[j - 1] + (std::tolower(key[i - 1]) == std::tolower(k[j - 1]) ? 0 : 1);
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
      }
      std::swap(prev, cur);
    }
    if (prev[k.size()] < best_d) {
      best_d = prev[k.size()];
      best = k;
    }
  }
  // Close means: at most a third of the longer word changed.
  if (best_d == std::string::npos || best_d * 3 > std::max(key.size(), best.size())) return "";
  return best;
}

namespace cfg {

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

int line_of_deep_key(std::string_view text) {
  // Counts the dots between two of the characters that end a key (or start
  // a value) outside strings and comments. A value has at most one dot (a
  // float, a time), so only a key or a header can pass kMaxKeyParts.
  enum class In { Code, Comment, Basic, Literal, MultiBasic, MultiLiteral } in = In::Code;
  int line = 1;
  int dots = 0;
  const auto at = [&](std::size_t i, std::string_view s) { return text.substr(i, s.size()) == s; };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (ch == '\n') ++line;
    switch (in) {
      case In::Code:
        if (ch == '.') {
          if (++dots >= kMaxKeyParts) return line;
        } else if (ch == '=' || ch == ',' || ch == '{' || ch == '}' || ch == '[' || ch == ']' ||
                   ch == '\n') {
          dots = 0;
        } else if (ch == '#') {
          in = In::Comment;
        } else if (at(i, "\"\"\"")) {
          in = In::MultiBasic;
          i += 2;
        } else if (at(i, "'''")) {
          in = In::MultiLiteral;
          i += 2;
        } else if (ch == '"') {
          in = In::Basic;
        } else if (ch == '\'') {
          in = In::Literal;
        }
        break;
      case In::Comment:
        if (ch == '\n') in = In::Code, dots = 0;
        break;
      case In::Basic:
        if (ch == '\\' && i + 1 < text.size() && text[i + 1] != '\n') ++i;
        else if (ch == '"' || ch == '\n') in = In::Code;
        if (ch == '\n') dots = 0;
        break;
      case In::Literal:
        if (ch == '\'' || ch == '\n') in = In::Code;
        if (ch == '\n') dots = 0;
        break;
      case In::MultiBasic:
      case In::MultiLiteral: {
        const char q = in == In::MultiBasic ? '"' : '\'';
        if (in == In::MultiBasic && ch == '\\' && i + 1 < text.size() && text[i + 1] != '\n') {
          ++i;
        } else if (ch == q && at(i, std::string(3, q))) {
          // A string may end in quotes of its own: the closing run is up to five.
          i += 2;
          for (int extra = 0; extra < 2 && i + 1 < text.size() && text[i + 1] == q; ++extra) ++i;
          in = In::Code;
        }
        break;
      }
    }
  }
  return 0;
}

std::string too_deep_key_reason() {
  return "a key or table header of more than " + std::to_string(kMaxKeyParts) +
         " dotted parts; a config nests a few levels at most";
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}

std::string quoted_list(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i)
    s += (i ? (i + 1 == names.size() ? " or " : ", ") : "") + ("\"" + names[i] + "\"");
  return s;
}

std::optional<double> as_number(const toml::node& n) {
  if (auto i = n.as_integer()) return static_cast<double>(i->get());
  if (auto f = n.as_floating_point()) return f->get();
  return std::nullopt;
}

std::optional<std::uint64_t> as_count(Ctx& c, const toml::node& n, const std::string& key) {
  if (auto i = n.as_integer()) {
    if (i->get() < 1) {
      c.error(line_of(n), key, "must be at least 1, got " + std::to_string(i->get()));
      return std::nullopt;
    }
    if (static_cast<std::uint64_t>(i->get()) > kMaxCount) {
      c.error(line_of(n), key,
              "must be at most " + std::to_string(kMaxCount) + " (9e18), got " +
                  std::to_string(i->get()));
      return std::nullopt;
    }
    return static_cast<std::uint64_t>(i->get());
  }
  if (auto f = n.as_floating_point()) {
    double v = f->get();
    if (v > static_cast<double>(kMaxCount)) {
      std::ostringstream os;
      os << "must be at most " << kMaxCount << " (9e18), got " << v;
      c.error(line_of(n), key, os.str());
      return std::nullopt;
    }
    if (!(v >= 1) || std::floor(v) != v) {
      std::ostringstream os;
      os << "must be a whole number of at least 1, got " << v;
      c.error(line_of(n), key, os.str());
      return std::nullopt;
    }
    return static_cast<std::uint64_t>(v);
  }
  c.error(line_of(n), key, "must be an integer, got " + type_name(n));
  return std::nullopt;
}

void unknown_keys(Ctx& c, const toml::table& t, const std::vector<std::string>& known,
                  const std::string& prefix) {
  for (auto&& [k, v] : t) {
    if (std::find(known.begin(), known.end(), k.str()) != known.end()) continue;
    const std::string hint = closest_key(k.str(), known);
    c.error(static_cast<int>(k.source().begin.line), prefix + "." + printable(k.str()),
            "unknown key" + (hint.empty() ? std::string("") : "; did you mean '" + hint + "'?"));
  }
}

std::vector<double> bounds(Ctx& c, const toml::node* n, const std::string& key, int dims,
                           double dflt, bool dims_ok) {
  if (!n) return std::vector<double>(static_cast<std::size_t>(std::max(dims, 0)), dflt);
  if (auto v = as_number(*n)) {
    if (!std::isfinite(*v)) c.error(line_of(*n), key, "must be a finite number");
    return std::vector<double>(static_cast<std::size_t>(std::max(dims, 0)), *v);
  }
  if (auto a = n->as_array()) {
    std::vector<double> out;
    for (std::size_t i = 0; i < a->size(); ++i) {
      auto v = as_number(*a->get(i));
      if (!v || !std::isfinite(*v)) {
        c.error(line_of(*a->get(i)), key + "[" + std::to_string(i) + "]",
                "must be a finite number, got " + type_name(*a->get(i)));
        return {};
      }
      out.push_back(*v);
    }
    if (dims_ok && static_cast<int>(out.size()) != dims) {
      c.error(line_of(*n), key,
              "has " + std::to_string(out.size()) + " values but dims = " + std::to_string(dims) +
                  "; give one number for all axes or exactly dims numbers");
      return {};
    }
    return out;
  }
  c.error(line_of(*n), key, "must be a number or an array of numbers, got " + type_name(*n));
  return {};
}

}  // namespace cfg
}  // namespace strata
