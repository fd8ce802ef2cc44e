#pragma once
// Stable, non-cryptographic hashing for cache keys, config hashes, RNG
// streams and the checksums of the files strata reads back (checkpoints,
// partial results). FNV-1a (Fowler, Noll, Vo; constants from the published
// spec) is enough here: every user of a hash also keeps or checks the full
// key text, and a checksum is there to catch damage and hand edits, not to
// withstand forgery (whatever a checksum passes is sanity-checked too).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace strata {

std::uint64_t fnv1a64(std::string_view data, std::uint64_t h = 0xcbf29ce484222325ULL);
// 16 lowercase hex digits.
std::string hex64(std::uint64_t v);

// The checksum of a JSON value: hex64 of FNV-1a over its dump(), which is
// canonical (sorted keys, one spelling per number), so it holds across a
// parse and re-dump of the same content.
std::string json_checksum(const nlohmann::json& content);

// A file's object sealed in place: its "checksum" field is json_checksum of
// the object without that field.
void seal_json(nlohmann::json& object);
enum class Seal { Intact, Missing, Broken };
// Whether a sealed object's content still matches its "checksum".
Seal seal_of(const nlohmann::json& object);

}  // namespace strata
