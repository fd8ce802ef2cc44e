#include "strata/integrator.hpp"

#include <algorithm>
#include <chrono>
#include <deque>

#include "strata/error.hpp"
#include "strata/kernel_source.hpp"
#include "strata/stratify.hpp"

namespace strata {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Samples per launch: big enough that launch overhead vanishes, small enough
// for a lively progress bar and two launches in flight.
constexpr std::uint64_t kLaunchSamples = std::uint64_t{1} << 25;

struct LayoutBuffers {
  cl::Buffer ints, inv;
};

LayoutBuffers upload_layout(Device& d, std::uint64_t batch, int dims) {
  const StrataLayout L = plan_strata(batch, dims);
  std::vector<cl_uint> ints = {static_cast<cl_uint>(L.radix.size()),
                               static_cast<cl_uint>(L.strata),
                               static_cast<cl_uint>(L.stratified)};
  std::vector<cl_double> inv;
  for (auto m : L.radix) {
    ints.push_back(m);
    inv.push_back(1.0 / m);
  }
  inv.push_back(1.0);  // never empty
  LayoutBuffers b;
  b.ints = cl::Buffer(d.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                      ints.size() * sizeof(cl_uint), ints.data());
  b.inv = cl::Buffer(d.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                     inv.size() * sizeof(cl_double), inv.data());
  return b;
}

// The work-group size when the user sets none. On PoCL's CPU device small
// groups measured about 5% faster than the driver's own choice, and they keep
// PoCL's per-group context (private arrays times the group size) small.
std::size_t default_work_group_size(const Device& d) {
  return d.info().type == "cpu" ? 32 : 0;
}

struct Launch {
  std::uint64_t first_batch = 0;
  std::uint64_t batches = 0;
  std::uint64_t batch_size = 0;
  bool tail = false;
};

}  // namespace

PreparedJob prepare(Device& device, ProgramCache& cache, const Job& job) {
  const auto t0 = Clock::now();
  PreparedJob p;
  p.job = job;
  if (!device.info().fp64)
    throw std::runtime_error("device " + device.info().name +
                             " has no double precision (cl_khr_fp64), which strata needs to "
                             "accumulate moments; pick another device with --device");
  const std::string opts = build_options();
  const int vw = vector_width(job.precision);
  const CacheStats before = cache.stats();
  auto where = [&] {
    const CacheStats& now = cache.stats();
    return now.compiles > before.compiles    ? "compiled"
           : now.disk_hits > before.disk_hits ? "disk"
                                              : "memory";
  };
  std::string log;
  // Vector lanes need DIMS vectors of private memory per work-item; past a
  // few hundred dimensions scalar work-items are the better shape anyway.
  if (job.dims <= 256) {
    if (auto prog = cache.try_build(device, integrate_source(job, vw), opts, &log)) {
      p.program = *prog;
      p.width = vw;
      p.build_seconds = since(t0);
      p.cache = where();
      return p;
    }
  }
  if (auto prog = cache.try_build(device, integrate_source(job, 1), opts, &log)) {
    p.program = *prog;
    p.width = 1;
    p.build_seconds = since(t0);
    p.cache = where();
    return p;
  }
  throw BuildError("the integrand of job '" + job.name + "' does not compile", log);
}

void warm_up(Device& device, PreparedJob& p, std::size_t work_group_size) {
  // Some drivers (PoCL) finish compiling for a work-group size at the first
  // launch; an empty launch here keeps that out of the sampling time.
  const auto t0 = Clock::now();
  try {
    cl::Kernel kernel(p.program, "strata_integrate");
    cl::Buffer dummy(device.context(), CL_MEM_READ_WRITE, 64);
    kernel.setArg(0, cl_ulong{0});
    kernel.setArg(1, cl_uint{1});
    kernel.setArg(2, cl_uint{1});
    kernel.setArg(3, cl_uint{0});  // no chunks: every work-item returns at once
    kernel.setArg(4, cl_uint{0});
    kernel.setArg(5, cl_uint{0});
    kernel.setArg(6, dummy);
    kernel.setArg(7, dummy);
    kernel.setArg(8, dummy);
    kernel.setArg(9, dummy);
    const std::size_t wg = work_group_size ? work_group_size : default_work_group_size(device);
    device.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(wg ? wg : 1),
                                        wg ? cl::NDRange(wg) : cl::NullRange);
    device.queue().finish();
  } catch (const cl::Error& e) {
    throw ClError(e.what(), e.err());
  }
  p.build_seconds += since(t0);
}

IntegrateOutcome run_integrate(Device& device, const PreparedJob& pj, const RunOptions& opts) {
  const Job& job = pj.job;
  const auto t0 = Clock::now();
  try {
    cl::Kernel kernel(pj.program, "strata_integrate");
    const std::uint64_t full = job.samples / job.batch;
    const std::uint64_t tail = job.samples % job.batch;
    const std::uint64_t per_launch =
        std::max<std::uint64_t>(1, std::min<std::uint64_t>(kLaunchSamples / job.batch, 1u << 16));

    std::vector<Launch> launches;
    for (std::uint64_t b = 0; b < full; b += per_launch)
      launches.push_back({b, std::min(per_launch, full - b), job.batch, false});
    if (tail) launches.push_back({full, 1, tail, true});

    const bool strat = job.sampler == Sampler::Stratified;
    LayoutBuffers main_layout = upload_layout(device, job.batch, strat ? job.dims : 0);
    LayoutBuffers tail_layout = tail ? upload_layout(device, tail, strat ? job.dims : 0) : main_layout;

    const std::uint64_t cpb_main = (job.batch + kChunk - 1) / kChunk;
    const std::uint64_t max_chunks = std::max(per_launch * cpb_main, (tail + kChunk - 1) / kChunk);
    if (max_chunks > 0xffffffffull)
      throw std::runtime_error("batch too large for one launch");

    struct Slot {
      cl::Buffer moments, counts;
      std::vector<double> host_moments;
      std::vector<cl_uint> host_counts;
      cl::Event done;
      const Launch* launch = nullptr;
    };
    Slot slots[2];
    for (auto& s : slots) {
      s.moments = cl::Buffer(device.context(), CL_MEM_WRITE_ONLY, max_chunks * 2 * sizeof(double));
      s.counts = cl::Buffer(device.context(), CL_MEM_WRITE_ONLY, max_chunks * 2 * sizeof(cl_uint));
      s.host_moments.resize(max_chunks * 2);
      s.host_counts.resize(max_chunks * 2);
    }

    const std::uint32_t key0 = static_cast<std::uint32_t>(job.seed);
    const std::uint32_t key1 = static_cast<std::uint32_t>(job.seed >> 32);
    Reducer reducer;
    std::uint64_t done_samples = 0;

    auto finish = [&](Slot& s) {
      s.done.wait();
      const Launch& l = *s.launch;
      const std::uint64_t cpb = (l.batch_size + kChunk - 1) / kChunk;
      for (std::uint64_t b = 0; b < l.batches; ++b) {
        Moments m;
        std::uint64_t bad = 0;
        for (std::uint64_t c = 0; c < cpb; ++c) {
          const std::size_t i = b * cpb + c;
          m.merge(Moments{static_cast<double>(s.host_counts[2 * i]), s.host_moments[2 * i],
                          s.host_moments[2 * i + 1]});
          bad += s.host_counts[2 * i + 1];
        }
        reducer.add_batch(m, bad);
      }
      done_samples += l.batches * l.batch_size;
      s.launch = nullptr;
      if (opts.progress) opts.progress(done_samples, job.samples);
    };

    const std::size_t wg =
        opts.work_group_size ? opts.work_group_size : default_work_group_size(device);
    auto& q = device.queue();
    for (std::size_t i = 0; i < launches.size(); ++i) {
      Slot& s = slots[i % 2];
      if (s.launch) finish(s);
      const Launch& l = launches[i];
      const std::uint64_t cpb = (l.batch_size + kChunk - 1) / kChunk;
      const std::uint64_t chunks = cpb * l.batches;
      const LayoutBuffers& lay = l.tail ? tail_layout : main_layout;
      kernel.setArg(0, static_cast<cl_ulong>(l.first_batch * job.batch));
      kernel.setArg(1, static_cast<cl_uint>(l.batch_size));
      kernel.setArg(2, static_cast<cl_uint>(cpb));
      kernel.setArg(3, static_cast<cl_uint>(chunks));
      kernel.setArg(4, static_cast<cl_uint>(key0));
      kernel.setArg(5, static_cast<cl_uint>(key1));
      kernel.setArg(6, lay.ints);
      kernel.setArg(7, lay.inv);
      kernel.setArg(8, s.moments);
      kernel.setArg(9, s.counts);
      cl::NDRange local = cl::NullRange;
      std::uint64_t global = chunks;
      if (wg > 0) {
        local = cl::NDRange(wg);
        global = (chunks + wg - 1) / wg * wg;
      }
      q.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(global), local);
      q.enqueueReadBuffer(s.moments, CL_FALSE, 0, chunks * 2 * sizeof(double),
                          s.host_moments.data());
      q.enqueueReadBuffer(s.counts, CL_FALSE, 0, chunks * 2 * sizeof(cl_uint),
                          s.host_counts.data(), nullptr, &s.done);
      q.flush();
      s.launch = &l;
    }
    // Drain in launch order.
    const std::size_t n = launches.size();
    for (std::size_t k = n >= 2 ? n - 2 : 0; k < n; ++k)
      if (slots[k % 2].launch) finish(slots[k % 2]);

    IntegrateOutcome out;
    out.estimate = reducer.finish(job.sampler, job.volume());
    out.seconds = since(t0);
    return out;
  } catch (const cl::Error& e) {
    // Reads may still be writing into the host buffers: let them land
    // before the buffers go away.
    try {
      device.queue().finish();
    } catch (const cl::Error&) {
    }
    throw ClError(e.what(), e.err());
  }
}

}  // namespace strata
