#include "core/shard.hpp"

#include <string_view>

#include "core/text.hpp"

namespace strata {

std::string Shard::str() const { return std::to_string(index) + "/" + std::to_string(count); }

// 128-bit products: I*B overflows 64 bits for very large batch counts.
std::uint64_t Shard::first_batch(std::uint64_t batches) const {
  return static_cast<std::uint64_t>(static_cast<unsigned __int128>(index) * batches / count);
}

std::uint64_t Shard::end_batch(std::uint64_t batches) const {
  return static_cast<std::uint64_t>(static_cast<unsigned __int128>(index + 1) * batches / count);
}

namespace {

// A whole number of at most 9 digits, or nullopt.
std::optional<std::uint64_t> small_number(std::string_view s) {
  if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string_view::npos)
    return std::nullopt;
  std::uint64_t v = 0;
  for (char c : s) v = v * 10 + static_cast<std::uint64_t>(c - '0');
  return v;
}

}  // namespace

std::optional<Shard> parse_shard(const std::string& text, std::string* why) {
  const std::string shown = "'" + printable(text) + "'";
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos || text.find('/', slash + 1) != std::string::npos) {
    *why = shown + " is not I/N (shard I of N, counted from 0, e.g. 0/4)";
    return std::nullopt;
  }
  const std::string_view i(text.data(), slash), n(text.data() + slash + 1, text.size() - slash - 1);
  const auto index = small_number(i), count = small_number(n);
  if (!count || *count > kMaxShards) {
    *why = shown + ": the count N must be a whole number from 1 to " + std::to_string(kMaxShards) +
           ", got '" + printable(n) + "'";
    return std::nullopt;
  }
  if (*count < 1) {
    *why = shown + ": the count N must be at least 1";
    return std::nullopt;
  }
  if (!index || *index >= *count) {
    *why = shown +
           ": the index I must be a whole number from 0 to N-1 = " + std::to_string(*count - 1) +
           ", got '" + printable(i) + "'";
    return std::nullopt;
  }
  return Shard{*index, *count};
}

}  // namespace strata
