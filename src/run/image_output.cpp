#include "run/image_output.hpp"

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace strata {

namespace fs = std::filesystem;

namespace {

// OpenImageIO picks the format by the extension, so the temporary keeps it.
void write_atomic(const fs::path& path, int width, int height, int channels, OIIO::TypeDesc type,
                  const void* pixels) {
  fs::create_directories(path.parent_path().empty() ? fs::path(".") : path.parent_path());
  const fs::path tmp = path.parent_path() / ("." + path.stem().string() + ".tmp" +
                                             std::to_string(::getpid()) + path.extension().string());
  auto out = OIIO::ImageOutput::create(tmp.string());
  if (!out) throw std::runtime_error("cannot write " + path.string() + ": " + OIIO::geterror());
  OIIO::ImageSpec spec(width, height, channels, type);
  if (!out->open(tmp.string(), spec) || !out->write_image(type, pixels) || !out->close()) {
    const std::string why = out->geterror();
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
  write_atomic(out_dir / (job.name + ".exr"), w, h, 3, OIIO::TypeDesc::FLOAT, img.mean.data());
  write_atomic(out_dir / (job.name + ".variance.exr"), w, h, 3, OIIO::TypeDesc::FLOAT,
               img.variance.data());
  const float scale = static_cast<float>(std::exp2(job.render().exposure.value_or(0.0)));
  std::vector<unsigned char> png(img.mean.size());
  for (std::size_t i = 0; i < png.size(); ++i) png[i] = srgb8(img.mean[i] * scale);
  write_atomic(out_dir / (job.name + ".png"), w, h, 3, OIIO::TypeDesc::UINT8, png.data());
  if (job.target_rel) {
    std::vector<float> spp(img.spp.begin(), img.spp.end());
    write_atomic(out_dir / (job.name + ".spp.exr"), w, h, 1, OIIO::TypeDesc::FLOAT, spp.data());
  }
}

RgbImage read_rgb_image(const fs::path& path) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) throw std::runtime_error("cannot read " + path.string() + ": " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels < 3)
    throw std::runtime_error(path.string() + " has " + std::to_string(spec.nchannels) +
                             " channels; an RGB image is needed");
  RgbImage img;
  img.width = spec.width;
  img.height = spec.height;
  img.rgb.resize(static_cast<std::size_t>(spec.width) * spec.height * 3);
  if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, img.rgb.data()))
    throw std::runtime_error("cannot read " + path.string() + ": " + in->geterror());
  return img;
}

}  // namespace strata
