#include "render/image_figures.hpp"

#include <cmath>
#include <stdexcept>

namespace strata {

ImageFigures image_figures(const ImageReduction& img, const std::vector<float>* reference) {
  const std::uint64_t P = img.pixels();
  if (reference && reference->size() != P * 3)
    throw std::logic_error("the reference has another size than the image");
  double rel = 0, var = 0, sq = 0;
  std::uint64_t with_var = 0, with_rel = 0;
  for (std::uint64_t i = 0; i < P; ++i) {
    const double* s = img.pixel(i);
    const double n = s[STRATA_PIXEL_N];
    if (n > 1) {
      // As render_result has it: the variance of the mean of n samples.
      const double v = s[STRATA_PIXEL_M2 + 3] / ((n - 1) * n);
      const double mean = s[STRATA_PIXEL_MEAN + 3];
      var += v;
      ++with_var;
      if (mean > 0) {
        rel += v / (mean * mean);
        ++with_rel;
      }
    }
    if (reference)
      for (int c = 0; c < 3; ++c) {
        const double d = s[STRATA_PIXEL_MEAN + c] - static_cast<double>((*reference)[3 * i + c]);
        sq += d * d;
      }
  }
  ImageFigures f;
  f.pixels = with_rel;
  f.rel_variance = with_rel ? rel / static_cast<double>(with_rel) : NAN;
  f.variance = with_var ? var / static_cast<double>(with_var) : NAN;
  f.rmse = reference && P ? std::sqrt(sq / static_cast<double>(3 * P)) : NAN;
  return f;
}

}  // namespace strata
