// components and covariance: an array of expressions or a body that writes
// out[0] .. out[K-1]; the description round-trips while scalar jobs keep
// their hashes; and each integrand that disagrees with its count, or
// combination not supported, names its key and line.
#include <gtest/gtest.h>

#include <string>

#include "config_support.hpp"
#include "integrate/integrate_source.hpp"
#include "strata/config.hpp"

namespace strata {
namespace {

const std::string kHead = "[[job]]\nname = \"c\"\ndims = 2\nsamples = 100000\n";

Job job(const std::string& body) { return test::job_from_toml(kHead + body); }

TEST(ComponentsConfig, AnArrayOfExpressionsIsOneComponentEach) {
  const Job j = job("integrand = [\"1\", \"x[0]\", \"x[0] * x[1]\"]\n");
  EXPECT_EQ(j.integral().components, 3);
  EXPECT_FALSE(j.integral().covariance);
  EXPECT_EQ(j.integral().integrand, "out[0] = (1);\nout[1] = (x[0]);\nout[2] = (x[0] * x[1]);\n");
  // Each line of the body is its expression's line of the file.
  EXPECT_EQ(j.integral().integrand_lines.front(), 5);
  // An array of one is the scalar integrand of its expression.
  const Job one = job("integrand = [\"x[0] * x[1]\"]\n");
  EXPECT_EQ(one.integral().components, 1);
  EXPECT_EQ(one.integral().integrand, "x[0] * x[1]");
  EXPECT_EQ(one.hash(), job("integrand = \"x[0] * x[1]\"\n").hash());
  // The kernel takes the vector form.
  const std::string src = integrate_source(j, 1);
  EXPECT_NE(src.find("#define STRATA_COMPONENTS 3"), std::string::npos);
  EXPECT_NE(src.find("void strata_integrand_k(const real* x, real* out"), std::string::npos);
}

TEST(ComponentsConfig, ABodyWritesEveryComponent) {
  const Job j = job("components = 2\ncovariance = true\nintegrand = \"\"\"\nconst real r = x[0] "
                    "* x[1];\nout[0] = r;\nout[1] = r * r;\n\"\"\"\n");
  EXPECT_EQ(j.integral().components, 2);
  EXPECT_TRUE(j.integral().covariance);
  // A loop's subscripts are not literals: the config takes it on trust (an
  // unwritten component reads NaN on the device).
  EXPECT_EQ(job("components = 4\nintegrand = \"for (int k = 0; k < 4; ++k) out[k] = x[0];\"\n")
                .integral()
                .components,
            4);
}

TEST(ComponentsConfig, TheDescriptionRoundTripsAndScalarJobsKeepTheirHashes) {
  const Job j = job(
      "integrand = [\"x[0]\", \"x[1]\"]\ncovariance = true\nsampler = \"plain\"\nexact = [0.5, 0.5]\n");
  const Job back = job_from_resolved(j.resolved());
  EXPECT_EQ(back.integral().components, 2);
  EXPECT_EQ(back.integral().exact_components, (std::vector<double>{0.5, 0.5}));
  EXPECT_TRUE(back.integral().covariance);
  EXPECT_EQ(back.hash(), j.hash());
  EXPECT_TRUE(integrate_cross(j));
  EXPECT_EQ(moments_per_chunk(j), 2u * 2 + 1);
  // covariance changes the job; components = 1 is the scalar job itself.
  EXPECT_NE(job("integrand = [\"x[0]\", \"x[1]\"]\nsampler = \"plain\"\n").hash(), j.hash());
  const Job one = job("integrand = \"x[0]\"\n");
  EXPECT_FALSE(one.resolved().contains("components"));
  EXPECT_EQ(job("components = 1\nintegrand = \"x[0]\"\n").hash(), one.hash());
  EXPECT_EQ(moments_per_chunk(one), 2u);
}

TEST(ComponentsConfig, IntegrandsThatDisagreeWithTheirCountAreRefused) {
  const std::string h = kHead;
  test::expect_config_issue(h + "components = 3\nintegrand = [\"x[0]\", \"x[1]\"]\n",
                            "components", "array of 2 expressions");
  test::expect_config_issue(h + "components = 2\nintegrand = \"x[0]\"\n", "integrand",
                            "one expression, one value");
  test::expect_config_issue(h + "components = 2\nintegrand = \"return x[0];\"\n", "integrand",
                            "returns a value");
  test::expect_config_issue(h + "components = 2\nintegrand = \"out[0] = 1; out[2] = 2;\"\n",
                            "integrand", "writes out[2], past the last component");
  test::expect_config_issue(h + "components = 3\nintegrand = \"out[0] = 1; out[1] = 2;\"\n",
                            "integrand", "never writes out[2]");
  test::expect_config_issue(h + "components = 2\nintegrand = \"real y = x[0];\"\n", "integrand",
                            "never writes out[...]");
  test::expect_config_issue(h + "integrand = [\"x[0]\", \"1;\"]\n", "integrand[1]",
                            "must be an expression");
  test::expect_config_issue(h + "integrand = [\"x[0]\", 2]\n", "integrand[1]", "must be a string");
  test::expect_config_issue(h + "integrand = []\n", "integrand", "empty array");
  test::expect_config_issue(h + "components = 0\nintegrand = \"x[0]\"\n", "components",
                            "integer from 1 to 64");
  test::expect_config_issue(h + "components = 65\nintegrand = \"x[0]\"\n", "components",
                            "integer from 1 to 64");
  test::expect_config_issue(h + "covariance = 1\nintegrand = [\"x[0]\", \"x[1]\"]\n",
                            "covariance", "true or false");
  test::expect_config_issue(h + "covariance = true\nintegrand = \"x[0]\"\n", "covariance",
                            "has one");
}

TEST(ComponentsConfig, CombinationsNotSupportedYetAreRefused) {
  const std::string h = kHead + "integrand = [\"x[0]\", \"x[1]\"]\n";
  test::expect_config_issue(h + "sampler = \"vegas\"\n", "integrand", "vegas");
  test::expect_config_issue(h + "exact = 1.0\n", "exact", "give an array of 2 values");
  test::expect_config_issue(h + "exact = [1.0, 2.0, 3.0]\n", "exact", "3 values for 2 components");
  test::expect_config_issue(kHead + "integrand = \"x[0]\"\nexact = [1.0]\n", "exact",
                            "one component");
  test::expect_config_issue(h + "exact = [1.0, \"a\"]\n", "exact[1]", "finite number");
  test::expect_config_issue(h + "importance = { method = \"tabulated\" }\n", "integrand",
                            "tabulated importance");
  test::expect_config_issue(
      h + "[job.sweep]\nsamples = [1000, 10000]\nsamplers = [\"vegas\", \"sobol\"]\n",
      "sweep.samplers", "vegas does not run a job of components yet");
  test::expect_config_issue(h + "params = { out = 1.0 }\n", "params.out", "rename");
  // The plain sampler's covariance keeps every pair's co-moments per lane.
  std::string many = "integrand = [";
  for (int k = 0; k < 17; ++k) many += std::string(k ? ", " : "") + "\"x[0]\"";
  test::expect_config_issue(kHead + many + "]\ncovariance = true\nsampler = \"plain\"\n",
                            "covariance", "the limit is 16");
}

}  // namespace
}  // namespace strata
