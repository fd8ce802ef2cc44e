#include "core/counts.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/text.hpp"

namespace strata {

std::optional<std::uint64_t> parse_count(const std::string& text, std::string* why) {
  std::string s;
  for (char c : text)
    if (c != '_') s += c;
  const std::string too_many = "'" + printable(text) +
                               "' is more samples than strata takes: at most " +
                               std::to_string(kMaxCount) + " (9e18)";
  if (!s.empty() && s.find_first_not_of("0123456789") == std::string::npos) {
    // Digits, read with a check for overflow rather than stoull's exception.
    std::uint64_t n = 0;
    for (char c : s) {
      const auto d = static_cast<std::uint64_t>(c - '0');
      if (n > (kMaxCount - d) / 10) {
        *why = too_many;
        return std::nullopt;
      }
      n = n * 10 + d;
    }
    if (n >= 1) return n;
  } else {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(s, &used);
    } catch (const std::out_of_range&) {
      used = s.size();  // past double's range: too large or too small
      v = s.find_first_of("-") == std::string::npos && s.find("e-") == std::string::npos &&
                  s.find("E-") == std::string::npos
              ? HUGE_VAL
              : 0;
    } catch (const std::exception&) {
      used = 0;
    }
    // stod also reads hex and "inf"; only decimal forms are counts.
    const bool decimal =
        used != 0 && used == s.size() && s.find_first_of("xXnN") == std::string::npos;
    if (decimal && v > static_cast<double>(kMaxCount)) {
      *why = too_many;
      return std::nullopt;
    }
    if (decimal && v >= 1 && std::floor(v) == v) return static_cast<std::uint64_t>(v);
  }
  *why = "'" + printable(text) + "' is not a whole number of at least 1";
  return std::nullopt;
}

bool normalize_count_list(std::vector<std::uint64_t>& counts, std::string* why) {
  std::sort(counts.begin(), counts.end());
  counts.erase(std::unique(counts.begin(), counts.end()), counts.end());
  if (counts.empty()) {
    *why = "the list of sample counts is empty";
    return false;
  }
  if (counts.size() > kMaxSweepPoints) {
    *why = "a sweep takes at most " + std::to_string(kMaxSweepPoints) + " sample counts, got " +
           std::to_string(counts.size());
    return false;
  }
  return true;
}

std::optional<std::vector<std::uint64_t>> parse_count_list(const std::string& text,
                                                           std::string* why) {
  std::vector<std::uint64_t> out;
  if (text.find(':') != std::string::npos) {
    const auto a = text.find(':'), b = text.find(':', a + 1);
    if (b == std::string::npos || text.find(':', b + 1) != std::string::npos ||
        b + 1 >= text.size() || (text[b + 1] != 'x' && text[b + 1] != 'X')) {
      *why = "'" + text + "' is not a range START:STOP:xFACTOR, e.g. 1e3:1e8:x10";
      return std::nullopt;
    }
    auto start = parse_count(text.substr(0, a), why);
    auto stop = parse_count(text.substr(a + 1, b - a - 1), why);
    if (!start || !stop) return std::nullopt;
    std::size_t used = 0;
    double factor = 0;
    try {
      factor = std::stod(text.substr(b + 2), &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != text.size() - b - 2 || !(factor > 1.0001) || factor > 1e9) {
      *why = "the factor in '" + text + "' must be a number above 1, as in x10 or x2";
      return std::nullopt;
    }
    if (*stop < *start) {
      *why = "the range '" + text + "' stops below its start";
      return std::nullopt;
    }
    // Multiply in floating point from the start, so that 1e3:1e8:x10 gives
    // exact powers of ten; a point within a part in 1e9 of stop is stop.
    for (int k = 0;; ++k) {
      const double v = std::round(static_cast<double>(*start) * std::pow(factor, k));
      if (v > static_cast<double>(*stop) * (1 + 1e-9)) break;
      if (k >= static_cast<int>(kMaxSweepPoints)) {
        *why = "the range '" + text + "' has more than " + std::to_string(kMaxSweepPoints) +
               " points; use a larger factor";
        return std::nullopt;
      }
      out.push_back(std::min<std::uint64_t>(static_cast<std::uint64_t>(v), *stop));
    }
  } else {
    std::size_t from = 0;
    while (from <= text.size()) {
      const auto comma = std::min(text.find(',', from), text.size());
      auto n = parse_count(text.substr(from, comma - from), why);
      if (!n) return std::nullopt;
      out.push_back(*n);
      from = comma + 1;
    }
  }
  if (!normalize_count_list(out, why)) return std::nullopt;
  return out;
}

}  // namespace strata
