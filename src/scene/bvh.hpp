#pragma once
// A bounding volume hierarchy over primitives' boxes, built on the host by
// the surface area heuristic over binned centroids, flattened depth first
// for the render kernel's traversal (kernels/render/bvh.cl).
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

namespace strata {

// An axis-aligned box. The default is the empty box (lo = +inf, hi = -inf),
// the identity of a union, which no ray enters.
struct Bounds {
  static constexpr float kInf = std::numeric_limits<float>::infinity();
  std::array<float, 3> lo{kInf, kInf, kInf};
  std::array<float, 3> hi{-kInf, -kInf, -kInf};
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

// The deepest leaf a build makes (the root at depth 0), whatever the
// primitives: kernels/render/bvh.cl's traversal stack (STRATA_BVH_STACK)
// holds one entry per level, so it must hold this many.
inline constexpr int kBvhMaxDepth = 64;

struct Bvh {
  std::vector<BvhNode> nodes;        // nodes[0] is the root
  std::vector<std::uint32_t> order;  // primitives in leaf order
};

// Leaves hold 1 .. max_leaf primitives (max_leaf >= 1, else
// std::invalid_argument). No primitives give a root alone, with the empty
// box and count 0: every ray misses it, so a traversal never reads its
// children. Primitive boxes must be finite and not empty. The tree depends
// only on the input (one thread, ties broken by input order).
Bvh build_bvh(const std::vector<Bounds>& primitives, int max_leaf = 4);

}  // namespace strata
