// The tests' tessellated sphere (support/sphere_mesh.hpp): its size, its
// vertices on the sphere, closed and facing out; and its OBJ text.
#include "sphere_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <utility>

namespace strata::test {
namespace {

TEST(SphereMesh, HasTheFewestRingsThatGiveTheTrianglesAskedFor) {
  for (std::size_t asked : {1u, 8u, 9u, 1000u, 100000u}) {
    const Mesh m = uv_sphere(1.0, asked);
    // n rings: 2 poles and n - 1 rings of 2n vertices, 4 n (n - 1) triangles.
    std::size_t n = 2;
    while (2 + (n - 1) * 2 * n < m.positions.size()) ++n;
    ASSERT_EQ(m.positions.size(), 2 + (n - 1) * 2 * n);
    EXPECT_EQ(m.triangles.size(), 4 * n * (n - 1));
    EXPECT_GE(m.triangles.size(), asked);
    if (n > 2) EXPECT_LT(4 * (n - 1) * (n - 2), asked);
  }
}

TEST(SphereMesh, VerticesLieOnTheSphere) {
  const Mesh m = uv_sphere(2.5, 5000);
  for (const auto& p : m.positions) {
    const double r = std::sqrt(double(p[0]) * p[0] + double(p[1]) * p[1] + double(p[2]) * p[2]);
    EXPECT_NEAR(r, 2.5, 1e-6);
  }
}

TEST(SphereMesh, IsClosedAndFacesOut) {
  const Mesh m = uv_sphere(1.0, 2000);
  // Closed and consistently oriented: each directed edge once, and its
  // reverse once.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
  for (const auto& [e, count] : edges) {
    EXPECT_EQ(count, 1);
    EXPECT_EQ(edges.count({e.second, e.first}), 1u);
  }
  // Outward: the normal (v1 - v0) x (v2 - v0) points away from the centre.
  for (const auto& t : m.triangles) {
    const auto &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                         u[0] * v[1] - u[1] * v[0]};
    EXPECT_GT(
        n[0] * (a[0] + b[0] + c[0]) + n[1] * (a[1] + b[1] + c[1]) + n[2] * (a[2] + b[2] + c[2]), 0);
  }
}

TEST(SphereMesh, WritesObjText) {
  const Mesh m = uv_sphere(1.0, 8);
  const auto path = std::filesystem::temp_directory_path() / "strata_sphere_mesh_test.obj";
  write_obj(m, path);
  std::ifstream in(path);
  std::string line;
  std::size_t v = 0, f = 0;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      float x, y, z;
      ASSERT_TRUE(s >> x >> y >> z) << line;
      EXPECT_EQ(x, m.positions[v][0]);
      EXPECT_EQ(y, m.positions[v][1]);
      EXPECT_EQ(z, m.positions[v][2]);
      ++v;
    } else {
      ASSERT_EQ(tag, "f") << line;
      std::uint32_t a, b, c;
      ASSERT_TRUE(s >> a >> b >> c) << line;
      EXPECT_EQ(a, m.triangles[f][0] + 1);
      EXPECT_EQ(b, m.triangles[f][1] + 1);
      EXPECT_EQ(c, m.triangles[f][2] + 1);
      ++f;
    }
  }
  EXPECT_EQ(v, m.positions.size());
  EXPECT_EQ(f, m.triangles.size());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace strata::test
