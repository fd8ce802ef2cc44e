#include "integrate/vegas_integrator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "core/launch_pacer.hpp"
#include "kernels/common/shared.h"
#include "strata/error.hpp"

namespace strata {
namespace {

using Clock = std::chrono::steady_clock;

// What an iteration trains the map on: the kernel's `train`.
enum class Training : cl_uint {
  None = STRATA_TRAIN_NONE,
  Vegas = STRATA_TRAIN_VEGAS,
  Abs = STRATA_TRAIN_ABS,
};

// One iteration's outputs, in fixed order.
struct IterationOut {
  VegasIteration r;           // over the unit cube
  std::vector<double> train;  // dims rows of bins: the map's training data
  std::vector<double> sigma;  // per hypercube, when asked for
  bool stopped = false;       // by go_on, before the iteration's end: the rest is not set
};

// Runs iterations of kernels/integrate/vegas.cl, with buffers for iterations of up to
// max_n samples and max_h hypercubes. W_, the kernel's lanes, is the size
// of its groups of hypercubes: the bits depend on it as on the lane order
// of plain sampling's sums, and never on the work-group size.
class Iterator {
 public:
  Iterator(Device& device, const IntegrateBuild& pj, std::size_t requested_wg, std::uint64_t max_n,
           std::uint64_t max_h, int bins)
      : device_(device),
        job_(pj.job),
        kernel_(pj.program, "strata_vegas"),
        W_(pj.width),
        data_(upload_job_data(device, pj.job)),
        U_(pj.job.point_dims()),
        B_(bins),
        wg_(vegas_work_group_size(device, requested_wg)),
        // Parts per launch at most: their histograms under 32 MiB.
        hist_parts_(std::min(std::max<std::uint64_t>(1, (std::uint64_t{1} << 22) /
                                                            (static_cast<std::uint64_t>(U_) * B_)),
                             max_n / kVegasPart + 1)),
        // From a part per compute unit, sized in seconds after that.
        pacer_(std::max<std::size_t>(device.info().compute_units, 1),
               std::max<std::size_t>(device.info().compute_units, 1), hist_parts_) {
    const auto wo = CL_MEM_WRITE_ONLY;
    const auto ro = CL_MEM_READ_ONLY;
    // The sigmas and the layout's tables only once an iteration needs them:
    // a job whose allocation stays even never holds their max_h words each.
    // Until then the kernel gets W words.
    max_h_ = max_h;
    sigma_buf_ = cl::Buffer(device.context(), wo, W_ * sizeof(double));
    for (auto& b : table_bufs_) b = cl::Buffer(device.context(), ro, W_ * sizeof(cl_uint));
    grid_buf_ =
        cl::Buffer(device.context(), ro, static_cast<std::size_t>(U_) * B_ * sizeof(cl_ulong));
    hist_buf_ = cl::Buffer(device.context(), wo, hist_parts_ * U_ * B_ * sizeof(double));
    parts_out_ = cl::Buffer(device.context(), wo, hist_parts_ * 2 * sizeof(double));
    parts_counts_ = cl::Buffer(device.context(), wo, hist_parts_ * 2 * sizeof(cl_uint));
    host_hist_.resize(hist_parts_ * U_ * B_);
    host_parts_.resize(hist_parts_ * 2);
    host_part_counts_.resize(hist_parts_ * 2);
  }

  // Fewer intervals from here on, at most the bins it was made for.
  void set_bins(int bins) { B_ = std::min(B_, bins); }

  // Polled after each launch but an iteration's last, with the fraction of
  // the iteration done: false stops the iteration there (run() then returns
  // it with `stopped`). A stop waits for no more than a launch, which the
  // pacer keeps near kLaunchSeconds.
  std::function<bool(double done)> go_on;

  // n samples from first_sample on, over `strata`, on `map`, allocated by
  // sigma (empty: evenly), training the map as `train` says (Abs: on |f J|
  // per sample, for a tabulation pilot). An even allocation needs no
  // tables; an adaptive one sends the kernel its vegas_layout.
  IterationOut run(const VegasMap& map, const VegasHypercubes& strata, std::uint64_t n,
                   std::uint64_t first_sample, const std::vector<double>& sigma, bool want_sigma,
                   Training train) {
    const std::uint64_t H = strata.hypercubes;
    // The queue runs in order, and launch() ends on a blocking read, so the
    // host's copies (members) outlive these writes.
    auto& queue = device_.queue();
    packed_ = map.packed();
    queue.enqueueWriteBuffer(grid_buf_, CL_FALSE, 0, packed_.size() * sizeof(cl_ulong),
                             packed_.data());
    int a = 3;  // after first_sample, first_part and parts, set per launch
    kernel_.setArg(a++, static_cast<cl_uint>(strata.per_axis));
    kernel_.setArg(a++, static_cast<cl_uint>(strata.axes));
    kernel_.setArg(a++, static_cast<cl_uint>(B_));
    kernel_.setArg(a++, static_cast<cl_uint>(want_sigma));
    kernel_.setArg(a++, static_cast<cl_uint>(train));
    kernel_.setArg(a++, static_cast<cl_uint>(job_.seed));
    kernel_.setArg(a++, static_cast<cl_uint>(job_.seed >> 32));
    kernel_.setArg(a++, static_cast<cl_uint>(job_.stream()));
    kernel_.setArg(a++, static_cast<cl_uint>(H));
    // Then listed, k, r and groups_per_part, below; then the buffers.
    kernel_.setArg(kVegasArgReals, data_.reals);
    kernel_.setArg(kVegasArgInts, data_.ints);
    kernel_.setArg(kVegasArgGrid, grid_buf_);
    for (int t = 0; t < 5; ++t)
      kernel_.setArg(kVegasArgTables + t, table_bufs_[t]);  // unused when even
    kernel_.setArg(kVegasArgSigma, sigma_buf_);
    kernel_.setArg(kVegasArgParts, parts_out_);
    kernel_.setArg(kVegasArgPartCounts, parts_counts_);
    kernel_.setArg(kVegasArgHist, hist_buf_);
    IterationOut o;
    double sum = 0, var = 0;
    std::uint64_t n_parts;
    if (want_sigma && !sigma_full_) {
      sigma_buf_ = cl::Buffer(device_.context(), CL_MEM_WRITE_ONLY, max_h_ * sizeof(double));
      sigma_full_ = true;
      kernel_.setArg(kVegasArgSigma, sigma_buf_);
    }
    if (sigma.size() != H) {
      // Even: hypercube h has k + (h < r) samples; parts of whole groups of
      // W hypercubes, at least kVegasPart samples each.
      const std::uint64_t k = n / H, r = n % H;
      const std::uint64_t groups = (H + W_ - 1) / W_;
      const std::uint64_t per_part =
          std::max<std::uint64_t>(1, (kVegasPart + W_ * k - 1) / (W_ * k));
      kernel_.setArg(a++, cl_uint{0});
      kernel_.setArg(a++, static_cast<cl_uint>(k));
      kernel_.setArg(a++, static_cast<cl_uint>(r));
      kernel_.setArg(a++, static_cast<cl_uint>(per_part));
      n_parts = (groups + per_part - 1) / per_part;
    } else {
      const std::vector<std::uint32_t> alloc =
          allocate_vegas(n, H, sigma, job_.integral().vegas.beta);
      layout_ = vegas_layout(alloc, W_, kVegasPart);
      // Each hypercube's first sample, and by position in the order its
      // first sample and count; the order padded with W hypercubes of none.
      first_.resize(H);
      for (std::uint64_t h = 0, j = 0; h < H; j += alloc[h], ++h)
        first_[h] = static_cast<cl_uint>(j);
      layout_.order.resize(H + W_, 0);
      start_.assign(H + W_, 0);
      count_.assign(H + W_, 0);
      for (std::uint64_t q = 0; q < H; ++q) {
        start_[q] = first_[layout_.order[q]];
        count_[q] = alloc[layout_.order[q]];
      }
      if (!tables_full_) {
        for (int t = 0; t < 5; ++t) {
          table_bufs_[t] =
              cl::Buffer(device_.context(), CL_MEM_READ_ONLY, (max_h_ + W_) * sizeof(cl_uint));
          kernel_.setArg(kVegasArgTables + t, table_bufs_[t]);
        }
        tables_full_ = true;
      }
      kernel_.setArg(a++, cl_uint{1});                              // listed
      for (int t = 0; t < 3; ++t) kernel_.setArg(a++, cl_uint{0});  // k, r, groups_per_part: unused
      const std::vector<cl_uint>* tables[5] = {&layout_.order, &start_, &count_, &layout_.groups,
                                               &layout_.part_first};
      for (int t = 0; t < 5; ++t)
        queue.enqueueWriteBuffer(table_bufs_[t], CL_FALSE, 0, tables[t]->size() * sizeof(cl_uint),
                                 tables[t]->data());
      n_parts = layout_.part_first.size() - 1;
    }
    launch(first_sample, n_parts, o, sum, var);
    if (o.stopped) return o;
    o.r.samples = n;
    if (want_sigma) {
      o.sigma.resize(H);
      queue.enqueueReadBuffer(sigma_buf_, CL_TRUE, 0, H * sizeof(double), o.sigma.data());
    }
    const double inv_h = 1.0 / static_cast<double>(H);
    o.r.estimate = sum * inv_h;
    o.r.standard_error = std::sqrt(var) * inv_h;
    return o;
  }

 private:
  // Runs the kernel (its arguments from 3 on set) over n_parts parts, as
  // many per launch as the pacer says (and the histogram buffer holds), and
  // adds up their outputs in part order: into sum that of their hypercube
  // means, into var that of var_h / n_h, the nonfinite counts and the
  // training data into o. So the sums do not depend on the launches.
  void launch(std::uint64_t first_sample, std::uint64_t n_parts, IterationOut& o, double& sum,
              double& var) {
    o.train.assign(static_cast<std::size_t>(U_) * B_, 0.0);
    auto& q = device_.queue();
    for (std::uint64_t p0 = 0, np = 0; p0 < n_parts; p0 += np) {
      if (p0 > 0 && go_on && !go_on(static_cast<double>(p0) / static_cast<double>(n_parts))) {
        o.stopped = true;
        return;
      }
      np = std::min(pacer_.size(), n_parts - p0);
      const auto t0 = Clock::now();
      kernel_.setArg(0, static_cast<cl_ulong>(first_sample));
      kernel_.setArg(1, static_cast<cl_uint>(p0));
      kernel_.setArg(2, static_cast<cl_uint>(np));
      if (wg_ > 0)
        q.enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange((np + wg_ - 1) / wg_ * wg_),
                               cl::NDRange(wg_));
      else
        q.enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange(np), cl::NullRange);
      q.enqueueReadBuffer(parts_out_, CL_FALSE, 0, np * 2 * sizeof(double), host_parts_.data());
      q.enqueueReadBuffer(parts_counts_, CL_FALSE, 0, np * 2 * sizeof(cl_uint),
                          host_part_counts_.data());
      q.enqueueReadBuffer(hist_buf_, CL_TRUE, 0, np * U_ * B_ * sizeof(double), host_hist_.data());
      pacer_.measured(np, std::chrono::duration<double>(Clock::now() - t0).count());
      for (std::uint64_t p = 0; p < np; ++p) {
        sum += host_parts_[2 * p];
        var += host_parts_[2 * p + 1];
        o.r.nonfinite += host_part_counts_[2 * p + 1];
        for (std::size_t i = 0; i < o.train.size(); ++i)
          o.train[i] += host_hist_[p * o.train.size() + i];
      }
    }
  }

  Device& device_;
  const Job& job_;
  cl::Kernel kernel_;
  int W_;  // lanes per work-item
  DataBuffers data_;
  int U_, B_;
  std::size_t wg_;
  std::uint64_t hist_parts_ = 1;
  LaunchPacer pacer_;
  cl::Buffer sigma_buf_, hist_buf_, parts_out_, parts_counts_;
  // The packed map, and the adaptive layout's tables (order, start, count,
  // groups, part_first), with the host's copies they are written from.
  cl::Buffer grid_buf_;
  cl::Buffer table_bufs_[5];
  std::uint64_t max_h_ = 0;
  bool sigma_full_ = false, tables_full_ = false;  // sized for max_h_ hypercubes
  std::vector<cl_ulong> packed_;
  std::vector<cl_uint> first_, start_, count_;
  VegasLayout layout_;
  std::vector<double> host_hist_, host_parts_;
  std::vector<cl_uint> host_part_counts_;
};

// A seed of its own for each set of nets (`which`: 0 the averaged nets, 1
// and 2 the probe's), a function of the job's: their scrambles are then
// independent of one another. The splitmix64 finalizer (Steele, Lea and
// Flood, "Fast splittable pseudorandom number generators", OOPSLA 2014).
std::uint64_t nets_seed(std::uint64_t seed, std::uint64_t which) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (which + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

struct NetsOut {
  Estimate estimate;  // over the job's domain
  bool stopped = false;
};

// `nets` through `map`, drawn by the job's nets program (its map as the
// table of a tabulated density); progress counts from `first_sample`.
NetsOut run_nets(Device& device, const IntegrateBuild& pj, const VegasMap& map,
                 const VegasNets& nets, std::uint64_t which, std::uint64_t first_sample,
                 std::uint64_t stop_index, const RunOptions& opts) {
  IntegrateBuild b = *pj.nets;
  b.job = vegas_nets_job(pj.job, nets, nets_seed(pj.job.seed, which));
  b.table = map.edges();
  RunOptions o;
  o.work_group_size = opts.work_group_size;
  NetsOut out;
  if (opts.progress)
    o.progress = [&](std::uint64_t done, std::uint64_t) {
      opts.progress(first_sample + done, pj.job.samples);
    };
  if (opts.after_launch)
    o.after_launch = [&](std::uint64_t, const Reducer&) {
      return opts.after_launch(stop_index, Reducer{});
    };
  const IntegrateOutcome io = run_integrate(device, b, o);
  out.stopped = !io.complete;
  out.estimate = io.estimate;
  return out;
}

}  // namespace

bool vegas_may_use_nets(const Job& job) {
  const VegasSettings& v = job.integral().vegas;
  if (v.points == VegasPoints::Random || !job.vegas_nets_apply()) return false;
  const std::uint64_t averaged = job.batch * static_cast<std::uint64_t>(v.iterations);
  if (plan_vegas_nets(averaged, kVegasNets).count == 0) return false;
  return v.points == VegasPoints::Sobol || v.probe_samples > 0;
}

Job vegas_nets_job(const Job& job, const VegasNets& nets, std::uint64_t seed) {
  Job j = job;
  j.sampler = Sampler::Sobol;
  j.integral().importance = Importance{};
  j.integral().importance.method = Importance::Method::Tabulated;
  j.integral().vegas = VegasSettings{};
  j.samples = nets.samples();
  j.requested_samples = 0;
  j.batch = nets.net;
  j.batch_given = true;
  j.seed = seed;
  j.target_abs.reset();
  j.target_rel.reset();
  j.time_limit.reset();
  return j;
}

void warm_up_vegas(Device& device, IntegrateBuild& p, std::size_t requested_wg) {
  const auto t0 = Clock::now();
  try {
    // No parts: every work-item returns at once. Its uint arguments 0
    // (nstrat and bins 1), then its buffers.
    cl::Buffer dummy(device.context(), CL_MEM_READ_WRITE, 64);
    cl::Kernel kernel(p.program, "strata_vegas");
    kernel.setArg(0, cl_ulong{0});
    for (cl_uint i = 1; i < kVegasArgReals; ++i)
      kernel.setArg(i, cl_uint{i == 3 || i == 5 ? 1u : 0u});
    for (cl_uint i = kVegasArgReals; i < kVegasArgs; ++i) kernel.setArg(i, dummy);
    const std::size_t wg = vegas_work_group_size(device, requested_wg);
    device.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(wg ? wg : 1),
                                        wg ? cl::NDRange(wg) : cl::NullRange);
    device.queue().finish();
  } catch (const cl::Error& e) {
    throw ClError(e.what(), e.err());
  }
  p.build_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
}

int vegas_bins(const Job& job) {
  if (job.integral().vegas.bins) return job.integral().vegas.bins;
  const int b = default_vegas_bins(job.batch, job.point_dims());
  // When the averaged iterations' hypercubes lie inside the intervals, so
  // must the warm-up's, so that every iteration trains the map on
  // hypercube variances (see VegasHypercubes): intervals no finer than the
  // warm-up's hypercubes, which the averaged ones cut further.
  const int m = most_vegas_per_axis(job.batch, job.point_dims());
  if (job.integral().vegas.warmup && m >= b) {
    const int mw = most_vegas_per_axis(job.integral().vegas.warmup_samples, job.point_dims());
    if (mw < b && mw >= kVegasDeepCubes) return deep_vegas_bins(mw, m);
  }
  const int most = static_cast<int>(
      std::clamp<std::uint64_t>(job.vegas_smallest_iteration() / 2, 2, kDefaultVegasBins));
  if (b <= most) return b;
  // Fewer: a multiple of the strata per axis, or a divisor of them.
  if (m <= most) return std::max(2, m * (most / m));
  for (int k = most; k >= 2; --k)
    if (m % k == 0) return k;
  return 2;
}

int vegas_step_bins(const Job& job, int bins) {
  const auto& v = job.integral().vegas;
  if (v.bins || v.warmup < 2) return 0;
  const int m = most_vegas_per_axis(job.batch, job.point_dims());
  if (m >= bins) return 0;  // the averaged hypercubes lie inside the intervals already
  const int mw = most_vegas_per_axis(v.warmup_samples, job.point_dims());
  if (mw < kVegasStepCubes) return 0;
  const int b = deep_vegas_bins(mw, m);
  return b < bins ? b : 0;
}

std::uint64_t vegas_averaged_samples(const Job& job, int warmup) {
  const auto& v = job.integral().vegas;
  const auto extra = static_cast<std::uint64_t>(std::max(0, warmup - v.warmup));
  const std::uint64_t planned = job.batch * static_cast<std::uint64_t>(v.iterations);
  const std::uint64_t taken = extra * v.warmup_samples;
  return taken < planned ? (planned - taken) / static_cast<std::uint64_t>(v.iterations) : 0;
}

bool vegas_warmup_goes_on(double movement, bool improving, const Job& job, int warmup,
                          int bins) {
  const auto& v = job.integral().vegas;
  if (!improving || !(movement > kVegasSettledMap) || v.warmup == 0 ||
      warmup >= kVegasLongestWarmup * v.warmup)
    return false;
  const double most = std::max(v.max_warmup_fraction, v.warmup_fraction);
  const auto next = static_cast<std::uint64_t>(warmup + 1) * v.warmup_samples;
  if (static_cast<double>(next) > most * static_cast<double>(job.samples)) return false;
  // Where a warm-up iteration has few samples to an interval, the map moves
  // by its training's noise however long it trains.
  if (v.warmup_samples < kVegasSettleSamples * static_cast<std::uint64_t>(bins)) return false;
  const std::uint64_t now = vegas_averaged_samples(job, warmup);
  const std::uint64_t left = vegas_averaged_samples(job, warmup + 1);
  if (left < std::max({v.warmup_samples, 2 * static_cast<std::uint64_t>(bins),
                       kMinVegasIteration}))
    return false;
  // Not at the averaged iterations' stratification: fewer hypercubes cost
  // more than the map gains (a 3-d step at 2^22: 48 per axis, not 72, and
  // three times the error).
  const int U = job.point_dims();
  return plan_vegas_hypercubes(left, U, bins).hypercubes ==
         plan_vegas_hypercubes(now, U, bins).hypercubes;
}

VegasOutcome run_vegas(Device& device, const IntegrateBuild& pj, const RunOptions& opts) {
  const Job& job = pj.job;
  const auto t0 = Clock::now();
  VegasOutcome out;
  const int U = job.point_dims();
  int B = vegas_bins(job);
  const auto& vs = job.integral().vegas;
  // The warm-up's iterations and all of them: the warm-up goes on past
  // `warmup` while the map still moves (vegas_warmup_goes_on).
  int W = vs.warmup;
  int T = vs.total_iterations();
  // The averaged iterations' samples, fewer when the warm-up went on.
  std::uint64_t per_iteration = job.batch;
  const auto samples_of = [&](int i) { return i < W ? vs.warmup_samples : per_iteration; };
  out.warmup = W;
  out.per_iteration = per_iteration;
  // The hypercubes of each kind of iteration; buffers fit the larger.
  VegasHypercubes warm = plan_vegas_hypercubes(job.integral().vegas.warmup_samples, U, B);
  VegasHypercubes main = plan_vegas_hypercubes(job.batch, U, B);
  // The intervals and hypercubes should the first iteration find a step
  // (the same as above where none is looked for).
  const int B_step = vegas_step_bins(job, B);
  const VegasHypercubes warm_step =
      B_step ? plan_vegas_hypercubes(job.integral().vegas.warmup_samples, U, B_step) : warm;
  const VegasHypercubes main_step = B_step ? plan_vegas_hypercubes(job.batch, U, B_step) : main;
  // The averaged iterations' hypercubes should the warm-up show the map
  // does not pay (vegas_map_useless): its iterations must be alike.
  const bool may_fall_back =
      W >= 2 && job.vegas_iteration_samples(0) == job.vegas_iteration_samples(W - 1);
  VegasHypercubes flat = uniform_vegas_hypercubes(job.batch, U);
  out.hypercubes = main;
  const std::uint64_t max_h =
      std::max({W ? warm_step.hypercubes : 1, W ? warm.hypercubes : 1, main.hypercubes,
                main_step.hypercubes, may_fall_back ? flat.hypercubes : 1});
  const std::uint64_t max_n = std::max(job.integral().vegas.warmup_samples, job.batch);
  const double volume = job.estimate_scale();
  try {
    Iterator iterate(device, pj, opts.work_group_size, max_n, max_h, B);
    VegasMap map(U, B);
    std::vector<double> sigma;  // per hypercube, from the iteration before
    std::uint64_t first_sample = 0;
    int it = 0;
    // Inside an iteration: progress, and a stop (the iteration is then
    // dropped, as a vegas job does not resume).
    if (opts.after_launch)
      iterate.go_on = [&](double done) {
        if (opts.progress)
          opts.progress(
              first_sample + static_cast<std::uint64_t>(
                                 done * static_cast<double>(samples_of(it))),
              job.samples);
        return opts.after_launch(static_cast<std::uint64_t>(it), Reducer{});
      };
    std::vector<VegasIteration> averaged;
    // The map the last averaged iteration ran on, and whether the map is
    // frozen (kVegasWorseMap).
    std::optional<VegasMap> last_map;
    bool frozen = false, uniform = false;
    bool probed = false;  // the probe runs once, where the iterations stop training
    std::vector<VegasIteration> warmed;  // the warm-up's, unit cube
    const auto plan = [&](int i) -> const VegasHypercubes& {
      return i < W ? warm : uniform ? flat : main;
    };
    const auto stopped = [&] {
      out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
      return out;
    };
    // The nets program is there for every job whose points are not
    // "random", of whatever size (a sweep's builds are shared across its
    // sample counts); whether these samples allow nets is the job's.
    const VegasPoints points = job.integral().vegas.points;
    const bool use_nets = pj.nets && vegas_may_use_nets(job);
    // The rest of the averaged samples as Sobol' nets through m
    // (VegasPoints): all of them after the warm-up ("sobol"), or those
    // after the averaged iterations before the probe and the probe
    // ("auto"), whose estimate is then the inverse-variance weighted mean
    // of the nets' and those iterations'. False when stopped.
    const auto finish_with_nets = [&](const VegasMap& m, const char* map_name) {
      const std::uint64_t rest = per_iteration * (vs.iterations - averaged.size()) +
                                 job.integral().vegas.probe_samples - out.probe_samples;
      const VegasNets nets = plan_vegas_nets(rest, kVegasNets);
      const NetsOut no = run_nets(device, pj, m, nets, 0, first_sample, W, opts);
      if (no.stopped) return false;
      out.points = "sobol";
      out.net_map = map_name;
      out.nets = nets;
      out.bins = m.bins();
      Estimate e = no.estimate;
      double est = e.estimate / volume, se = e.standard_error / volume;
      VegasIteration last;
      last.standard_error = NAN;  // no iteration to check against
      if (!averaged.empty())
        last = averaged.back();
      else if (!warmed.empty())
        last = warmed.back();
      for (const VegasIteration& r : averaged) {
        // An iteration's error rests on its hypercubes' samples, the nets'
        // on their spread; both are unbiased and independent.
        const double wn = se > 0 ? 1 / (se * se) : HUGE_VAL;
        const double wr = r.standard_error > 0 ? 1 / (r.standard_error * r.standard_error) : 0;
        if (std::isfinite(wn) && wr > 0) {
          est = (wn * est + wr * r.estimate) / (wn + wr);
          se = 1 / std::sqrt(wn + wr);
        }
        e.used += r.samples - r.nonfinite;
        e.nonfinite += r.nonfinite;
      }
      out.doubts = vegas_net_doubts(no.estimate.estimate / volume,
                                    no.estimate.standard_error / volume, last, e.nonfinite);
      e.batches = nets.count + averaged.size();
      out.reliable = out.doubts.empty();
      // Nets have no iterations whose agreement chi^2 could test.
      out.average.estimate = est;
      out.average.standard_error = se;
      out.average.dof = static_cast<int>(nets.count) - 1;
      e.estimate = est * volume;
      e.standard_error = se * volume;
      e.variance = e.standard_error * e.standard_error * static_cast<double>(e.used);
      // The nets' Student t factor (their spread's degrees of freedom).
      e.ci95_lo = e.estimate - e.ci95_factor * e.standard_error;
      e.ci95_hi = e.estimate + e.ci95_factor * e.standard_error;
      out.estimate = e;
      out.complete = true;
      return true;  // the caller returns stopped(), which times it
    };
    if (W == 0 && use_nets && points == VegasPoints::Sobol) {
      if (finish_with_nets(VegasMap(U, 1), "uniform")) out.map = "uniform";
      return stopped();
    }
    for (; it < T; ++it) {
      const std::uint64_t n = samples_of(it);
      const VegasHypercubes& strata = plan(it);
      const std::uint64_t H = strata.hypercubes;
      // The first averaged iteration may cut the cube differently from the
      // warm-up: its sigmas do not carry over.
      if (sigma.size() != H) sigma.clear();
      // The next iteration moves samples by this one's sigmas only if it has
      // the same hypercubes and samples enough to spare (vegas_adapts).
      const bool next_adapts = it + 1 < T && job.integral().vegas.beta > 0 &&
                               plan(it + 1).hypercubes == H &&
                               vegas_adapts(samples_of(it + 1), H);
      // The map is refined after every iteration but the last.
      IterationOut o = iterate.run(map, strata, n, first_sample, sigma, next_adapts,
                                   it + 1 < T && !frozen ? Training::Vegas : Training::None);
      if (o.stopped) {
        out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        return out;
      }
      sigma = std::move(o.sigma);
      VegasIteration r = o.r;
      bool revert = false;
      if (it < W) warmed.push_back(r);
      if (it == W - 1 && W >= 2 && r.standard_error > 0)
        out.map_gain = (warmed[0].standard_error * warmed[0].standard_error) /
                       (r.standard_error * r.standard_error);
      if (may_fall_back && it == W - 1 &&
          vegas_map_useless(warmed[0], {warmed.begin() + 1, warmed.end()})) {
        // The averaged iterations go on the uniform map, as deep as they
        // may; the map is not trained again.
        uniform = frozen = true;
        // One interval: every hypercube lies inside it, and the kernel
        // maps its samples by the hypercube's affine map, with no lookup
        // per sample.
        B = 1;
        map = VegasMap(U, B);
        iterate.set_bins(B);
        out.hypercubes = flat;
        out.map = "uniform";
      }
      if (it >= W) {
        // Averaged iterations have equal samples and hypercubes: one whose
        // error grew on a refined map says the refinement made it worse.
        if (!averaged.empty() && !frozen) revert = vegas_map_got_worse(averaged.back(), r);
        averaged.push_back(r);
      }
      r.estimate *= volume;
      r.standard_error *= volume;
      out.iterations.push_back(r);
      if (revert) {
        map = *last_map;
        frozen = true;
        out.map = "frozen";
      } else if (it >= W) {
        last_map = map;
      }
      if (it == 0 && B_step && (out.step_axis = vegas_step_axis(o.train, U, B)) >= 0) {
        // From here on the map trains on the hypercubes' variances, which
        // gather its intervals at the step (vegas_step_axis). It starts
        // again from the uniform map: the (f J)^2 one leaves an interval
        // over the step and the zero beyond, whose sliver of f the next
        // iterations sample thinly (on a 3-d step, errors 4 times the
        // uniform map's).
        map = VegasMap(U, B_step);
        B = B_step;
        warm = warm_step;
        main = main_step;
        out.hypercubes = main;
        iterate.set_bins(B);
        sigma.clear();
      } else if (it + 1 < T && !frozen) {
        // Trained on hypercube variances (after a step), the refinement
        // keeps a share of the map it refines (kVegasStepKeep).
        const VegasMap before = map;
        map.refine(o.train, vs.alpha);
        if (out.step_axis >= 0) map.blend(before, kVegasStepKeep);
        if (it == W - 1 && !uniform && out.step_axis < 0 &&
            vegas_warmup_goes_on(vegas_map_movement(before, map), vegas_still_improving(warmed),
                                 job, W, B)) {
          // One more warm-up iteration, out of the averaged ones' samples;
          // their hypercubes are cut for what is left them.
          out.warmup = ++W;
          ++T;
          out.per_iteration = per_iteration = vegas_averaged_samples(job, W);
          main = plan_vegas_hypercubes(per_iteration, U, B);
          flat = uniform_vegas_hypercubes(per_iteration, U);
          out.hypercubes = main;
        }
      }

      first_sample += n;
      if (opts.progress) opts.progress(first_sample, job.samples);
      if (it + 1 < T && opts.after_launch && !opts.after_launch(it + 1, Reducer{})) {
        out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        return out;
      }
      if (it == W - 1 && use_nets && points == VegasPoints::Sobol) {
        finish_with_nets(map, uniform ? "uniform" : "adaptive");
        return stopped();
      }
      const double movement = it >= W && !uniform && !frozen && last_map
                                  ? vegas_map_movement(*last_map, map)
                                  : 0;
      if (it == W) out.map_movement = movement;
      // Whether the averaged iterations train the map on their hypercubes'
      // variances (each hypercube inside one interval per axis).
      const bool on_variances = out.hypercubes.axes == U && out.hypercubes.per_axis >= B &&
                                out.hypercubes.per_axis % B == 0;
      if (!probed && it >= W && it + 1 < T && use_nets && points == VegasPoints::Auto &&
          vegas_iterations_done_training(movement, frozen, on_variances, averaged)) {
        probed = true;
        // The probe: nets through the map as the last averaged iteration
        // left it and through the uniform one, each against the iteration
        // on that map
        // (vegas_net_gain), a random one on about the same map with all its
        // samples: the warm-up's last, on a map still converging, can be
        // thousands of times worse (a narrow 10-d peak). Not while the
        // iterations still train the map (vegas_iterations_done_training):
        // nets would freeze what they go on improving. Once only, and not
        // after the last averaged iteration, which leaves nets no samples.
        const VegasNets probe{vegas_probe_net(job.integral().vegas.warmup_samples),
                              kVegasProbeNets};
        struct Candidate {
          VegasMap map;
          const char* name;
          std::uint64_t which;
        };
        std::vector<Candidate> candidates;
        if (!uniform) candidates.push_back({map, "adaptive", 1});
        candidates.push_back({VegasMap(U, 1), "uniform", 2});
        // The iteration on the map the nets run through: where this one's
        // map was reverted, the one before it.
        const VegasIteration& baseline =
            revert && averaged.size() >= 2 ? averaged[averaged.size() - 2] : averaged.back();
        int pick = -1;
        for (std::size_t c = 0; c < candidates.size(); ++c) {
          const NetsOut po = run_nets(device, pj, candidates[c].map, probe, candidates[c].which,
                                      first_sample, static_cast<std::uint64_t>(W), opts);
          if (po.stopped) return stopped();
          first_sample += probe.samples();
          out.probe_samples += probe.samples();
          const double g = vegas_net_gain(baseline, per_iteration, po.estimate.estimate / volume,
                                          po.estimate.standard_error / volume, probe.samples());
          if (g > out.net_gain) {
            out.net_gain = g;
            pick = static_cast<int>(c);
          }
        }
        if (pick >= 0) {
          finish_with_nets(candidates[pick].map, candidates[pick].name);
          return stopped();
        }
      }
    }

    out.complete = true;
    out.bins = B;
    out.average = average_iterations(averaged);
    out.doubts = vegas_doubts(out.average, averaged);
    out.reliable = out.doubts.empty();
    Estimate& e = out.estimate;
    e.estimate = out.average.estimate * volume;
    e.standard_error = out.average.standard_error * volume;
    e.batches = averaged.size();
    for (const auto& i : averaged) {
      e.used += i.samples - i.nonfinite;
      e.nonfinite += i.nonfinite;
    }
    // The per-sample variance that would give this error with plain
    // sampling of the averaged samples: comparable across samplers.
    e.variance = e.standard_error * e.standard_error * static_cast<double>(e.used);
    // Each iteration's error rests on thousands of samples, so the interval
    // is normal.
    e.ci95_factor = 1.959963984540054;
    e.ci95_lo = e.estimate - e.ci95_factor * e.standard_error;
    e.ci95_hi = e.estimate + e.ci95_factor * e.standard_error;
    out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return out;
  } catch (const cl::Error& e) {
    throw ClError(e.what(), e.err());
  }
}

VegasMap run_tabulation_pilot(Device& device, const IntegrateBuild& pilot, int bins,
                              std::uint64_t samples, double floor, std::size_t requested_wg) {
  const Job& job = pilot.job;
  const int U = job.point_dims();
  // Strata aligned with the histogram's equal intervals: each interval of
  // each axis then gets its share of the pilot exactly.
  const VegasHypercubes strata = plan_vegas_hypercubes(samples, U, bins);
  try {
    Iterator iterate(device, pilot, requested_wg, samples, strata.hypercubes, bins);
    // Far from the main run's indices: the pilot's points are its own.
    const IterationOut o = iterate.run(VegasMap(U, bins), strata, samples, kPilotFirstSample, {},
                                       false, Training::Abs);
    return tabulated_map(U, bins, o.train, floor);
  } catch (const cl::Error& e) {
    throw ClError(e.what(), e.err());
  }
}

}  // namespace strata
