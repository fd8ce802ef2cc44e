// The render scene's buffers on the host (src/render/scene_data.cpp): the
// patches that brute force tests, and the boxes of cubes.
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

// The Cornell box's five walls and light are parallelograms, and its two
// cubes boxes whose maps send their triangles' vertices to the surface of
// [-1, 1]^3.
TEST(SceneData, CornellBoxIsSixParallelogramsAndTwoBoxes) {
  const SceneData d = scene_data(cornell());
  EXPECT_EQ(d.nplain, 6u);
  EXPECT_EQ(d.nboxes(), 2u);
  EXPECT_EQ(d.npatches(), 6u + 12);
  for (std::uint32_t i = 0; i < d.nplain; ++i) EXPECT_EQ(d.patches[16 * i + 12], 2.0f);
  for (std::uint32_t b = 0; b < d.nboxes(); ++b) {
    const float* m = &d.boxes[16 * b];
    std::int32_t first;
    std::memcpy(&first, &m[12], 4);
    EXPECT_EQ(first, static_cast<std::int32_t>(d.nplain + 6 * b));
    std::int32_t shape;
    std::memcpy(&shape, &d.patches[16 * first + 13], 4);
    int seen = 0;
    for (std::uint32_t i = 0; i < d.ntris(); ++i) {
      if (d.tri_shape[i] != shape) continue;
      ++seen;
      for (int k = 0; k < 3; ++k) {
        float v[3];
        for (int a = 0; a < 3; ++a)
          v[a] = d.tris[12 * i + a] + (k ? d.tris[12 * i + 4 * k + a] : 0);
        const float x = dot4(m, v), y = dot4(m + 4, v), z = dot4(m + 8, v);
        EXPECT_NEAR(std::max({std::abs(x), std::abs(y), std::abs(z)}), 1, 1e-5);
      }
    }
    EXPECT_EQ(seen, 12);
  }
}

}  // namespace
}  // namespace strata
