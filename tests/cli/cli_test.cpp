// End-to-end runs of build/strata: exit statuses, messages, and that a
// refused run writes nothing and leaves earlier results alone.
#include <gtest/gtest.h>

#include <fstream>

#include "cli_support.hpp"

namespace {

using namespace strata::test;

const char* kSmall = R"([[job]]
name = "small"
dims = 2
integrand = "x[0] * x[1]"
samples = 100000
batch = 10000
exact = 0.25
)";

TEST_F(Cli, VersionAndHelp) {
  Proc v = run_strata("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_NE(v.out.find("strata "), std::string::npos);
  Proc h = run_strata("--help");
  EXPECT_EQ(h.status, 0);
  EXPECT_NE(h.out.find("run"), std::string::npos);
}

TEST_F(Cli, DevicesListsAnOpenClDevice) {
  Proc r = run_strata("devices");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("0:0"), std::string::npos);
}

TEST_F(Cli, RunWritesAResult) {
  auto cfg = write("a.toml", kSmall);
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(out / "small.json");
  ASSERT_TRUE(in);
  auto j = nlohmann::json::parse(in);
  for (const char* k : {"name",
                        "type",
                        "sampler",
                        "dims",
                        "samples",
                        "batches",
                        "estimate",
                        "stderr",
                        "variance",
                        "ci95",
                        "exact",
                        "error",
                        "nonfinite",
                        "seconds",
                        "samples_per_second",
                        "kernel_build_seconds",
                        "device",
                        "seed",
                        "strata_version",
                        "config_hash"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_LT(std::abs(j["estimate"].get<double>() - 0.25), 4 * j["stderr"].get<double>());
  EXPECT_EQ(j["samples"], 100000);
  EXPECT_EQ(j["batches"], 10);
  EXPECT_EQ(files_in_out(), 1u) << "no temporary files left behind";
}

TEST_F(Cli, SeedAndSamplesOverrides) {
  auto cfg = write("a.toml", kSmall);
  ASSERT_EQ(
      run_strata("run " + cfg.string() + " --quiet --seed 7 --samples 2e5 --out " + out.string())
          .status,
      0);
  std::ifstream in(out / "small.json");
  auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["seed"], 7);
  EXPECT_EQ(j["samples"], 200000);
}

// A second process compiles nothing, and the bits do not depend on the
// work-group size or on whether the kernel came from the compiler or the cache.
TEST_F(Cli, SecondRunHitsTheCacheWithTheSameBits) {
  auto cfg = write("a.toml", std::string(kSmall) +
                                 "\n[[job]]\nname = \"branchy\"\ndims = 2\nintegrand = \"\"\"\n"
                                 "  if (x[0] < 0.5) return x[1];\n  return 2 * x[1];\n\"\"\"\n"
                                 "samples = 300000\nprecision = \"single\"\n");
  const std::string env = "STRATA_CACHE_DIR=" + (dir / "cache").string() + " ";
  const std::string bin = std::string(STRATA_BINARY);
  auto run = [&](const std::string& args, const fs::path& o) {
    const std::string cmd =
        env + bin + " run " + cfg.string() + " --quiet --out " + o.string() + " " + args;
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(run("", dir / "r1"), 0);
  ASSERT_EQ(run("--work-group-size 7", dir / "r2"), 0);
  ASSERT_EQ(run("--work-group-size 1", dir / "r3"), 0);
  for (const char* name : {"small.json", "branchy.json"}) {
    auto a = read_json(dir / "r1" / name), b = read_json(dir / "r2" / name),
         c = read_json(dir / "r3" / name);
    EXPECT_EQ(a["kernel_cache"], "compiled") << name;
    EXPECT_EQ(b["kernel_cache"], "disk") << name;
    for (const auto& r : {b, c}) {
      EXPECT_EQ(r["estimate"].get<double>(), a["estimate"].get<double>()) << name;
      EXPECT_EQ(r["stderr"].get<double>(), a["stderr"].get<double>()) << name;
    }
  }
  EXPECT_EQ(read_json(dir / "r1" / "branchy.json")["kernel_lanes"], 1);
}

TEST_F(Cli, NonFiniteSamplesAreReported) {
  auto cfg = write("a.toml",
                   "[[job]]\nname = \"holes\"\ndims = 1\nintegrand = \"1 / (x[0] - x[0])\"\n"
                   "samples = 1000\nsampler = \"plain\"\n\n[[job]]\nname = \"fine\"\n"
                   "dims = 1\nintegrand = \"x[0]\"\nsamples = 1024\n");
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  // Every sample of "holes" is NaN: that job fails, "fine" still runs.
  EXPECT_EQ(r.status, 1);
  auto j = read_json(out / "fine.json");
  EXPECT_EQ(j["nonfinite"], 0);
  EXPECT_TRUE(j["warnings"].empty());
}

TEST_F(Cli, CheckRunsNothing) {
  auto cfg = write("a.toml", kSmall);
  Proc r = run_strata("check " + cfg.string());
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("small: ok"), std::string::npos);
  Proc bad = run_strata("check " + write("b.toml", "[[job]]\nname = \"b\"\ndims = 0\n").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("job[0].dims"), std::string::npos) << bad.err;
}

// --spp is --samples under a render's name for it: the same count for every job.
TEST_F(Cli, SppIsTheSamplesOverride) {
  auto cfg = write("a.toml", kSmall);
  Proc spp = run_strata("check " + cfg.string() + " --spp 2e4");
  Proc samples = run_strata("check " + cfg.string() + " --samples 2e4");
  EXPECT_EQ(spp.status, 0) << spp.err;
  EXPECT_NE(spp.out.find("20000 samples"), std::string::npos) << spp.out;
  EXPECT_EQ(spp.out, samples.out);
  Proc run = run_strata("run " + cfg.string() + " -q --spp 2e4 --out " + out.string());
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(read_json(out / "small.json")["samples"], 20000);
}

TEST_F(Cli, DirectoriesAndDeviceSpecs) {
  write("a.toml", kSmall);
  write("b.toml", "[[job]]\nname = \"other\"\ndims = 1\nintegrand = \"x[0]\"\nsamples = 1000\n");
  for (const char* spec : {"0:0", "cpu", "pthread"}) {
    fs::remove_all(out);
    Proc r =
        run_strata("run " + dir.string() + " --quiet --device " + spec + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << spec << ": " << r.err;
    EXPECT_TRUE(fs::exists(out / "small.json"));
    EXPECT_TRUE(fs::exists(out / "other.json"));
  }
}

// Every bad-input case: exit 2, a message naming the key, nothing written,
// and an earlier result in the out dir untouched.
struct Bad {
  const char* what;
  std::string toml;
  const char* expect;  // text the message must contain
};

class BadInput : public Cli, public ::testing::WithParamInterface<Bad> {};

TEST_P(BadInput, ExitsTwoAndWritesNothing) {
  const Bad& b = GetParam();
  fs::create_directories(out);
  std::ofstream(out / "small.json") << "earlier result\n";
  auto cfg = write("bad.toml", b.toml);
  auto good = write("good.toml", std::string(kSmall));
  Proc r = run_strata("run " + good.string() + " " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(b.expect), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.toml"), std::string::npos) << r.err;
  EXPECT_EQ(files_in_out(), 1u);
  std::ifstream in(out / "small.json");
  std::string s;
  std::getline(in, s);
  EXPECT_EQ(s, "earlier result") << "the earlier result was touched";
}

const std::string kHead = "[[job]]\nname = \"b\"\n";
INSTANTIATE_TEST_SUITE_P(
    Cases, BadInput,
    ::testing::Values(
        Bad{"syntax", kHead + "dims = = 2\n", "bad.toml:3"},
        Bad{"unknown_key", kHead + "dims = 1\nintegrand = \"1\"\nsamples = 10\nsampels = 3\n",
            "did you mean 'samples'"},
        Bad{"wrong_type", kHead + "dims = \"two\"\nintegrand = \"1\"\nsamples = 10\n",
            "job[0].dims: must be an integer"},
        Bad{"dims_small", kHead + "dims = 0\nintegrand = \"1\"\nsamples = 10\n", "job[0].dims"},
        Bad{"dims_large", kHead + "dims = 5000\nintegrand = \"1\"\nsamples = 10\n", "job[0].dims"},
        Bad{"lower_upper",
            kHead + "dims = 1\nlower = 2\nupper = 1\nintegrand = \"1\"\nsamples = 10\n",
            "job[0].upper"},
        Bad{"samples", kHead + "dims = 1\nintegrand = \"1\"\nsamples = 0\n", "job[0].samples"},
        Bad{"batch", kHead + "dims = 1\nintegrand = \"1\"\nsamples = 10\nbatch = 0\n",
            "job[0].batch"},
        Bad{"sampler", kHead + "dims = 1\nintegrand = \"1\"\nsamples = 10\nsampler = \"sobolx\"\n",
            "job[0].sampler"},
        Bad{"name_suffix",
            "[[job]]\nname = \"x.checkpoint\"\ndims = 1\nintegrand = \"1\"\nsamples = 10\n",
            "ends like a file strata writes"},
        Bad{"name_escape", "[[job]]\nname = \"../x\"\ndims = 1\nintegrand = \"1\"\nsamples = 10\n",
            "job[0].name"},
        Bad{"no_compile",
            kHead + "dims = 1\nintegrand = \"\"\"\n  return x[0] +* 2;\n\"\"\"\nsamples = 100\n",
            "bad.toml:5:"}),
    [](const auto& info) { return std::string(info.param.what); });

TEST_F(Cli, AllErrorsAreListed) {
  auto a = write("a.toml", kHead + "dims = 0\nintegrand = \"1\"\nsamples = 10\n");
  auto b = write("b.toml", "[[job]]\nname = \"c\"\ndims = 1\nintegrand = \"1\"\nsamples = -1\n");
  Proc r = run_strata("run " + a.string() + " " + b.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("a.toml:3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("b.toml:5"), std::string::npos) << r.err;
  EXPECT_EQ(files_in_out(), 0u);
}

TEST_F(Cli, UsageErrorsExitTwo) {
  EXPECT_EQ(run_strata("run").status, 2);
  EXPECT_EQ(run_strata("frobnicate").status, 2);
  auto cfg = write("a.toml", kSmall);
  EXPECT_EQ(run_strata("run " + cfg.string() + " --samples lots").status, 2);
  Proc r = run_strata("run " + cfg.string() + " --device no-such-device --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no OpenCL device matches"), std::string::npos) << r.err;
  EXPECT_EQ(files_in_out(), 0u);
}

TEST_F(Cli, AFailingJobExitsOneAndTheOthersStillRun) {
  auto cfg = write("a.toml", std::string(kSmall) +
                                 "\n[[job]]\nname = \"all-nan\"\ndims = 1\nintegrand = \"NAN\"\n"
                                 "samples = 1000\nsampler = \"plain\"\n");
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("all-nan"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "small.json"));
  EXPECT_FALSE(fs::exists(out / "all-nan.json"));
}

// Every integrate config shipped in configs/ runs end to end (with fewer samples).
TEST_F(Cli, ShippedConfigsRun) {
  int n = 0;
  for (const fs::path& f : shipped_integrate_configs()) {
    ++n;
    Proc r = run_strata("run " + f.string() + " --samples 1e7 --out " + out.string());
    EXPECT_EQ(r.status, 0) << f << "\n" << r.err;
  }
  EXPECT_GE(n, 1);
  ASSERT_TRUE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().extension() != ".json") continue;
    std::ifstream in(e.path());
    auto j = nlohmann::json::parse(in);
    if (j.contains("exact") && j["exact"].is_array()) {
      // One per component.
      for (std::size_t k = 0; k < j["exact"].size(); ++k)
        EXPECT_LE(std::abs(j["error"][k].get<double>()),
                  4 * j["stderr"][k].get<double>() + 1e-12 * std::abs(j["exact"][k].get<double>()))
            << e.path() << " component " << k;
    } else if (j.contains("exact")) {
      EXPECT_LE(std::abs(j["error"].get<double>()),
                4 * j["stderr"].get<double>() + 1e-12 * std::abs(j["exact"].get<double>()))
          << e.path();
    }
  }
}

}  // namespace
