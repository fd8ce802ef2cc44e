#pragma once
// A tessellated sphere for the tests that set a mesh beside the analytic
// sphere it approximates, and an OBJ writer for the tests that read one.
#include <cstddef>
#include <filesystem>

#include "scene/mesh.hpp"

namespace strata::test {

// A UV sphere about the origin: n rings of latitude from pole (0, 0, r) to
// pole (0, 0, -r) and 2n segments of longitude, the fewest rings that give
// at least min_triangles (4 n (n - 1) triangles; n >= 2). Every vertex lies
// on the sphere (to float rounding), so the mesh is inscribed: its faces lie
// inside by up to r (1 - cos(pi / 2n)) or so. Closed, with each triangle
// counter-clockwise seen from outside (normals point out).
Mesh uv_sphere(double radius, std::size_t min_triangles);

// `v x y z` lines (shortest text that reads back as the same float), then
// `f a b c` lines with 1-based indices. Throws std::runtime_error if the
// file cannot be written.
void write_obj(const Mesh& mesh, const std::filesystem::path& path);

}  // namespace strata::test
