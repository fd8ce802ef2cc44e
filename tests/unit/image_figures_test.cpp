// What a render sweep follows of an image: its mean relative variance, its
// mean variance and its RMSE against a reference, from the pixels' state.
#include "render/image_figures.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

namespace strata {
namespace {

// A pixel of n finite samples whose channels have these means and M2s (the
// radiance, channel 3, their average).
void set_pixel(ImageReduction& img, std::uint64_t i, double n, std::array<double, 4> mean,
               std::array<double, 4> m2) {
  double* s = &img.state()[i * ImageReduction::kWords];
  s[STRATA_PIXEL_N] = n;
  for (int c = 0; c < 4; ++c) {
    s[STRATA_PIXEL_MEAN + c] = mean[c];
    s[STRATA_PIXEL_M2 + c] = m2[c];
  }
}

TEST(ImageFigures, CountOnlyThePixelsThatHaveThem) {
  ImageReduction img(3);
  set_pixel(img, 0, 4, {1, 2, 3, 2}, {0, 0, 0, 12});  // var of mean 12 / (3 * 4) = 1
  set_pixel(img, 1, 1, {5, 5, 5, 5}, {0, 0, 0, 0});   // one sample: no variance
  set_pixel(img, 2, 3, {0, 0, 0, 0}, {0, 0, 0, 18});  // 18 / (2 * 3) = 3, mean 0
  const ImageFigures f = image_figures(img, nullptr);
  EXPECT_DOUBLE_EQ(f.rel_variance, 1.0 / 4);  // pixel 0 alone: 1 / 2^2
  EXPECT_DOUBLE_EQ(f.variance, (1.0 + 3.0) / 2);
  EXPECT_EQ(f.pixels, 1u);
  EXPECT_TRUE(std::isnan(f.rmse));

  const std::vector<float> ref = {1, 2, 4, 5, 5, 5, 0, 0, 3};
  EXPECT_DOUBLE_EQ(image_figures(img, &ref).rmse, std::sqrt((1.0 + 9.0) / 9));
}

TEST(ImageFigures, OneSamplePerPixelHasNoVariance) {
  ImageReduction img(2);
  set_pixel(img, 0, 1, {1, 1, 1, 1}, {0, 0, 0, 0});
  set_pixel(img, 1, 1, {2, 2, 2, 2}, {0, 0, 0, 0});
  const ImageFigures f = image_figures(img, nullptr);
  EXPECT_TRUE(std::isnan(f.rel_variance));
  EXPECT_TRUE(std::isnan(f.variance));
  EXPECT_EQ(f.pixels, 0u);
}

}  // namespace
}  // namespace strata
