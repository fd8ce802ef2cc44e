// Render jobs on the device, through the whole kind (scene layout, kernel,
// pass loop, result): scenes with closed-form images, error bars that hold,
// and bits that do not depend on how the work is cut.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "render/image_reduction.hpp"
#include "scene/mesh.hpp"
#include "sphere_mesh.hpp"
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

Result render(const Job& job, std::size_t wg = 0,
              SurfaceQueries queries = SurfaceQueries::ByScene) {
  auto pj = prepare_render(test::device(), test::cache(), job, wg, queries);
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

namespace strata {
namespace {

Material of_type(const std::string& name, Material::Type type, double rho = 1, double ior = 1.5) {
  Material m;
  m.name = name;
  m.type = type;
  m.reflectance = {rho, rho, rho};
  m.ior = ior;
  return m;
}

// A perfect mirror and a clear glass sphere in the furnace neither add nor
// take light: every pixel shows the background. The mirror does so on
// every sample; glass chooses between reflection and refraction by their
// Fresnel weights and roulette ends its long internal paths, so only its
// mean is exact.
TEST(Render, MirrorAndGlassSpheresInTheFurnaceConserveEnergy) {
  const double L = 2.0;
  Render mirror = furnace(1, L, 8);
  mirror.materials = {of_type("mirror", Material::Type::Mirror, 1.0)};
  const Result m = render(render_job(mirror, 8));
  for (float v : m.image->mean) EXPECT_NEAR(v, L, 1e-5);

  Render glass = furnace(1, L, 8);
  glass.materials = {of_type("glass", Material::Type::Dielectric, 1, 1.5)};
  const Result g = render(render_job(glass, 512));
  const double z = (g.estimate.estimate - L) / g.estimate.standard_error;
  EXPECT_LT(std::abs(z), 4) << g.estimate.estimate << " +- " << g.estimate.standard_error;
  EXPECT_GT(g.estimate.standard_error, 0);  // not trivially exact: the paths differ
}

// A diffuse sphere lit by a small emitting sphere, seen against a dim
// background: direct light, shadows, bounces and edges.
Render lit_scene(int size = 16) {
  Render r = furnace(0.7, 0.2, size);
  r.max_depth = 8;
  Shape light = sphere(0, 0.25, {20, 18, 12});
  light.center = {1.5, 1.5, 1.5};  // out of the camera's view: seen only by its light
  r.shapes.push_back(light);
  return r;
}

// The variance of a pixel's mean falls as 1/spp, and its mean does not
// move with spp: over the image, the summed variance at 16 spp is four
// times that at 64 (to 10%, a spread the 256 pixels' estimates allow), and
// the two images' means agree within 4 of their combined errors.
TEST(Render, VarianceOfTheMeanFallsAsOneOverSpp) {
  const Result a = render(render_job(lit_scene(), 16, Sampler::Plain, 3));
  const Result b = render(render_job(lit_scene(), 64, Sampler::Plain, 4));
  double va = 0, vb = 0;
  for (float v : a.image->variance) va += v;
  for (float v : b.image->variance) vb += v;
  EXPECT_NEAR(va / vb, 4.0, 0.4);
  const double se = std::hypot(a.estimate.standard_error, b.estimate.standard_error);
  EXPECT_LT(std::abs(a.estimate.estimate - b.estimate.estimate), 4 * se);
}

// Over independent seeds, the image means spread as their reported
// standard errors say: the mean of ((x_k - mean) / sigma_k)^2, times
// K / (K - 1), lies in [0.5, 1.6] (chi^2 on 31 degrees of freedom over 31
// does with probability above 97%).
TEST(Render, ReportedErrorOfTheImageMeanIsHonestOverSeeds) {
  const int K = 32;
  std::vector<double> x, s;
  for (int k = 0; k < K; ++k) {
    const Result r = render(render_job(lit_scene(16), 64, Sampler::Plain, 100 + k));
    x.push_back(r.estimate.estimate);
    s.push_back(r.estimate.standard_error);
  }
  double mean = 0;
  for (double v : x) mean += v / K;
  double chi2 = 0;
  for (int k = 0; k < K; ++k) chi2 += (x[k] - mean) * (x[k] - mean) / (s[k] * s[k]);
  chi2 /= (K - 1);
  EXPECT_GT(chi2, 0.5);
  EXPECT_LT(chi2, 1.6);
}

// The actual error of the pixels (their spread over seeds, summed over the
// image) is lower with stratified and Sobol' points than with independent
// ones.
TEST(Render, StratifiedAndSobolPixelsSpreadLessThanIndependent) {
  const int K = 8;
  auto spread = [&](Sampler s) {
    std::vector<std::vector<float>> images;
    for (int k = 0; k < K; ++k)
      images.push_back(render(render_job(lit_scene(), 16, s, 200 + k)).image->mean);
    double total = 0;
    for (std::size_t i = 0; i < images[0].size(); ++i) {
      double m = 0, m2 = 0;
      for (int k = 0; k < K; ++k) m += images[k][i] / K;
      for (int k = 0; k < K; ++k) m2 += (images[k][i] - m) * (images[k][i] - m);
      total += m2 / (K - 1);
    }
    return total;
  };
  const double independent = spread(Sampler::Plain);
  const double stratified = spread(Sampler::Stratified);
  const double sobol = spread(Sampler::Sobol);
  EXPECT_LT(stratified, 0.8 * independent) << stratified << " vs " << independent;
  EXPECT_LT(sobol, 0.8 * independent) << sobol << " vs " << independent;
}

// Adaptive sampling: a pixel stops once its relative standard error meets
// the target (after min_spp samples), so the background's pixels, which
// have none, stop at min_spp, lit ones take more, and the bits are still
// those of any other cut into passes.
TEST(Render, AdaptivePixelsStopAtTheirTarget) {
  Job j = render_job(lit_scene(), 512, Sampler::Plain, 5, 8);
  j.target_rel = 0.05;
  j.render().min_spp = 16;
  const Result r = render(j);
  const Image& img = *r.image;
  std::uint32_t least = UINT32_MAX, most = 0;
  for (std::size_t p = 0; p < img.spp.size(); ++p) {
    least = std::min(least, img.spp[p]);
    most = std::max(most, img.spp[p]);
    if (img.spp[p] < 512) {
      // Stopped early: it met the target on its radiance (the channels' mean).
      const double m = (img.mean[3 * p] + img.mean[3 * p + 1] + img.mean[3 * p + 2]) / 3;
      const double v = img.variance[3 * p] + img.variance[3 * p + 1] + img.variance[3 * p + 2];
      EXPECT_LE(std::sqrt(v) / 3, 0.05 * m * 1.5 + 1e-12) << "pixel " << p;
    }
  }
  EXPECT_EQ(least, 16u);
  EXPECT_GT(most, 16u);
  EXPECT_GT(img.converged, 0u);
  Job k = j;
  k.batch = 100;
  EXPECT_EQ(render(k).image->spp, img.spp);
  EXPECT_EQ(render(k).image->mean, img.mean);
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

// Shards split the rows: each runs every pass over its own, and the image
// joined from their saved states has the bits of the whole run.
TEST(Render, RowShardsJoinToTheBitsOfTheWholeImage) {
  Render r = lit_scene(12);
  r.height = 10;
  const Job j = render_job(r, 8, Sampler::Sobol, 9, 3);
  const Result whole = render(j);
  auto pj = prepare_render(test::device(), test::cache(), j, 0);
  std::vector<nlohmann::json> saved;
  for (std::uint64_t i = 0; i < 3; ++i) {
    auto part = pj->tally_shard(Shard{i, 3});
    ASSERT_TRUE(part);
    auto red = part->start();
    part->run(0, part->batches(), *red, {});
    saved.push_back(red->save());
  }
  const Result joined = render_result(j, *render_join(j, saved));
  EXPECT_EQ(joined.image->mean, whole.image->mean);
  EXPECT_EQ(joined.image->variance, whole.image->variance);
  EXPECT_EQ(joined.estimate.estimate, whole.estimate.estimate);
  std::swap(saved[0], saved[1]);
  EXPECT_THROW(render_join(j, saved), std::runtime_error);
  saved.pop_back();
  EXPECT_THROW(render_join(j, saved), std::runtime_error);
}

// A checkpoint's saved state reads back to the same bits, and a run that
// goes on from it ends where an unbroken one does.
TEST(Render, ResumingFromASavedStateGivesTheSameBits) {
  const Job j = render_job(lit_scene(8), 12, Sampler::Stratified, 2, 2);
  const Result whole = render(j);
  auto pj = prepare_render(test::device(), test::cache(), j, 0);
  auto red = pj->start();
  pj->run(0, 2, *red, {});
  auto back = pj->restore(red->save());
  pj->run(2, pj->batches(), *back, {});
  EXPECT_EQ(pj->result(*back).image->mean, whole.image->mean);
}

// A pass runs in launches of a few samples per pixel; a stop after one of
// them leaves the pass unmerged (the reduction as it was), and running the
// pass again from there ends on the bits of an unbroken run.
TEST(Render, AStopInsideAPassLeavesItUnmergedAndARerunGivesTheSameBits) {
  const Job j = render_job(lit_scene(8), 24, Sampler::Stratified, 2, 12);
  const Result whole = render(j);
  auto pj = prepare_render(test::device(), test::cache(), j, 0);
  auto red = pj->start();
  pj->run(0, 1, *red, {});
  const nlohmann::json after_first = red->save();
  int launches = 0;
  std::uint64_t seen = 0;
  BatchHooks stop_at_once;
  stop_at_once.launch = [&](std::uint64_t done, std::uint64_t) {
    seen = done;
    return ++launches > 1;
  };
  EXPECT_EQ(pj->run(1, pj->batches(), *red, stop_at_once), 1u);
  EXPECT_EQ(launches, 1) << "the hooks saw no launch inside the pass";
  EXPECT_GT(seen, 0u);
  EXPECT_LT(seen, 8u * 8 * 12) << "the first launch was the whole pass";
  EXPECT_EQ(red->merged(), 1u);
  EXPECT_EQ(red->save(), after_first);
  EXPECT_EQ(pj->run(1, pj->batches(), *red, {}), 2u);
  EXPECT_EQ(pj->result(*red).image->mean, whole.image->mean);
  EXPECT_EQ(pj->result(*red).image->variance, whole.image->variance);
}

}  // namespace
}  // namespace strata

#include <fstream>
#include <sstream>

#include "scene/mesh.hpp"
#include "sphere_mesh.hpp"

namespace strata {
namespace {

std::string cornell_text(int size, int spp) {
  std::ifstream in(std::string(STRATA_SOURCE_DIR) + "/configs/cornell.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string t = ss.str();
  auto set = [&](const std::string& from, const std::string& to) {
    const auto at = t.find(from);
    if (at != std::string::npos) t.replace(at, from.size(), to);
  };
  set("width = 256", "width = " + std::to_string(size));
  set("height = 256", "height = " + std::to_string(size));
  set("spp = 256", "spp = " + std::to_string(spp));
  return t;
}

// The Cornell box with next-event estimation and MIS, and with BSDF
// sampling alone: the same image within their errors (the image means
// within 4 combined standard errors), MIS with the lower variance, and no
// NaN or Inf path anywhere.
TEST(Render, CornellBoxAgreesWithAndWithoutNeeWhileMisHasLessVariance) {
  Job mis = test::job_from_toml(cornell_text(32, 128));
  mis.sampler = Sampler::Plain;
  Job bsdf = mis;
  bsdf.render().nee = false;
  bsdf.seed = 2;
  const Result a = render(mis), b = render(bsdf);
  const double se = std::hypot(a.estimate.standard_error, b.estimate.standard_error);
  EXPECT_LT(std::abs(a.estimate.estimate - b.estimate.estimate), 4 * se)
      << a.estimate.estimate << " vs " << b.estimate.estimate << " +- " << se;
  for (int c = 0; c < 3; ++c) {
    const double sc = std::hypot(a.image->standard_error_rgb[c], b.image->standard_error_rgb[c]);
    EXPECT_LT(std::abs(a.image->mean_rgb[c] - b.image->mean_rgb[c]), 4 * sc) << "channel " << c;
  }
  // Per pixel: pixels that see the light's edge vary alike in both (their
  // camera samples decide), so compare the typical pixel, the median ratio.
  std::vector<double> ratio;
  for (std::size_t i = 0; i < a.image->variance.size(); ++i)
    if (b.image->variance[i] > 0) ratio.push_back(a.image->variance[i] / b.image->variance[i]);
  std::nth_element(ratio.begin(), ratio.begin() + ratio.size() / 2, ratio.end());
  EXPECT_LT(ratio[ratio.size() / 2], 0.1);
  EXPECT_EQ(a.image->nonfinite, 0u);
  EXPECT_EQ(b.image->nonfinite, 0u);
  for (float v : a.image->mean) EXPECT_TRUE(std::isfinite(v) && v >= 0);
}

// A sphere of 100k triangles in the furnace: inscribed and convex, so its
// pixels show exactly rho L as the analytic sphere's do; lit by a small
// light, its image agrees with the analytic sphere's within their errors
// and the facets' departure from the sphere (a few parts in 10^4).
TEST(Render, AHundredThousandTriangleSphereRendersAsTheSphere) {
  // Through an OBJ file, as a config's mesh comes.
  const std::string obj = ::testing::TempDir() + "/strata_sphere_100k.obj";
  test::write_obj(test::uv_sphere(1.0, 100000), obj);
  auto mesh = std::make_shared<Mesh>(read_obj(obj));
  std::remove(obj.c_str());
  ASSERT_GE(mesh->triangles.size(), 100000u);
  auto with_mesh = [&](Render r) {
    r.shapes[0].type = Shape::Type::Mesh;
    r.shapes[0].mesh = mesh;
    return r;
  };
  const double rho = 0.6, L = 1.5;
  const Result exact = render(render_job(furnace(rho, L), 4));
  const Result faceted = render(render_job(with_mesh(furnace(rho, L)), 4));
  const Image& e = *exact.image;
  const Image& f = *faceted.image;
  int same = 0;
  for (std::size_t p = 0; p < e.spp.size(); ++p)
    if (std::abs(e.mean[3 * p] - rho * L) < 1e-6 && e.variance[3 * p] == 0) {
      EXPECT_NEAR(f.mean[3 * p], rho * L, 1e-6) << "pixel " << p;
      ++same;
    }
  EXPECT_GT(same, 0);

  const Result a = render(render_job(lit_scene(), 256, Sampler::Plain, 11));
  const Result b = render(render_job(with_mesh(lit_scene()), 256, Sampler::Plain, 12));
  const double se = std::hypot(a.estimate.standard_error, b.estimate.standard_error);
  EXPECT_LT(std::abs(a.estimate.estimate - b.estimate.estimate),
            4 * se + 1e-3 * a.estimate.estimate)
      << a.estimate.estimate << " vs " << b.estimate.estimate << " +- " << se;
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

// configs/cornell.toml at another size, spp and sampler: rectangles, cubes
// and an area light.
Job cornell(int width, int height, std::uint64_t spp, Sampler sampler, std::uint64_t seed,
            std::uint64_t per_pass) {
  std::ifstream in(std::filesystem::path(STRATA_SOURCE_DIR) / "configs" / "cornell.toml");
  std::ostringstream text;
  text << in.rdbuf();
  Job j = test::job_from_toml(text.str());
  j.render().width = width;
  j.render().height = height;
  j.samples = spp;
  j.batch = per_pass;
  j.sampler = sampler;
  j.seed = seed;
  return j;
}

const SurfaceQueries kBothQueries[] = {SurfaceQueries::BruteForce, SurfaceQueries::Bvh};

// Brute force (the rooms's rectangles as parallelograms, the cubes as
// boxes) and the BVH over their triangles meet the same surfaces, so with
// the same uniforms they trace the same paths: the images agree but for
// the odd pixel where rounding sends a path another way.
TEST(Render, CornellBoxThroughPatchesAndBoxesMatchesTheBvh) {
  const Job j = cornell(32, 32, 16, Sampler::Stratified, 3, 4);
  const Result a = render(j, 0, SurfaceQueries::BruteForce);
  const Result b = render(j, 0, SurfaceQueries::Bvh);
  int apart = 0;
  for (std::size_t i = 0; i < a.image->mean.size(); ++i)
    if (std::abs(a.image->mean[i] - b.image->mean[i]) > 1e-4f * (1 + b.image->mean[i])) ++apart;
  EXPECT_LE(apart, 6) << "of " << a.image->mean.size();
  const double se = std::hypot(a.estimate.standard_error, b.estimate.standard_error);
  EXPECT_LT(std::abs(a.estimate.estimate - b.estimate.estimate), se);
  EXPECT_GT(a.estimate.estimate, 0.1);
}

// The bits of a scene of triangles and boxes do not depend on the passes,
// the work-group size or the shards either, whichever way the kernel meets
// the surfaces: 24 x 20 pixels are 30 work-items of 16, none of them cut
// by a shard's rows at a multiple of 16.
TEST(Render, CornellBoxSameBitsWhateverThePassesWorkGroupsOrShards) {
  for (SurfaceQueries q : kBothQueries) {
    const int how = static_cast<int>(q);
    for (Sampler s : {Sampler::Plain, Sampler::Stratified}) {
      const Job j = cornell(24, 20, 8, s, 11, 8);
      const Result a = render(j, 0, q);
      Job k = j;
      k.batch = 3;
      const Result b = render(k, 4, q);
      k.batch = 1;
      const Result c = render(k, 1, q);
      EXPECT_EQ(a.image->mean, b.image->mean) << to_string(s) << " " << how;
      EXPECT_EQ(a.image->variance, b.image->variance) << to_string(s) << " " << how;
      EXPECT_EQ(a.image->mean, c.image->mean) << to_string(s) << " " << how;

      auto pj = prepare_render(test::device(), test::cache(), j, 0, q);
      std::vector<nlohmann::json> saved;
      for (std::uint64_t i = 0; i < 3; ++i) {
        auto part = pj->tally_shard(Shard{i, 3});
        auto red = part->start();
        part->run(0, part->batches(), *red, {});
        saved.push_back(red->save());
      }
      const Result joined = render_result(j, *render_join(j, saved));
      EXPECT_EQ(joined.image->mean, a.image->mean) << to_string(s) << " " << how;
    }
  }
}

// Brute force for a small scene, the BVH for a big mesh: by the scene.
TEST(Render, SmallScenesGoByBruteForceAndBigMeshesThroughTheBvh) {
  const Job small = cornell(16, 16, 4, Sampler::Plain, 1, 4);
  EXPECT_NE(prepare_render(test::device(), test::cache(), small, 0)->describe().find("every surface"),
            std::string::npos);
  Job big = small;
  Shape ball;
  ball.type = Shape::Type::Mesh;
  ball.mesh = std::make_shared<Mesh>(test::uv_sphere(0.3, 1000));
  big.render().shapes.push_back(ball);
  auto pj = prepare_render(test::device(), test::cache(), big, 0);
  EXPECT_NE(pj->describe().find("BVH"), std::string::npos) << pj->describe();
  auto red = pj->start();
  pj->run(0, pj->batches(), *red, {});
  const Result r = pj->result(*red);
  EXPECT_GT(r.estimate.estimate, 0.05);
  EXPECT_EQ(r.image->nonfinite, 0u);
}

// A cube is convex, so in the furnace every path that meets it leaves to
// the background after one bounce: its pixels show exactly rho L, with no
// variance, through its box or its triangles.
TEST(Render, WhiteFurnaceThroughACubeShowsAlbedoTimesBackground) {
  const double rho = 0.6, L = 1.5;
  Render r = furnace(rho, L);
  Shape cube;
  cube.type = Shape::Type::Cube;
  cube.material = 0;
  cube.transform.m = {0.6, 0, 0, 0, 0, 0.5, 0.3, 0, 0, -0.3, 0.5, 0};  // turned about x
  r.shapes = {cube};
  for (SurfaceQueries q : kBothQueries) {
    const Result res = render(render_job(r, 8), 0, q);
    const Image& img = *res.image;
    int on_cube = 0;
    for (std::size_t p = 0; p < img.spp.size(); ++p) {
      const int x = static_cast<int>(p % img.width), y = static_cast<int>(p / img.width);
      if (std::abs(x - 7.5) < 2 && std::abs(y - 7.5) < 2) {
        ++on_cube;
        EXPECT_NEAR(img.mean[3 * p], rho * L, 1e-6) << static_cast<int>(q);
        EXPECT_LT(img.variance[3 * p], 1e-12);
      }
    }
    EXPECT_GT(on_cube, 0);
    EXPECT_EQ(img.nonfinite, 0u);
  }
}

// The same through a cube: a mirror cube shows the background on every
// sample, and a glass one in the mean, its paths meeting the box from
// inside after each refraction in.
TEST(Render, MirrorAndGlassCubesInTheFurnaceConserveEnergy) {
  const double L = 2.0;
  Shape cube;
  cube.type = Shape::Type::Cube;
  cube.transform.m = {0.5, 0, 0.3, 0, 0, 0.6, 0, 0, -0.3, 0, 0.5, 0};  // turned about y
  for (SurfaceQueries q : kBothQueries) {
    Render mirror = furnace(1, L, 8);
    mirror.materials = {of_type("mirror", Material::Type::Mirror, 1.0)};
    mirror.shapes = {cube};
    const Result m = render(render_job(mirror, 8), 0, q);
    for (float v : m.image->mean) EXPECT_NEAR(v, L, 1e-5) << static_cast<int>(q);

    Render glass = furnace(1, L, 8);
    glass.materials = {of_type("glass", Material::Type::Dielectric, 1, 1.5)};
    glass.shapes = {cube};
    const Result g = render(render_job(glass, 512), 0, q);
    const double z = (g.estimate.estimate - L) / g.estimate.standard_error;
    EXPECT_LT(std::abs(z), 4) << g.estimate.estimate << " +- " << g.estimate.standard_error;
    EXPECT_GT(g.estimate.standard_error, 0);
  }
}

}  // namespace
}  // namespace strata
