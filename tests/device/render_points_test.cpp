// The uniforms of a render sample (kernels/render/points.cl) on the device:
// a lane of the vector build draws what the scalar build draws for the same
// (pixel, sample, block), with or without a cache of its pixel's seeds, and
// stratified points cover their strata.
#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <sstream>

#include "cl/kernel_source.hpp"
#include "kernels/common/shared.h"
#include "strata/error.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

struct Counters {
  std::vector<cl_uint> pixel, sample, block;
};

// Every (pixel, sample, block) of pixels [0, 4), samples [0, spp) and
// blocks [0, 5), padded with repeats to a multiple of 16.
Counters counters(cl_uint spp) {
  Counters c;
  for (cl_uint p = 0; p < 4; ++p)
    for (cl_uint b = 0; b < 5; ++b)
      for (cl_uint s = 0; s < spp; ++s) {
        c.pixel.push_back(1000 + 37 * p);
        c.sample.push_back(s);
        c.block.push_back(b);
      }
  while (c.pixel.size() % 16) {
    c.pixel.push_back(c.pixel.back());
    c.sample.push_back(c.sample.back());
    c.block.push_back(c.block.back());
  }
  return c;
}

// The four uniforms of each counter, component-major, from a build of
// `width` lanes, the seeds of the first `cached` blocks from a cache.
std::vector<float> draw(int width, const Counters& c, int sampler, cl_uint spp,
                        cl_uint cached = 0) {
  auto& dev = test::device();
  std::ostringstream src;
  src << kernel_text("common/shared.h") << "#define STRATA_WIDTH " << width
      << "\n#define STRATA_DOUBLE 0\n";
  for (const char* f : {"common/lanes.cl", "common/philox.cl", "render/points.cl",
                        "test/render_points.cl"})
    src << kernel_text(f);
  cl::Program p;
  try {
    p = test::cache().build(dev, src.str(), build_options());
  } catch (const BuildError& e) {
    ADD_FAILURE() << e.log();
    throw;
  }
  const std::size_t n = c.pixel.size();
  auto in = [&](const std::vector<cl_uint>& v) {
    return cl::Buffer(dev.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * 4,
                      const_cast<cl_uint*>(v.data()));
  };
  cl::Buffer bp = in(c.pixel), bs = in(c.sample), bb = in(c.block);
  cl::Buffer bo(dev.context(), CL_MEM_WRITE_ONLY, n * 16);
  cl::Kernel k(p, "strata_draw_render_points");
  int a = 0;
  k.setArg(a++, bp);
  k.setArg(a++, bs);
  k.setArg(a++, bb);
  k.setArg(a++, static_cast<cl_uint>(n));
  k.setArg(a++, static_cast<cl_int>(sampler));
  k.setArg(a++, spp);
  k.setArg(a++, static_cast<cl_uint>(0x5EED));
  k.setArg(a++, static_cast<cl_uint>(7));
  k.setArg(a++, static_cast<cl_uint>(0));
  k.setArg(a++, cached);
  k.setArg(a++, bo);
  dev.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(n / width));
  std::vector<float> out(4 * n);
  dev.queue().enqueueReadBuffer(bo, CL_TRUE, 0, out.size() * 4, out.data());
  return out;
}

struct Case {
  int sampler;
  cl_uint spp;
};

class RenderPoints : public ::testing::TestWithParam<Case> {};

TEST_P(RenderPoints, VectorLanesDrawTheScalarBuildsUniforms) {
  const Case c = GetParam();
  const Counters ctr = counters(c.spp);
  const std::vector<float> one = draw(1, ctr, c.sampler, c.spp);
  const std::vector<float> lanes = draw(16, ctr, c.sampler, c.spp);
  ASSERT_EQ(one.size(), lanes.size());
  EXPECT_EQ(std::memcmp(one.data(), lanes.data(), one.size() * sizeof(float)), 0);
  // Blocks 0 .. 2 from the cache, 3 and 4 drawn afresh.
  for (int width : {1, 16}) {
    const std::vector<float> cached = draw(width, ctr, c.sampler, c.spp, 3);
    EXPECT_EQ(std::memcmp(one.data(), cached.data(), one.size() * sizeof(float)), 0) << width;
  }
  for (float u : lanes) {
    EXPECT_GT(u, 0.0f);
    EXPECT_LT(u, 1.0f);
  }
}

INSTANTIATE_TEST_SUITE_P(Samplers, RenderPoints,
                         ::testing::Values(Case{STRATA_SAMPLER_PLAIN, 16},
                                           Case{STRATA_SAMPLER_STRATIFIED, 16},
                                           Case{STRATA_SAMPLER_STRATIFIED, 12},
                                           Case{STRATA_SAMPLER_SOBOL, 16}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           const char* name = i.param.sampler == STRATA_SAMPLER_PLAIN ? "plain"
                                              : i.param.sampler == STRATA_SAMPLER_SOBOL
                                                  ? "sobol"
                                                  : "stratified";
                           return std::string(name) + std::to_string(i.param.spp);
                         });

// A pixel's spp stratified samples take every cell of the nx by spp / nx
// grid of a pair once, and every one of the spp slices of each 1D uniform.
TEST(RenderPoints, StratifiedSamplesCoverEveryStratumOnce) {
  const cl_uint spp = 12, nx = 3, ny = 4;
  const Counters ctr = counters(spp);
  const std::vector<float> u = draw(16, ctr, STRATA_SAMPLER_STRATIFIED, spp);
  const std::size_t n = ctr.pixel.size();
  for (std::size_t first = 0; first + spp <= 4 * 5 * spp; first += spp) {
    std::set<int> cells, zs, ws;
    for (std::size_t i = first; i < first + spp; ++i) {
      cells.insert(static_cast<int>(u[i] * nx) + nx * static_cast<int>(u[n + i] * ny));
      zs.insert(static_cast<int>(u[2 * n + i] * spp));
      ws.insert(static_cast<int>(u[3 * n + i] * spp));
    }
    EXPECT_EQ(cells.size(), spp) << "pixel " << ctr.pixel[first] << " block " << ctr.block[first];
    EXPECT_EQ(zs.size(), spp);
    EXPECT_EQ(ws.size(), spp);
  }
}

}  // namespace
}  // namespace strata
