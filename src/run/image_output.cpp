#include "run/image_output.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "run/image_module.hpp"

namespace strata {

namespace fs = std::filesystem;

namespace {

// The reasons the module gives fit here.
constexpr std::size_t kWhySize = 4096;

// The image module, or a std::runtime_error saying that `what` (the file
// named) cannot be done without it.
const strata_image_api& module_for(const std::string& what) {
  try {
    return image_module();
  } catch (const std::exception& e) {
    throw std::runtime_error(what + ": " + e.what());
  }
}

// OpenImageIO picks the format by the extension, so the temporary keeps it.
void write_atomic(const fs::path& path, int width, int height, int channels, strata_image_type type,
                  const void* pixels) {
  const strata_image_api& api = module_for("cannot write " + path.string());
  fs::create_directories(path.parent_path().empty() ? fs::path(".") : path.parent_path());
  const fs::path tmp = path.parent_path() / ("." + path.stem().string() + ".tmp" +
                                             std::to_string(::getpid()) + path.extension().string());
  char why[kWhySize] = "";
  if (api.write(tmp.c_str(), width, height, channels, type, pixels, why, sizeof why) != 0) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path.string() + ": " + why);
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot rename the temporary of " + path.string() + ": " +
                             ec.message());
  }
}

}  // namespace

unsigned char srgb8(float v) {
  if (!(v > 0)) return 0;
  const float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
  return static_cast<unsigned char>(std::lround(std::clamp(s, 0.0f, 1.0f) * 255));
}

std::vector<std::pair<std::string, std::string>> image_output_names(const Job& job) {
  std::vector<std::pair<std::string, std::string>> out = {{"image", job.name + ".exr"},
                                                          {"variance", job.name + ".variance.exr"},
                                                          {"preview", job.name + ".png"}};
  if (job.target_rel) out.push_back({"spp", job.name + ".spp.exr"});
  return out;
}

void write_image_outputs(const fs::path& out_dir, const Job& job, const Image& img) {
  const int w = img.width, h = img.height;
  write_atomic(out_dir / (job.name + ".exr"), w, h, 3, STRATA_IMAGE_FLOAT, img.mean.data());
  write_atomic(out_dir / (job.name + ".variance.exr"), w, h, 3, STRATA_IMAGE_FLOAT,
               img.variance.data());
  const float scale = static_cast<float>(std::exp2(job.render().exposure.value_or(0.0)));
  std::vector<unsigned char> png(img.mean.size());
  for (std::size_t i = 0; i < png.size(); ++i) png[i] = srgb8(img.mean[i] * scale);
  write_atomic(out_dir / (job.name + ".png"), w, h, 3, STRATA_IMAGE_UINT8, png.data());
  if (job.target_rel) {
    std::vector<float> spp(img.spp.begin(), img.spp.end());
    write_atomic(out_dir / (job.name + ".spp.exr"), w, h, 1, STRATA_IMAGE_FLOAT, spp.data());
  }
}

RgbImage read_rgb_image(const fs::path& path) {
  const strata_image_api& api = module_for("cannot read " + path.string());
  char why[kWhySize] = "";
  RgbImage img;
  int channels = 0;
  const std::unique_ptr<void, void (*)(void*)> in(
      api.open(path.c_str(), &img.width, &img.height, &channels, why, sizeof why), api.close);
  if (!in) throw std::runtime_error("cannot read " + path.string() + ": " + why);
  if (channels < 3)
    throw std::runtime_error(path.string() + " has " + std::to_string(channels) +
                             " channels; an RGB image is needed");
  img.rgb.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  if (api.read_rgb(in.get(), img.rgb.data(), why, sizeof why) != 0)
    throw std::runtime_error("cannot read " + path.string() + ": " + why);
  return img;
}

}  // namespace strata
