#include "core/tallies.hpp"

#include <stdexcept>
#include <string>

#include "core/comoments.hpp"
#include "core/exact_json.hpp"

namespace strata {

Tallies Tallies::with_covariance(std::size_t n, bool samples) {
  Tallies t(n);
  t.covariance_ = true;
  t.samples_ = samples;
  t.batch_cross_.assign(component_pairs(n), 0.0);
  if (samples) t.sample_cross_.assign(component_pairs(n), 0.0);
  return t;
}

std::uint64_t Tallies::merged() const {
  return reducers_.empty() ? 0 : reducers_.front().state().count;
}

void Tallies::add(const BatchRecord& record) {
  if (record.tallies.size() != reducers_.size())
    throw std::runtime_error("a batch record of " + std::to_string(record.tallies.size()) +
                             " tallies for a job of " + std::to_string(reducers_.size()));
  const std::size_t k = reducers_.size();
  if (covariance_) {
    // Before the moments merge: the co-moments' update reads the means so far.
    if (samples_ && record.cross.size() != component_pairs(k))
      throw std::runtime_error("a batch record without the co-moments of its components");
    std::vector<double> ma(k), mb(k), sa(k);
    for (std::size_t i = 0; i < k; ++i) {
      ma[i] = reducers_[i].state().batches.mean;
      sa[i] = reducers_[i].state().samples.mean;
      mb[i] = record.tallies[i].moments.mean;
    }
    const double nb = record.tallies[0].moments.n;
    merge_comoments(batch_cross_, nullptr, k, ma.data(), reducers_[0].state().batches.n, mb.data(),
                    nb);
    if (samples_)
      merge_comoments(sample_cross_, record.cross.data(), k, sa.data(),
                      reducers_[0].state().samples.n, mb.data(), nb);
  }
  for (std::size_t i = 0; i < k; ++i) {
    const TallyRecord& t = record.tallies[i];
    reducers_[i].add_batch(t.moments, t.nonfinite, t.attempts);
  }
}

namespace {

nlohmann::json bits(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(double_bits(x));
  return a;
}

std::vector<double> from_bits(const nlohmann::json& a, std::size_t n) {
  if (!a.is_array() || a.size() != n)
    throw std::runtime_error("its reduction does not hold the co-moments of " +
                             std::to_string(n) + " pairs of components");
  std::vector<double> v;
  for (const auto& x : a) v.push_back(double_from_bits(x.get<std::string>()));
  return v;
}

}  // namespace

nlohmann::json Tallies::save() const {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& r : reducers_) a.push_back(to_json(r.state()));
  if (!covariance_) return a;
  nlohmann::json o = {{"tallies", a}, {"batch_comoments", bits(batch_cross_)}};
  if (samples_) o["sample_comoments"] = bits(sample_cross_);
  return o;
}

Tallies Tallies::restore(const nlohmann::json& saved, std::size_t n) {
  if (!saved.is_array() || saved.size() != n)
    throw std::runtime_error(n == 1 ? std::string("it does not hold the one tally of an integral")
                                    : "it does not hold " + std::to_string(n) + " tallies");
  Tallies t(0);
  for (const auto& s : saved) t.reducers_.emplace_back(reducer_state_from_json(s));
  return t;
}

Tallies Tallies::restore_with_covariance(const nlohmann::json& saved, std::size_t n,
                                         bool samples) {
  if (!saved.is_object() || !saved.contains("tallies") || !saved.contains("batch_comoments") ||
      saved.contains("sample_comoments") != samples)
    throw std::runtime_error("its reduction does not hold the covariance of " +
                             std::to_string(n) + " components");
  Tallies t = restore(saved.at("tallies"), n);
  t.covariance_ = true;
  t.samples_ = samples;
  t.batch_cross_ = from_bits(saved.at("batch_comoments"), component_pairs(n));
  if (samples) t.sample_cross_ = from_bits(saved.at("sample_comoments"), component_pairs(n));
  return t;
}

std::unique_ptr<Reduction> Tallies::clone() const { return std::make_unique<Tallies>(*this); }

}  // namespace strata
