// Render jobs on the device, through the whole kind (scene layout, kernel,
// pass loop, result): scenes with closed-form images, error bars that hold,
// and bits that do not depend on how the work is cut.
#include <gtest/gtest.h>

#include <cmath>

#include "render/image_reduction.hpp"
#include "render/render_job.hpp"
#include "strata/result.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

Material diffuse(const std::string& name, double rho, bool two_sided = false) {
  Material m;
  m.name = name;
  m.type = Material::Type::Diffuse;
  m.reflectance = {rho, rho, rho};
  m.two_sided = two_sided;
  return m;
}

Shape sphere(int material, double radius, Vec3 emission = {0, 0, 0}, bool flip = false) {
  Shape s;
  s.type = Shape::Type::Sphere;
  s.material = material;
  s.radius = radius;
  s.emission = emission;
  s.flip_normals = flip;
  return s;
}

Job render_job(Render r, std::uint64_t spp, Sampler sampler = Sampler::Plain,
               std::uint64_t seed = 1, std::uint64_t per_pass = 4) {
  Job j;
  j.name = "render";
  j.type = "render";
  j.samples = spp;
  j.batch = per_pass;
  j.sampler = sampler;
  j.seed = seed;
  j.kind = std::move(r);
  return j;
}

Result render(const Job& job, std::size_t wg = 0) {
  auto pj = prepare_render(test::device(), test::cache(), job, wg);
  pj->warm_up();
  auto red = pj->start();
  pj->run(0, pj->batches(), *red, {});
  return pj->result(*red);
}

// A sphere of albedo rho at the origin, the camera at distance 4 seeing all
// of it, a uniform background of radiance L.
Render furnace(double rho, double L, int size = 16) {
  Render r;
  r.width = r.height = size;
  r.max_depth = -1;
  r.camera.origin = {0, 0, 4};
  r.camera.fov = 40;
  r.background = {L, L, L};
  r.materials = {diffuse("grey", rho)};
  r.shapes = {sphere(0, 1)};
  return r;
}

TEST(Render, WhiteFurnaceShowsAlbedoTimesBackgroundWithNoVariance) {
  const double rho = 0.6, L = 1.5;
  const Result res = render(render_job(furnace(rho, L), 8));
  ASSERT_TRUE(res.image);
  const Image& img = *res.image;
  int on_sphere = 0;
  for (std::size_t p = 0; p < img.spp.size(); ++p) {
    EXPECT_EQ(img.spp[p], 8u);
    for (int c = 0; c < 3; ++c) {
      const float v = img.mean[3 * p + c];
      // Each pixel sees the sphere, the background, or both at its edge.
      EXPECT_GE(v, rho * L * (1 - 1e-6));
      EXPECT_LE(v, L * (1 + 1e-6));
    }
    // The centre pixels see the sphere alone: exactly rho L, every sample.
    const int x = static_cast<int>(p % img.width), y = static_cast<int>(p / img.width);
    if (std::abs(x - 7.5) < 3 && std::abs(y - 7.5) < 3) {
      ++on_sphere;
      EXPECT_NEAR(img.mean[3 * p], rho * L, 1e-6);
      EXPECT_LT(img.variance[3 * p], 1e-12);
    }
  }
  EXPECT_GT(on_sphere, 0);
  EXPECT_EQ(img.nonfinite, 0u);
}

// Inside a closed sphere of albedo rho emitting Le inward, every path sees
// Le at each vertex, carried by rho^k: the radiance is Le / (1 - rho).
TEST(Render, InsideAnEmittingSphereTheRadianceIsLeOverOneMinusRho) {
  const double rho = 0.5, Le = 1.0;
  Render r;
  r.width = r.height = 8;
  r.max_depth = -1;
  r.camera.origin = {0, 0, 0};
  r.camera.target = {0, 0, -1};
  r.camera.fov = 60;
  r.materials = {diffuse("wall", rho)};
  r.shapes = {sphere(0, 1, {Le, Le, Le}, /*flip=*/true)};
  for (bool nee : {true, false}) {
    r.nee = nee;
    const Result res = render(render_job(r, 256));
    const double exact = Le / (1 - rho);
    const double z = (res.estimate.estimate - exact) / res.estimate.standard_error;
    EXPECT_LT(std::abs(z), 4) << "nee " << nee << ": " << res.estimate.estimate << " +- "
                              << res.estimate.standard_error;
  }
}

TEST(Render, SameSeedSameBitsWhateverThePassesOrWorkGroups) {
  Render r = furnace(0.5, 1.0);
  Shape light = sphere(0, 0.3, {4, 4, 4});
  light.center = {1.5, 1.5, 0};
  r.shapes.push_back(light);
  r.max_depth = 6;
  for (Sampler s : {Sampler::Plain, Sampler::Stratified, Sampler::Sobol}) {
    const Result a = render(render_job(r, 16, s, 7, 16), 0);
    const Result b = render(render_job(r, 16, s, 7, 3), 8);
    const Result c = render(render_job(r, 16, s, 7, 1), 1);
    EXPECT_EQ(a.image->mean, b.image->mean) << to_string(s);
    EXPECT_EQ(a.image->variance, b.image->variance) << to_string(s);
    EXPECT_EQ(a.image->mean, c.image->mean) << to_string(s);
    const Result other = render(render_job(r, 16, s, 8, 16));
    EXPECT_NE(a.image->mean, other.image->mean) << to_string(s);
  }
}

}  // namespace
}  // namespace strata
