#pragma once
// Stable, non-cryptographic hashing for cache keys, config hashes and RNG
// streams. FNV-1a (Fowler, Noll, Vo; constants from the published spec) is
// enough here: every user of a hash also keeps or checks the full key text.
#include <cstdint>
#include <string>
#include <string_view>

namespace strata {

std::uint64_t fnv1a64(std::string_view data, std::uint64_t h = 0xcbf29ce484222325ULL);
// 16 lowercase hex digits.
std::string hex64(std::uint64_t v);

}  // namespace strata
