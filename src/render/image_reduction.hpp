#pragma once
// What a render's passes merge into: every pixel's state (finite samples,
// mean and M2 of R, G, B and their average, NaN/Inf samples), in the
// layout of the kernel's (kernels/common/shared.h, STRATA_PIXEL_*).
#include <cstdint>
#include <vector>

#include "core/kind.hpp"
#include "kernels/common/shared.h"

namespace strata {

class ImageReduction : public Reduction {
 public:
  static constexpr int kWords = STRATA_PIXEL_WORDS;
  // The pixels [first, first + pixels) of an image: all of them, or a
  // shard's rows.
  explicit ImageReduction(std::uint64_t pixels = 0, std::uint64_t first = 0)
      : state_(pixels * kWords, 0.0), first_(first) {}
  // Throws std::runtime_error on a saved state of another shape.
  static ImageReduction restore(const nlohmann::json& saved, std::uint64_t pixels,
                                std::uint64_t first);
  // The image whose shards' saved states these are, in order, as merged
  // `passes`; throws std::runtime_error unless they tile [0, pixels).
  static ImageReduction join(const std::vector<nlohmann::json>& saved, std::uint64_t pixels,
                             std::uint64_t passes);

  std::uint64_t merged() const override { return passes_; }
  void add(const BatchRecord&) override;  // renders carry no batch records
  nlohmann::json save() const override;
  std::unique_ptr<Reduction> clone() const override {
    return std::make_unique<ImageReduction>(*this);
  }

  std::uint64_t pixels() const { return state_.size() / kWords; }
  std::uint64_t first_pixel() const { return first_; }
  const double* pixel(std::uint64_t i) const { return &state_[i * kWords]; }
  std::vector<double>& state() { return state_; }
  const std::vector<double>& state() const { return state_; }
  void set_merged(std::uint64_t passes) { passes_ = passes; }

 private:
  std::vector<double> state_;
  std::uint64_t first_ = 0;
  std::uint64_t passes_ = 0;
};

}  // namespace strata
