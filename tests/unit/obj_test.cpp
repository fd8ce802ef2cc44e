// read_obj: OBJ polygons fanned into triangles, relative indices, and each
// malformed file refused with the line at fault.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scene/mesh.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;

// In a folder of the test's own: ctest runs tests side by side.
fs::path write_obj(const std::string& name, const std::string& text) {
  const fs::path d = fs::path(::testing::TempDir()) / "strata_obj_test" /
                     ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::create_directories(d);
  std::ofstream(d / name, std::ios::binary) << text;
  return d / name;
}

// The problem read_obj reports for `text`: its line and its reason.
MeshError error_of(const std::string& text) {
  try {
    read_obj(write_obj("bad.obj", text));
  } catch (const MeshError& e) {
    return e;
  }
  ADD_FAILURE() << "no MeshError for:\n" << text;
  return MeshError(-1, "");
}

const char* kCube = R"(# the cube [-1,1]^3, one quad per side
o cube
v -1 -1 -1
v  1 -1 -1
v  1  1 -1
v -1  1 -1
v -1 -1  1
v  1 -1  1
v  1  1  1
v -1  1  1
vn 0 0 1
f 5//1 6//1 7//1 8//1
f 2 1 4 3
f 1 5 8 4
f 6 2 3 7
f 4 8 7 3
f 1 2 6 5
)";

TEST(Obj, CubeOfQuadsGivesTwelveTriangles) {
  const Mesh m = read_obj(write_obj("cube.obj", kCube));
  ASSERT_EQ(m.positions.size(), 8u);
  ASSERT_EQ(m.triangles.size(), 12u);
  EXPECT_EQ(m.positions[6], (std::array<float, 3>{1, 1, 1}));
  // The first quad, 5 6 7 8, fanned from its first vertex.
  EXPECT_EQ(m.triangles[0], (std::array<std::uint32_t, 3>{4, 5, 6}));
  EXPECT_EQ(m.triangles[1], (std::array<std::uint32_t, 3>{4, 6, 7}));
  for (const auto& t : m.triangles)
    for (std::uint32_t v : t) EXPECT_LT(v, 8u);
}

TEST(Obj, PolygonsFanFromTheirFirstVertex) {
  const Mesh m = read_obj(write_obj("pentagon.obj",
                                    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0.5 2 0\nv 0 1 0\n"
                                    "f 1 2 3 4 5\n"));
  ASSERT_EQ(m.triangles.size(), 3u);
  EXPECT_EQ(m.triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(m.triangles[2], (std::array<std::uint32_t, 3>{0, 3, 4}));
}

TEST(Obj, NegativeIndicesCountBackFromTheLastVertex) {
  const Mesh m = read_obj(write_obj("relative.obj",
                                    "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n"
                                    "v 0 0 1\nv 1 0 1\nv 0 1 1\nf -1/1 -2 -3\nvt 0 0\n"));
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.triangles[0], (std::array<std::uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (std::array<std::uint32_t, 3>{5, 4, 3}));
}

TEST(Obj, MissingFileSaysSo) {
  try {
    read_obj(fs::path(::testing::TempDir()) / "strata_obj_test" / "none" / "none.obj");
    FAIL() << "expected a MeshError";
  } catch (const MeshError& e) {
    EXPECT_EQ(e.line, 0);
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
}

TEST(Obj, MalformedVertexLineHasItsLine) {
  const MeshError e = error_of("# a comment\nv 0 0 0\nv 1 abc 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(e.line, 3);
  EXPECT_NE(std::string(e.what()).find("'abc'"), std::string::npos) << e.what();
  EXPECT_EQ(error_of("v 0 0 0\nv 1 0\n").line, 2);
}

TEST(Obj, MalformedFaceLineHasItsLine) {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  MeshError e = error_of(v + "f 1 2 x\n");
  EXPECT_EQ(e.line, 4);
  EXPECT_NE(std::string(e.what()).find("not a face vertex"), std::string::npos) << e.what();
  e = error_of(v + "f 1 2\n");
  EXPECT_EQ(e.line, 4);
  EXPECT_NE(std::string(e.what()).find("at least three"), std::string::npos) << e.what();
  e = error_of(v + "\nf 0 1 2\n");
  EXPECT_EQ(e.line, 5);
  EXPECT_NE(std::string(e.what()).find("start at 1"), std::string::npos) << e.what();
  e = error_of(v + "f 1 2 -4\n");
  EXPECT_EQ(e.line, 4);
  EXPECT_NE(std::string(e.what()).find("counts back past"), std::string::npos) << e.what();
}

TEST(Obj, FaceIndexOutOfRangeIsRefused) {
  const MeshError e = error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\nv 1 1 1\n");
  EXPECT_EQ(e.line, 5);
  EXPECT_NE(std::string(e.what()).find("vertex 9"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("defines 4"), std::string::npos) << e.what();
}

TEST(Obj, NoTrianglesIsAnError) {
  const MeshError e = error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n");
  EXPECT_EQ(e.line, 0);
  EXPECT_NE(std::string(e.what()).find("no faces"), std::string::npos) << e.what();
  EXPECT_EQ(error_of("").line, 0);
}

}  // namespace
}  // namespace strata
