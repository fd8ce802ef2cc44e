#pragma once
// What every part of the config reader uses: the collector of problems, and
// the readers of TOML values that report a wrong one by file, line and key.
#include <toml++/toml.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "strata/error.hpp"

namespace strata::cfg {

// Collects the problems of one file. `ok` says whether the job being read
// has had none so far.
struct Ctx {
  const std::string& file;
  std::vector<ConfigIssue>& issues;
  bool ok = true;
  void error(int line, std::string key, std::string reason) {
    issues.push_back({file, line, std::move(key), std::move(reason)});
    ok = false;
  }
};

int line_of(const toml::node& n);

// toml++ 3.3 (Debian 12's) reads a dotted key by recursing once per part, so
// that a key or table header of some ten thousand parts overflows the stack
// inside toml::parse. No config nests more than a few levels, so a text
// with a key of more than kMaxKeyParts parts is refused before it is parsed.
constexpr int kMaxKeyParts = 64;
// The line (from 1) of the first key or table header in the TOML `text`
// with more than kMaxKeyParts dotted parts, or 0 when there is none. Dots
// inside strings and comments are not counted.
int line_of_deep_key(std::string_view text);
// What the issue at that line says.
std::string too_deep_key_reason();

// "a string", "an integer", ... for messages.
std::string type_name(const toml::node& n);

// "a", "b" or "c"
std::string quoted_list(const std::vector<std::string>& names);

// An integer or a float, as a double.
std::optional<double> as_number(const toml::node& n);

// A positive count: a TOML integer, or a float that is a whole number (so
// "1e8" works as users write it).
std::optional<std::uint64_t> as_count(Ctx& c, const toml::node& n, const std::string& key);

// Reports every key of `t` that is not in `known`, with the closest known
// one as a hint.
void unknown_keys(Ctx& c, const toml::table& t, const std::vector<std::string>& known,
                  const std::string& prefix);

// One bound of a box: absent (dflt on every axis), one number for every
// axis, or exactly dims numbers (checked only when dims_ok).
std::vector<double> bounds(Ctx& c, const toml::node* n, const std::string& key, int dims,
                           double dflt, bool dims_ok);

}  // namespace strata::cfg
