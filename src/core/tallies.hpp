#pragma once
// The reduction of kinds whose batches add moments to tallies (an
// integral's one, a vector-valued integral's one per component): one
// Reducer per tally, each merging the batches' records in batch order. (A
// render merges each pixel's samples one by one on the device instead:
// render/image_reduction.hpp.)
#include <vector>

#include "core/kind.hpp"
#include "core/reducer.hpp"

namespace strata {

class Tallies : public Reduction {
 public:
  explicit Tallies(std::size_t n = 1) : reducers_(n) {}
  // n tallies of one vector-valued integral, whose components share their
  // samples, that also keeps the co-moments (core/comoments.hpp) of every
  // pair: of the batch means, each weighted by its samples as the Reducer's
  // `batches` are, and with `samples` of the samples themselves, which then
  // come in each record's `cross`.
  static Tallies with_covariance(std::size_t n, bool samples);
  // Throws std::runtime_error on a saved state of another shape.
  static Tallies restore(const nlohmann::json& saved, std::size_t n);
  static Tallies restore_with_covariance(const nlohmann::json& saved, std::size_t n, bool samples);

  std::uint64_t merged() const override;
  void add(const BatchRecord& record) override;
  nlohmann::json save() const override;
  std::unique_ptr<Reduction> clone() const override;

  Reducer& operator[](std::size_t i) { return reducers_[i]; }
  const Reducer& operator[](std::size_t i) const { return reducers_[i]; }
  std::size_t size() const { return reducers_.size(); }
  // The pairs' co-moments of batch means and of samples (empty without).
  const std::vector<double>& batch_comoments() const { return batch_cross_; }
  const std::vector<double>& sample_comoments() const { return sample_cross_; }

 private:
  std::vector<Reducer> reducers_;
  bool covariance_ = false, samples_ = false;
  std::vector<double> batch_cross_, sample_cross_;
};

}  // namespace strata
