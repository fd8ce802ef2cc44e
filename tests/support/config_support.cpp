#include "config_support.hpp"

#include <vector>

namespace strata::test {

Job job_from_toml(const std::string& toml) {
  std::vector<ConfigIssue> issues;
  auto jobs = parse_config(toml, "test.toml", Overrides{}, issues);
  for (const auto& i : issues) ADD_FAILURE() << i.str();
  if (jobs.size() != 1) {
    ADD_FAILURE() << "expected one job, got " << jobs.size();
    return Job{};
  }
  return jobs[0];
}

void expect_config_issue(const std::string& toml, const std::string& key,
                         const std::string& words) {
  std::vector<ConfigIssue> issues;
  parse_config(toml, "t.toml", Overrides{}, issues);
  bool found = false;
  for (const auto& i : issues)
    found = found || (i.key.find(key) != std::string::npos &&
                      i.reason.find(words) != std::string::npos && i.file == "t.toml");
  EXPECT_TRUE(found) << "wanted an issue on " << key << " saying '" << words << "' for:\n"
                     << toml << (issues.empty() ? "(no issue)" : "got: " + issues[0].str());
}

}  // namespace strata::test
