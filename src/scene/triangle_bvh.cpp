#include "scene/triangle_bvh.hpp"

#include <algorithm>

namespace strata {

std::vector<Bounds> triangle_bounds(const Mesh& mesh) {
  std::vector<Bounds> boxes(mesh.triangles.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    for (std::uint32_t v : mesh.triangles[i]) {
      const auto& p = mesh.positions[v];
      for (int a = 0; a < 3; ++a) {
        boxes[i].lo[a] = std::min(boxes[i].lo[a], p[a]);
        boxes[i].hi[a] = std::max(boxes[i].hi[a], p[a]);
      }
    }
  }
  return boxes;
}

TriangleBvh build_triangle_bvh(const Mesh& mesh, int max_leaf) {
  TriangleBvh t{build_bvh(triangle_bounds(mesh), max_leaf), {}};
  t.triangles.resize(12 * t.bvh.order.size());
  float* out = t.triangles.data();
  for (std::uint32_t i : t.bvh.order) {
    const auto& tri = mesh.triangles[i];
    const auto& v0 = mesh.positions[tri[0]];
    const auto& v1 = mesh.positions[tri[1]];
    const auto& v2 = mesh.positions[tri[2]];
    for (int a = 0; a < 3; ++a) {
      out[a] = v0[a];
      out[4 + a] = v1[a] - v0[a];
      out[8 + a] = v2[a] - v0[a];
    }
    out[3] = out[7] = out[11] = 0;
    out += 12;
  }
  return t;
}

}  // namespace strata
