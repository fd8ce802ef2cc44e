#pragma once
// A bounding volume hierarchy over primitives' boxes, built on the host by
// the surface area heuristic over binned centroids, flattened depth first
// for the render kernel's traversal (kernels/render/bvh.cl).
#include <array>
#include <cstdint>
#include <vector>

namespace strata {

struct Bounds {
  std::array<float, 3> lo{}, hi{};
};

// 32 bytes, the kernel's two float4 per node. An interior node (count 0)
// has its first child at the next index and its second at `offset`; a leaf
// holds primitives order[offset .. offset + count).
struct BvhNode {
  float lo[3];
  std::uint32_t offset;
  float hi[3];
  std::uint32_t count;
};
static_assert(sizeof(BvhNode) == 32);

struct Bvh {
  std::vector<BvhNode> nodes;      // nodes[0] is the root
  std::vector<std::uint32_t> order;  // primitives in leaf order
};

Bvh build_bvh(const std::vector<Bounds>& primitives, int max_leaf = 4);

}  // namespace strata
