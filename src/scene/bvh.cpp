// Binned SAH construction of the BVH (bvh.hpp), after I. Wald, "On fast
// construction of SAH-based bounding volume hierarchies", IEEE Symposium on
// Interactive Ray Tracing 2007. A node's primitives fall into kBins equal
// bins of their centroids along each axis, and of the kBins - 1 planes
// between bins per axis the build takes the one of least surface area
// heuristic cost (MacDonald and Booth 1990)
//   C_split = C_node + (n_L A_L + n_R A_R) / A,   C_leaf = n,
// A being a box's surface area and n a count of primitives; costs are in
// units of one ray/triangle test, and a node visit (two child box tests)
// costs about one. A node becomes a leaf when it holds one primitive, or at
// most max_leaf primitives and C_leaf <= C_split; a node whose centroids all
// coincide (no plane separates them) is halved as it lies. Nodes of fewer
// than kBins primitives use one bin per primitive.
//
// Depth: a node at depth d with n primitives is split at its median
// centroid instead once d + ceil(log2 n) >= kBvhMaxDepth. From there every
// split halves n, so d + ceil(log2 n) stays put and no leaf lies deeper
// than kBvhMaxDepth, which is what the kernel's fixed stack relies on.
#include "scene/bvh.hpp"

#include <algorithm>
#include <bit>
#include <stdexcept>

namespace strata {
namespace {

constexpr int kBins = 32;
constexpr float kNodeCost = 1.0f;

// A box in four lanes, the fourth unused (0 in a primitive's box), 32
// bytes. Trivial, so that the bins a small node does not use cost nothing
// to declare; kEmpty starts one.
struct Box {
  float lo[4];
  float hi[4];
  // Through a copy, which lets GCC keep the bins' values in registers
  // rather than store each lane back: a third off the build's time.
  void grow(const Box& b) {
    Box g;
    for (int a = 0; a < 4; ++a) g.lo[a] = b.lo[a] < lo[a] ? b.lo[a] : lo[a];
    for (int a = 0; a < 4; ++a) g.hi[a] = b.hi[a] > hi[a] ? b.hi[a] : hi[a];
    *this = g;
  }
  // Grows the box of centroids by b's centroid. Centroids are kept doubled
  // (lo + hi), which orders them as the centroids do and saves a multiply.
  void grow_centroid(const Box& b) {
    float c[4];
    for (int a = 0; a < 4; ++a) c[a] = b.lo[a] + b.hi[a];
    for (int a = 0; a < 4; ++a) lo[a] = std::min(lo[a], c[a]);
    for (int a = 0; a < 4; ++a) hi[a] = std::max(hi[a], c[a]);
  }
  // Half the surface area: the heuristic only compares areas.
  float half_area() const {
    const float x = hi[0] - lo[0], y = hi[1] - lo[1], z = hi[2] - lo[2];
    return x * y + y * z + z * x;
  }
};

constexpr Box kEmpty = {{Bounds::kInf, Bounds::kInf, Bounds::kInf, 0},
                        {-Bounds::kInf, -Bounds::kInf, -Bounds::kInf, 0}};

inline float centroid2(const Box& b, int a) { return b.lo[a] + b.hi[a]; }

// A node's range of primitives with its box and its box of centroids.
struct Range {
  std::uint32_t begin, end;
  Box box, centroids;
};

int widest_axis(const Box& b) {
  int w = 0;
  for (int a = 1; a < 3; ++a)
    if (b.hi[a] - b.lo[a] > b.hi[w] - b.lo[w]) w = a;
  return w;
}

// ceil(log2 n) for n >= 1.
int ceil_log2(std::uint32_t n) { return static_cast<int>(std::bit_width(n - 1)); }

// The bins of one axis: bin = floor((c - base) * scale), clamped to the
// `bins` bins. The comparisons are written so that a NaN lands in bin 0 and
// a value past the last bin in the last, never an out-of-range conversion.
struct Binning {
  float base = 0, scale = 0;  // scale 0: the axis cannot be split
  int bins = 1;
  int bin(float c) const {
    const float f = (c - base) * scale;
    return f > 0 ? (f < static_cast<float>(bins) ? static_cast<int>(f) : bins - 1) : 0;
  }
};

struct Split {
  int axis = -1;  // -1: no plane separates the centroids
  int last_left_bin = 0;
  float cost = 0;  // n_L A_L + n_R A_R
  Binning binning;
};

// The primitives' boxes and indices move together, in two arrays: boxes
// of 32 bytes stream through binning and partitioning, and the fourth lanes
// stay 0 rather than carry an index's bits into float arithmetic.
class Builder {
 public:
  Builder(std::vector<Box>& boxes, std::vector<std::uint32_t>& index, int max_leaf,
          std::vector<BvhNode>& nodes)
      : boxes_(boxes),
        index_(index),
        max_leaf_(static_cast<std::uint32_t>(max_leaf)),
        nodes_(nodes) {}

  Range whole() const { return bounds(0, static_cast<std::uint32_t>(boxes_.size())); }

  void build(const Range& r, int depth) {
    const std::uint32_t n = r.end - r.begin;
    const std::size_t at = nodes_.size();
    BvhNode node{};
    for (int a = 0; a < 3; ++a) {
      node.lo[a] = r.box.lo[a];
      node.hi[a] = r.box.hi[a];
    }
    nodes_.push_back(node);
    auto make_leaf = [&] {
      nodes_[at].offset = r.begin;
      nodes_[at].count = n;
    };

    if (n == 1) return make_leaf();
    Range left, right;
    if (depth + ceil_log2(n) >= kBvhMaxDepth) {
      if (n <= max_leaf_) return make_leaf();
      halve(r, widest_axis(r.centroids), &left, &right);
    } else {
      const Split s = best_split(r);
      if (s.axis < 0) {
        if (n <= max_leaf_) return make_leaf();
        halve(r, -1, &left, &right);
      } else {
        const float area = r.box.half_area();
        const float split_cost = kNodeCost + (area > 0 ? s.cost / area : 0.0f);
        if (n <= max_leaf_ && static_cast<float>(n) <= split_cost) return make_leaf();
        partition(r, s, &left, &right);
      }
    }
    build(left, depth + 1);
    nodes_[at].offset = static_cast<std::uint32_t>(nodes_.size());
    build(right, depth + 1);
  }

 private:
  Range bounds(std::uint32_t begin, std::uint32_t end) const {
    Range r{begin, end, kEmpty, kEmpty};
    for (std::uint32_t i = begin; i < end; ++i) {
      r.box.grow(boxes_[i]);
      r.centroids.grow_centroid(boxes_[i]);
    }
    return r;
  }

  // Small nodes use as many bins as primitives: more would mostly be
  // empty, and a node's fixed cost (its bins) would dominate the build.
  Split best_split(const Range& r) const {
    const int nb = static_cast<int>(std::min<std::uint32_t>(kBins, r.end - r.begin));
    Binning binning[3];
    for (int a = 0; a < 3; ++a) {
      const float extent = r.centroids.hi[a] - r.centroids.lo[a];
      const float scale = static_cast<float>(nb) / extent;
      // A flat or nearly flat axis (scale inf or NaN) has nothing to split.
      if (extent > 0 && scale < Bounds::kInf) binning[a] = {r.centroids.lo[a], scale, nb};
    }
    Box bins[3][kBins];
    std::uint32_t counts[3][kBins];
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k < nb; ++k) {
        bins[a][k] = kEmpty;
        counts[a][k] = 0;
      }
    }
    for (std::uint32_t i = r.begin; i < r.end; ++i) {
      const Box& b = boxes_[i];
      for (int a = 0; a < 3; ++a) {
        const int k = binning[a].bin(centroid2(b, a));
        bins[a][k].grow(b);
        ++counts[a][k];
      }
    }
    Split best;
    for (int a = 0; a < 3; ++a) {
      if (binning[a].scale == 0) continue;
      // right[k]: the cost term of bins k+1 .. nb-1, or -1 if empty.
      float right[kBins];
      Box rb = kEmpty;
      std::uint32_t nr = 0;
      for (int k = nb - 1; k > 0; --k) {
        rb.grow(bins[a][k]);
        nr += counts[a][k];
        right[k - 1] = nr > 0 ? static_cast<float>(nr) * rb.half_area() : -1.0f;
      }
      Box lb = kEmpty;
      std::uint32_t nl = 0;
      for (int k = 0; k < nb - 1; ++k) {
        lb.grow(bins[a][k]);
        nl += counts[a][k];
        if (nl == 0 || right[k] < 0) continue;
        const float cost = static_cast<float>(nl) * lb.half_area() + right[k];
        if (best.axis < 0 || cost < best.cost) best = {a, k, cost, binning[a]};
      }
    }
    return best;
  }

  void swap(std::uint32_t i, std::uint32_t j) {
    std::swap(boxes_[i], boxes_[j]);
    std::swap(index_[i], index_[j]);
  }

  // Hoare's partition by the split's side, growing each side's bounds on
  // the way, so that the children need no pass of their own.
  void partition(const Range& r, const Split& s, Range* left, Range* right) {
    auto goes_left = [&](std::uint32_t i) {
      return s.binning.bin(centroid2(boxes_[i], s.axis)) <= s.last_left_bin;
    };
    Range l{r.begin, 0, kEmpty, kEmpty}, rr{0, r.end, kEmpty, kEmpty};
    std::uint32_t i = r.begin, j = r.end;
    for (;;) {
      while (i < j && goes_left(i)) {
        l.box.grow(boxes_[i]);
        l.centroids.grow_centroid(boxes_[i]);
        ++i;
      }
      while (i < j && !goes_left(j - 1)) {
        --j;
        rr.box.grow(boxes_[j]);
        rr.centroids.grow_centroid(boxes_[j]);
      }
      if (i >= j) break;
      swap(i, j - 1);
    }
    // Both sides hold a counted bin, so neither is empty; halve if that
    // ever failed rather than recurse forever.
    if (i == r.begin || i == r.end) return halve(r, -1, left, right);
    l.end = rr.begin = i;
    *left = l;
    *right = rr;
  }

  // The lower half to the left: by (centroid along `axis`, index), a total
  // order, so the halves do not depend on how nth_element breaks ties; or,
  // for axis -1, in their present order.
  void halve(const Range& r, int axis, Range* left, Range* right) {
    const std::uint32_t mid = r.begin + (r.end - r.begin) / 2;
    if (axis >= 0) {
      std::vector<std::pair<Box, std::uint32_t>> v;
      v.reserve(r.end - r.begin);
      for (std::uint32_t i = r.begin; i < r.end; ++i) v.push_back({boxes_[i], index_[i]});
      std::nth_element(v.begin(), v.begin() + (mid - r.begin), v.end(),
                       [axis](const auto& x, const auto& y) {
                         const float cx = centroid2(x.first, axis), cy = centroid2(y.first, axis);
                         return cx < cy || (cx == cy && x.second < y.second);
                       });
      for (std::uint32_t i = r.begin; i < r.end; ++i) {
        boxes_[i] = v[i - r.begin].first;
        index_[i] = v[i - r.begin].second;
      }
    }
    *left = bounds(r.begin, mid);
    *right = bounds(mid, r.end);
  }

  std::vector<Box>& boxes_;
  std::vector<std::uint32_t>& index_;
  std::uint32_t max_leaf_;
  std::vector<BvhNode>& nodes_;
};

}  // namespace

Bvh build_bvh(const std::vector<Bounds>& primitives, int max_leaf) {
  if (max_leaf < 1) throw std::invalid_argument("build_bvh: max_leaf must be at least 1");
  // Node indices (up to 2n - 1 of them) must fit the nodes' 32-bit offsets.
  if (primitives.size() > 0x7fffffffu)
    throw std::length_error("build_bvh: more than 2^31 - 1 primitives");
  Bvh bvh;
  if (primitives.empty()) {
    const Bounds empty;
    bvh.nodes.push_back(
        {{empty.lo[0], empty.lo[1], empty.lo[2]}, 0, {empty.hi[0], empty.hi[1], empty.hi[2]}, 0});
    return bvh;
  }
  const auto n = static_cast<std::uint32_t>(primitives.size());
  std::vector<Box> boxes(n);
  bvh.order.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const Bounds& b = primitives[i];
    boxes[i] = {{b.lo[0], b.lo[1], b.lo[2], 0}, {b.hi[0], b.hi[1], b.hi[2], 0}};
    bvh.order[i] = i;
  }
  bvh.nodes.reserve(n);
  Builder builder(boxes, bvh.order, max_leaf, bvh.nodes);
  builder.build(builder.whole(), 0);
  return bvh;
}

}  // namespace strata
