#pragma once
// A mesh's BVH and its triangles as kernels/render/bvh.cl reads them: the
// node buffer is Bvh::nodes as it lies in memory, and the triangle buffer
// holds the triangles in the BVH's leaf order, three float4 each.
#include <cstdint>
#include <vector>

#include "scene/bvh.hpp"
#include "scene/mesh.hpp"

namespace strata {

struct TriangleBvh {
  Bvh bvh;  // bvh.order[i]: the mesh's index of leaf-order triangle i
  // Triangle i at [12 i, 12 i + 12): (v0, 0), (e1 = v1 - v0, 0),
  // (e2 = v2 - v0, 0), the edges Möller-Trumbore's test takes.
  std::vector<float> triangles;
};

// Each triangle's box.
std::vector<Bounds> triangle_bounds(const Mesh& mesh);

// The mesh's triangle indices must name its positions.
TriangleBvh build_triangle_bvh(const Mesh& mesh, int max_leaf = 4);

}  // namespace strata
