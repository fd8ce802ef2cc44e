#include "run/parts.hpp"

#include <algorithm>
#include <stdexcept>

#include "core/exact_json.hpp"

namespace strata {
namespace {

std::string list(const std::vector<std::uint64_t>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s;
}

}  // namespace

nlohmann::json part_json(const Job& job, const Shard& shard, std::uint64_t first, std::uint64_t end,
                         const std::vector<BatchRecord>& records) {
  return {{"job", job.resolved()},
          {"config_hash", job.hash()},
          {"requested_samples", job.requested_samples},
          {"shard",
           {{"index", shard.index},
            {"count", shard.count},
            {"first_batch", first},
            {"end_batch", end}}},
          {"records", records_json(records)}};
}

Part part_from_json(const nlohmann::json& j, const std::string& file) {
  Part p;
  p.file = file;
  p.job = j.at("job");
  p.hash = j.at("config_hash").get<std::string>();
  p.requested_samples = j.value("requested_samples", std::uint64_t{0});
  const auto& s = j.at("shard");
  p.index = s.at("index").get<std::uint64_t>();
  p.count = s.at("count").get<std::uint64_t>();
  p.first = s.at("first_batch").get<std::uint64_t>();
  p.end = s.at("end_batch").get<std::uint64_t>();
  if (p.count == 0 || p.index >= p.count || p.end < p.first)
    throw std::runtime_error("its shard fields are out of range");
  p.records = j.at("records");
  p.reduction = j.value("reduction", nlohmann::json());
  return p;
}

std::vector<Part> check_parts(std::vector<Part> parts, bool every_shard) {
  if (parts.empty()) throw std::runtime_error("no shard holds its batches");
  const Part& p0 = parts.front();
  for (const auto& p : parts) {
    if (p.hash != p0.hash)
      throw std::runtime_error(p.file + " has config hash " + p.hash + " but " + p0.file + " has " +
                               p0.hash + ": they are shards of different configs");
    if (p.count != p0.count)
      throw std::runtime_error(p.file + " is one of " + std::to_string(p.count) + " shards but " +
                               p0.file + " is one of " + std::to_string(p0.count));
  }
  if (job_from_resolved(p0.job).hash() != p0.hash)
    throw std::runtime_error(p0.file + ": its job description does not match its config hash");
  std::sort(parts.begin(), parts.end(),
            [](const Part& a, const Part& b) { return a.index < b.index; });
  std::vector<std::uint64_t> seen(p0.count, 0);
  for (const auto& p : parts) ++seen[p.index];
  std::vector<std::uint64_t> missing, twice;
  for (std::uint64_t i = 0; i < p0.count; ++i) {
    if (seen[i] == 0) missing.push_back(i);
    if (seen[i] > 1) twice.push_back(i);
  }
  if (!twice.empty())
    throw std::runtime_error("shard" + std::string(twice.size() > 1 ? "s " : " ") + list(twice) +
                             " of " + std::to_string(p0.count) +
                             " given more than once (overlapping parts)");
  if (every_shard && !missing.empty())
    throw std::runtime_error("missing shard" + std::string(missing.size() > 1 ? "s " : " ") +
                             list(missing) + " of " + std::to_string(p0.count) +
                             "; run them with --shard I/" + std::to_string(p0.count));
  return parts;
}

std::vector<BatchRecord> join_parts(std::vector<Part> given, std::uint64_t first, std::uint64_t end,
                                    bool every_shard) {
  const std::vector<Part> parts = check_parts(std::move(given), every_shard);
  const Part& p0 = parts.front();
  std::vector<std::uint64_t> missing;
  {
    std::vector<bool> seen(p0.count, false);
    for (const auto& p : parts) seen[p.index] = true;
    for (std::uint64_t i = 0; i < p0.count; ++i)
      if (!seen[i]) missing.push_back(i);
  }
  // The ranges must tile [first, end): the assignment is fixed, so anything
  // else means a part was edited or came from another strata.
  std::vector<BatchRecord> records;
  std::uint64_t at = first;
  for (const auto& p : parts) {
    if (p.first == p.end && p.first == at) continue;  // a shard with no batches here
    if (p.first != at)
      throw std::runtime_error(p.file + " covers batches from " + std::to_string(p.first) +
                               " but the shards before it end at " + std::to_string(at) +
                               (p.first > at ? " (a gap)" : " (an overlap)"));
    const auto rs = records_from_json(p.records);
    if (rs.size() != p.end - p.first)
      throw std::runtime_error(p.file + " holds " + std::to_string(rs.size()) +
                               " batch records for batches [" + std::to_string(p.first) + ", " +
                               std::to_string(p.end) + ")");
    records.insert(records.end(), rs.begin(), rs.end());
    at = p.end;
  }
  if (at != end)
    throw std::runtime_error(
        "the shards cover batches [" + std::to_string(first) + ", " + std::to_string(at) +
        ") of [" + std::to_string(first) + ", " + std::to_string(end) + ")" +
        (missing.empty()
             ? ""
             : "; missing shard(s) " + list(missing) + " of " + std::to_string(p0.count)));
  return records;
}

}  // namespace strata
