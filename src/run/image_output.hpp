#pragma once
// A render's image files, through OpenImageIO in the image module
// (image_module.hpp, loaded on first use), each written atomically (a
// temporary beside it, then a rename): <name>.exr (mean radiance, float
// RGB), <name>.variance.exr (the variance of each pixel's mean, RGB),
// <name>.png (an sRGB preview, scaled by 2^exposure) and, for adaptive
// renders, <name>.spp.exr (the samples each pixel took).
#include <filesystem>
#include <string>
#include <vector>

#include "strata/result.hpp"

namespace strata {

// The files' names, by what they hold: "image", "variance", "preview", "spp".
std::vector<std::pair<std::string, std::string>> image_output_names(const Job& job);

// Writes them into out_dir; throws std::runtime_error naming the file that
// could not be written.
void write_image_outputs(const std::filesystem::path& out_dir, const Job& job, const Image& image);

// Reads an RGB float image (a reference EXR); throws std::runtime_error.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<float> rgb;
};
RgbImage read_rgb_image(const std::filesystem::path& path);

// An 8-bit sRGB value of linear radiance v.
unsigned char srgb8(float v);

}  // namespace strata
