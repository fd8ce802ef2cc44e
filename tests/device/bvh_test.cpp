// kernels/render/bvh.cl on the device against a brute-force loop over every
// triangle on the host (in double): the same nearest triangle but for
// near-ties, its distance within 1e-5 relative, and bvh_occluded true
// exactly where bvh_nearest hits. Rays come from a fixed seed, with finite
// and infinite tmax, and zero direction components where the geometry is
// axis-aligned.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "cl/kernel_source.hpp"
#include "scene/triangle_bvh.hpp"
#include "sphere_mesh.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

struct Ray {
  float o[3], tmax;
  float d[3], unused;
};

// One kernel's nearest hits: index[r] and hit[r] = (t, b1, b2, 0).
struct Nearest {
  std::vector<int> index;
  std::vector<cl_float4> hit;
};

struct DeviceHits {
  Nearest scalar;  // bvh_nearest
  Nearest packet;  // bvh_nearest16
  std::vector<int> occluded;
};

cl::Program trace_program() {
  return test::cache().build(test::device(),
                             kernel_text("render/bvh.cl") + kernel_text("test/bvh_trace.cl"),
                             build_options());
}

// OpenCL has no empty buffers: an empty vector travels as one zero float4.
cl::Buffer input(const void* data, std::size_t bytes) {
  static const float zero[4] = {};
  return cl::Buffer(test::device().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                    bytes ? bytes : sizeof zero, const_cast<void*>(bytes ? data : zero));
}

// Runs the kernel `name` with one work-item per `lanes` rays (rays.size()
// a multiple of lanes).
Nearest nearest(cl::Program& p, const char* name, int lanes, cl::Buffer& nodes, cl::Buffer& tris,
                cl::Buffer& rays, std::size_t n) {
  auto& dev = test::device();
  cl::Buffer index(dev.context(), CL_MEM_WRITE_ONLY, n * sizeof(int));
  cl::Buffer hit(dev.context(), CL_MEM_WRITE_ONLY, n * sizeof(cl_float4));
  cl::Kernel k(p, name);
  k.setArg(0, nodes);
  k.setArg(1, tris);
  k.setArg(2, rays);
  k.setArg(3, index);
  k.setArg(4, hit);
  dev.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(n / lanes));
  Nearest out{std::vector<int>(n), std::vector<cl_float4>(n)};
  dev.queue().enqueueReadBuffer(index, CL_FALSE, 0, n * sizeof(int), out.index.data());
  dev.queue().enqueueReadBuffer(hit, CL_TRUE, 0, n * sizeof(cl_float4), out.hit.data());
  return out;
}

// The packet kernel's rays are padded to a multiple of 16 with rays that
// cannot hit (tmax 0); their results are dropped.
DeviceHits trace(const TriangleBvh& t, std::vector<Ray> rays) {
  auto& dev = test::device();
  cl::Program p = trace_program();
  const std::size_t n = rays.size();
  rays.resize((n + 15) / 16 * 16, Ray{{0, 0, 0}, 0, {1, 0, 0}, 0});
  cl::Buffer nodes = input(t.bvh.nodes.data(), t.bvh.nodes.size() * sizeof(BvhNode));
  cl::Buffer tris = input(t.triangles.data(), t.triangles.size() * sizeof(float));
  cl::Buffer rb = input(rays.data(), rays.size() * sizeof(Ray));
  DeviceHits h;
  h.scalar = nearest(p, "strata_bvh_trace_nearest", 1, nodes, tris, rb, n);
  h.packet = nearest(p, "strata_bvh_trace_nearest16", 16, nodes, tris, rb, rays.size());
  h.packet.index.resize(n);
  h.packet.hit.resize(n);
  cl::Buffer occluded(dev.context(), CL_MEM_WRITE_ONLY, n * sizeof(int));
  cl::Kernel occ(p, "strata_bvh_trace_occluded");
  occ.setArg(0, nodes);
  occ.setArg(1, tris);
  occ.setArg(2, rb);
  occ.setArg(3, occluded);
  dev.queue().enqueueNDRangeKernel(occ, cl::NullRange, cl::NDRange(n));
  h.occluded.resize(n);
  dev.queue().enqueueReadBuffer(occluded, CL_TRUE, 0, n * sizeof(int), h.occluded.data());
  return h;
}

struct HostHit {
  int index = -1;
  double t = 0, b1 = 0, b2 = 0;
};

// Moller-Trumbore in double on leaf-order triangle i; u, v, t regardless
// of the bounds, false only when the ray is parallel to the plane.
bool host_triangle(const std::vector<float>& tris, std::size_t i, const Ray& r, double* u,
                   double* v, double* t) {
  const float* f = &tris[12 * i];
  const double v0[3] = {f[0], f[1], f[2]}, e1[3] = {f[4], f[5], f[6]}, e2[3] = {f[8], f[9], f[10]};
  const double d[3] = {r.d[0], r.d[1], r.d[2]};
  const double s[3] = {r.o[0] - v0[0], r.o[1] - v0[1], r.o[2] - v0[2]};
  auto cross = [](const double* a, const double* b, double* c) {
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
  };
  auto dot = [](const double* a, const double* b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  };
  double p[3], q[3];
  cross(d, e2, p);
  const double det = dot(e1, p);
  if (det == 0) return false;
  cross(s, e1, q);
  *u = dot(s, p) / det;
  *v = dot(d, q) / det;
  *t = dot(e2, q) / det;
  return true;
}

HostHit brute_nearest(const std::vector<float>& tris, const Ray& r) {
  HostHit best;
  double tmax = r.tmax;
  for (std::size_t i = 0; i < tris.size() / 12; ++i) {
    double u, v, t;
    if (!host_triangle(tris, i, r, &u, &v, &t)) continue;
    if (u >= 0 && v >= 0 && u + v <= 1 && t > 0 && t < tmax) {
      best = {static_cast<int>(i), t, u, v};
      tmax = t;
    }
  }
  return best;
}

// How far outside triangle i (in barycentrics) or past the ray's interval
// (relative to t) the ray passes: <= 0 for a hit; small for a near miss.
double miss_margin(const std::vector<float>& tris, std::size_t i, const Ray& r) {
  double u, v, t;
  if (!host_triangle(tris, i, r, &u, &v, &t)) return 1;
  const double outside = std::max({-u, -v, u + v - 1});
  const double interval = t <= 0 ? 1 : (t >= r.tmax ? (t - r.tmax) / t : 0);
  return std::max(outside, interval);
}

// Compares one kernel's hits with the brute force's; near-ties (another
// triangle at the same distance: a shared edge or vertex) and grazes of an
// edge (a hit or a miss by float rounding) are allowed, but only rarely.
// Distances agree within 1e-5 relative to the larger of t and the scene's
// size: float coordinates of size L carry errors of L 2^-24, so a hit close
// to the origin has a larger relative error in t.
void expect_nearest(const char* kernel, const Nearest& dev, const std::vector<HostHit>& host,
                    const std::vector<float>& tris, const std::vector<Ray>& rays, double size,
                    double max_odd) {
  int odd = 0;
  for (std::size_t r = 0; r < rays.size(); ++r) {
    const HostHit& h = host[r];
    const int di = dev.index[r];
    const cl_float4& dh = dev.hit[r];
    if (di == h.index) {
      if (di < 0) {
        EXPECT_EQ(dh.s[0], rays[r].tmax) << kernel << ", ray " << r << ": a miss changed t";
        continue;
      }
      EXPECT_NEAR(dh.s[0], h.t, 1e-5 * std::max(h.t, size)) << kernel << ", ray " << r;
      EXPECT_NEAR(dh.s[1], h.b1, 1e-3) << kernel << ", ray " << r;
      EXPECT_NEAR(dh.s[2], h.b2, 1e-3) << kernel << ", ray " << r;
      continue;
    }
    ++odd;
    if (di >= 0 && h.index >= 0) {
      // A near-tie: the device's triangle is hit (to rounding) as near.
      EXPECT_NEAR(dh.s[0], h.t, 1e-5 * std::max(h.t, size))
          << kernel << ", ray " << r << ": triangles " << di << " (device) and " << h.index
          << " (host)";
      EXPECT_LT(miss_margin(tris, di, rays[r]), 1e-4) << kernel << ", ray " << r;
    } else if (di >= 0) {
      EXPECT_LT(miss_margin(tris, di, rays[r]), 1e-4)
          << kernel << ", ray " << r << ": the device hit " << di << ", the host nothing";
    } else {
      // The device missed a hit that only just lies inside its triangle.
      double u, v, tt;
      host_triangle(tris, h.index, rays[r], &u, &v, &tt);
      EXPECT_LT(std::min({u, v, 1 - u - v}), 1e-4)
          << kernel << ", ray " << r << ": the device missed triangle " << h.index;
    }
  }
  EXPECT_LE(odd, max_odd * rays.size())
      << kernel << ": " << odd << " near-ties or grazes in " << rays.size();
}

// Both nearest kernels against the brute force, and bvh_occluded true
// exactly where bvh_nearest hits. Returns the number of rays the brute
// force saw hit.
int expect_matches(const TriangleBvh& t, const std::vector<Ray>& rays, double size = 1,
                   double max_odd = 0.002) {
  const DeviceHits dev = trace(t, rays);
  std::vector<HostHit> host(rays.size());
  int hits = 0;
  for (std::size_t r = 0; r < rays.size(); ++r) {
    host[r] = brute_nearest(t.triangles, rays[r]);
    hits += host[r].index >= 0;
    EXPECT_EQ(dev.occluded[r], dev.scalar.index[r] >= 0 ? 1 : 0) << "ray " << r;
  }
  expect_nearest("bvh_nearest", dev.scalar, host, t.triangles, rays, size, max_odd);
  expect_nearest("bvh_nearest16", dev.packet, host, t.triangles, rays, size, max_odd);
  return hits;
}

class Rays {
 public:
  explicit Rays(std::uint64_t seed) : rng_(seed) {}
  double u() { return (rng_() >> 11) * 0x1p-53; }
  // Uniform on the unit sphere.
  void direction(float* d) {
    const double z = 2 * u() - 1, phi = 2 * M_PI * u(), s = std::sqrt(1 - z * z);
    d[0] = static_cast<float>(s * std::cos(phi));
    d[1] = static_cast<float>(s * std::sin(phi));
    d[2] = static_cast<float>(z);
  }
  // Origins uniform in [-h, h]^3, directions uniform, a quarter of them
  // with a finite tmax in (0, 2h).
  std::vector<Ray> random(std::size_t n, double h) {
    std::vector<Ray> rays(n);
    for (std::size_t i = 0; i < n; ++i) {
      Ray& r = rays[i];
      for (float& x : r.o) x = static_cast<float>((2 * u() - 1) * h);
      direction(r.d);
      r.tmax = i % 4 == 3 ? static_cast<float>(2 * h * u()) : kInf;
      r.unused = 0;
    }
    return rays;
  }

 private:
  std::mt19937_64 rng_;
};

class BvhDevice : public ::testing::TestWithParam<int> {};

TEST_P(BvhDevice, SphereMatchesBruteForce) {
  const TriangleBvh t = build_triangle_bvh(test::uv_sphere(1.0, 20000), GetParam());
  Rays gen(1);
  auto rays = gen.random(3000, 1.5);
  // Rays from outside aimed near the centre, as a camera's would be.
  for (int i = 0; i < 1000; ++i) {
    Ray r{{0, 0, 3}, kInf, {}, 0};
    r.d[0] = static_cast<float>(gen.u() - 0.5);
    r.d[1] = static_cast<float>(gen.u() - 0.5);
    r.d[2] = -1;
    rays.push_back(r);
  }
  EXPECT_GT(expect_matches(t, rays), 1000);
}

TEST_P(BvhDevice, TriangleSoupMatchesBruteForce) {
  // Overlapping triangles of sizes from 0.01 to 1 in [-1, 1]^3.
  std::mt19937_64 rng(5);
  auto u = [&] { return (rng() >> 11) * 0x1p-53; };
  Mesh m;
  for (std::uint32_t i = 0; i < 3000; ++i) {
    const double size = std::pow(10.0, -2 + 2 * u());
    const double c[3] = {2 * u() - 1, 2 * u() - 1, 2 * u() - 1};
    for (int k = 0; k < 3; ++k)
      m.positions.push_back({static_cast<float>(c[0] + size * (u() - 0.5)),
                             static_cast<float>(c[1] + size * (u() - 0.5)),
                             static_cast<float>(c[2] + size * (u() - 0.5))});
    m.triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
  }
  Rays gen(2);
  EXPECT_GT(expect_matches(build_triangle_bvh(m, GetParam()), gen.random(4000, 1.2)), 1000);
}

INSTANTIATE_TEST_SUITE_P(MaxLeaf, BvhDevice, ::testing::Values(1, 4, 8));

// A floor of 32 x 32 unit squares at z = 0 (flat boxes), hit along the
// axes: the slab test's zero direction components and grazing planes.
TEST(BvhDevice, AxisAlignedRaysOnAFlatFloor) {
  Mesh m;
  for (int i = 0; i <= 32; ++i)
    for (int j = 0; j <= 32; ++j) m.positions.push_back({float(i), float(j), 0});
  for (std::uint32_t i = 0; i < 32; ++i) {
    for (std::uint32_t j = 0; j < 32; ++j) {
      const std::uint32_t a = i * 33 + j, b = a + 33;
      m.triangles.push_back({a, b, b + 1});
      m.triangles.push_back({a, b + 1, a + 1});
    }
  }
  const TriangleBvh t = build_triangle_bvh(m);
  Rays gen(3);
  std::vector<Ray> rays;
  for (int k = 0; k < 2000; ++k) {
    const float x = static_cast<float>(32 * gen.u()), y = static_cast<float>(32 * gen.u());
    rays.push_back({{x, y, 1}, kInf, {0, 0, -1}, 0});         // straight down: hits
    rays.push_back({{x, y, -2}, kInf, {0, 0, 1}, 0});         // straight up: hits the back
    rays.push_back({{x, y, 1}, 0.5f, {0, 0, -1}, 0});         // stops short
    rays.push_back({{x, y, 0}, kInf, {1, 0, 0}, 0});          // in the plane: misses
    rays.push_back({{-1, y, 0.5f}, kInf, {1, 0, 0}, 0});      // above it: misses
    rays.push_back({{x, y, 1}, kInf, {0.3f, -0.2f, -1}, 0});  // oblique
  }
  expect_matches(t, rays, 32);
  const DeviceHits h = trace(t, rays);
  int down = 0;
  for (std::size_t r = 0; r < rays.size(); r += 6)
    down += (h.scalar.index[r] >= 0) + (h.scalar.index[r + 1] >= 0);
  EXPECT_EQ(down, 4000);
}

TEST(BvhDevice, DegenerateTrees) {
  Rays gen(4);
  const auto rays = gen.random(500, 1.0);
  // No triangles: every ray misses.
  const DeviceHits none = trace(build_triangle_bvh(Mesh{}), rays);
  for (std::size_t r = 0; r < rays.size(); ++r) {
    EXPECT_EQ(none.scalar.index[r], -1);
    EXPECT_EQ(none.packet.index[r], -1);
    EXPECT_EQ(none.occluded[r], 0);
  }
  // One triangle.
  Mesh one;
  one.positions = {{-1, -1, 0}, {1, -1, 0}, {0, 1, 0}};
  one.triangles = {{0, 1, 2}};
  expect_matches(build_triangle_bvh(one), rays);
  // Triangles shrunk to one point: a tree of halvings that nothing hits.
  Mesh point;
  point.positions = {{0.1f, 0.2f, 0.3f}};
  point.triangles.assign(300, {0, 0, 0});
  const DeviceHits dots = trace(build_triangle_bvh(point), rays);
  for (std::size_t r = 0; r < rays.size(); ++r) {
    EXPECT_EQ(dots.scalar.index[r], -1);
    EXPECT_EQ(dots.packet.index[r], -1);
  }
  // Triangles turned about one axis by half a turn in all (a whole turn
  // would make coplanar pairs), centred on the origin (to rounding): their
  // centroids are hardly apart.
  Mesh fan;
  for (std::uint32_t i = 0; i < 200; ++i) {
    const double a = M_PI * i / 200, c = std::cos(a), s = std::sin(a);
    // An equilateral triangle about the origin in the plane of x and
    // (0, c, s).
    for (int k = 0; k < 3; ++k) {
      const double b = 2 * M_PI * k / 3, x = 0.8 * std::cos(b), y = 0.8 * std::sin(b);
      fan.positions.push_back(
          {static_cast<float>(x), static_cast<float>(c * y), static_cast<float>(s * y)});
    }
    fan.triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
  }
  expect_matches(build_triangle_bvh(fan), rays, 1, 0.01);
}

}  // namespace
}  // namespace strata
