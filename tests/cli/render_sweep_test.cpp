// Sweeps of render jobs over spp through `strata sweep`: the files they
// leave, the slopes of the image's noise, that each point is the render it
// stands for, and the references and shards they refuse.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "cli_support.hpp"

namespace {

using namespace strata::test;

// A small open box under a ceiling light, with a sphere on its floor and a
// grey sky through the open front: every pixel sees something lit.
const char* kBox = R"toml([[job]]
name = "box"
type = "render"
width = 32
height = 32
spp = 16
max_depth = 4
sampler = "independent"
seed = 1

[job.camera]
origin = [0, 0, 3.9]
target = [0, 0, 0]
up = [0, 1, 0]
fov = 39.3077

[job.background]
radiance = [0.3, 0.3, 0.4]

[job.materials.white]
type = "diffuse"
reflectance = [0.8, 0.7, 0.6]

[job.materials.red]
type = "diffuse"
reflectance = [0.6, 0.05, 0.05]

[[job.shapes]]
type = "rectangle"
material = "white"
emission = [12, 10, 6]
transform = [ { translate = [0, 0.99, 0] }, { rotate = { axis = [1, 0, 0], angle = 90 } }, { scale = 0.4 } ]

[[job.shapes]]
type = "rectangle"
material = "white"
transform = [ { translate = [0, -1, 0] }, { rotate = { axis = [1, 0, 0], angle = -90 } } ]

[[job.shapes]]
type = "rectangle"
material = "white"
transform = [ { translate = [0, 0, -1] } ]

[[job.shapes]]
type = "rectangle"
material = "red"
transform = [ { translate = [-1, 0, 0] }, { rotate = { axis = [0, 1, 0], angle = 90 } } ]

[[job.shapes]]
type = "sphere"
material = "white"
radius = 0.4
transform = [ { translate = [0.3, -0.6, 0] } ]
)toml";

// The points of one sampler, by field.
std::vector<double> column(const nlohmann::json& sweep, const std::string& sampler,
                           const char* key) {
  std::vector<double> v;
  for (const auto& p : sweep["points"])
    if (p["sampler"] == sampler) v.push_back(p[key].is_number() ? p[key].get<double>() : NAN);
  return v;
}

class RenderSweep : public Cli {
 protected:
  // The box rendered at high spp with a seed of its own (so that its noise
  // is not the sweep's), as a reference: <dir>/ref/box.exr.
  fs::path reference(int size = 32) {
    std::string text = kBox;
    if (size != 32) {
      const std::string from = "width = 32\nheight = 32", to = "width = " + std::to_string(size) +
                                                               "\nheight = " + std::to_string(size);
      text.replace(text.find(from), from.size(), to);
    }
    const fs::path d = dir / ("ref" + std::to_string(size));
    Proc r = run_strata("run " + write("ref.toml", text).string() + " -q --spp 4096 --seed 977 " +
                        "--out " + d.string());
    EXPECT_EQ(r.status, 0) << r.err;
    return d / "box.exr";
  }
  // The box with `reference` among its job's keys.
  fs::path with_reference(const fs::path& ref) {
    std::string text = kBox;
    const std::string after = "seed = 1\n";
    text.insert(text.find(after) + after.size(), "reference = \"" + ref.string() + "\"\n");
    return write("box.toml", text);
  }
};

TEST_F(RenderSweep, WritesCsvJsonAndSvgWithHonestSlopes) {
  const fs::path cfg = with_reference(reference());
  Proc r = run_strata("sweep " + cfg.string() + " --spp 1:64:x4 --sampler independent,sobol " +
                      "--out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("box [independent]: relative variance slope"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("box [sobol]: RMSE slope"), std::string::npos) << r.out;

  const auto rows = csv_rows(out / "box.sweep.csv");
  ASSERT_EQ(rows.size(), 9u);
  EXPECT_EQ(rows[0],
            (std::vector<std::string>{"sampler", "spp", "spp_per_pass", "estimate", "stderr",
                                      "rel_variance", "variance", "rmse", "seconds"}));
  EXPECT_EQ(rows[1][0], "independent");
  EXPECT_EQ(rows[1][1], "1");
  EXPECT_EQ(rows[1][5], "") << "one sample per pixel has no variance";
  EXPECT_EQ(rows[8][0], "sobol");
  EXPECT_EQ(rows[8][1], "64");
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_NE(rows[i][7], "") << "row " << i;

  const auto j = read_json(out / "box.sweep.json");
  EXPECT_EQ(j["type"], "render");
  EXPECT_EQ(j["spp"], (std::vector<std::uint64_t>{1, 4, 16, 64}));
  ASSERT_EQ(j["points"].size(), 8u);
  const auto& fit = j["fits"]["independent"]["rel_variance"];
  ASSERT_TRUE(fit["slope_stderr"].is_number()) << fit;
  EXPECT_EQ(fit["points"], 3);
  EXPECT_LT(std::abs(fit["slope"].get<double>() + 1), 4 * fit["slope_stderr"].get<double>()) << fit;
  EXPECT_NEAR(j["fits"]["independent"]["variance"]["slope"].get<double>(), -1, 0.1)
      << j["fits"]["independent"];
  EXPECT_NEAR(j["fits"]["independent"]["rmse"]["slope"].get<double>(), -0.5, 0.1)
      << j["fits"]["independent"];
  for (const char* s : {"independent", "sobol"}) {
    const auto rel = column(j, s, "rel_variance"), rmse = column(j, s, "rmse"),
               secs = column(j, s, "seconds");
    EXPECT_TRUE(std::isnan(rel[0])) << s;
    for (std::size_t k = 1; k < rel.size(); ++k) {
      if (k > 1) EXPECT_LT(rel[k], rel[k - 1]) << s << " point " << k;
      EXPECT_LT(rmse[k], rmse[k - 1]) << s << " point " << k;
      EXPECT_GE(secs[k], secs[k - 1]) << s << ": seconds to reach a point add up";
    }
  }

  const fs::path svg = out / "box.sweep.svg";
  const std::string check =
      "python3 -c \"import sys,xml.etree.ElementTree as E; r=E.parse(sys.argv[1]).getroot(); "
      "sys.exit(0 if r.tag.endswith('svg') else 1)\" " +
      svg.string();
  EXPECT_EQ(std::system(check.c_str()), 0) << "not a valid SVG: " << svg;
  const std::string text = read_text(svg);
  for (const char* label :
       {"independent: relative variance", "sobol: RMSE", "spp^-1 reference", "samples per pixel"})
    EXPECT_NE(text.find(label), std::string::npos) << label;
}

// Each point has the bits of `strata run --spp N`: independent and sobol
// points snapshot one run to the largest spp, stratified ones are their own.
TEST_F(RenderSweep, EachPointIsTheRenderItStandsFor) {
  const fs::path cfg = write("box.toml", kBox);
  Proc r = run_strata("sweep " + cfg.string() + " --spp 1,6,16,50 -q " +
                      "--sampler independent,sobol,stratified --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(files_in_out(), 3u);
  const auto j = read_json(out / "box.sweep.json");
  ASSERT_EQ(j["points"].size(), 12u);
  EXPECT_TRUE(j["reference"].is_null());
  for (const auto& p : j["points"]) {
    EXPECT_TRUE(p["rmse"].is_null());
    const std::string sampler = p["sampler"];
    const auto n = p["spp"].get<std::uint64_t>();
    const fs::path o = dir / ("one-" + sampler + std::to_string(n));
    Proc run = run_strata("run " + cfg.string() + " -q --spp " + std::to_string(n) + " --sampler " +
                          sampler + " --out " + o.string());
    ASSERT_EQ(run.status, 0) << run.err;
    const auto res = read_json(o / "box.json");
    EXPECT_EQ(p["estimate"], res["estimate"]) << sampler << " spp=" << n;
    EXPECT_EQ(p["stderr"], res["stderr"]) << sampler << " spp=" << n;
    EXPECT_EQ(p["spp_per_pass"], res["spp_per_pass"]) << sampler << " spp=" << n;
  }
}

TEST_F(RenderSweep, RefusesABadReferenceBeforeRunning) {
  // Not there: the config reader refuses it.
  Proc missing = run_strata("sweep " + with_reference(dir / "nowhere.exr").string() +
                            " --spp 1:16:x4 --out " + out.string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("nowhere.exr"), std::string::npos) << missing.err;
  // There, but no image.
  const fs::path junk = write("junk.exr", "not an image\n");
  Proc unreadable =
      run_strata("sweep " + with_reference(junk).string() + " --spp 1:16:x4 --out " + out.string());
  EXPECT_EQ(unreadable.status, 2);
  EXPECT_NE(unreadable.err.find(junk.string()), std::string::npos) << unreadable.err;
  EXPECT_NE(unreadable.err.find("nothing was run"), std::string::npos) << unreadable.err;
  // An image of another size.
  const fs::path small = reference(16);
  Proc size = run_strata("sweep " + with_reference(small).string() + " --spp 1:16:x4 --out " +
                         out.string());
  EXPECT_EQ(size.status, 2);
  EXPECT_NE(size.err.find(small.string()), std::string::npos) << size.err;
  EXPECT_NE(size.err.find("16x16"), std::string::npos) << size.err;
  EXPECT_EQ(files_in_out(), 0u);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(RenderSweep, RefusesWhatItCannotRun) {
  const fs::path cfg = write("box.toml", kBox);
  Proc shard =
      run_strata("sweep " + cfg.string() + " --spp 1:16:x4 --shard 0/2 --out " + out.string());
  EXPECT_EQ(shard.status, 2);
  EXPECT_NE(shard.err.find("cannot be sharded yet"), std::string::npos) << shard.err;
  Proc latin =
      run_strata("sweep " + cfg.string() + " --spp 1:16:x4 --sampler latin --out " + out.string());
  EXPECT_EQ(latin.status, 2);
  EXPECT_NE(latin.err.find("a render samples with independent"), std::string::npos) << latin.err;
  Proc none = run_strata("sweep " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("--spp"), std::string::npos) << none.err;
  EXPECT_EQ(files_in_out(), 0u);
}

}  // namespace
