// Domains and importance methods: a config that makes no sense is refused
// with an issue on its key.
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>
#include <vector>

#include "strata/config.hpp"

namespace strata {
namespace {

// Each config fragment (added to a minimal valid job) must be refused with
// an issue on `key` whose reason contains `says`.
struct Refusal {
  const char* toml;
  const char* key;
  const char* says;
};

void expect_refused(std::initializer_list<Refusal> cases) {
  for (const Refusal& b : cases) {
    std::vector<ConfigIssue> issues;
    parse_config(std::string("[[job]]\nname = \"d\"\nintegrand = \"1\"\nsamples = 1000\n") + b.toml,
                 "d.toml", {}, issues);
    bool found = false;
    for (const auto& i : issues)
      found = found || (i.key == b.key && i.reason.find(b.says) != std::string::npos);
    EXPECT_TRUE(found) << b.toml << "\n" << (issues.empty() ? "(no issue)" : issues[0].str());
  }
}

TEST(DomainConfig, NonsenseIsRefusedWithTheKey) {
  expect_refused({
      {"domain = \"hemisphere\"\ndims = 2\n", "job[0].dims", "must be 3"},
      {"domain = \"sphere\"\nlower = -1.0\n", "job[0].lower", "no meaning on the sphere"},
      {"domain = \"disc\"\n", "job[0].domain", "unknown domain 'disc'"},
      {"dims = 3\nimportance = { method = \"cosine\" }\n", "job[0].importance.method",
       "set domain = \"hemisphere\""},
      {"domain = \"hemisphere\"\nimportance = { method = \"cosnie\" }\n",
       "job[0].importance.method", "unknown method 'cosnie'"},
      {"domain = \"hemisphere\"\nimportance = { method = \"cosine\", exponant = 2 }\n",
       "job[0].importance.exponant", "did you mean 'exponent'"},
      {"domain = \"hemisphere\"\nimportance = { method = \"cosine\", exponent = -1 }\n",
       "job[0].importance.exponent", "from 0"},
      {"domain = \"simplex\"\ndims = 1024\n", "job[0].dims", "below 1024"},
  });
}

TEST(InverseCdf, BadSettingsAreRefused) {
  expect_refused({
      {"dims = 2\nimportance = { method = \"inverse_cdf\", pdf = \"1\" }\n",
       "job[0].importance.inverse_cdf", "is missing"},
      {"dims = 2\nimportance = { method = \"inverse_cdf\", pdf = [\"1\", \"1\", \"1\"], "
       "inverse_cdf = \"u\" }\n",
       "job[0].importance.pdf", "has 3 expressions but dims = 2"},
      {"domain = \"sphere\"\nimportance = { method = \"inverse_cdf\", pdf = \"1\", "
       "inverse_cdf = \"u\" }\n",
       "job[0].importance.method", "needs domain = \"box\""},
      {"domain = \"hemisphere\"\nimportance = { method = \"cosine\", pdf = \"1\" }\n",
       "job[0].importance.pdf", "is not a key of method = \"cosine\""},
      {"dims = 1\nparams = { u = 0.5 }\nimportance = { method = \"inverse_cdf\", pdf = \"1\", "
       "inverse_cdf = \"u\" }\n",
       "job[0].params.u", "argument of the importance expressions"},
  });
}

}  // namespace
}  // namespace strata
