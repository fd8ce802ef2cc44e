// The image module: OpenImageIO behind the table of image_abi.hpp. Built as
// its own shared object (CMakeLists.txt, target strata_image) and loaded by
// image_module.cpp on first use.
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include "run/image_abi.hpp"

namespace {

void set_why(char* why, size_t why_size, const std::string& text) {
  if (why_size > 0) std::snprintf(why, why_size, "%s", text.c_str());
}

// Runs f, turning anything it throws into a failure with its reason.
template <class F>
int guarded(char* why, size_t why_size, F&& f) {
  try {
    std::string failure;
    if (f(failure)) return 0;
    set_why(why, why_size, failure);
  } catch (const std::exception& e) {
    set_why(why, why_size, e.what());
  } catch (...) {
    set_why(why, why_size, "unknown error");
  }
  return 1;
}

int write_image(const char* path, int width, int height, int channels, int type,
                const void* pixels, char* why, size_t why_size) {
  return guarded(why, why_size, [&](std::string& failure) {
    const OIIO::TypeDesc t = type == STRATA_IMAGE_UINT8 ? OIIO::TypeDesc::UINT8
                                                        : OIIO::TypeDesc::FLOAT;
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
      failure = OIIO::geterror();
      return false;
    }
    OIIO::ImageSpec spec(width, height, channels, t);
    if (!out->open(path, spec) || !out->write_image(t, pixels) || !out->close()) {
      failure = out->geterror();
      return false;
    }
    return true;
  });
}

void* open_image(const char* path, int* width, int* height, int* channels, char* why,
                 size_t why_size) {
  std::unique_ptr<OIIO::ImageInput> in;
  guarded(why, why_size, [&](std::string& failure) {
    in = OIIO::ImageInput::open(path);
    if (!in) {
      failure = OIIO::geterror();
      return false;
    }
    const OIIO::ImageSpec& spec = in->spec();
    *width = spec.width;
    *height = spec.height;
    *channels = spec.nchannels;
    return true;
  });
  return in.release();
}

int read_rgb(void* image, float* rgb, char* why, size_t why_size) {
  auto* in = static_cast<OIIO::ImageInput*>(image);
  return guarded(why, why_size, [&](std::string& failure) {
    if (in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, rgb)) return true;
    failure = in->geterror();
    return false;
  });
}

void close_image(void* image) { delete static_cast<OIIO::ImageInput*>(image); }

const strata_image_api kApi = {STRATA_IMAGE_ABI, write_image, open_image, read_rgb, close_image};

}  // namespace

extern "C" __attribute__((visibility("default"))) const strata_image_api* strata_image_module() {
  return &kApi;
}
