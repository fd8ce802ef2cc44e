#pragma once
// Runs a vegas job: warmup + iterations iterations of kernels/integrate/vegas.cl, each
// on the map and allocation the iterations before it trained, then the
// weighted average of the last `iterations`. Every step on the host is a
// fixed-order function of the kernel's outputs, so a seed gives the same
// bits on any device and work-group size.
#include <cstdint>
#include <string>
#include <vector>

#include "integrate/integrator.hpp"
#include "integrate/vegas.hpp"

namespace strata {

// Samples of an iteration per work-item part (whole groups of hypercubes,
// at least this many samples): fixed by the host, so results do not depend
// on the work-group size.
constexpr std::uint64_t kVegasPart = 4096;

// kernels/integrate/vegas.cl's arguments by position: first_sample (a ulong), then
// uints up to kVegasArgReals, then its buffers in this order (5 tables).
enum VegasArg : unsigned {
  kVegasArgReals = 16,
  kVegasArgInts,
  kVegasArgGrid,
  kVegasArgTables,
  kVegasArgSigma = kVegasArgTables + 5,
  kVegasArgParts,
  kVegasArgPartCounts,
  kVegasArgHist,
  kVegasArgs
};

// The vegas kernel launched once with no work, as warm_up() does for the
// integrate kernel; adds its time to build_seconds.
void warm_up_vegas(Device& device, IntegrateBuild& job, std::size_t work_group_size = 0);

// The map's intervals per axis: the config's bins, or the default for its
// averaged iterations, but no more than half the samples of its smallest
// iteration (fewer than 2 samples to an interval leave most untrained),
// kept commensurate with the averaged iterations' strata.
int vegas_bins(const Job& job);
// The map's intervals should the first iteration find a step in f
// (vegas_step_axis), when it has `bins` before: as many as the warm-up's
// hypercubes per axis (deep_vegas_bins), so that every later iteration
// trains it on the hypercubes' variances; 0 where that does not apply
// (bins set by the config, a warm-up of fewer than 2 iterations or fewer
// than kVegasStepCubes hypercubes per axis, or a map trained so already).
int vegas_step_bins(const Job& job, int bins);

// The warm-up goes on, one iteration of warmup_samples more at a time,
// while the refinement after its last iteration still moved the map by more
// than kVegasSettledMap (vegas_map_movement) and that iteration still did
// better than every one before it (vegas_still_improving): the iterations
// averaged on a map still converging are wasted, and the map converges by
// refinements, not samples (a narrow 10-d peak needs 10 or more). A map
// that moves but no longer improves moves by its training's noise, and so
// does one whose warm-up iterations have fewer than kVegasSettleSamples
// samples to an interval (a 3-d step at 2^17 samples: 11, and the
// extension's sharper map left the averaged iterations' errors too small,
// sum z^2 / K = 2.3 over 64 seeds). Nor does a map trained on the
// hypercubes' variances after a step (vegas_step_axis): it moves by their
// noise, and on a 3-d step at 2^22 a warm-up gone on to 9 iterations left
// the averaged ones errors twice those after 5. The samples come out
// of the averaged iterations, which share what is left evenly (their
// remainder, fewer than `iterations`, is not drawn); the warm-up takes at
// most max_warmup_fraction of the samples (never less than
// warmup_fraction), and the averaged iterations keep at least a warm-up
// iteration's samples, twice the bins and kMinVegasIteration each, and as
// many hypercubes as before; it runs at most kVegasLongestWarmup times
// `warmup` iterations.
// Whether the warm-up of `warmup` iterations so far, whose last refinement
// moved the map by `movement`, takes one more (the map has `bins`).
constexpr int kVegasLongestWarmup = 4;
constexpr std::uint64_t kVegasSettleSamples = 64;
bool vegas_warmup_goes_on(double movement, bool improving, const Job& job, int warmup,
                          int bins);
// The samples of each averaged iteration after a warm-up of `warmup`
// iterations (job.batch at the config's warm-up).
std::uint64_t vegas_averaged_samples(const Job& job, int warmup);

// Whether a vegas job may draw its averaged samples as Sobol' nets: its
// points are not "random", its domain and importance allow them
// (Job::vegas_nets_apply), and its samples leave nets of kMinVegasNet points
// or more (for "auto", also a probe of kVegasProbeNets such nets out of one
// warm-up iteration's samples).
bool vegas_may_use_nets(const Job& job);
// The job as a sobol one that draws `nets` through a tabulated density (the
// vegas map, whose intervals the kernel takes from the table), its
// scrambles keyed by `seed`.
Job vegas_nets_job(const Job& job, const VegasNets& nets, std::uint64_t seed);

struct VegasOutcome {
  Estimate estimate;                       // the average, over the job's domain
  VegasAverage average;                    // of the averaged iterations, unit cube
  std::vector<VegasIteration> iterations;  // every one run, warm-up first, domain scale
  VegasHypercubes hypercubes;              // of the averaged iterations
  // What became of the map: "adaptive" (refined after every iteration but
  // the last), "frozen" (back to the one before and kept, kVegasWorseMap)
  // or "uniform" (the averaged iterations on the uniform map,
  // vegas_map_useless); and the warm-up's gain, its first iteration's
  // variance over its last's (0 with fewer than two).
  std::string map = "adaptive";
  double map_gain = 0;
  // The map's intervals per axis at the end, and the axis on which the
  // first iteration found a step (vegas_step_axis; -1: none, or not looked
  // for), after which the map had vegas_step_bins intervals.
  int bins = 0;
  int step_axis = -1;
  // What the averaged samples were (VegasPoints): "random" iterations or
  // "sobol" nets; for nets, their map ("adaptive": the warm-up's, or
  // "uniform"), how many of how many points, the probe's samples (0 when
  // none ran) and its gain (vegas_net_gain; 0 when none).
  std::string points = "random";
  std::string net_map;
  VegasNets nets;
  std::uint64_t probe_samples = 0;
  double net_gain = 0;
  // vegas_map_movement of the refinement after the first averaged
  // iteration (0 on the uniform map, or with one averaged iteration).
  double map_movement = 0;
  // The warm-up's iterations as run (vegas_warmup_goes_on), and the
  // averaged iterations' samples after it.
  int warmup = 0;
  std::uint64_t per_iteration = 0;
  bool reliable = false;
  std::vector<std::string> doubts;  // why not, when not
  bool complete = false;            // false when stopped by after_launch
  double seconds = 0;
};

// Uses opts.work_group_size, progress (samples done), and after_launch
// (called after each iteration with the next one's index, and after each
// launch inside an iteration with its own; false stops the run, which is
// then not complete). The batch range and stop_after_batch
// do not apply: iterations depend on each other.
VegasOutcome run_vegas(Device& device, const IntegrateBuild& job, const RunOptions& opts);

// The first sample index of a tabulation pilot: 2^62, beyond any job's own.
constexpr std::uint64_t kPilotFirstSample = std::uint64_t{1} << 62;

// The density of `tabulated` importance sampling: a pilot of `samples`
// stratified samples of the job's integrand (`pilot`: the job built as a
// vegas one without importance) histograms |f| on `bins` equal intervals per
// axis, and tabulated_map() turns that into the map the kernel samples.
VegasMap run_tabulation_pilot(Device& device, const IntegrateBuild& pilot, int bins,
                              std::uint64_t samples, double floor, std::size_t requested_wg);

}  // namespace strata
