// The host BVH build (src/scene/bvh.cpp) by its invariants: every primitive
// in exactly one leaf, each node's box the union of what it holds, leaves of
// 1 .. max_leaf primitives, no leaf deeper than kBvhMaxDepth, the same tree
// for the same input; degenerate inputs; and the leaf-order triangle buffer
// (src/scene/triangle_bvh.cpp).
#include "scene/bvh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "cl/kernel_source.hpp"
#include "scene/triangle_bvh.hpp"
#include "sphere_mesh.hpp"

namespace strata {
namespace {

struct TreeStats {
  int max_depth = 0;
  std::size_t leaves = 0;
};

bool same_box(const BvhNode& n, const Bounds& b) {
  for (int a = 0; a < 3; ++a)
    if (n.lo[a] != b.lo[a] || n.hi[a] != b.hi[a]) return false;
  return true;
}

void grow(Bounds& b, const float* lo, const float* hi) {
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = std::min(b.lo[a], lo[a]);
    b.hi[a] = std::max(b.hi[a], hi[a]);
  }
}

// Walks the tree from the root, checking every invariant on the way.
TreeStats check_tree(const Bvh& bvh, const std::vector<Bounds>& prims, int max_leaf) {
  TreeStats stats;
  EXPECT_EQ(bvh.order.size(), prims.size());
  std::vector<int> seen_node(bvh.nodes.size(), 0), seen_slot(prims.size(), 0),
      seen_prim(prims.size(), 0);
  struct Visit {
    std::uint32_t node;
    int depth;
  };
  std::vector<Visit> pending{{0, 0}};
  while (!pending.empty()) {
    const Visit v = pending.back();
    pending.pop_back();
    if (v.node >= bvh.nodes.size()) {
      ADD_FAILURE() << "node index " << v.node << " past the end";
      continue;
    }
    const BvhNode& n = bvh.nodes[v.node];
    ++seen_node[v.node];
    stats.max_depth = std::max(stats.max_depth, v.depth);
    Bounds u;
    if (n.count == 0) {
      const std::uint32_t c0 = v.node + 1, c1 = n.offset;
      EXPECT_GT(c1, c0) << "node " << v.node;
      if (c0 >= bvh.nodes.size() || c1 >= bvh.nodes.size()) {
        ADD_FAILURE() << "node " << v.node << "'s children past the end";
        continue;
      }
      grow(u, bvh.nodes[c0].lo, bvh.nodes[c0].hi);
      grow(u, bvh.nodes[c1].lo, bvh.nodes[c1].hi);
      pending.push_back({c0, v.depth + 1});
      pending.push_back({c1, v.depth + 1});
    } else {
      ++stats.leaves;
      EXPECT_LE(n.count, static_cast<std::uint32_t>(max_leaf)) << "leaf " << v.node;
      if (std::size_t(n.offset) + n.count > prims.size()) {
        ADD_FAILURE() << "leaf " << v.node << " past the primitives";
        continue;
      }
      for (std::uint32_t i = n.offset; i < n.offset + n.count; ++i) {
        ++seen_slot[i];
        const std::uint32_t p = bvh.order[i];
        if (p >= prims.size()) {
          ADD_FAILURE() << "primitive index " << p << " past the end";
          continue;
        }
        ++seen_prim[p];
        grow(u, prims[p].lo.data(), prims[p].hi.data());
      }
    }
    // The union of what the node holds: containment, and no slack.
    EXPECT_TRUE(same_box(n, u)) << "node " << v.node << "'s box is not its contents' union";
  }
  for (std::size_t k = 0; k < seen_node.size(); ++k)
    EXPECT_EQ(seen_node[k], 1) << "node " << k << " reached " << seen_node[k] << " times";
  for (std::size_t i = 0; i < prims.size(); ++i) {
    EXPECT_EQ(seen_slot[i], 1) << "leaf slot " << i;
    EXPECT_EQ(seen_prim[i], 1) << "primitive " << i << " in " << seen_prim[i] << " leaves";
  }
  EXPECT_LE(stats.max_depth, kBvhMaxDepth);
  return stats;
}

std::vector<Bounds> random_boxes(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto u = [&] { return static_cast<float>((rng() >> 11) * 0x1p-53); };
  std::vector<Bounds> boxes(n);
  for (auto& b : boxes) {
    const float size = 0.001f + 0.05f * u();
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = u() * 10 - 5;
      b.hi[a] = b.lo[a] + size * u();
    }
  }
  return boxes;
}

Bounds point_box(float x, float y, float z) {
  Bounds b;
  b.lo = b.hi = {x, y, z};
  return b;
}

class BvhLeafSize : public ::testing::TestWithParam<int> {};

TEST_P(BvhLeafSize, SphereMeshKeepsTheInvariants) {
  const auto prims = triangle_bounds(test::uv_sphere(1.0, 20000));
  const Bvh bvh = build_bvh(prims, GetParam());
  const TreeStats s = check_tree(bvh, prims, GetParam());
  // A balanced tree of such leaves is about log2(n / max_leaf) deep; SAH
  // on a sphere stays within a few levels of that.
  EXPECT_LE(s.max_depth, 30);
}

TEST_P(BvhLeafSize, RandomBoxesKeepTheInvariants) {
  const auto prims = random_boxes(10000, 7);
  check_tree(build_bvh(prims, GetParam()), prims, GetParam());
}

INSTANTIATE_TEST_SUITE_P(MaxLeaf, BvhLeafSize, ::testing::Values(1, 2, 4, 8));

TEST(Bvh, SameInputSameTree) {
  const auto prims = random_boxes(5000, 11);
  const Bvh a = build_bvh(prims), b = build_bvh(prims);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  EXPECT_EQ(std::memcmp(a.nodes.data(), b.nodes.data(), a.nodes.size() * sizeof(BvhNode)), 0);
  EXPECT_EQ(a.order, b.order);
}

TEST(Bvh, EmptyIsARootThatNoRayEnters) {
  const Bvh bvh = build_bvh({});
  ASSERT_EQ(bvh.nodes.size(), 1u);
  EXPECT_TRUE(bvh.order.empty());
  EXPECT_EQ(bvh.nodes[0].count, 0u);
  for (int a = 0; a < 3; ++a) EXPECT_GT(bvh.nodes[0].lo[a], bvh.nodes[0].hi[a]);
}

TEST(Bvh, OnePrimitiveIsOneLeaf) {
  const std::vector<Bounds> prims{random_boxes(1, 3)};
  const Bvh bvh = build_bvh(prims);
  ASSERT_EQ(bvh.nodes.size(), 1u);
  EXPECT_EQ(bvh.nodes[0].count, 1u);
  EXPECT_EQ(bvh.nodes[0].offset, 0u);
  check_tree(bvh, prims, 4);
}

TEST(Bvh, CoincidentCentroidsAreHalved) {
  // No plane separates the centroids: the build halves the range.
  const std::vector<Bounds> prims(1000, point_box(1, 2, 3));
  const TreeStats s = check_tree(build_bvh(prims), prims, 4);
  EXPECT_LE(s.max_depth, 9);  // ceil(log2(1000 / 4)) + 1
  // Boxes of different sizes about one centre: the same.
  std::vector<Bounds> nested(300);
  for (std::size_t i = 0; i < nested.size(); ++i) {
    const float r = 1.0f + static_cast<float>(i);
    nested[i].lo = {-r, -r, -r};
    nested[i].hi = {r, r, r};
  }
  check_tree(build_bvh(nested, 2), nested, 2);
}

TEST(Bvh, FlatAndLinearInputsKeepTheInvariants) {
  std::vector<Bounds> line, plane;
  for (int i = 0; i < 500; ++i) line.push_back(point_box(0.5f * i, 0, 0));
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) plane.push_back(point_box(float(i), float(j), 0));
  check_tree(build_bvh(line), line, 4);
  check_tree(build_bvh(plane), plane, 4);
}

TEST(Bvh, DepthIsBoundedOnAnExponentialSpread) {
  // Centroids at 1.02^i: every binned split peels a few primitives off the
  // far end, so without the median fallback the tree would be thousands of
  // levels deep.
  std::vector<Bounds> prims;
  for (int i = 0; i < 4000; ++i) {
    const float x = std::pow(1.02f, static_cast<float>(i));
    Bounds b = point_box(x, 0, 0);
    b.hi[0] = x * 1.001f;
    prims.push_back(b);
  }
  const TreeStats s = check_tree(build_bvh(prims, 1), prims, 1);
  EXPECT_GT(s.max_depth, 40) << "the spread no longer reaches the depth limit";
}

TEST(Bvh, RefusesLeavesOfNothing) {
  EXPECT_THROW(build_bvh(random_boxes(3, 1), 0), std::invalid_argument);
}

TEST(Bvh, KernelStackHoldsTheDeepestPath) {
  const std::string text(kernel_file("render/bvh.cl"));
  EXPECT_NE(text.find("#define STRATA_BVH_STACK " + std::to_string(kBvhMaxDepth) + "\n"),
            std::string::npos);
}

TEST(TriangleBvh, TrianglesAreInLeafOrderAsOriginAndEdges) {
  const Mesh mesh = test::uv_sphere(2.0, 500);
  const TriangleBvh t = build_triangle_bvh(mesh);
  check_tree(t.bvh, triangle_bounds(mesh), 4);
  ASSERT_EQ(t.triangles.size(), 12 * mesh.triangles.size());
  for (std::size_t i = 0; i < t.bvh.order.size(); ++i) {
    const auto& tri = mesh.triangles[t.bvh.order[i]];
    const float* f = &t.triangles[12 * i];
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(f[a], mesh.positions[tri[0]][a]);
      EXPECT_EQ(f[4 + a], mesh.positions[tri[1]][a] - mesh.positions[tri[0]][a]);
      EXPECT_EQ(f[8 + a], mesh.positions[tri[2]][a] - mesh.positions[tri[0]][a]);
    }
    EXPECT_EQ(f[3], 0.0f);
  }
}

}  // namespace
}  // namespace strata
