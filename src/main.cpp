// strata: the command line. It parses arguments and calls the library.
#include <CLI/CLI.hpp>
#include <cmath>
#include <iostream>

#include "strata/progress.hpp"
#include "strata/runner.hpp"
#include "strata/version.hpp"

namespace {

// Sample counts as users write them: 100000, 100_000, 1e6.
std::uint64_t parse_count(const std::string& text) {
  std::string s;
  for (char c : text)
    if (c != '_') s += c;
  if (!s.empty() && s.find_first_not_of("0123456789") == std::string::npos && s.size() < 19) {
    const std::uint64_t n = std::stoull(s);
    if (n < 1) throw CLI::ValidationError("--samples", "must be at least 1");
    return n;
  }
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size() || s.find_first_of("xX") != std::string::npos || !(v >= 1) || v > 9.0e18 || std::floor(v) != v)
    throw CLI::ValidationError("--samples", "'" + text + "' is not a whole number of at least 1");
  return static_cast<std::uint64_t>(v);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"strata: Monte Carlo integration on OpenCL devices"};
  app.set_version_flag("--version", std::string("strata ") + strata::kVersion);
  app.require_subcommand(1);

  strata::RunRequest req;
  std::string samples, out_dir = "results";
  std::uint64_t seed = 0;

  auto add_common = [&](CLI::App* c) {
    c->add_option("CONFIG", req.configs, "TOML config files or directories of them")
        ->required();
    c->add_option("--device", req.device,
                  "OpenCL device: P:D, cpu, gpu or part of its name (default: first CPU)");
    c->add_option("--seed", seed, "Seed for every job (replaces the configs' seed)");
    c->add_option("--samples", samples, "Samples for every job, e.g. 1e8 (replaces the configs')");
  };
  CLI::App* run = app.add_subcommand("run", "Run the jobs in the configs and write results");
  add_common(run);
  run->add_option("--out", out_dir, "Directory for result files")->capture_default_str();
  run->add_flag("--quiet,-q", req.quiet, "Print nothing but errors");
  run->add_option("--work-group-size", req.work_group_size,
                  "OpenCL work-group size (default: the driver's choice); results do not "
                  "depend on it");
  CLI::App* check =
      app.add_subcommand("check", "Validate configs and build their kernels; run nothing");
  add_common(check);
  app.add_subcommand("devices", "List OpenCL platforms and devices");

  try {
    app.parse(argc, argv);
    if (!samples.empty()) req.overrides.samples = parse_count(samples);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : strata::kExitUsage;
  }
  if (run->count("--seed") || check->count("--seed")) req.overrides.seed = seed;
  req.out_dir = out_dir;
  req.progress = strata::stderr_is_tty();

  if (app.got_subcommand("devices")) return strata::devices_command(std::cout, std::cerr);
  if (app.got_subcommand("check")) return strata::check_command(req, std::cout, std::cerr);
  return strata::run_command(req, std::cout, std::cerr);
}
