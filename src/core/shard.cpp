#include "core/shard.hpp"

#include <regex>

namespace strata {

std::string Shard::str() const { return std::to_string(index) + "/" + std::to_string(count); }

// 128-bit products: I*B overflows 64 bits for very large batch counts.
std::uint64_t Shard::first_batch(std::uint64_t batches) const {
  return static_cast<std::uint64_t>(static_cast<unsigned __int128>(index) * batches / count);
}

std::uint64_t Shard::end_batch(std::uint64_t batches) const {
  return static_cast<std::uint64_t>(static_cast<unsigned __int128>(index + 1) * batches / count);
}

std::optional<Shard> parse_shard(const std::string& text, std::string* why) {
  static const std::regex re("([0-9]{1,9})/([0-9]{1,9})");
  std::smatch m;
  if (!std::regex_match(text, m, re)) {
    *why = "'" + text + "' is not I/N (shard I of N, counted from 0, e.g. 0/4)";
    return std::nullopt;
  }
  Shard s{std::stoull(m[1]), std::stoull(m[2])};
  if (s.count < 1 || s.index >= s.count) {
    *why = "shard " + text + " is out of range: I counts from 0 to N-1 (e.g. 0/4 ... 3/4)";
    return std::nullopt;
  }
  return s;
}

}  // namespace strata
