#pragma once
// Reducer states and batch records as JSON that reads back to the same bits.
// Doubles go out as the 16 hex digits of their IEEE-754 pattern: a resumed or
// merged run must continue from exactly the numbers it stopped at, and a
// decimal round trip is one more thing to trust.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/record.hpp"
#include "core/reducer.hpp"

namespace strata {

std::string double_bits(double v);
// Throws std::runtime_error on anything but 16 hex digits.
double double_from_bits(const std::string& hex);

nlohmann::json to_json(const Moments& m);
Moments moments_from_json(const nlohmann::json& j);

nlohmann::json to_json(const ReducerState& s);
ReducerState reducer_state_from_json(const nlohmann::json& j);

// A run of consecutive batch records, [first, first + records.size()): one
// row [n, mean, m2, nonfinite(, attempts)] per batch of one tally, an array
// of such rows per batch of several, and {"tallies": rows, "cross": [...]}
// where the batch carries co-moments of components (BatchRecord::cross).
nlohmann::json records_json(const std::vector<BatchRecord>& records);
std::vector<BatchRecord> records_from_json(const nlohmann::json& j);

}  // namespace strata
