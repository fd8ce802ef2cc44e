#include "render/image_reduction.hpp"

#include <stdexcept>

#include "core/exact_json.hpp"

namespace strata {

namespace {

// Doubles as the hex digits of their bits (core/exact_json's), one after
// another, so that a checkpoint reads back to the same bits.
std::string to_hex(const std::vector<double>& v) {
  std::string out;
  out.reserve(v.size() * 16);
  for (double d : v) out += double_bits(d);
  return out;
}

std::vector<double> from_hex(const std::string& s) {
  if (s.size() % 16) throw std::runtime_error("pixel state is not whole doubles");
  std::vector<double> v(s.size() / 16);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = double_from_bits(s.substr(16 * i, 16));
  return v;
}

}  // namespace

void ImageReduction::add(const BatchRecord&) {
  throw std::logic_error("a render's passes are not replayed from records");
}

nlohmann::json ImageReduction::save() const {
  return {{"first_pixel", first_},
          {"pixels", pixels()},
          {"passes", passes_},
          {"state", to_hex(state_)}};
}

ImageReduction ImageReduction::join(const std::vector<nlohmann::json>& saved,
                                    std::uint64_t pixels, std::uint64_t passes) {
  ImageReduction out(0, 0);
  for (const auto& s : saved) {
    const std::uint64_t first = s.value("first_pixel", std::uint64_t{0});
    if (first != out.pixels())
      throw std::runtime_error("a shard's pixels start at " + std::to_string(first) +
                               " but the shards before it end at " +
                               std::to_string(out.pixels()));
    // Each shard ran all of its passes (a partial result is written only
    // then), and their size does not change a pixel's bits.
    const ImageReduction part = restore(s, s.value("pixels", std::uint64_t{0}), first);
    out.state_.insert(out.state_.end(), part.state_.begin(), part.state_.end());
  }
  if (out.pixels() != pixels)
    throw std::runtime_error("the shards hold " + std::to_string(out.pixels()) + " of " +
                             std::to_string(pixels) + " pixels");
  out.passes_ = passes;
  return out;
}

ImageReduction ImageReduction::restore(const nlohmann::json& saved, std::uint64_t pixels,
                                       std::uint64_t first) {
  if (!saved.is_object() || !saved.contains("state") || !saved.contains("passes"))
    throw std::runtime_error("not the saved state of a render");
  if (saved.value("pixels", std::uint64_t{0}) != pixels)
    throw std::runtime_error("the saved render has " +
                             std::to_string(saved.value("pixels", std::uint64_t{0})) +
                             " pixels, this job " + std::to_string(pixels));
  if (saved.value("first_pixel", std::uint64_t{0}) != first)
    throw std::runtime_error("the saved render starts at another pixel");
  ImageReduction r(0, first);
  r.state_ = from_hex(saved.at("state").get<std::string>());
  if (r.state_.size() != pixels * kWords)
    throw std::runtime_error("the saved render's pixel state is cut short");
  r.passes_ = saved.at("passes").get<std::uint64_t>();
  return r;
}

}  // namespace strata
