// strata: the command line. It parses arguments and calls the library.
#include <CLI/CLI.hpp>
#include <iostream>
#include <optional>

#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "core/counts.hpp"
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
      throw CLI::ValidationError("--sampler", "unknown sampler '" + name + "'; expected " + all +
                                                  " (independent: plain, as renders call it)");
    }
    if (std::find(out.begin(), out.end(), *s) == out.end()) out.push_back(*s);
  }
  if (out.empty()) throw CLI::ValidationError("--sampler", "name at least one sampler");
  return out;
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
  std::string samples, samplers, shard, out_dir = "results";
  std::uint64_t seed = 0;

  auto add_common = [&](CLI::App* c) {
    c->add_option("CONFIG", req.configs, "TOML config files or directories of them")->required();
    c->add_option("--device", req.device,
                  "OpenCL device: P:D, cpu, gpu or part of its name (default: first CPU)");
    c->add_option("--seed", seed, "Seed for every job (replaces the configs' seed)");
  };
  auto add_running = [&](CLI::App* c) {
    c->add_option("--out", out_dir, "Directory for result files")->capture_default_str();
    c->add_flag("--quiet,-q", req.quiet, "Print nothing but errors");
    c->add_option("--work-group-size", req.work_group_size,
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
  run->add_option("--checkpoint-every", req.checkpoint_interval,
                  "Seconds between checkpoints of a running job (0: only on SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber)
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

  CLI::App* check =
      app.add_subcommand("check", "Validate configs and build their kernels; run nothing");
  add_common(check);
  check->add_option("--samples,--spp", samples,
                    "Samples for every job; a render job's samples per pixel (replaces the "
                    "configs')");

  CLI::App* merge = app.add_subcommand(
      "merge", "Merge the partial results of shards into the results of the whole jobs");
  merge->add_option("PARTS", merge_req.parts, "Partial result files, or directories of them")
      ->required();
  merge->add_option("--out", merge_req.out_dir, "Directory for merged results")
      ->capture_default_str();
  merge->add_flag("--quiet,-q", merge_req.quiet, "Print nothing but errors");

  app.add_subcommand("devices", "List OpenCL platforms and devices");

  strata::SweepRequest sweep_req;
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
    if (!samplers.empty()) {
      sweep_req.samplers = sampler_list(samplers);
      if (!app.got_subcommand("sweep")) {
        if (sweep_req.samplers.size() != 1)
          throw CLI::ValidationError("--sampler", "run takes one sampler");
        req.overrides.sampler = sweep_req.samplers[0];
      }
    }
    if (!shard.empty()) req.shard = shard_arg(shard);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : strata::kExitUsage;
  }
  if (run->count("--seed") || check->count("--seed") || sweep->count("--seed"))
    req.overrides.seed = seed;
  req.out_dir = out_dir;
  req.progress = strata::stderr_is_tty();

  // The commands report what they expect to go wrong; anything else still
  // ends with a message and a status, never with std::terminate.
  try {
    if (app.got_subcommand("devices")) return strata::devices_command(std::cout, std::cerr);
    if (app.got_subcommand("check")) return strata::check_command(req, std::cout, std::cerr);
    if (app.got_subcommand("merge")) return strata::merge_command(merge_req, std::cout, std::cerr);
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
