#pragma once
// The files a command line names: each path as given, a directory standing
// for its files with one extension, in name order.
#include <string>
#include <vector>

namespace strata {

// The files with `extension` (".toml") directly in `dir`, sorted by name.
std::vector<std::string> files_in(const std::string& dir, const std::string& extension);

}  // namespace strata
