#include "core/checkpoint.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "core/exact_json.hpp"
#include "core/hash.hpp"
#include "strata/version.hpp"

namespace strata {
namespace {
// 2: the reduction of any kind, as an array of tallies.
constexpr int kFormat = 2;
}  // namespace

std::filesystem::path checkpoint_path(const std::filesystem::path& out_dir,
                                      const std::string& name) {
  return out_dir / (name + ".checkpoint.json");
}

void write_checkpoint(const std::filesystem::path& path, const Checkpoint& c) {
  nlohmann::json body = {{"format", kFormat},
                         {"strata_version", kVersion},
                         {"name", c.name},
                         {"config_hash", c.config_hash},
                         {"shard", c.shard},
                         {"next_batch", c.next_batch},
                         {"reduction", c.reduction},
                         {"records", records_json(c.records)},
                         {"seconds", double_bits(c.seconds)},
                         {"resumes", c.resumes}};
  nlohmann::json file = {{"checkpoint", body}, {"checksum", json_checksum(body)}};
  write_file_atomic(path, file.dump(1) + "\n");
}

Checkpoint read_checkpoint(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    const auto file = nlohmann::json::parse(ss.str());
    const auto& body = file.at("checkpoint");
    if (json_checksum(body) != file.at("checksum").get<std::string>())
      throw std::runtime_error("its checksum does not match its content (damaged or edited)");
    if (body.at("format").get<int>() != kFormat)
      throw std::runtime_error("it has format " + body.at("format").dump() +
                               ", this strata reads " + std::to_string(kFormat));
    Checkpoint c;
    c.name = body.at("name").get<std::string>();
    c.config_hash = body.at("config_hash").get<std::string>();
    c.shard = body.at("shard").get<std::string>();
    c.next_batch = body.at("next_batch").get<std::uint64_t>();
    c.reduction = body.at("reduction");
    c.records = records_from_json(body.at("records"));
    c.seconds = double_from_bits(body.at("seconds").get<std::string>());
    c.resumes = body.at("resumes").get<std::uint64_t>();
    if (!(std::isfinite(c.seconds) && c.seconds >= 0))
      throw std::runtime_error("its seconds, " + std::to_string(c.seconds) +
                               ", are not a time (edited?)");
    return c;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("it is not a strata checkpoint (") + e.what() + ")");
  }
}

}  // namespace strata
