#include "run/image_module.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <stdexcept>
#include <system_error>

// Set by CMakeLists.txt: the module's file name and the directory the build
// puts it in.
#ifndef STRATA_IMAGE_MODULE_FILE
#define STRATA_IMAGE_MODULE_FILE "libstrata_image.so"
#endif

namespace strata {

namespace fs = std::filesystem;

std::vector<fs::path> image_module_paths() {
  if (const char* p = std::getenv("STRATA_IMAGE_MODULE"); p && *p) return {fs::path(p)};
  std::vector<fs::path> paths;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) paths.push_back(exe.parent_path() / STRATA_IMAGE_MODULE_FILE);
#ifdef STRATA_IMAGE_MODULE_DIR
  const fs::path built = fs::path(STRATA_IMAGE_MODULE_DIR) / STRATA_IMAGE_MODULE_FILE;
  if (paths.empty() || paths.front() != built) paths.push_back(built);
#endif
  return paths;
}

ImageModule load_image_module() {
  ImageModule m;
  std::string tried;
  for (const fs::path& path : image_module_paths()) {
    std::string why;
    if (void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL)) {
      const auto entry =
          reinterpret_cast<strata_image_entry>(::dlsym(handle, STRATA_IMAGE_ENTRY));
      const strata_image_api* api = entry ? entry() : nullptr;
      if (api && api->abi == STRATA_IMAGE_ABI) {
        m.api = api;
        return m;
      }
      why = api ? "built for another version of strata (image ABI " + std::to_string(api->abi) +
                      ", this strata's is " + std::to_string(STRATA_IMAGE_ABI) + ")"
                : std::string("no ") + STRATA_IMAGE_ENTRY + " in it";
      ::dlclose(handle);
    } else {
      const char* e = ::dlerror();
      why = e ? e : "dlopen failed";
    }
    // dlerror's text mostly starts with the path already.
    if (why.rfind(path.string() + ": ", 0) != 0) why = path.string() + ": " + why;
    tried += "\n  " + why;
  }
  m.error =
      "cannot load the image module (" STRATA_IMAGE_MODULE_FILE
      "), which reads and writes image files; tried:" +
      tried +
      "\nrebuild the strata_image target (cmake --build BUILD --target strata_image), or set "
      "STRATA_IMAGE_MODULE to the path of " STRATA_IMAGE_MODULE_FILE;
  return m;
}

const strata_image_api& image_module() {
  static const ImageModule loaded = load_image_module();
  if (!loaded.api) throw std::runtime_error(loaded.error);
  return *loaded.api;
}

}  // namespace strata
