#pragma once
// The commands of the strata executable: each prints what it did and
// returns its exit status. All configs are validated and all kernels built
// before any job runs; a refused run writes nothing.
#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "cli/request.hpp"
#include "run/sweep.hpp"
#include "strata/job.hpp"

namespace strata {

int run_command(const RunRequest& req, std::ostream& out, std::ostream& err);
// Validates configs and builds their kernels; runs nothing, writes nothing.
int check_command(const RunRequest& req, std::ostream& out, std::ostream& err);
int devices_command(std::ostream& out, std::ostream& err);

struct SweepRequest {
  RunRequest run;                      // configs, device, out, seed, shard, ...
  std::vector<std::uint64_t> samples;  // empty: each job's [job.sweep] samples
  std::vector<Sampler> samplers;       // empty: [job.sweep] samplers, else the job's
};
// `strata sweep`: each job at a list of sample counts; writes
// <out>/<name>.sweep.{csv,json,svg}, or with --shard a partial sweep.
int sweep_command(const SweepRequest& req, std::ostream& out, std::ostream& err);
// A sweep joined from its shards' partial sweeps, to be written once every
// job of a merge has been joined.
struct JoinedSweep {
  Plan plan;
  std::vector<Point> points;
  std::string device;
};
// Joins partial sweeps (file, content), checked by read_partials, by job;
// a sweep that cannot be joined is reported on err, left out and counted in
// *refused.
std::vector<JoinedSweep> join_sweeps(
    const std::vector<std::pair<std::string, nlohmann::json>>& files, std::ostream& err,
    std::size_t* refused);
// Writes a joined sweep's CSV, JSON and SVG and says where; throws when
// they cannot be written.
void write_joined_sweep(const JoinedSweep& s, const std::filesystem::path& out_dir, bool quiet,
                        std::ostream& out);

struct CompareRequest {
  RunRequest run;                 // configs, device, seed, samples, precision, time limit, ...
  std::string job;                // --job; "" for the configs' only integrate job
  std::vector<Sampler> samplers;  // empty: every integrate sampler
  bool json = false;              // one JSON array on stdout instead of the table
};
// `strata compare`: one integrate job with each sampler at the same samples
// and seed, in memory (it writes no files), and a row per sampler: estimate,
// stderr, seconds, efficiency against plain, vegas's chi^2/dof and
// reliability, the error in sigmas. A sampler the job cannot use is a row
// saying why. Exit 0 when every row ran or was refused; 1 when one failed;
// 2 when nothing could run.
int compare_command(const CompareRequest& req, std::ostream& out, std::ostream& err);

struct MergeRequest {
  std::vector<std::string> parts;  // partial result files, or directories of them
  std::filesystem::path out_dir = "results";
  bool quiet = false;
};
// Partial results of shards into the results an unsharded run would have
// written. Exit 0 when every job merged, 2 when the parts are inconsistent
// (nothing is written for that job), naming what is missing or overlapping.
int merge_command(const MergeRequest& req, std::ostream& out, std::ostream& err);

}  // namespace strata
