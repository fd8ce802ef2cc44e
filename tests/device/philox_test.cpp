// Philox4x32-10 against the known-answer vectors published with Random123
// (philox_kat.hpp), through kernels/common/philox.cl on the device in scalar and
// vector lanes.
#include "rng/philox.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "cl/kernel_source.hpp"
#include "philox_kat.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

using test::kKat;

// Runs the KAT kernel with `width` lanes; lane l of work-item i computes
// vector i (the counter words are broadcast to every lane).
std::vector<cl_uint> device_kat(int width) {
  auto& dev = test::device();
  std::ostringstream src;
  src << "#define STRATA_WIDTH " << width << "\n#define STRATA_DOUBLE 0\n"
      << kernel_file("common/lanes.cl") << kernel_file("common/philox.cl");
  // The vector build checks every lane gives the same answer, then stores lane 0.
  if (width == 1) {
    src << kernel_file("test/philox_kat.cl");
  } else {
    src << R"(
__kernel void strata_philox_kat(__global const uint* ctr, __global const uint* key,
                                __global uint* out) {
  const size_t i = get_global_id(0);
  STRATA_ULANE c0 = ctr[4 * i], c1 = ctr[4 * i + 1], c2 = ctr[4 * i + 2], c3 = ctr[4 * i + 3];
  strata_philox4x32_10(&c0, &c1, &c2, &c3, key[2 * i], key[2 * i + 1]);
  const int same = all(c0 == c0.s0) && all(c1 == c1.s0) && all(c2 == c2.s0) && all(c3 == c3.s0);
  out[4 * i] = same ? c0.s0 : 0u;
  out[4 * i + 1] = same ? c1.s0 : 0u;
  out[4 * i + 2] = same ? c2.s0 : 0u;
  out[4 * i + 3] = same ? c3.s0 : 0u;
})";
  }
  cl::Program p = test::cache().build(dev, src.str(), build_options());
  std::vector<cl_uint> ctr, key;
  for (const auto& k : kKat) {
    ctr.insert(ctr.end(), k.ctr.begin(), k.ctr.end());
    key.insert(key.end(), k.key.begin(), k.key.end());
  }
  const std::size_t n = std::size(kKat);
  cl::Buffer bc(dev.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, ctr.size() * 4, ctr.data());
  cl::Buffer bk(dev.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, key.size() * 4, key.data());
  cl::Buffer bo(dev.context(), CL_MEM_WRITE_ONLY, n * 16);
  cl::Kernel k(p, "strata_philox_kat");
  k.setArg(0, bc);
  k.setArg(1, bk);
  k.setArg(2, bo);
  dev.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(n));
  std::vector<cl_uint> out(n * 4);
  dev.queue().enqueueReadBuffer(bo, CL_TRUE, 0, out.size() * 4, out.data());
  return out;
}

class PhiloxDevice : public ::testing::TestWithParam<int> {};

TEST_P(PhiloxDevice, KnownAnswers) {
  auto out = device_kat(GetParam());
  for (std::size_t i = 0; i < std::size(kKat); ++i)
    for (int w = 0; w < 4; ++w) EXPECT_EQ(out[4 * i + w], kKat[i].out[w]) << "vector " << i;
}

INSTANTIATE_TEST_SUITE_P(Lanes, PhiloxDevice, ::testing::Values(1, 8, 16));

}  // namespace
}  // namespace strata
