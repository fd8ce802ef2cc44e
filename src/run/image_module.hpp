#pragma once
// The image module (image_abi.hpp), loaded with dlopen on first use so that
// only a process that writes or reads an image loads OpenImageIO. It is
// looked for at $STRATA_IMAGE_MODULE when that is set (and only there);
// otherwise beside the running executable, then in the build directory it
// was built into.
#include <filesystem>
#include <string>
#include <vector>

#include "run/image_abi.hpp"

namespace strata {

// One attempt to load the module: its table, or null and why not (the paths
// tried, dlerror's text and the fix).
struct ImageModule {
  const strata_image_api* api = nullptr;
  std::string error;
};

// The places looked in, in order.
std::vector<std::filesystem::path> image_module_paths();

// Loads it afresh from image_module_paths() (dlopen counts its references,
// so a module already loaded is the same one).
ImageModule load_image_module();

// The process's module, loaded once (thread-safe); throws std::runtime_error
// with load_image_module's error when it cannot be loaded.
const strata_image_api& image_module();

}  // namespace strata
