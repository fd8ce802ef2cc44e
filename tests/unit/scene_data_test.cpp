// The render scene's buffers on the host (src/render/scene_data.cpp): the
// patches that brute force tests.
#include "render/scene_data.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config_support.hpp"

namespace strata {
namespace {

Render cornell() {
  std::ifstream in(std::filesystem::path(STRATA_SOURCE_DIR) / "configs" / "cornell.toml");
  std::ostringstream text;
  text << in.rdbuf();
  return test::job_from_toml(text.str()).render();
}

float dot4(const float* row, const float* p) {
  return row[0] * p[0] + row[1] * p[1] + row[2] * p[2] + row[3];
}

// A patch's rows give a triangle's vertices the coordinates (0, 0), (1, 0)
// and (0, 1) and height 0, and its normal is e1 x e2, of unit length.
TEST(SceneData, TrianglePlanesGiveTheirVerticesTheirCoordinates) {
  const SceneData d = scene_data(cornell());
  ASSERT_EQ(d.ntris(), 36u);
  ASSERT_EQ(d.planes.size(), 16u * 36);
  for (std::uint32_t i = 0; i < d.ntris(); ++i) {
    const float* t = &d.tris[12 * i];
    const float* P = &d.planes[16 * i];
    float v[3][3];
    for (int a = 0; a < 3; ++a) {
      v[0][a] = t[a];
      v[1][a] = t[a] + t[4 + a];
      v[2][a] = t[a] + t[8 + a];
    }
    const float want_u[3] = {0, 1, 0}, want_v[3] = {0, 0, 1};
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(dot4(P, v[k]), want_u[k], 1e-5) << "triangle " << i;
      EXPECT_NEAR(dot4(P + 4, v[k]), want_v[k], 1e-5) << "triangle " << i;
      EXPECT_NEAR(dot4(P + 8, v[k]), 0, 1e-5) << "triangle " << i;
    }
    EXPECT_NEAR(std::hypot(P[8], P[9], P[10]), 1, 1e-6);
    EXPECT_EQ(P[12], 1.0f);  // a triangle's bound on u + v
    EXPECT_EQ(d.tri_shape[i], [&] {
      std::int32_t s;
      std::memcpy(&s, &P[13], 4);
      return s;
    }());
  }
}

// The Cornell box's five walls, its light and its cubes' twelve faces are
// parallelograms.
TEST(SceneData, CornellBoxIsEighteenParallelograms) {
  const SceneData d = scene_data(cornell());
  EXPECT_EQ(d.npatches(), 18u);
  for (std::uint32_t i = 0; i < d.npatches(); ++i) EXPECT_EQ(d.patches[16 * i + 12], 2.0f);
}

}  // namespace
}  // namespace strata
