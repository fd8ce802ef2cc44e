// kernels/common/warps.cl with several warps in one program, as a kernel that
// draws from more than one (a path tracer's) holds them: on the device, in
// scalar and vector lanes of both precisions, every direction is a unit
// vector on its hemisphere or sphere, every simplex point lies inside the
// simplex, and each cosine lobe's weight is 1 / p: times cos^n it gives the
// lobe's integral 2 pi / (n + 1) exactly but for rounding.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <tuple>

#include "cl/kernel_source.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

constexpr int kWarps = 5;    // hemisphere, sphere, cosine 1, cosine 2.5, simplex
constexpr int kValues = 4;   // x[0..2] and the weight
constexpr int kItems = 512;  // work-items, each of STRATA_WIDTH samples

const char* kKernel = R"(
__kernel void warps(__global strata_scalar* out) {
  const uint g = get_global_id(0);
  real u[STRATA_UDIMS], x[3];
  strata_uniforms(u, (STRATA_WLANE)((ulong)g * STRATA_WIDTH) + STRATA_CONVERT(ulong, STRATA_IOTA),
                  12345u, 678u, 9u);
  __global strata_scalar* o = out + (ulong)g * 5 * 4 * STRATA_WIDTH;
#define STRATA_PUT(r, w)                                   \
  do {                                                     \
    const real w_ = (w);                                   \
    for (int c = 0; c < 3; ++c)                            \
      STRATA_STORE(x[c], o + ((r) * 4 + c) * STRATA_WIDTH); \
    STRATA_STORE(w_, o + ((r) * 4 + 3) * STRATA_WIDTH);    \
  } while (0)
  STRATA_PUT(0, strata_warp_hemisphere(u, x));
  STRATA_PUT(1, strata_warp_sphere(u, x));
  STRATA_PUT(2, strata_warp_cosine(u, x, 1.0));
  STRATA_PUT(3, strata_warp_cosine(u, x, 2.5));
  STRATA_PUT(4, strata_warp_simplex(u, x, 3));
}
)";

template <class T>
std::vector<T> run_warps(int width) {
  auto& dev = test::device();
  std::ostringstream src;
  src << kernel_file("common/shared.h") << "#define STRATA_WIDTH " << width
      << "\n#define STRATA_DOUBLE " << (sizeof(T) == 8 ? 1 : 0) << "\n#define STRATA_UDIMS 4\n";
  for (const char* f :
       {"common/lanes.cl", "common/philox.cl", "common/uniforms.cl", "common/warps.cl"})
    src << kernel_file(f) << "\n";
  src << kKernel;
  cl::Program p = test::cache().build(dev, src.str(), build_options());
  const std::size_t n = static_cast<std::size_t>(kItems) * kWarps * kValues * width;
  cl::Buffer bo(dev.context(), CL_MEM_WRITE_ONLY, n * sizeof(T));
  cl::Kernel k(p, "warps");
  k.setArg(0, bo);
  dev.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(kItems));
  std::vector<T> out(n);
  dev.queue().enqueueReadBuffer(bo, CL_TRUE, 0, n * sizeof(T), out.data());
  return out;
}

template <class T>
void check_warps(int width) {
  const std::vector<T> out = run_warps<T>(width);
  const double tol = sizeof(T) == 8 ? 1e-12 : 2e-6;
  auto at = [&](int item, int warp, int c, int lane) {
    return static_cast<double>(
        out[((static_cast<std::size_t>(item) * kWarps + warp) * kValues + c) * width + lane]);
  };
  for (int i = 0; i < kItems; ++i) {
    for (int l = 0; l < width; ++l) {
      for (int w = 0; w < 4; ++w) {
        const double x = at(i, w, 0, l), y = at(i, w, 1, l), z = at(i, w, 2, l);
        ASSERT_NEAR(x * x + y * y + z * z, 1.0, 4 * tol) << "warp " << w << " item " << i;
        if (w != 1) ASSERT_GE(z, 0.0) << "warp " << w << " item " << i;
      }
      EXPECT_EQ(at(i, 0, 3, l), 1.0);
      EXPECT_EQ(at(i, 1, 3, l), 1.0);
      for (const auto& [w, n] : {std::pair{2, 1.0}, std::pair{3, 2.5}}) {
        const double f = at(i, w, 3, l) * std::pow(at(i, w, 2, l), n);
        ASSERT_NEAR(f / (2 * M_PI / (n + 1)), 1.0, 8 * tol) << "cosine " << n << " item " << i;
      }
      const double a = at(i, 4, 0, l), b = at(i, 4, 1, l), c = at(i, 4, 2, l);
      ASSERT_TRUE(a >= 0 && b >= 0 && c >= 0 && a + b + c <= 1) << "simplex item " << i;
      EXPECT_EQ(at(i, 4, 3, l), 1.0);
    }
  }
}

class WarpsDevice : public ::testing::TestWithParam<std::tuple<int, bool>> {};

TEST_P(WarpsDevice, SeveralInOneProgram) {
  const auto [width, dbl] = GetParam();
  if (dbl)
    check_warps<double>(width);
  else
    check_warps<float>(width);
}

INSTANTIATE_TEST_SUITE_P(Lanes, WarpsDevice,
                         ::testing::Values(std::tuple{1, false}, std::tuple{16, false},
                                           std::tuple{1, true}, std::tuple{8, true}),
                         [](const auto& info) {
                           return (std::get<1>(info.param) ? "double" : "single") +
                                  std::to_string(std::get<0>(info.param));
                         });

}  // namespace
}  // namespace strata
