#pragma once
// The reduction of kinds whose batches add moments to tallies (an
// integral's one): one Reducer per tally, each merging the batches' records
// in batch order. (A render merges each pixel's samples one by one on the
// device instead: render/image_reduction.hpp.)
#include <vector>

#include "core/kind.hpp"
#include "core/reducer.hpp"

namespace strata {

class Tallies : public Reduction {
 public:
  explicit Tallies(std::size_t n = 1) : reducers_(n) {}
  // Throws std::runtime_error on a saved state of another shape.
  static Tallies restore(const nlohmann::json& saved, std::size_t n);

  std::uint64_t merged() const override;
  void add(const BatchRecord& record) override;
  nlohmann::json save() const override;
  std::unique_ptr<Reduction> clone() const override;

  Reducer& operator[](std::size_t i) { return reducers_[i]; }
  const Reducer& operator[](std::size_t i) const { return reducers_[i]; }
  std::size_t size() const { return reducers_.size(); }

 private:
  std::vector<Reducer> reducers_;
};

}  // namespace strata
