#include "integrate/integrator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "cl/kernel_source.hpp"
#include "core/comoments.hpp"
#include "core/launch_pacer.hpp"
#include "integrate/integrate_source.hpp"
#include "integrate/vegas_integrator.hpp"
#include "rng/grid.hpp"
#include "rng/sobol.hpp"
#include "strata/error.hpp"

namespace strata {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The most samples a launch holds: past that, launch overhead is long gone,
// and a lively progress bar and two launches in flight stay cheap in memory.
// Launches are sized in seconds (core/launch_pacer.hpp) up to this.
constexpr std::uint64_t kLaunchSamples = std::uint64_t{1} << 25;

struct LayoutBuffers {
  cl::Buffer ints, inv;
};

LayoutBuffers upload_layout(Device& d, std::uint64_t batch, int dims) {
  const GridLayout L = plan_grid(batch, dims);
  std::vector<cl_uint> ints = {static_cast<cl_uint>(L.radix.size()), static_cast<cl_uint>(L.cells),
                               static_cast<cl_uint>(L.extra)};
  std::vector<cl_double> inv;
  for (auto m : L.radix) {
    ints.push_back(m);
    inv.push_back(1.0 / m);
  }
  // The weights of a sample in a cell of n + 1 samples and of n, after the
  // reciprocals (kernels/integrate/integrate.cl's layout).
  inv.push_back(cell_weight(L, batch, L.per_cell + 1));
  inv.push_back(cell_weight(L, batch, L.per_cell));
  LayoutBuffers b;
  b.ints = cl::Buffer(d.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                      ints.size() * sizeof(cl_uint), ints.data());
  b.inv = cl::Buffer(d.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                     inv.size() * sizeof(cl_double), inv.data());
  return b;
}

}  // namespace

cl::Buffer upload_reals(Device& d, Precision precision, const std::vector<double>& values) {
  const auto flags = CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR;
  if (precision == Precision::Single) {
    std::vector<cl_float> f(values.begin(), values.end());
    return cl::Buffer(d.context(), flags, f.size() * sizeof(cl_float), f.data());
  }
  std::vector<cl_double> r(values.begin(), values.end());
  return cl::Buffer(d.context(), flags, r.size() * sizeof(cl_double), r.data());
}

DataBuffers upload_job_data(Device& d, const Job& job) {
  const JobData data = job_data(job);
  DataBuffers b;
  const auto flags = CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR;
  b.reals = upload_reals(d, job.integral().precision, data.reals);
  std::vector<cl_long> i(data.ints.begin(), data.ints.end());
  b.ints = cl::Buffer(d.context(), flags, i.size() * sizeof(cl_long), i.data());
  return b;
}

namespace {

// The work-group size when the user sets none. On PoCL's CPU device small
// groups run faster than the driver's own choice (docs/PERFORMANCE.md), and
// they keep PoCL's per-group context (private arrays times the group size)
// small.
std::size_t default_work_group_size(const Device& d) { return d.info().type == "cpu" ? 32 : 0; }

}  // namespace

std::size_t work_group_size(const Device& d, std::size_t requested) {
  return requested ? requested : default_work_group_size(d);
}

namespace {

// The work-group size of a launch of `items` work-items in a run of groups of
// `wg`: on a CPU device, where each group runs on one core, a launch too
// small to give every core a group runs in groups of one, so that a short
// launch of a slow integrand still spreads over the cores.
std::size_t launch_group_size(const Device& d, std::size_t wg, std::uint64_t items) {
  if (d.info().type != "cpu" || wg <= 1) return wg;
  return items < std::max<std::size_t>(d.info().compute_units, 1) * wg ? 1 : wg;
}

}  // namespace

std::size_t vegas_work_group_size(const Device& d, std::size_t requested) {
  // A vegas iteration has few work-items (one per part of kVegasPart
  // samples): on a CPU, groups of one keep every core busy.
  return requested ? requested : d.info().type == "cpu" ? 1 : 0;
}

namespace {

std::uint64_t chunks_of(std::uint64_t samples) { return (samples + kChunk - 1) / kChunk; }

// The arguments of kernels/integrate/integrate.cl's strata_integrate, in order.
struct KernelArgs {
  cl_ulong first_sample = 0;
  cl_uint batch_size = 1;
  cl_uint chunks_per_batch = 1;
  cl_uint chunks = 0;
  cl_uint per_item = 1;  // chunks per work-item
  cl_uint key0 = 0, key1 = 0, stream = 0;
  const cl::Buffer* layout = nullptr;
  const cl::Buffer* inv = nullptr;
  const cl::Buffer* reals = nullptr;
  const cl::Buffer* ints = nullptr;
  const cl::Buffer* sobol = nullptr;
  cl_uint sobol_bits = 0;
  const cl::Buffer* moments = nullptr;
  const cl::Buffer* counts = nullptr;
  const cl::Buffer* tries = nullptr;
  const cl::Buffer* table = nullptr;
  cl_uint table_bins = 1;
  cl_ulong point_samples = 0;  // a grid's: samples per point (0: none)
  cl_uint reals_stride = 0;    // a grid's: reals per point
  cl_uint common_random_numbers = 0;
};

// Sets the arguments and enqueues one work-item per per_item chunks, padded to whole
// work-groups of `wg` (0: the driver's choice of group). With an `offset`
// (per_item 1 only), the work-items are chunks [offset, a.chunks) of the
// launch's batches, each written at its own index as in a launch from 0.
void enqueue_integrate(cl::CommandQueue& q, cl::Kernel& k, const KernelArgs& a, std::size_t wg,
                       std::uint64_t offset = 0) {
  k.setArg(0, a.first_sample);
  k.setArg(1, a.batch_size);
  k.setArg(2, a.chunks_per_batch);
  k.setArg(3, a.chunks);
  k.setArg(4, a.per_item);
  k.setArg(5, a.key0);
  k.setArg(6, a.key1);
  k.setArg(7, a.stream);
  k.setArg(8, *a.layout);
  k.setArg(9, *a.inv);
  k.setArg(10, *a.reals);
  k.setArg(11, *a.ints);
  k.setArg(12, *a.sobol);
  k.setArg(13, a.sobol_bits);
  k.setArg(14, *a.moments);
  k.setArg(15, *a.counts);
  k.setArg(16, *a.tries);
  k.setArg(17, *a.table);
  k.setArg(18, a.table_bins);
  k.setArg(19, a.point_samples);
  k.setArg(20, a.reals_stride);
  k.setArg(21, a.common_random_numbers);
  const std::uint64_t items =
      std::max<std::uint64_t>((a.chunks - offset + a.per_item - 1) / a.per_item, 1);
  const cl::NDRange from = offset ? cl::NDRange(offset) : cl::NullRange;
  if (wg > 0)
    q.enqueueNDRangeKernel(k, from, cl::NDRange((items + wg - 1) / wg * wg), cl::NDRange(wg));
  else
    q.enqueueNDRangeKernel(k, from, cl::NDRange(items), cl::NullRange);
}

// Waits for the queue when it goes out of scope, so that no read is still
// writing into host buffers that an exception is about to free.
struct DrainOnExit {
  cl::CommandQueue& q;
  ~DrainOnExit() {
    try {
      q.finish();
    } catch (const cl::Error&) {
    }
  }
};

// A launch: `units` consecutive units of the range, from unit `first_unit`
// of batch `first_batch` on. A unit is a chunk, or a whole batch when
// batches are no bigger than a chunk; so a launch may start or end inside a
// batch, and the host merges a batch once its last unit is in.
struct Launch {
  std::uint64_t first_batch = 0;
  std::uint64_t first_unit = 0;  // of first_batch
  std::uint64_t units = 0;
  std::uint64_t batch_size = 0;
  bool tail = false;
};

}  // namespace

namespace {

// The job's program alone (prepare() adds the programs it leans on).
IntegrateBuild prepare_program(Device& device, ProgramCache& cache, const Job& job) {
  const auto t0 = Clock::now();
  IntegrateBuild p;
  p.job = job;
  if (!device.info().fp64)
    throw std::runtime_error("device " + device.info().name +
                             " has no double precision (cl_khr_fp64), which strata needs to "
                             "accumulate moments; pick another device with --device");
  const std::string opts = build_options();
  const int vw = vector_width(job.integral().precision);
  const CacheStats before = cache.stats();
  auto where = [&] {
    const CacheStats& now = cache.stats();
    return now.compiles > before.compiles     ? "compiled"
           : now.disk_hits > before.disk_hits ? "disk"
                                              : "memory";
  };
  std::string log;
  // Vector lanes need DIMS vectors of private memory per work-item; past a
  // few hundred dimensions scalar work-items are the better shape anyway.
  for (int width : {vw, 1}) {
    if (width > 1 && std::max(job.integral().dims, job.point_dims()) > 256) continue;
    if (auto prog = cache.try_build(device, integrate_source(job, width), opts, &log)) {
      p.program = *prog;
      p.width = width;
      p.cache = where();
      p.build_seconds = since(t0);
      return p;
    }
  }
  // Neither compiled: build once more with the config's positions, so that
  // the log the user reads points into their file.
  cache.try_build(device, integrate_source(job, 1, true), opts, &log);
  throw BuildError("the integrand of job '" + job.name + "' does not compile", log);
}

}  // namespace

IntegrateBuild prepare(Device& device, ProgramCache& cache, const Job& job) {
  const auto t0 = Clock::now();
  IntegrateBuild p = prepare_program(device, cache, job);
  if (job.integral().importance.method == Importance::Method::Tabulated) {
    Job pilot = job;
    pilot.sampler = Sampler::Vegas;
    pilot.integral().importance = Importance{};
    p.pilot = std::make_shared<IntegrateBuild>(prepare_program(device, cache, pilot));
  }
  if (job.sampler == Sampler::Vegas && job.integral().vegas.points != VegasPoints::Random &&
      job.vegas_nets_apply())
    p.nets = std::make_shared<IntegrateBuild>(
        prepare_program(device, cache, vegas_nets_job(job, {kMinVegasNet, 2}, job.seed)));
  p.build_seconds = since(t0);
  return p;
}

void warm_up(Device& device, IntegrateBuild& p, std::size_t requested_wg) {
  // Some drivers (PoCL) finish compiling for a work-group size at the first
  // launch; an empty launch here keeps that out of the sampling time.
  const auto t0 = Clock::now();
  try {
    cl::Buffer dummy(device.context(), CL_MEM_READ_WRITE, 64);
    cl::Kernel kernel(p.program, "strata_integrate");
    KernelArgs a;  // no chunks: every work-item returns at once
    a.layout = a.inv = a.reals = a.ints = a.sobol = a.moments = a.counts = a.tries = a.table =
        &dummy;
    // Both group sizes a run may launch with (launch_group_size).
    const std::size_t wg = work_group_size(device, requested_wg);
    enqueue_integrate(device.queue(), kernel, a, wg);
    if (launch_group_size(device, wg, 0) != wg)
      enqueue_integrate(device.queue(), kernel, a, launch_group_size(device, wg, 0));
    device.queue().finish();
  } catch (const cl::Error& e) {
    throw ClError(e.what(), e.err());
  }
  p.build_seconds += since(t0);
  if (p.pilot) {
    // The pilot is a vegas iteration of the job without importance.
    warm_up_vegas(device, *p.pilot, requested_wg);
    if (p.table.empty()) {
      const Job& job = p.job;
      const auto tp = Clock::now();
      p.table = run_tabulation_pilot(device, *p.pilot, job.integral().importance.bins,
                                     job.integral().importance.pilot,
                                     job.integral().importance.floor, requested_wg)
                    .edges();
      p.pilot_seconds = since(tp);
    }
  }
}

bool target_met(const Job& job, const Reducer& reducer) {
  if (reducer.state().count < kMinTargetBatches) return false;
  const Estimate e = reducer.finish(job.sampler, job.estimate_scale());
  if (!std::isfinite(e.standard_error)) return false;
  const double goal =
      std::max(job.target_abs.value_or(0.0), job.target_rel.value_or(0.0) * std::abs(e.estimate));
  return e.standard_error <= goal;
}

IntegrateOutcome run_integrate(Device& device, const IntegrateBuild& pj, const RunOptions& opts,
                               const Reducer& start) {
  Reducer r = start;
  return run_integrate(device, pj, opts, r);
}

namespace {

// Words of Sobol' scrambling a batch of n samples needs.
std::uint64_t sobol_words(const Job& job, std::uint64_t n) {
  return static_cast<std::uint64_t>(job.point_dims()) * (sobol_index_bits(n) + 1);
}

// The launches of a range of batches, made one at a time as they are
// needed, each of the size asked for (in units) where the range has that
// many left: through the whole batches, then the short last batch (batch
// `full`) if the range holds it. A launch holds at most cap() units counted
// from the start of its first batch, so the buffers of one launch hold any
// launch; one of a batch or more ends at a batch's end.
class LaunchPlan {
 public:
  LaunchPlan(const Job& job, std::uint64_t first, std::uint64_t end) : job_(job) {
    full_ = job.samples / job.batch;
    tail_ = job.samples % job.batch;
    end_ = std::min(end, job.batches());
    next_ = std::min(first, end_);
    per_launch =
        std::max<std::uint64_t>(1, std::min<std::uint64_t>(kLaunchSamples / job.batch, 1u << 16));
    if (job.sampler == Sampler::Sobol)  // a launch's scrambling tables under 16 MiB
      per_launch = std::max<std::uint64_t>(
          1, std::min(per_launch, (std::uint64_t{1} << 22) / sobol_words(job, job.batch)));
    run_tail = tail_ && next_ <= full_ && end_ > full_;
    samples = (std::min(end_, full_) - std::min(next_, full_)) * job.batch + (run_tail ? tail_ : 0);
    max_chunks = std::max(per_launch * chunks_of(job.batch), run_tail ? chunks_of(tail_) : 0);
    max_sobol = job.sampler == Sampler::Sobol ? std::max(per_launch * sobol_words(job, job.batch),
                                                         run_tail ? sobol_words(job, tail_) : 0)
                                              : 1;
  }
  std::uint64_t tail() const { return tail_; }
  // Units in a launch at most.
  std::uint64_t cap() const { return max_chunks; }
  // Units in a work-item.
  std::uint64_t per_item() const {
    return std::max<std::uint64_t>(1, kChunk / std::min<std::uint64_t>(job_.batch, kChunk));
  }
  // The next launch, of up to `want` units, or nullopt after the last.
  std::optional<Launch> next(std::uint64_t want) {
    want = std::max<std::uint64_t>(want, 1);
    const std::uint64_t whole_end = std::min(end_, full_);
    // A batch's units are its chunks (one when it is no bigger than a chunk).
    if (next_ < whole_end) return take(want, chunks_of(job_.batch), whole_end, job_.batch, false);
    if (run_tail && next_ == full_ && full_ < end_)
      return take(want, chunks_of(tail_), full_ + 1, tail_, true);
    return std::nullopt;
  }

  std::uint64_t per_launch = 1;  // batches
  bool run_tail = false;
  std::uint64_t samples = 0;     // in the range
  std::uint64_t max_chunks = 0;  // of one launch
  std::uint64_t max_sobol = 1;   // scrambling words of one launch

 private:
  // Up to `want` units from (next_, unit_) on, of batches of `upb` units
  // that end at batch `stop`.
  Launch take(std::uint64_t want, std::uint64_t upb, std::uint64_t stop, std::uint64_t size,
              bool tail) {
    const std::uint64_t left = (stop - next_) * upb - unit_;
    std::uint64_t end = unit_ + std::min({want, left, max_chunks - unit_});
    if (end > upb) end = end / upb * upb;  // a batch or more: end at a batch's end
    const Launch l{next_, unit_, end - unit_, size, tail};
    next_ += end / upb;
    unit_ = end % upb;
    return l;
  }

  const Job& job_;
  std::uint64_t full_ = 0, tail_ = 0, end_ = 0, next_ = 0;
  std::uint64_t unit_ = 0;  // of batch next_: where the next launch starts
};

// One launch in flight: its output buffers and their host copies.
struct Slot {
  cl::Buffer moments, counts, sobol, tries;
  std::vector<double> host_moments;
  std::vector<cl_uint> host_counts;
  std::vector<cl_ulong> host_tries;
  std::vector<std::uint32_t> host_sobol;
  cl::Event done;
  std::optional<Launch> launch;
  Clock::time_point enqueued;
};

// Everything the kernel reads and writes over a run: the job's values, a
// tabulated job's map, the grids of the whole and the short batch, and two
// slots so that one launch computes while the host merges the other.
struct LaunchBuffers {
  DataBuffers data;
  cl::Buffer table;
  cl_uint table_bins = 1;  // intervals per axis of the table
  LayoutBuffers main_layout, tail_layout;
  Slot slots[2];
};

LaunchBuffers make_buffers(Device& device, const IntegrateBuild& pj, const LaunchPlan& plan) {
  const Job& job = pj.job;
  LaunchBuffers b;
  b.data = upload_job_data(device, job);
  if (job.integral().importance.method == Importance::Method::Tabulated) {
    if (pj.table.empty())
      throw std::logic_error("a tabulated job ran before its warm-up ran the pilot");
    b.table = upload_reals(device, job.integral().precision, pj.table);
    b.table_bins = static_cast<cl_uint>(pj.table.size() / job.point_dims() - 1);
  } else {
    b.table = cl::Buffer(device.context(), CL_MEM_READ_ONLY, 64);
  }
  const int udims =
      job.sampler == Sampler::Stratified ? job.point_dims() : 0;  // only it has a grid
  b.main_layout = upload_layout(device, job.batch, udims);
  b.tail_layout = plan.run_tail ? upload_layout(device, plan.tail(), udims) : b.main_layout;
  if (plan.max_chunks > 0xffffffffull) throw std::runtime_error("batch too large for one launch");
  const bool rejection = job.integral().importance.method == Importance::Method::Rejection;
  const std::uint64_t chunks = plan.max_chunks;
  for (auto& s : b.slots) {
    const std::size_t m = moments_per_chunk(job);
    s.moments = cl::Buffer(device.context(), CL_MEM_WRITE_ONLY, chunks * m * sizeof(double));
    s.counts = cl::Buffer(device.context(), CL_MEM_WRITE_ONLY, chunks * 2 * sizeof(cl_uint));
    s.host_moments.resize(chunks * m);
    s.host_counts.resize(chunks * 2);
    s.sobol = cl::Buffer(device.context(), CL_MEM_READ_ONLY, plan.max_sobol * sizeof(cl_uint));
    // Candidates per chunk, which only rejection sampling writes.
    s.tries = cl::Buffer(device.context(), CL_MEM_WRITE_ONLY,
                         (rejection ? chunks : 1) * sizeof(cl_ulong));
    s.host_tries.resize(rejection ? chunks : 0);
  }
  return b;
}

// Sets the kernel's arguments for launch l (a Sobol' job's scrambles made
// here, while the device works on the launch before), enqueues it and the
// reads of its results into slot s, each unit at its index in the launch.
void enqueue(Device& device, cl::Kernel& kernel, const Job& job, LaunchBuffers& b, Slot& s,
             const Launch& l, std::size_t wg) {
  auto& q = device.queue();
  const LayoutBuffers& lay = l.tail ? b.tail_layout : b.main_layout;
  const std::uint64_t upb = chunks_of(l.batch_size);
  const std::uint64_t first = l.first_unit, end = l.first_unit + l.units;
  const std::uint64_t batches = (end + upb - 1) / upb;  // that the launch touches
  KernelArgs a;
  a.first_sample = l.first_batch * job.batch;
  a.batch_size = static_cast<cl_uint>(l.batch_size);
  a.chunks_per_batch = static_cast<cl_uint>(upb);
  a.chunks = static_cast<cl_uint>(end);
  // Batches smaller than a chunk: several to a work-item, so that each
  // still draws about a chunk's worth of samples. (Such a batch is one unit,
  // so a launch of them starts at unit 0.)
  a.per_item = static_cast<cl_uint>(std::max<std::uint64_t>(1, kChunk / l.batch_size));
  a.key0 = static_cast<cl_uint>(job.seed);
  a.key1 = static_cast<cl_uint>(job.seed >> 32);
  a.stream = job.stream();
  a.layout = &lay.ints;
  a.inv = &lay.inv;
  a.reals = &b.data.reals;
  a.ints = &b.data.ints;
  a.sobol = &s.sobol;
  // A grid's points (Grid::point_samples) in turn, each its row of reals;
  // with common random numbers each point's batches are scrambled as the
  // first point's.
  const Grid& grid = job.integral().grid;
  const std::uint64_t point_batches = grid.point_samples ? grid.point_samples / job.batch : 0;
  const bool crn = point_batches && grid.common_random_numbers;
  if (point_batches) {
    a.point_samples = grid.point_samples;
    a.reals_stride = static_cast<cl_uint>(reals_per_point(job));
    a.common_random_numbers = crn ? 1 : 0;
  }
  if (job.sampler == Sampler::Sobol) {
    a.sobol_bits = static_cast<cl_uint>(sobol_index_bits(l.batch_size));
    s.host_sobol.clear();
    for (std::uint64_t k = 0; k < batches; ++k)
      sobol_scramble(job.seed, job.stream(), crn ? (l.first_batch + k) % point_batches : l.first_batch + k,
                     job.point_dims(), static_cast<int>(a.sobol_bits), &s.host_sobol);
    q.enqueueWriteBuffer(s.sobol, CL_FALSE, 0, s.host_sobol.size() * sizeof(cl_uint),
                         s.host_sobol.data());
  }
  a.moments = &s.moments;
  a.counts = &s.counts;
  a.tries = &s.tries;
  a.table = &b.table;
  a.table_bins = b.table_bins;
  s.enqueued = Clock::now();
  const std::uint64_t items = (l.units + a.per_item - 1) / a.per_item;
  enqueue_integrate(q, kernel, a, launch_group_size(device, wg, items), first);
  const std::uint64_t n = l.units;
  const std::uint64_t m = moments_per_chunk(job);
  q.enqueueReadBuffer(s.moments, CL_FALSE, first * m * sizeof(double), n * m * sizeof(double),
                      s.host_moments.data() + first * m);
  if (job.integral().importance.method == Importance::Method::Rejection)
    q.enqueueReadBuffer(s.tries, CL_FALSE, first * sizeof(cl_ulong), n * sizeof(cl_ulong),
                        s.host_tries.data() + first);
  q.enqueueReadBuffer(s.counts, CL_FALSE, first * 2 * sizeof(cl_uint), n * 2 * sizeof(cl_uint),
                      s.host_counts.data() + first * 2, nullptr, &s.done);
  q.flush();
  s.launch = l;
}

// Merges unit u of a finished launch (its index in the launch) into r, after
// the units of its batch before it: so a batch's record is its chunks merged
// in order, however launches split them. A vector-valued integral's unit
// holds its k components' means, then their M2, then (`cross`) the pairs'
// co-moments; every component has the unit's count, and its nonfinite
// samples and candidates are the first tally's.
void merge_unit(const Slot& s, std::uint64_t u, bool rejection, bool cross, BatchRecord& r) {
  const std::size_t k = r.tallies.size();
  const double n = static_cast<double>(s.host_counts[2 * u]);
  if (k == 1) {
    r.tallies[0].moments.merge(Moments{n, s.host_moments[2 * u], s.host_moments[2 * u + 1]});
  } else {
    const std::size_t stride = 2 * k + (cross ? component_pairs(k) : 0);
    const double* m = s.host_moments.data() + u * stride;
    if (cross) {
      std::vector<double> before(k);
      for (std::size_t i = 0; i < k; ++i) before[i] = r.tallies[i].moments.mean;
      merge_comoments(r.cross, m + 2 * k, k, before.data(), r.tallies[0].moments.n, m, n);
    }
    for (std::size_t i = 0; i < k; ++i) r.tallies[i].moments.merge(Moments{n, m[i], m[k + i]});
  }
  r.tallies[0].nonfinite += s.host_counts[2 * u + 1];
  if (rejection) r.tallies[0].attempts += s.host_tries[u];
}

// A batch's record before its first unit merges.
BatchRecord empty_record(const Job& job) {
  BatchRecord r;
  const std::size_t k = static_cast<std::size_t>(job.integral().components);
  r.tallies.resize(k);
  if (integrate_cross(job)) r.cross.assign(component_pairs(k), 0.0);
  return r;
}

}  // namespace

IntegrateOutcome run_integrate(Device& device, const IntegrateBuild& pj, const RunOptions& opts,
                               Reducer& reducer) {
  const Job& job = pj.job;
  const auto t0 = Clock::now();
  try {
    cl::Kernel kernel(pj.program, "strata_integrate");
    LaunchPlan plan(job, opts.first_batch, opts.end_batch);
    LaunchBuffers buffers = make_buffers(device, pj, plan);
    DrainOnExit drain{device.queue()};
    const bool rejection = job.integral().importance.method == Importance::Method::Rejection;
    const std::uint64_t end = std::min(opts.end_batch, job.batches());

    IntegrateOutcome out;
    out.next_batch = std::min(opts.first_batch, end);
    std::uint64_t done_samples = 0;
    bool go_on = true;
    // The batch whose first units are in and its last still to come.
    const bool cross = integrate_cross(job);
    BatchRecord pending = empty_record(job);
    // From a work-item per compute unit: however slow the integrand, the
    // run measures its rate before it commits to a long launch, and no
    // launch leaves a unit idle.
    const std::uint64_t narrowest =
        std::max<std::uint64_t>(device.info().compute_units, 1) * plan.per_item();
    LaunchPacer pacer(narrowest, narrowest, plan.cap());
    Clock::time_point last_done = t0;
    // Merges a finished launch's units in order, and each batch whose last
    // unit it holds. After a stop, launches still in flight are merged too;
    // a batch they leave unfinished is not.
    auto collect = [&](Slot& s) {
      s.done.wait();
      const auto now = Clock::now();
      // The device's time for it: from its start, or from the end of the
      // launch it queued behind.
      pacer.measured(s.launch->units,
                     std::chrono::duration<double>(now - std::max(s.enqueued, last_done)).count());
      last_done = now;
      const Launch l = *s.launch;
      s.launch.reset();
      const std::uint64_t upb = chunks_of(l.batch_size);
      for (std::uint64_t u = l.first_unit; u < l.first_unit + l.units; ++u)
        done_samples += upb == 1 ? l.batch_size
                                 : std::min<std::uint64_t>(kChunk, l.batch_size - u % upb * kChunk);
      for (std::uint64_t u = l.first_unit; u < l.first_unit + l.units && !out.stopped; ++u) {
        merge_unit(s, u, rejection, cross, pending);
        if ((u + 1) % upb != 0) continue;
        const TallyRecord& first = pending.tallies[0];
        reducer.add_batch(first.moments, first.nonfinite, first.attempts);
        const std::uint64_t b = l.first_batch + u / upb;
        if (opts.on_batch) opts.on_batch(b, pending);
        pending = empty_record(job);
        out.next_batch = b + 1;
        if (opts.stop_after_batch && opts.stop_after_batch(reducer)) {
          out.stopped = true;
          go_on = false;
        }
      }
      if (opts.progress) opts.progress(done_samples, plan.samples);
      if (!out.stopped && opts.after_launch && !opts.after_launch(out.next_batch, reducer))
        go_on = false;
    };

    const std::size_t wg = work_group_size(device, opts.work_group_size);
    std::size_t launched = 0;
    for (std::optional<Launch> l; go_on && (l = plan.next(pacer.size())); ++launched) {
      Slot& s = buffers.slots[launched % 2];
      if (s.launch) {
        collect(s);
        if (!go_on) break;
      }
      enqueue(device, kernel, job, buffers, s, *l, wg);
    }
    // Merge what is still in flight, in launch order.
    for (std::size_t k = launched >= 2 ? launched - 2 : 0; k < launched; ++k)
      if (buffers.slots[k % 2].launch) collect(buffers.slots[k % 2]);

    out.complete = out.stopped || out.next_batch >= end;
    out.reducer = reducer;
    out.estimate = reducer.finish(job.sampler, job.estimate_scale());
    out.seconds = since(t0);
    return out;
  } catch (const cl::Error& e) {
    throw ClError(e.what(), e.err());
  }
}

}  // namespace strata
