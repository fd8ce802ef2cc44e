#pragma once
// Sample counts as users write them, on the command line and in configs:
// 100000, 100_000, 1e6; and lists of them for sweeps: "1e3,1e4,1e5" or a
// geometric range "1e3:1e8:x10" (start, stop, factor; stop is included when
// the factor lands on it).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace strata {

// The most samples (or samples per pixel) a job may take: 9e18, below 2^63
// so that sums of counts stay in range.
constexpr std::uint64_t kMaxCount = 9'000'000'000'000'000'000ULL;

// nullopt (and *why, which gives the maximum when it is exceeded) unless
// `text` is a whole number from 1 to kMaxCount.
std::optional<std::uint64_t> parse_count(const std::string& text, std::string* why);

// Ascending, without repeats; nullopt (and *why) on a malformed list.
std::optional<std::vector<std::uint64_t>> parse_count_list(const std::string& text,
                                                           std::string* why);

// Sorts and removes repeats; *why when the list is empty or too long.
bool normalize_count_list(std::vector<std::uint64_t>& counts, std::string* why);

constexpr std::size_t kMaxSweepPoints = 200;

}  // namespace strata
