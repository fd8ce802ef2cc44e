#include "core/files.hpp"

#include <algorithm>
#include <filesystem>

namespace strata {

std::vector<std::string> files_in(const std::string& dir, const std::string& extension) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec))
    if (e.path().extension() == extension) found.push_back(e.path().string());
  std::sort(found.begin(), found.end());
  return found;
}

}  // namespace strata
