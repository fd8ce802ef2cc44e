#pragma once
// What a render's image says of its own noise, as single numbers a sweep
// can follow against spp: the mean relative variance of its pixels'
// radiance, the plain mean of their variance, and, given a reference, the
// RMSE against it. The radiance of a pixel is the average of R, G and B,
// the fourth channel of its state (render/image_reduction.hpp), so its
// variance counts the channels' covariance.
#include <cstdint>
#include <vector>

#include "render/image_reduction.hpp"

namespace strata {

struct ImageFigures {
  // Mean over the pixels with at least 2 finite samples and a mean
  // radiance above 0 of var_of_mean / mean^2; falls as 1/spp.
  double rel_variance = 0;
  // Mean over the pixels with at least 2 finite samples of var_of_mean.
  double variance = 0;
  // sqrt of the mean over every pixel and channel of (mean - reference)^2;
  // NaN without a reference. Falls as spp^-1/2 until the reference's own
  // noise shows.
  double rmse = 0;
  std::uint64_t pixels = 0;  // in rel_variance
};

// NaN for a figure no pixel has (every variance needs 2 samples of a
// pixel). `reference`: RGB floats of the same image, row by row from the
// top left (3 per pixel), or nullptr.
ImageFigures image_figures(const ImageReduction& image, const std::vector<float>* reference);

}  // namespace strata
