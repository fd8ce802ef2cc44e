#include "core/exact_json.hpp"

#include <bit>
#include <cstdio>
#include <stdexcept>

namespace strata {

std::string double_bits(double v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx",
                static_cast<unsigned long long>(std::bit_cast<std::uint64_t>(v)));
  return buf;
}

double double_from_bits(const std::string& hex) {
  if (hex.size() != 16 || hex.find_first_not_of("0123456789abcdef") != std::string::npos)
    throw std::runtime_error("'" + hex + "' is not the 16 hex digits of a double");
  return std::bit_cast<double>(static_cast<std::uint64_t>(std::stoull(hex, nullptr, 16)));
}

nlohmann::json to_json(const Moments& m) {
  return nlohmann::json::array({double_bits(m.n), double_bits(m.mean), double_bits(m.m2)});
}

Moments moments_from_json(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 3) throw std::runtime_error("moments must be [n, mean, m2]");
  return Moments{double_from_bits(j[0].get<std::string>()),
                 double_from_bits(j[1].get<std::string>()),
                 double_from_bits(j[2].get<std::string>())};
}

nlohmann::json to_json(const ReducerState& s) {
  return {{"samples", to_json(s.samples)}, {"batches", to_json(s.batches)},
          {"nonfinite", s.nonfinite},      {"count", s.count},
          {"nonempty", s.nonempty},        {"attempts", s.attempts}};
}

ReducerState reducer_state_from_json(const nlohmann::json& j) {
  ReducerState s;
  s.samples = moments_from_json(j.at("samples"));
  s.batches = moments_from_json(j.at("batches"));
  s.nonfinite = j.at("nonfinite").get<std::uint64_t>();
  s.count = j.at("count").get<std::uint64_t>();
  s.nonempty = j.at("nonempty").get<std::uint64_t>();
  s.attempts = j.value("attempts", std::uint64_t{0});
  return s;
}

namespace {

// [n, mean, m2, nonfinite], n and nonfinite as integers (n is a count, exact
// in a double up to 2^53), and a fifth, the candidates drawn, for rejection
// sampling.
nlohmann::json tally_row(const TallyRecord& r) {
  nlohmann::json row = {static_cast<std::uint64_t>(r.moments.n), double_bits(r.moments.mean),
                        double_bits(r.moments.m2), r.nonfinite};
  if (r.attempts) row.push_back(r.attempts);
  return row;
}

TallyRecord tally_from_row(const nlohmann::json& row) {
  if (!row.is_array() || (row.size() != 4 && row.size() != 5) || !row[0].is_number_unsigned())
    throw std::runtime_error("a batch record must be [n, mean, m2, nonfinite(, attempts)]");
  TallyRecord r;
  r.moments.n = static_cast<double>(row[0].get<std::uint64_t>());
  r.moments.mean = double_from_bits(row[1].get<std::string>());
  r.moments.m2 = double_from_bits(row[2].get<std::string>());
  r.nonfinite = row[3].get<std::uint64_t>();
  if (row.size() == 5) r.attempts = row[4].get<std::uint64_t>();
  return r;
}

}  // namespace

nlohmann::json records_json(const std::vector<BatchRecord>& records) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& r : records) {
    if (r.tallies.size() == 1) {
      a.push_back(tally_row(r.tallies[0]));
      continue;
    }
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& t : r.tallies) rows.push_back(tally_row(t));
    if (r.cross.empty()) {
      a.push_back(rows);
      continue;
    }
    nlohmann::json cross = nlohmann::json::array();
    for (double c : r.cross) cross.push_back(double_bits(c));
    a.push_back({{"tallies", rows}, {"cross", cross}});
  }
  return a;
}

std::vector<BatchRecord> records_from_json(const nlohmann::json& j) {
  if (!j.is_array()) throw std::runtime_error("batch records must be an array");
  std::vector<BatchRecord> out;
  out.reserve(j.size());
  for (const auto& row : j) {
    BatchRecord r;
    if (row.is_object()) {
      if (!row.contains("tallies") || !row.contains("cross") || !row.at("cross").is_array())
        throw std::runtime_error("a batch record of components must be {tallies, cross}");
      for (const auto& t : row.at("tallies")) r.tallies.push_back(tally_from_row(t));
      for (const auto& c : row.at("cross")) r.cross.push_back(double_from_bits(c.get<std::string>()));
    } else if (!row.empty() && row.is_array() && row[0].is_array())
      for (const auto& t : row) r.tallies.push_back(tally_from_row(t));
    else
      r.tallies.push_back(tally_from_row(row));
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace strata
