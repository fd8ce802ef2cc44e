#include "core/hash.hpp"

#include <cstdio>

namespace strata {

std::uint64_t fnv1a64(std::string_view data, std::uint64_t h) {
  for (unsigned char c : data) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string json_checksum(const nlohmann::json& content) { return hex64(fnv1a64(content.dump())); }

namespace {
constexpr const char* kChecksumKey = "checksum";
}  // namespace

void seal_json(nlohmann::json& object) {
  object.erase(kChecksumKey);
  object[kChecksumKey] = json_checksum(object);
}

Seal seal_of(const nlohmann::json& object) {
  if (!object.is_object() || !object.contains(kChecksumKey) ||
      !object[kChecksumKey].is_string())
    return Seal::Missing;
  nlohmann::json content = object;
  content.erase(kChecksumKey);
  return json_checksum(content) == object[kChecksumKey].get<std::string>() ? Seal::Intact
                                                                           : Seal::Broken;
}

}  // namespace strata
