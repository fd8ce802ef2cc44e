// bvh_rays -- rays per second of kernels/render/bvh.cl's bvh_nearest on the
// OpenCL device, one work-item per ray (kernels/test/bvh_trace.cl).
//
// For a UV sphere of radius 1 (tests/support/sphere_mesh.hpp) of each size
// asked for, it times the host build, then traces two sets of rays:
//   primary: a 1024 x 1024 pinhole image from (0, 0, 3) towards the centre
//            (45 degree field of view), in 4 x 4 tiles of consecutive rays,
//            as a camera pass would launch them;
//   random:  2^20 rays, origins uniform in [-1.5, 1.5]^3, directions uniform
//            on the sphere: the incoherent rays of later bounces.
// Each launch runs once untimed (to compile and warm up), then `repeats`
// times; the best wall time (enqueue to finish) gives the figure, and the
// process's CPU time over that launch (all of PoCL's threads) a second one,
// rays per CPU second, which a machine shared with other work disturbs less.
//
// Usage: bvh_rays [triangles ...] [--repeats N] [--max-leaf N] [--device SPEC]
//        (defaults: 100000 1000000, 5 repeats, leaves of 4, the first CPU
//        device)
// Prints one line per mesh and ray set.
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "cl/device.hpp"
#include "cl/kernel_source.hpp"
#include "cl/program_cache.hpp"
#include "scene/triangle_bvh.hpp"
#include "tests/support/sphere_mesh.hpp"

namespace {

using namespace strata;
using Clock = std::chrono::steady_clock;

struct Ray {
  float o[3], tmax;
  float d[3], unused;
};

constexpr float kInf = std::numeric_limits<float>::infinity();

std::vector<Ray> primary_rays(int size) {
  std::vector<Ray> rays;
  rays.reserve(std::size_t(size) * size);
  const double half = std::tan(45.0 / 2 * M_PI / 180);
  for (int ty = 0; ty < size; ty += 4)
    for (int tx = 0; tx < size; tx += 4)
      for (int y = ty; y < ty + 4; ++y)
        for (int x = tx; x < tx + 4; ++x) {
          const double px = (2 * (x + 0.5) / size - 1) * half;
          const double py = (1 - 2 * (y + 0.5) / size) * half;
          const double n = std::sqrt(px * px + py * py + 1);
          rays.push_back({{0, 0, 3}, kInf, {float(px / n), float(py / n), float(-1 / n)}, 0});
        }
  return rays;
}

std::vector<Ray> random_rays(std::size_t count) {
  std::mt19937_64 rng(1);
  auto u = [&] { return (rng() >> 11) * 0x1p-53; };
  std::vector<Ray> rays(count);
  for (Ray& r : rays) {
    for (float& x : r.o) x = float(3 * u() - 1.5);
    const double z = 2 * u() - 1, phi = 2 * M_PI * u(), s = std::sqrt(1 - z * z);
    r.d[0] = float(s * std::cos(phi));
    r.d[1] = float(s * std::sin(phi));
    r.d[2] = float(z);
    r.tmax = kInf;
    r.unused = 0;
  }
  return rays;
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// User and system time of every thread of the process so far.
double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Timing {
  double best_s;
  double cpu_s;  // of the best launch
  double hit_fraction;
};

Timing time_trace(Device& dev, cl::Program& program, const char* kernel, int lanes,
                  const TriangleBvh& t, const std::vector<Ray>& rays, int repeats) {
  auto& ctx = dev.context();
  auto& q = dev.queue();
  cl::Buffer nodes(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                   t.bvh.nodes.size() * sizeof(BvhNode), const_cast<BvhNode*>(t.bvh.nodes.data()));
  cl::Buffer tris(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, t.triangles.size() * sizeof(float),
                  const_cast<float*>(t.triangles.data()));
  cl::Buffer rb(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, rays.size() * sizeof(Ray),
                const_cast<Ray*>(rays.data()));
  const std::size_t n = rays.size();
  cl::Buffer index(ctx, CL_MEM_WRITE_ONLY, n * sizeof(int));
  cl::Buffer hit(ctx, CL_MEM_WRITE_ONLY, n * 4 * sizeof(float));
  cl::Kernel k(program, kernel);
  k.setArg(0, nodes);
  k.setArg(1, tris);
  k.setArg(2, rb);
  k.setArg(3, index);
  k.setArg(4, hit);
  double best = 1e300, best_cpu = 0;
  for (int r = 0; r <= repeats; ++r) {
    const auto t0 = Clock::now();
    const double c0 = cpu_seconds();
    q.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(n / lanes));
    q.finish();
    const double wall = seconds_since(t0), cpu = cpu_seconds() - c0;
    if (r > 0 && wall < best) {
      best = wall;
      best_cpu = cpu;
    }
  }
  std::vector<int> idx(n);
  q.enqueueReadBuffer(index, CL_TRUE, 0, n * sizeof(int), idx.data());
  std::size_t hits = 0;
  for (int i : idx) hits += i >= 0;
  return {best, best_cpu, double(hits) / n};
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::size_t> sizes;
  int repeats = 5, max_leaf = 4;
  std::string spec;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeats" && i + 1 < argc) {
      repeats = std::atoi(argv[++i]);
    } else if (a == "--max-leaf" && i + 1 < argc) {
      max_leaf = std::atoi(argv[++i]);
    } else if (a == "--device" && i + 1 < argc) {
      spec = argv[++i];
    } else {
      sizes.push_back(std::strtoull(a.c_str(), nullptr, 10));
    }
  }
  if (sizes.empty()) sizes = {100000, 1000000};
  try {
    Device dev = Device::open(spec);
    ProgramCache cache{""};
    cl::Program program = cache.build(
        dev, kernel_text("render/bvh.cl") + kernel_text("test/bvh_trace.cl"), build_options());
    std::printf("device: %s\n", dev.info().name.c_str());
    const auto primary = primary_rays(1024);
    const auto random = random_rays(std::size_t(1) << 20);
    for (std::size_t size : sizes) {
      const Mesh mesh = test::uv_sphere(1.0, size);
      const auto t0 = Clock::now();
      const double c0 = cpu_seconds();
      const TriangleBvh t = build_triangle_bvh(mesh, max_leaf);
      const double build_s = seconds_since(t0), build_cpu = cpu_seconds() - c0;
      std::printf("%zu triangles: build %.0f ms, %.0f ms of CPU (%zu nodes)\n",
                  mesh.triangles.size(), 1e3 * build_s, 1e3 * build_cpu, t.bvh.nodes.size());
      for (const auto& [name, rays] :
           {std::pair{"primary", &primary}, std::pair{"random", &random}}) {
        for (const auto& [kernel, lanes] : {std::pair{"strata_bvh_trace_nearest", 1},
                                            std::pair{"strata_bvh_trace_nearest16", 16}}) {
          const Timing tm = time_trace(dev, program, kernel, lanes, t, *rays, repeats);
          std::printf(
              "  %-8s %zu rays, %2d per work-item: %.2f Mrays/s, %.2f M per CPU second "
              "(%.1f ms, %.0f%% hit)\n",
              name, rays->size(), lanes, rays->size() / tm.best_s * 1e-6,
              rays->size() / tm.cpu_s * 1e-6, 1e3 * tm.best_s, 100 * tm.hit_fraction);
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bvh_rays: %s\n", e.what());
    return 1;
  }
  return 0;
}
