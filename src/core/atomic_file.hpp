#pragma once
// Writes a file so that readers see either the old content or the new, never
// a half-written file: write a temporary beside it, flush, then rename over.
#include <filesystem>
#include <string_view>

namespace strata {

void write_file_atomic(const std::filesystem::path& path, std::string_view content);

}  // namespace strata
