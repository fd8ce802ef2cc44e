#pragma once
// A triangle mesh as read from an OBJ file: positions and triangles (the
// OBJ's polygons fanned into triangles), in the OBJ's object space.
#include <array>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "strata/render.hpp"

namespace strata {

struct Mesh {
  std::vector<std::array<float, 3>> positions;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

// A missing, unreadable or malformed OBJ: `line` is the OBJ's line at fault
// (0 when the problem is not on one line).
struct MeshError : std::runtime_error {
  MeshError(int line, const std::string& reason) : std::runtime_error(reason), line(line) {}
  int line;
};

// Throws MeshError.
Mesh read_obj(const std::filesystem::path& path);

}  // namespace strata
