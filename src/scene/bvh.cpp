#include "scene/bvh.hpp"

#include <algorithm>
#include <numeric>

namespace strata {

// One leaf holding every primitive.
Bvh build_bvh(const std::vector<Bounds>& primitives, int) {
  Bvh b;
  BvhNode root{};
  for (int a = 0; a < 3; ++a) {
    root.lo[a] = 0;
    root.hi[a] = 0;
  }
  if (!primitives.empty()) {
    root.lo[0] = root.lo[1] = root.lo[2] = 1e30f;
    root.hi[0] = root.hi[1] = root.hi[2] = -1e30f;
    for (const Bounds& p : primitives)
      for (int a = 0; a < 3; ++a) {
        root.lo[a] = std::min(root.lo[a], p.lo[a]);
        root.hi[a] = std::max(root.hi[a], p.hi[a]);
      }
  }
  root.offset = 0;
  root.count = static_cast<std::uint32_t>(primitives.size());
  b.nodes.push_back(root);
  b.order.resize(primitives.size());
  std::iota(b.order.begin(), b.order.end(), 0u);
  return b;
}

}  // namespace strata
