// The config reader of render jobs: configs/cornell.toml in full, every
// refused case with its file, line, key and reason, meshes and scene files,
// and the resolved description's round trip. Parsing only; no device.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include "scene/mesh.hpp"
#include "strata/config.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;

// A scratch folder of this test's own.
fs::path scratch() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::path(::testing::TempDir()) / "strata_render_config" / info->name();
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The smallest scene, as the [[job]] table holds it (lines 7 to 14 after
// the header of `render`).
const std::string kScene = R"([job.camera]
origin = [0, 0, 4]
target = [0, 0, 0]
[job.materials.white]
type = "diffuse"
[[job.shapes]]
type = "sphere"
material = "white"
)";

// A render job: its header (lines 1 to 6), `keys` from line 7, then the
// scene. `keys` may also add keys to the scene's last shape, which comes
// last.
std::string render(const std::string& keys = "", const std::string& scene = kScene,
                   const std::string& shape_keys = "") {
  return "[[job]]\nname = \"r\"\ntype = \"render\"\nwidth = 16\nheight = 8\nspp = 4\n" + keys +
         scene + shape_keys;
}

// The line on which `text` has `needle` first, from 1.
int line_with(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

std::vector<ConfigIssue> issues_of(const std::string& text, const std::string& file = "t.toml",
                                   const Overrides& ov = {}) {
  std::vector<ConfigIssue> issues;
  parse_config(text, file, ov, issues);
  return issues;
}

// Some issue of `text` has exactly `key`, the line `line` of `file`, and a
// reason with every one of `words`.
void expect_issue(const std::string& text, const std::string& key, int line,
                  const std::vector<std::string>& words, const std::string& config = "t.toml",
                  const std::string& file = "", const Overrides& ov = {}) {
  const auto issues = issues_of(text, config, ov);
  const std::string want_file = file.empty() ? config : file;
  for (const auto& i : issues) {
    if (i.key != key) continue;
    EXPECT_EQ(i.file, want_file) << i.str();
    EXPECT_EQ(i.line, line) << i.str();
    for (const auto& w : words) EXPECT_NE(i.reason.find(w), std::string::npos) << i.str();
    return;
  }
  ADD_FAILURE() << "no issue on " << key << " for:\n"
                << text << (issues.empty() ? "(no issue)" : "got: " + issues[0].str());
}

Job one_job(const std::string& text, const std::string& file = "t.toml", const Overrides& ov = {}) {
  std::vector<ConfigIssue> issues;
  auto jobs = parse_config(text, file, ov, issues);
  for (const auto& i : issues) ADD_FAILURE() << i.str();
  if (jobs.size() != 1) {
    ADD_FAILURE() << "expected one job, got " << jobs.size();
    return Job{};
  }
  return jobs[0];
}

void expect_near(const Vec3& got, const Vec3& want) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], 1e-12) << "axis " << i;
}

void expect_round_trip(const Job& job) {
  const nlohmann::json r = job.resolved();
  for (const Job& back :
       {job_from_resolved(r), job_from_resolved(nlohmann::json::parse(r.dump()))}) {
    EXPECT_EQ(back.resolved(), r) << back.resolved().dump() << "\n" << r.dump();
    EXPECT_EQ(back.hash(), job.hash());
  }
}

const fs::path kCornell = fs::path(STRATA_SOURCE_DIR) / "configs" / "cornell.toml";

TEST(RenderConfig, CornellBoxParses) {
  const Job j = one_job(read(kCornell), kCornell.string());
  ASSERT_TRUE(j.is_render());
  EXPECT_EQ(j.type, "render");
  const Render& r = j.render();
  EXPECT_EQ(r.width, 256);
  EXPECT_EQ(r.height, 256);
  EXPECT_EQ(j.samples, 256u);
  EXPECT_EQ(j.batch, 4u);  // 2^18 samples over 65536 pixels
  EXPECT_EQ(j.sampler, Sampler::Stratified);
  EXPECT_EQ(r.max_depth, 8);
  EXPECT_EQ(r.rr_depth, 5);
  EXPECT_TRUE(r.nee);
  expect_near(r.camera.origin, {0, 0, 3.9});
  EXPECT_EQ(r.camera.fov, 39.3077);

  ASSERT_EQ(r.materials.size(), 3u);
  EXPECT_EQ(r.materials[0].name, "green");
  EXPECT_EQ(r.materials[1].name, "red");
  EXPECT_EQ(r.materials[2].name, "white");
  expect_near(r.materials[1].reflectance, {0.570068, 0.0430135, 0.0443706});

  ASSERT_EQ(r.shapes.size(), 8u);
  const std::vector<int> material = {2, 2, 2, 2, 0, 1, 2, 2};
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(r.shapes[i].material, material[i]) << i;
  EXPECT_TRUE(r.shapes[0].emits());
  for (std::size_t i = 1; i < 8; ++i) EXPECT_FALSE(r.shapes[i].emits()) << i;

  // The light: T R S of the rectangle's corners, facing down.
  const Transform& light = r.shapes[0].transform;
  expect_near(light.point({1, 1, 0}), {0.23, 0.99, 0.2});
  expect_near(light.point({-1, -1, 0}), {-0.23, 0.99, -0.18});
  expect_near(light.vector({0, 0, 1}), {0, -0.19, 0});
  // Right angles are exact: the floor's corner and the walls' normals.
  EXPECT_EQ(r.shapes[1].transform.point({1, 1, 0}), (Vec3{1, -1, -1}));
  EXPECT_EQ(r.shapes[1].transform.vector({0, 0, 1}), (Vec3{0, 1, 0}));
  EXPECT_EQ(r.shapes[2].transform.vector({0, 0, 1}), (Vec3{0, -1, 0}));
  EXPECT_EQ(r.shapes[4].transform.vector({0, 0, 1}), (Vec3{-1, 0, 0}));
  EXPECT_EQ(r.shapes[5].transform.vector({0, 0, 1}), (Vec3{1, 0, 0}));
  // The small box's corner, scaled, turned -17 degrees about y, moved; it
  // stands on the floor.
  const double a = -17 * std::numbers::pi / 180;
  expect_near(
      r.shapes[6].transform.point({1, 1, 1}),
      {0.335 + 0.3 * (std::cos(a) + std::sin(a)), -0.4, 0.38 + 0.3 * (std::cos(a) - std::sin(a))});
  EXPECT_NEAR(r.shapes[6].transform.point({1, -1, 1})[1], -1, 1e-12);
  EXPECT_NEAR(r.shapes[7].transform.determinant(), 0.3 * 0.61 * 0.3, 1e-12);
}

TEST(RenderConfig, CornellBoxRoundTrips) {
  const Job j = one_job(read(kCornell), kCornell.string());
  expect_round_trip(j);
  const nlohmann::json r = j.resolved();
  EXPECT_EQ(r["type"], "render");
  EXPECT_EQ(r["sampler"], "stratified");
  EXPECT_EQ(r["shapes"][4]["material"], "green");
  EXPECT_EQ(r["shapes"][0]["transform"].size(), 12u);
  EXPECT_FALSE(r.contains("spp_per_pass"));
  EXPECT_FALSE(r.contains("min_spp")) << "without a target, min_spp changes no pixel";
}

TEST(RenderConfig, DefaultsAndOverrides) {
  const Job j = one_job(render());
  EXPECT_EQ(j.batch, 4u) << "2^18 samples over 128 pixels, at most spp";
  EXPECT_EQ(j.render().camera.up, (Vec3{0, 1, 0}));
  EXPECT_EQ(j.render().materials[0].reflectance, (Vec3{0.5, 0.5, 0.5}));
  EXPECT_EQ(j.render().shapes[0].radius, 1);
  Overrides ov;
  ov.samples = 64;
  ov.sampler = Sampler::Plain;
  ov.seed = 7;
  const Job o = one_job(render(), "t.toml", ov);
  EXPECT_EQ(o.samples, 64u);
  EXPECT_EQ(o.sampler, Sampler::Plain);
  EXPECT_EQ(o.seed, 7u);
  EXPECT_EQ(o.resolved()["sampler"], "independent");
  EXPECT_EQ(one_job(render("sampler = \"sobol\"\n")).sampler, Sampler::Sobol);
}

TEST(RenderConfig, PassSizeChangesNoHash) {
  const Job a = one_job(render());
  const Job b = one_job(render("spp_per_pass = 1\n"));
  EXPECT_EQ(b.batch, 1u);
  EXPECT_TRUE(b.batch_given);
  EXPECT_EQ(a.hash(), b.hash());
  EXPECT_EQ(one_job(render("spp_per_pass = 100\n")).batch, 4u) << "at most spp";
  Job c = a;
  c.resize(10, 3);
  EXPECT_EQ(c.samples, 10u);
  EXPECT_EQ(c.batch, 3u);
  c.resize(2, 3);
  EXPECT_EQ(c.batch, 2u);
}

TEST(RenderConfig, TargetAndMinSpp) {
  const Job j = one_job(render("target_rel_error = 0.01\n"));
  EXPECT_EQ(j.target_rel, 0.01);
  EXPECT_EQ(j.render().min_spp, 4u) << "the default 16, at most spp";
  EXPECT_EQ(j.resolved()["min_spp"], 4u);
  expect_round_trip(j);
  expect_issue(render("target_rel_error = 0.01\nmin_spp = 5\n"), "job[0].min_spp", 8,
               {"above spp = 4"});
  expect_issue(render("min_spp = 2\n"), "job[0].min_spp", 7, {"only matters with target"});
  expect_issue(render("target_rel_error = 0\n"), "job[0].target_rel_error", 7, {"above 0"});
}

TEST(RenderConfig, WidthZeroIsRefused) {
  expect_issue(render("", kScene).replace(render().find("width = 16"), 10, "width = 0"),
               "job[0].width", 4, {"from 1 to 16384", "got 0"});
}

TEST(RenderConfig, HugeImageIsRefused) {
  std::string t = render();
  expect_issue(t.replace(t.find("width = 16"), 10, "width = 20000"), "job[0].width", 4, {"16384"});
  t = render();
  t.replace(t.find("width = 16"), 10, "width = 10000");
  expect_issue(t.replace(t.find("height = 8"), 10, "height = 10000"), "job[0].width", 4,
               {"100000000 pixels", "2^26"});
}

TEST(RenderConfig, SppZeroIsRefused) {
  std::string t = render();
  expect_issue(t.replace(t.find("spp = 4"), 7, "spp = 0"), "job[0].spp", 6, {"at least 1"});
}

TEST(RenderConfig, SppPastWhatTheKernelCountsIsRefused) {
  // The kernel counts a pixel's samples in 32-bit uint.
  std::string t = render();
  EXPECT_EQ(one_job(t.replace(t.find("spp = 4"), 7, "spp = 4294967295")).samples, 4294967295u);
  t = render();
  expect_issue(t.replace(t.find("spp = 4"), 7, "spp = 4294967296"), "job[0].spp", 6,
               {"4294967296", "the limit is 4294967295"});
  expect_issue(render("spp_per_pass = 4294967296\n"), "job[0].spp_per_pass", 7,
               {"the limit is 4294967295"});
  expect_issue(render("target_rel_error = 0.01\nmin_spp = 5e9\n"), "job[0].min_spp", 8,
               {"5000000000", "the limit is 4294967295"});
  Overrides ov;
  ov.samples = std::uint64_t{1} << 33;
  expect_issue(render(), "job[0].spp", 6, {"--spp", "8589934592", "the limit is 4294967295"},
               "t.toml", "", ov);
  ov.samples = 4294967295u;
  EXPECT_EQ(one_job(render(), "t.toml", ov).samples, 4294967295u);
}

TEST(RenderConfig, DepthsAreChecked) {
  expect_issue(render("max_depth = 0\n"), "job[0].max_depth", 7, {"at least 1", "-1"});
  EXPECT_EQ(one_job(render("max_depth = -1\n")).render().max_depth, -1);
  expect_issue(render("rr_depth = 0\n"), "job[0].rr_depth", 7, {"at least 1"});
  expect_issue(render("nee = 1\n"), "job[0].nee", 7, {"true or false"});
}

TEST(RenderConfig, SamplersOfOtherKindsAreRefused) {
  expect_issue(render("sampler = \"latin\"\n"), "job[0].sampler", 7,
               {"unknown sampler 'latin'", "\"independent\", \"stratified\" or \"sobol\""});
  expect_issue(render("sampler = \"plain\"\n"), "job[0].sampler", 7, {"\"independent\""});
  Overrides ov;
  ov.sampler = Sampler::Vegas;
  expect_issue(render(), "job[0].sampler", 1, {"--sampler vegas", "command line"}, "t.toml", "",
               ov);
}

TEST(RenderConfig, UnknownMaterialType) {
  const std::string t =
      render("", std::string(kScene).replace(kScene.find("diffuse"), 7, "difuse"));
  expect_issue(t, "job[0].materials.white.type", line_with(t, "difuse"),
               {"unknown material type 'difuse'", "did you mean 'diffuse'"});
}

TEST(RenderConfig, UnknownShapeType) {
  const std::string t = render("", std::string(kScene).replace(kScene.find("sphere"), 6, "blob"));
  expect_issue(t, "job[0].shapes[0].type", line_with(t, "blob"),
               {"unknown shape type 'blob'", "\"rectangle\", \"cube\", \"sphere\" or \"mesh\""});
}

TEST(RenderConfig, ShapeNamingAMissingMaterial) {
  const std::string t =
      render("", kScene, "[[job.shapes]]\ntype = \"cube\"\nmaterial = \"whte\"\n");
  expect_issue(t, "job[0].shapes[1].material", line_with(t, "whte"),
               {"'whte', which is not defined", "\"white\"", "did you mean 'white'"});
}

TEST(RenderConfig, ZeroScaleIsRefused) {
  const std::string t = render("", kScene, "transform = [ { scale = [1, 0, 1] } ]\n");
  expect_issue(t, "job[0].shapes[0].transform[0].scale", line_with(t, "transform"),
               {"zero component"});
}

TEST(RenderConfig, ZeroRotationAxisIsRefused) {
  const std::string t = render(
      "", kScene,
      "transform = [\n { translate = [0, 1, 0] },\n { rotate = { axis = [0, 0, 0], angle = 30 } "
      "}\n]\n");
  expect_issue(t, "job[0].shapes[0].transform[1].rotate.axis", line_with(t, "axis"),
               {"is zero", "axis"});
}

TEST(RenderConfig, MalformedTransformSteps) {
  const std::string shape = "[[job.shapes]]\ntype = \"cube\"\nmaterial = \"white\"\n";
  std::string t = render("", kScene, shape + "transform = [ { rotat = { axis = [0, 1, 0] } } ]\n");
  expect_issue(t, "job[0].shapes[1].transform[0].rotat", line_with(t, "rotat"),
               {"did you mean 'rotate'"});
  t = render("", kScene, shape + "transform = [ { translate = [1, 0, 0], scale = 2 } ]\n");
  expect_issue(t, "job[0].shapes[1].transform[0]", line_with(t, "transform"), {"one key"});
  t = render("", kScene, shape + "transform = [ { rotate = { axis = [0, 1, 0] } } ]\n");
  expect_issue(t, "job[0].shapes[1].transform[0].rotate.angle", line_with(t, "transform"),
               {"missing"});
  t = render("", kScene, shape + "transform = [ { scale = 1e-200 }, { scale = 1e-200 } ]\n");
  expect_issue(t, "job[0].shapes[1].transform", line_with(t, "transform"), {"degenerate"});
}

TEST(RenderConfig, SphereWithNonUniformScaleIsRefused) {
  const std::string t = render("", kScene,
                               "transform = [ { rotate = { axis = [0, 0, 1], angle = 30 } }, "
                               "{ scale = [1, 2, 1] } ]\n");
  expect_issue(t, "job[0].shapes[0].transform", line_with(t, "transform"),
               {"keep a sphere round", "uniform scale"});
  // Turned and scaled alike on every axis, it stays a sphere.
  one_job(render("", kScene,
                 "transform = [ { rotate = { axis = [1, 1, 0], angle = 30 } }, { scale = -2 } ]\n"
                 "center = [1, 2, 3]\nradius = 0.5\n"));
}

TEST(RenderConfig, UpParallelToTheViewIsRefused) {
  std::string t = render("",
                         "[job.camera]\norigin = [0, 0, 4]\ntarget = [0, 0, 0]\nup = [0, 0, "
                         "-2]\n[job.materials.white]\ntype = \"diffuse\"\n[[job.shapes]]\n"
                         "type = \"cube\"\nmaterial = \"white\"\n");
  expect_issue(t, "job[0].camera.up", line_with(t, "up ="), {"parallel to the view direction"});
  t = render("",
             "[job.camera]\norigin = [0, 5, 0]\ntarget = [0, 0, 0]\n[job.materials.white]\n"
             "type = \"diffuse\"\n[[job.shapes]]\ntype = \"cube\"\nmaterial = \"white\"\n");
  expect_issue(t, "job[0].camera.up", line_with(t, "[job.camera]"),
               {"defaults to [0, 1, 0]", "parallel"});
}

TEST(RenderConfig, CameraOnItsTargetIsRefused) {
  const std::string t =
      render("", std::string(kScene).replace(kScene.find("[0, 0, 0]"), 9, "[0, 0, 4]"));
  expect_issue(t, "job[0].camera.target", line_with(t, "target"), {"is the camera's origin"});
  expect_issue(render("", "[[job.shapes]]\ntype = \"cube\"\nmaterial = \"white\"\n"),
               "job[0].camera", 1, {"is missing"});
  const std::string fov =
      render("", std::string(kScene).insert(kScene.find("[job.materials"), "fov = 180\n"));
  expect_issue(fov, "job[0].camera.fov", line_with(fov, "fov"), {"between 0 and 180"});
}

TEST(RenderConfig, ReflectanceOutsideZeroToOne) {
  std::string t = render("", kScene +
                                 "[job.materials.grey]\ntype = \"diffuse\"\nreflectance = "
                                 "[0.5, -0.1, 0.5]\n");
  expect_issue(t, "job[0].materials.grey.reflectance[1]", line_with(t, "reflectance"),
               {"is negative (-0.1)", "from 0 to 1"});
  t = render("", kScene + "[job.materials.mirror]\ntype = \"mirror\"\nreflectance = 1.2\n");
  expect_issue(t, "job[0].materials.mirror.reflectance", line_with(t, "reflectance"),
               {"is above 1 (1.2)"});
}

TEST(RenderConfig, IorAtMostZeroIsRefused) {
  for (const char* ior : {"0", "-1.5"}) {
    const std::string t =
        render("", kScene + "[job.materials.glass]\ntype = \"dielectric\"\nior = " + ior + "\n");
    expect_issue(t, "job[0].materials.glass.ior", line_with(t, "ior"), {"must be above 0"});
  }
  const std::string t =
      render("", kScene + "[job.materials.glass]\ntype = \"dielectric\"\nreflectance = 0.5\n");
  expect_issue(t, "job[0].materials.glass.reflectance", line_with(t, "reflectance"),
               {"no meaning for a dielectric"});
}

TEST(RenderConfig, MaterialsAndShapesHaveEveryField) {
  const Job j =
      one_job(render("",
                     "[job.materials.glass]\ntype = \"dielectric\"\nior = 1.33\n"
                     "[job.materials.chrome]\ntype = \"mirror\"\ntwo_sided = true\n" +
                         kScene,
                     "emission = 2\nflip_normals = true\ncenter = [1, 0, 0]\nradius = 0.25\n"
                     "transform = [ { translate = [0, 1, 0] } ]\n"));
  const Render& r = j.render();
  ASSERT_EQ(r.materials.size(), 3u);
  EXPECT_EQ(r.materials[0].name, "chrome");
  EXPECT_EQ(r.materials[0].type, Material::Type::Mirror);
  EXPECT_EQ(r.materials[0].reflectance, (Vec3{1, 1, 1}));
  EXPECT_TRUE(r.materials[0].two_sided);
  EXPECT_EQ(r.materials[1].ior, 1.33);
  EXPECT_EQ(r.shapes[0].material, 2);
  EXPECT_EQ(r.shapes[0].emission, (Vec3{2, 2, 2}));
  EXPECT_TRUE(r.shapes[0].flip_normals);
  EXPECT_EQ(r.shapes[0].radius, 0.25);
  EXPECT_EQ(r.shapes[0].transform.point(r.shapes[0].center), (Vec3{1, 1, 0}));
  expect_round_trip(j);
  // A key of another shape type.
  const std::string t = render("", kScene, "file = \"x.obj\"\n");
  expect_issue(t, "job[0].shapes[0].file", line_with(t, "file"), {"no meaning for a sphere"});
}

TEST(RenderConfig, IntegrateKeyInARenderJob) {
  const std::string t = render("samples = 100\n");
  expect_issue(t, "job[0].samples", 7, {"unknown key", "integrate jobs", "did you mean 'spp'"});
  expect_issue(render("spq = 4\n"), "job[0].spq", 7, {"did you mean 'spp'"});
  // And a render key in an integrate job.
  expect_issue("[[job]]\nname = \"a\"\ndims = 1\nintegrand = \"1\"\nsamples = 10\nwidth = 4\n",
               "job[0].width", 6, {"render jobs", "type = \"render\""});
}

TEST(RenderConfig, UnknownTypeListsBoth) {
  expect_issue("[[job]]\nname = \"a\"\ntype = \"draw\"\n", "job[0].type", 3,
               {"unknown job type 'draw'", "\"integrate\" or \"render\""});
}

const char* kQuad = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n";

TEST(RenderConfig, MeshIsReadAndRoundTrips) {
  const fs::path d = scratch();
  write(d / "meshes" / "quad.obj", kQuad);
  const std::string t =
      render("", kScene,
             "[[job.shapes]]\ntype = \"mesh\"\nmaterial = \"white\"\nfile = \"meshes/quad.obj\"\n"
             "[[job.shapes]]\ntype = \"mesh\"\nmaterial = \"white\"\nfile = "
             "\"meshes/../meshes/quad.obj\"\n"
             "emission = [1, 2, 3]\n");
  const Job j = one_job(t, (d / "c.toml").string());
  const Shape& s = j.render().shapes[1];
  EXPECT_EQ(s.type, Shape::Type::Mesh);
  EXPECT_EQ(s.file, (d / "meshes" / "quad.obj").string());
  ASSERT_TRUE(s.mesh);
  EXPECT_EQ(s.mesh->triangles.size(), 2u);
  EXPECT_EQ(s.file_hash.size(), 16u);
  EXPECT_EQ(j.render().shapes[2].mesh, s.mesh) << "one OBJ is read once";
  expect_round_trip(j);
  EXPECT_EQ(job_from_resolved(j.resolved()).render().shapes[1].mesh->positions.size(), 4u);

  // An edit to the OBJ is a new description, and the old one no longer reads back.
  const std::string before = j.hash();
  write(d / "meshes" / "quad.obj", std::string(kQuad) + "# edited\n");
  EXPECT_NE(one_job(t, (d / "c.toml").string()).hash(), before);
  EXPECT_THROW(job_from_resolved(j.resolved()), std::runtime_error);
}

TEST(RenderConfig, MissingObjIsRefused) {
  const fs::path d = scratch();
  const std::string t = render(
      "", kScene, "[[job.shapes]]\ntype = \"mesh\"\nmaterial = \"white\"\nfile = \"none.obj\"\n");
  expect_issue(t, "job[0].shapes[1].file", line_with(t, "none.obj"),
               {(d / "none.obj").string() + ": the file does not exist"}, (d / "c.toml").string());
  expect_issue(render("", kScene, "[[job.shapes]]\ntype = \"mesh\"\nmaterial = \"white\"\n"),
               "job[0].shapes[1].file", line_with(render(), "[[job.shapes]]") + 3, {"missing"});
}

TEST(RenderConfig, MalformedObjNamesItsLine) {
  const fs::path d = scratch();
  write(d / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 3\nf 1 2 7\n");
  write(d / "worse.obj", "# a triangle\nv 0 0 0\nv 1 zero 0\n");
  write(d / "empty.obj", "v 0 0 0\n");
  const std::string shape = "[[job.shapes]]\ntype = \"mesh\"\nmaterial = \"white\"\n";
  const std::string t = render("", kScene,
                               shape + "file = \"bad.obj\"\n" + shape + "file = \"worse.obj\"\n" +
                                   shape + "file = \"empty.obj\"\n");
  const std::string c = (d / "c.toml").string();
  expect_issue(t, "job[0].shapes[1].file", line_with(t, "bad.obj"),
               {(d / "bad.obj").string() + ":6:", "vertex 7"}, c);
  expect_issue(t, "job[0].shapes[2].file", line_with(t, "worse.obj"),
               {(d / "worse.obj").string() + ":3:", "'zero'"}, c);
  expect_issue(t, "job[0].shapes[3].file", line_with(t, "empty.obj"),
               {(d / "empty.obj").string() + ": ", "no faces"}, c);
}

// A scene file: its camera, materials and shapes, and meshes beside it.
const std::string kSceneFile = R"([camera]
origin = [0, 0, 4]
target = [0, 0, 0]
fov = 45
[background]
radiance = 0.25
[materials.white]
type = "diffuse"
[[shapes]]
type = "mesh"
material = "white"
file = "quad.obj"
[[shapes]]
type = "rectangle"
material = "white"
emission = 5
)";

TEST(RenderConfig, SceneFileIsReadAndRoundTrips) {
  const fs::path d = scratch();
  write(d / "scenes" / "s.toml", kSceneFile);
  write(d / "scenes" / "quad.obj", kQuad);
  const std::string t = render("scene = \"scenes/s.toml\"\n", "");
  const Job j = one_job(t, (d / "c.toml").string());
  const Render& r = j.render();
  EXPECT_EQ(r.scene_file, (d / "scenes" / "s.toml").string());
  EXPECT_EQ(r.camera.fov, 45);
  EXPECT_EQ(r.background, (Vec3{0.25, 0.25, 0.25}));
  ASSERT_EQ(r.shapes.size(), 2u);
  EXPECT_EQ(r.shapes[0].file, (d / "scenes" / "quad.obj").string()) << "from the scene's folder";
  expect_round_trip(j);
}

TEST(RenderConfig, SceneFileProblemsNameTheSceneFile) {
  const fs::path d = scratch();
  write(d / "quad.obj", kQuad);
  std::string scene = kSceneFile;
  scene.replace(scene.find("diffuse"), 7, "matte");
  scene += "[[shapes]]\ntype = \"cube\"\nmaterial = \"white\"\ntransform = [ { scale = 0 } ]\n";
  scene = "lights = 1\n" + scene;
  write(d / "s.toml", scene);
  const std::string t = render("scene = \"s.toml\"\n", "");
  const std::string c = (d / "c.toml").string(), s = (d / "s.toml").string();
  expect_issue(t, "materials.white.type", line_with(scene, "matte"), {"unknown material type"}, c,
               s);
  expect_issue(t, "shapes[2].transform[0].scale", line_with(scene, "scale = 0"), {"zero component"},
               c, s);
  expect_issue(t, "lights", line_with(scene, "lights"), {"unknown key", "scene file"}, c, s);
  EXPECT_TRUE(issues_of(t, c).size() >= 3u);

  write(d / "broken.toml", "[camera\norigin = 1\n");
  expect_issue(render("scene = \"broken.toml\"\n", ""), "", 1, {}, c, (d / "broken.toml").string());
  expect_issue(render("scene = \"none.toml\"\n", ""), "job[0].scene", 7,
               {"cannot read the scene file " + (d / "none.toml").string()}, c);
}

TEST(RenderConfig, SceneFileAndInlineSceneTogetherAreRefused) {
  const fs::path d = scratch();
  write(d / "s.toml", kSceneFile);
  write(d / "quad.obj", kQuad);
  const std::string t = render("scene = \"s.toml\"\n");
  expect_issue(t, "job[0].camera", line_with(t, "[job.camera]"),
               {"the scene comes from scene = (line 7)"}, (d / "c.toml").string());
  expect_issue(t, "job[0].shapes", line_with(t, "[[job.shapes]]"), {"keep the one or the other"},
               (d / "c.toml").string());
}

TEST(RenderConfig, ReferenceAndExposure) {
  const fs::path d = scratch();
  write(d / "ref.exr", "not really an EXR");
  const Job j =
      one_job(render("reference = \"ref.exr\"\nexposure = -1.5\n"), (d / "c.toml").string());
  EXPECT_EQ(j.render().reference, (d / "ref.exr").string());
  EXPECT_EQ(j.render().exposure, -1.5);
  EXPECT_EQ(j.hash(), one_job(render(), (d / "c.toml").string()).hash())
      << "what the image is compared with changes no pixel";
  expect_issue(render("reference = \"none.exr\"\n"), "job[0].reference", 7, {"does not exist"},
               (d / "c.toml").string());
}

TEST(RenderConfig, ProblemsAreAllCollected) {
  const std::string t =
      render("max_depth = 0\nrr_depth = 0\nfoo = 1\n",
             std::string(kScene).replace(kScene.find("diffuse"), 7, "x"), "radius = -1\n");
  EXPECT_GE(issues_of(t).size(), 5u);
}

}  // namespace
}  // namespace strata
