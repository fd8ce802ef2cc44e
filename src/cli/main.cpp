// strata: the command line. It parses arguments and calls the library.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <optional>

#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "core/counts.hpp"
#include "core/text.hpp"
#include "strata/config.hpp"
#include "strata/version.hpp"

namespace {

std::uint64_t count_arg(const std::string& text) {
  std::string why;
  auto n = strata::parse_count(text, &why);
  if (!n) throw CLI::ValidationError("--samples", why);
  return *n;
}

std::vector<strata::Sampler> sampler_list(const std::string& text) {
  std::vector<strata::Sampler> out;
  std::stringstream ss(text);
  std::string name;
  while (std::getline(ss, name, ',')) {
    // "independent" is a render's name for plain sampling; the command line
    // takes both, as it may name the samplers of integrals and renders alike.
    auto s = name == "independent" ? std::optional(strata::Sampler::Plain)
                                   : strata::sampler_from_string(name);
    if (!s) {
      std::string all;
      for (const auto& n : strata::sampler_names()) all += (all.empty() ? "" : ", ") + n;
      throw CLI::ValidationError("--sampler", "unknown sampler '" + strata::printable(name) +
                                                  "'; expected " + all +
                                                  " (independent: plain, as renders call it)");
    }
    if (std::find(out.begin(), out.end(), *s) == out.end()) out.push_back(*s);
  }
  if (out.empty()) throw CLI::ValidationError("--sampler", "name at least one sampler");
  return out;
}

// 0 to 2^64 - 1, every seed there is; digits only, so that "-5" is not
// read as 2^64 - 5 nor 2^64 saturated to the largest.
std::uint64_t seed_arg(const std::string& text) {
  const std::string why = "'" + strata::printable(text) +
                          "' is not a seed: give a whole number from 0 to 18446744073709551615";
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
    throw CLI::ValidationError("--seed", why);
  std::uint64_t v = 0;
  for (char c : text) {
    const auto d = static_cast<std::uint64_t>(c - '0');
    if (v > (UINT64_MAX - d) / 10) throw CLI::ValidationError("--seed", why);
    v = v * 10 + d;
  }
  return v;
}

// A work-group size: a whole number from 1 to kMaxWorkGroup (no device has
// larger groups).
constexpr std::size_t kMaxWorkGroup = 4096;
std::size_t work_group_arg(const std::string& text) {
  std::size_t v = 0;
  const bool digits = !text.empty() && text.size() <= 5 &&
                      text.find_first_not_of("0123456789") == std::string::npos;
  if (digits) v = std::stoul(text);
  if (!digits || v < 1 || v > kMaxWorkGroup)
    throw CLI::ValidationError("--work-group-size",
                               "'" + strata::printable(text) +
                                   "' is not a work-group size: give a whole number from 1 to " +
                                   std::to_string(kMaxWorkGroup));
  return v;
}

// Seconds between checkpoints: finite and at least 0.
std::string checkpoint_every_problem(const std::string& text) {
  std::size_t used = 0;
  double v = -1;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v) || v < 0)
    return "'" + strata::printable(text) +
           "' is not a number of seconds: give a finite number of at least 0 (0: only on "
           "SIGINT/SIGTERM)";
  return "";
}

// The subcommands, and a hint when argv names none of them: CLI11 alone
// says only that one is required.
const std::vector<std::string> kCommands = {"run", "sweep", "compare", "merge", "check", "devices"};
std::string unknown_command(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') return "";
  const std::string given = argv[1];
  if (std::find(kCommands.begin(), kCommands.end(), given) != kCommands.end()) return "";
  const std::string hint = strata::closest_key(given, kCommands);
  return "unknown command '" + strata::printable(given) + "'" +
         (hint.empty() ? "" : " (did you mean '" + hint + "'?)") +
         "; the commands are run, sweep, compare, merge, check and devices (strata --help)";
}

strata::Precision precision_arg(const std::string& text) {
  if (text == "single") return strata::Precision::Single;
  if (text == "double") return strata::Precision::Double;
  throw CLI::ValidationError(
      "--precision", "'" + strata::printable(text) + "' is not a precision: give single or double");
}

strata::Shard shard_arg(const std::string& text) {
  std::string why;
  auto s = strata::parse_shard(text, &why);
  if (!s) throw CLI::ValidationError("--shard", why);
  return *s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"strata: Monte Carlo integration on OpenCL devices"};
  app.set_version_flag("--version", std::string("strata ") + strata::kVersion);
  app.require_subcommand(1);

  strata::RunRequest req;
  strata::MergeRequest merge_req;
  std::string samples, samplers, shard, seed, work_group, precision, out_dir = "results";
  double time_limit = 0;

  auto add_common = [&](CLI::App* c) {
    c->add_option("CONFIG", req.configs, "TOML config files or directories of them")->required();
    c->add_option("--device", req.device,
                  "OpenCL device: P:D, cpu, gpu or part of its name (default: first CPU)");
    c->add_option("--seed", seed, "Seed for every job (replaces the configs' seed)");
  };
  auto add_running = [&](CLI::App* c) {
    c->add_option("--out", out_dir, "Directory for result files")->capture_default_str();
    c->add_flag("--quiet,-q", req.quiet, "Print nothing but errors");
    c->add_option("--work-group-size", work_group,
                  "OpenCL work-group size (default: strata's choice); results do not depend on it");
    c->add_option("--shard", shard,
                  "Run only shard I of N (I from 0) and write a partial result; join the "
                  "shards with strata merge");
  };

  CLI::App* run = app.add_subcommand("run", "Run the jobs in the configs and write results");
  add_common(run);
  // --spp is the same count under a render's name for it: its samples per pixel.
  run->add_option("--samples,--spp", samples,
                  "Samples for every job, e.g. 1e8; a render job's samples per pixel "
                  "(replaces the configs')");
  run->add_option("--sampler", samplers, "Sampler for every job (replaces the configs')");
  add_running(run);
  run->add_flag("--keep-going,-k", req.keep_going,
                "Run the valid jobs when some configs or kernels are bad (exit status 1)");
  run->add_flag("--restart", req.restart,
                "Start jobs afresh, ignoring and replacing their checkpoints");
  run->add_option("--time-limit", time_limit,
                  "Seconds any job may run before it is stopped, its checkpoint kept (replaces "
                  "the configs' time_limit)")
      ->check(CLI::PositiveNumber);
  run->add_option("--checkpoint-every", req.checkpoint_interval,
                  "Seconds between checkpoints of a running job (0: only on SIGINT/SIGTERM)")
      ->check(checkpoint_every_problem)
      ->capture_default_str();

  CLI::App* sweep = app.add_subcommand(
      "sweep", "Run jobs at a list of sample counts; write CSV, JSON and an SVG plot");
  add_common(sweep);
  sweep->add_option("--samples,--spp", samples,
                    "Sample counts: 1e3,1e4,1e5 or a range 1e3:1e8:x10 (default: the job's "
                    "[job.sweep] samples); a render job's samples per pixel, e.g. 1:1024:x4");
  sweep->add_option("--sampler", samplers,
                    "Samplers to compare, e.g. plain,stratified or, for a render, "
                    "independent,stratified,sobol (default: [job.sweep] samplers, else the "
                    "job's sampler)");
  add_running(sweep);
  sweep->add_flag(
      "--keep-going,-k", req.keep_going,
      "Sweep the valid jobs when some configs, sweeps or kernels are bad (exit status 1)");

  strata::CompareRequest compare_req;
  CLI::App* compare = app.add_subcommand(
      "compare",
      "Run one integrate job with every sampler at the same samples and seed, and print how "
      "efficient each is; write no files");
  add_common(compare);
  compare->add_option("--job", compare_req.job,
                      "The job to compare (default: the configs' only integrate job)");
  compare->add_option("--samples", samples,
                      "Samples for every sampler, e.g. 1e7 (replaces the config's)");
  compare->add_option("--sampler", samplers,
                      "Samplers to compare, in order, e.g. plain,sobol (default: plain, "
                      "stratified, latin, sobol, vegas)");
  compare->add_option("--precision", precision,
                      "single or double: the type `real` for every sampler (replaces the "
                      "config's)");
  compare->add_flag("--json", compare_req.json,
                    "Print the rows as one JSON array on stdout, and nothing else there");
  compare->add_option("--work-group-size", work_group,
                      "OpenCL work-group size (default: strata's choice); results do not depend "
                      "on it");
  compare
      ->add_option("--time-limit", time_limit,
                   "Seconds each sampler may run before it is stopped (replaces the config's "
                   "time_limit)")
      ->check(CLI::PositiveNumber);

  CLI::App* check =
      app.add_subcommand("check", "Validate configs and build their kernels; run nothing");
  add_common(check);
  check->add_option("--samples,--spp", samples,
                    "Samples for every job; a render job's samples per pixel (replaces the "
                    "configs')");

  for (CLI::App* c : {run, check, compare})
    c->add_flag_callback(
        "--no-isolation", [&] { req.isolate = false; },
        "Build and run in this process, not in a worker process (for debugging: a crashing "
        "kernel then ends the whole run)");

  CLI::App* merge = app.add_subcommand(
      "merge", "Merge the partial results of shards into the results of the whole jobs");
  merge->add_option("PARTS", merge_req.parts, "Partial result files, or directories of them")
      ->required();
  merge->add_option("--out", merge_req.out_dir, "Directory for merged results")
      ->capture_default_str();
  merge->add_flag("--quiet,-q", merge_req.quiet, "Print nothing but errors");

  app.add_subcommand("devices", "List OpenCL platforms and devices");

  strata::SweepRequest sweep_req;
  if (const std::string why = unknown_command(argc, argv); !why.empty()) {
    std::cerr << "error: " << why << "\n";
    return strata::kExitUsage;
  }
  try {
    app.parse(argc, argv);
    if (!samples.empty()) {
      if (app.got_subcommand("sweep")) {
        std::string why;
        auto list = strata::parse_count_list(samples, &why);
        if (!list) throw CLI::ValidationError("--samples", why);
        sweep_req.samples = *list;
      } else {
        req.overrides.samples = count_arg(samples);
      }
    }
    const bool samplers_given =
        run->count("--sampler") || sweep->count("--sampler") || compare->count("--sampler");
    if (samplers_given) {
      sweep_req.samplers = sampler_list(samplers);
      compare_req.samplers = sweep_req.samplers;
      if (app.got_subcommand("run")) {
        if (sweep_req.samplers.size() != 1)
          throw CLI::ValidationError("--sampler", "run takes one sampler");
        req.overrides.sampler = sweep_req.samplers[0];
      }
    }
    if (!shard.empty()) req.shard = shard_arg(shard);
    for (CLI::App* c : {run, check, sweep, compare})
      if (c->count("--seed")) req.overrides.seed = seed_arg(seed);
    for (CLI::App* c : {run, sweep, compare})
      if (c->count("--work-group-size")) req.work_group_size = work_group_arg(work_group);
    if (compare->count("--precision")) req.overrides.precision = precision_arg(precision);
    for (CLI::App* c : {run, sweep})
      if (c->count("--shard") && shard.empty()) req.shard = shard_arg(shard);
    for (const std::string& p : {out_dir, merge_req.out_dir.string()})
      if (p.size() > strata::kMaxPathBytes)
        throw CLI::ValidationError("--out", "the path is " + std::to_string(p.size()) +
                                                " bytes long; the limit is " +
                                                std::to_string(strata::kMaxPathBytes));
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : strata::kExitUsage;
  }
  if (run->count("--time-limit") || compare->count("--time-limit")) {
    if (!std::isfinite(time_limit)) {
      std::cerr << "--time-limit: must be a finite number of seconds above 0\n";
      return strata::kExitUsage;
    }
    req.time_limit = time_limit;
  }
  req.out_dir = out_dir;
  req.progress = strata::stderr_is_tty();

  // The commands report what they expect to go wrong; anything else still
  // ends with a message and a status, never with std::terminate.
  try {
    if (app.got_subcommand("devices")) return strata::devices_command(std::cout, std::cerr);
    if (app.got_subcommand("check")) return strata::check_command(req, std::cout, std::cerr);
    if (app.got_subcommand("merge")) return strata::merge_command(merge_req, std::cout, std::cerr);
    if (app.got_subcommand("compare")) {
      compare_req.run = req;
      return strata::compare_command(compare_req, std::cout, std::cerr);
    }
    if (app.got_subcommand("sweep")) {
      sweep_req.run = req;
      return strata::sweep_command(sweep_req, std::cout, std::cerr);
    }
    return strata::run_command(req, std::cout, std::cerr);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return strata::kExitJobFailed;
  }
}
