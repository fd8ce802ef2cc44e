#include "core/tallies.hpp"

#include <stdexcept>
#include <string>

#include "core/exact_json.hpp"

namespace strata {

std::uint64_t Tallies::merged() const {
  return reducers_.empty() ? 0 : reducers_.front().state().count;
}

void Tallies::add(const BatchRecord& record) {
  if (record.tallies.size() != reducers_.size())
    throw std::runtime_error("a batch record of " + std::to_string(record.tallies.size()) +
                             " tallies for a job of " + std::to_string(reducers_.size()));
  for (std::size_t i = 0; i < reducers_.size(); ++i) {
    const TallyRecord& t = record.tallies[i];
    reducers_[i].add_batch(t.moments, t.nonfinite, t.attempts);
  }
}

nlohmann::json Tallies::save() const {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& r : reducers_) a.push_back(to_json(r.state()));
  return a;
}

Tallies Tallies::restore(const nlohmann::json& saved, std::size_t n) {
  if (!saved.is_array() || saved.size() != n)
    throw std::runtime_error("its reduction does not hold " + std::to_string(n) + " tallies");
  Tallies t(0);
  for (const auto& s : saved) t.reducers_.emplace_back(reducer_state_from_json(s));
  return t;
}

std::unique_ptr<Reduction> Tallies::clone() const { return std::make_unique<Tallies>(*this); }

}  // namespace strata
