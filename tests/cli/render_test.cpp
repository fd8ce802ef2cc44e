// Render jobs through `strata run` and `strata merge`: the files a render
// writes and what its result says; bad scenes refused before anything runs;
// checkpoints and shards that end on the bits of an unbroken run.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <thread>

#include "cli_support.hpp"
#include "core/checkpoint.hpp"
#include "run/image_output.hpp"

namespace {

using namespace strata;
using strata::test::Cli;
using strata::test::Proc;
using strata::test::read_json;
using strata::test::read_text;
using strata::test::run_strata;
namespace fs = std::filesystem;

// configs/cornell.toml at a size a test can afford.
std::string small_cornell(int size, int spp, const std::string& extra = "") {
  std::string t = read_text(fs::path(STRATA_SOURCE_DIR) / "configs" / "cornell.toml");
  t = std::regex_replace(t, std::regex("width = 256"), "width = " + std::to_string(size));
  t = std::regex_replace(t, std::regex("height = 256"), "height = " + std::to_string(size));
  t = std::regex_replace(t, std::regex("spp = 256"), "spp = " + std::to_string(spp) + extra);
  return t;
}

TEST_F(Cli, ARenderWritesItsImagesAndResult) {
  const auto cfg = write("cornell.toml", small_cornell(24, 8));
  Proc p = run_strata("run " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_NE(p.out.find("paths/s"), std::string::npos) << p.out;
  for (const char* f : {"cornell.exr", "cornell.variance.exr", "cornell.png", "cornell.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "cornell.spp.exr"));  // not adaptive
  const auto r = read_json(out / "cornell.json");
  EXPECT_EQ(r["type"], "render");
  EXPECT_EQ(r["spp"], 8);
  EXPECT_EQ(r["paths"], 24 * 24 * 8);
  EXPECT_EQ(r["nonfinite"], 0);
  EXPECT_GT(r["paths_per_second"].get<double>(), 0);
  EXPECT_EQ(r["seed"], 1);
  for (const char* k : {"device", "config_hash", "strata_version", "mean_radiance",
                        "mean_radiance_stderr", "seconds", "warnings"})
    EXPECT_TRUE(r.contains(k)) << k;
  const RgbImage img = read_rgb_image(out / "cornell.exr");
  EXPECT_EQ(img.width, 24);
  EXPECT_EQ(img.height, 24);
  // The image's mean is the result's, channel by channel.
  double red = 0;
  for (std::size_t i = 0; i < img.rgb.size(); i += 3) red += img.rgb[i];
  EXPECT_NEAR(red / (24 * 24), r["mean_radiance"][0].get<double>(), 1e-6);
}

// An adaptive render writes the samples each pixel took; its target is each
// pixel's own, so it shards over rows like any render, to the same bits.
TEST_F(Cli, AnAdaptiveRenderWritesItsSamplesPerPixelAndShards) {
  const auto cfg =
      write("cornell.toml", small_cornell(16, 64, "\ntarget_rel_error = 0.2\nmin_spp = 8"));
  Proc p = run_strata("run " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(p.status, 0) << p.err;
  ASSERT_TRUE(fs::exists(out / "cornell.spp.exr"));
  const auto r = read_json(out / "cornell.json");
  EXPECT_EQ(r["max_spp"], 64);
  EXPECT_LT(r["mean_spp"].get<double>(), 64);
  EXPECT_GE(r["mean_spp"].get<double>(), 8);
  std::string parts;
  for (int i = 0; i < 2; ++i) {
    const fs::path d = dir / ("shard" + std::to_string(i));
    Proc s = run_strata("run " + cfg.string() + " -q --shard " + std::to_string(i) + "/2 --out " +
                        d.string());
    ASSERT_EQ(s.status, 0) << s.err;
    parts += " " + (d / "cornell.json").string();
  }
  Proc m = run_strata("merge" + parts + " --out " + (dir / "merged").string());
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_EQ(read_rgb_image(dir / "merged" / "cornell.exr").rgb,
            read_rgb_image(out / "cornell.exr").rgb);
  EXPECT_EQ(read_json(dir / "merged" / "cornell.json")["mean_spp"], r["mean_spp"]);
}

// Each bad scene exits 2 naming its file, line and key, and writes nothing.
TEST_F(Cli, BadScenesAreRefusedBeforeAnythingRuns) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"type = \"diffuse\"\nreflectance = [0.885809", "type = \"velvet\"\nreflectance = [0.885809"},
      {"type = \"rectangle\"", "type = \"torus\""},
      {"material = \"red\"", "material = \"blue\""},
      {"{ scale = [0.23, 0.19, 0.19] }", "{ scale = [0.23, 0, 0.19] }"},
      {"axis = [1, 0, 0], angle = 90", "axis = [0, 0, 0], angle = 90"},
      {"width = 16", "width = 0"},
      {"width = 16", "width = 100000"},
      {"spp = 4", "spp = 0"},
      {"up = [0, 1, 0]", "up = [0, 0, 1]"},
      {"reflectance = [0.105421", "reflectance = [-0.105421"},
      {"reflectance = [0.570068", "reflectance = [1.570068"},
  };
  for (const auto& [from, to] : cases) {
    std::string t = small_cornell(16, 4);
    const auto at = t.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    const auto cfg = write("bad.toml", t);
    Proc p = run_strata("run " + cfg.string() + " --out " + out.string());
    EXPECT_EQ(p.status, 2) << to << "\n" << p.err;
    EXPECT_NE(p.err.find(cfg.string() + ":"), std::string::npos) << to << "\n" << p.err;
    EXPECT_EQ(files_in_out(), 0u) << to;
  }
  // A glass of no index, and a mesh whose OBJ is missing or malformed.
  const std::string glass = small_cornell(16, 4) +
                            "\n[job.materials.glass]\ntype = \"dielectric\"\nior = 0\n";
  Proc g = run_strata("run " + write("glass.toml", glass).string() + " --out " + out.string());
  EXPECT_EQ(g.status, 2) << g.err;
  EXPECT_NE(g.err.find("ior"), std::string::npos) << g.err;
  for (const std::string obj : {"", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n"}) {
    if (!obj.empty()) write("bad.obj", obj);
    const std::string mesh = small_cornell(16, 4) +
                             "\n[[job.shapes]]\ntype = \"mesh\"\nfile = \"" +
                             (obj.empty() ? "missing.obj" : "bad.obj") + "\"\nmaterial = \"white\"\n";
    Proc m = run_strata("run " + write("mesh.toml", mesh).string() + " --out " + out.string());
    EXPECT_EQ(m.status, 2) << m.err;
    EXPECT_NE(m.err.find(obj.empty() ? "missing.obj" : "bad.obj:4"), std::string::npos) << m.err;
    EXPECT_EQ(files_in_out(), 0u);
  }
}

// Three shards of the rows, merged, are the unsharded image bit for bit;
// and so is a run stopped by SIGINT and resumed.
TEST_F(Cli, ShardedAndResumedRendersKeepTheBits) {
  const auto cfg = write("cornell.toml", small_cornell(20, 12, "\nspp_per_pass = 2"));
  Proc whole = run_strata("run " + cfg.string() + " -q --out " + (dir / "whole").string());
  ASSERT_EQ(whole.status, 0) << whole.err;
  std::string parts;
  for (int i = 0; i < 3; ++i) {
    const fs::path d = dir / ("shard" + std::to_string(i));
    Proc s = run_strata("run " + cfg.string() + " -q --shard " + std::to_string(i) + "/3 --out " +
                        d.string());
    ASSERT_EQ(s.status, 0) << s.err;
    EXPECT_FALSE(fs::exists(d / "cornell.exr"));  // images come from the merge
    parts += " " + (d / "cornell.json").string();
  }
  Proc m = run_strata("merge" + parts + " --out " + out.string());
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_EQ(read_rgb_image(out / "cornell.exr").rgb,
            read_rgb_image(dir / "whole" / "cornell.exr").rgb);
  EXPECT_EQ(read_rgb_image(out / "cornell.variance.exr").rgb,
            read_rgb_image(dir / "whole" / "cornell.variance.exr").rgb);
  const auto a = read_json(out / "cornell.json"), b = read_json(dir / "whole" / "cornell.json");
  EXPECT_EQ(a["estimate"], b["estimate"]);
  EXPECT_EQ(a["mean_radiance"], b["mean_radiance"]);

  // A longer render, stopped after its first checkpoint.
  const auto slow = write("slow.toml", small_cornell(64, 256, "\nspp_per_pass = 1"));
  Proc ref = run_strata("run " + slow.string() + " -q --out " + (dir / "ref").string());
  ASSERT_EQ(ref.status, 0) << ref.err;
  auto c = strata::test::start_strata(
      "run " + slow.string() + " --checkpoint-every 0.01 --out " + (dir / "int").string(), dir);
  const auto ck = checkpoint_path(dir / "int", "cornell");
  for (int i = 0; i < 3000 && !fs::exists(ck); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(fs::exists(ck)) << "no checkpoint appeared";
  ::kill(c.pid, SIGINT);
  Proc stopped = strata::test::wait_for(c);
  if (stopped.status == 130) {
    EXPECT_FALSE(fs::exists(dir / "int" / "cornell.exr"));
    Proc r = run_strata("run " + slow.string() + " --out " + (dir / "int").string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("resuming from its checkpoint"), std::string::npos) << r.out;
    EXPECT_EQ(read_json(dir / "int" / "cornell.json")["resumes"], 1);
  } else {
    ADD_FAILURE() << "the render ended before it could be stopped: " << stopped.status;
  }
  EXPECT_EQ(read_rgb_image(dir / "int" / "cornell.exr").rgb,
            read_rgb_image(dir / "ref" / "cornell.exr").rgb);
}

}  // namespace
