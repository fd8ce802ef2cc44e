#include "strata/vegas_integrator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "strata/error.hpp"

namespace strata {
namespace {

using Clock = std::chrono::steady_clock;

// Part boundaries: whole hypercubes, each part at least kVegasPart samples
// (the last may be smaller). Returns parts + 1 first-hypercube indices.
std::vector<cl_uint> make_parts(const std::vector<cl_uint>& start) {
  const std::size_t H = start.size() - 1;
  std::vector<cl_uint> first = {0};
  for (std::size_t h = 1; h < H; ++h)
    if (start[h] - start[first.back()] >= kVegasPart) first.push_back(static_cast<cl_uint>(h));
  first.push_back(static_cast<cl_uint>(H));
  return first;
}

template <class T>
cl::Buffer upload(Device& d, const std::vector<T>& v) {
  return cl::Buffer(d.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, v.size() * sizeof(T),
                    const_cast<T*>(v.data()));
}

}  // namespace

VegasOutcome run_vegas(Device& device, const PreparedJob& pj, const RunOptions& opts) {
  const Job& job = pj.job;
  const auto t0 = Clock::now();
  VegasOutcome out;
  const int U = job.point_dims();
  const int B = job.vegas_bins();
  const std::uint64_t n = job.batch;
  const int T = job.vegas.total_iterations();
  out.strata = plan_vegas_strata(n, U);
  const std::uint64_t H = out.strata.hypercubes;
  const double volume = job.volume();
  const bool single = job.precision == Precision::Single;
  try {
    cl::Kernel kernel(pj.program, "strata_vegas");
    const DataBuffers data = upload_job_data(device, job);
    auto& q = device.queue();
    cl::Buffer moments(device.context(), CL_MEM_WRITE_ONLY, 2 * H * sizeof(double));
    cl::Buffer counts(device.context(), CL_MEM_WRITE_ONLY, 2 * H * sizeof(cl_uint));
    // Parts per launch: their histograms under 32 MiB.
    const std::uint64_t per_launch =
        std::max<std::uint64_t>(1, (std::uint64_t{1} << 22) / (static_cast<std::uint64_t>(U) * B));
    const std::uint64_t most_parts = n / kVegasPart + 1;
    const std::uint64_t hist_parts = std::min(per_launch, most_parts);
    cl::Buffer hist_buf(device.context(), CL_MEM_WRITE_ONLY, hist_parts * U * B * sizeof(double));
    std::vector<double> host_moments(2 * H), host_hist(hist_parts * U * B);
    std::vector<cl_uint> host_counts(2 * H);
    const std::size_t wg = vegas_work_group_size(device, opts.work_group_size);

    VegasMap map(U, B);
    std::vector<double> sigma;  // per hypercube, from the iteration before
    std::uint64_t done = 0;
    std::vector<VegasIteration> averaged;
    for (int it = 0; it < T; ++it) {
      const std::vector<std::uint32_t> alloc = allocate_vegas(n, H, sigma, job.vegas.beta);
      std::vector<cl_uint> start(H + 1, 0);
      for (std::uint64_t h = 0; h < H; ++h) start[h + 1] = start[h] + alloc[h];
      const std::vector<cl_uint> parts = make_parts(start);
      const std::uint64_t n_parts = parts.size() - 1;

      cl::Buffer grid_buf;
      if (single) {
        std::vector<cl_float> g(map.edges().begin(), map.edges().end());
        grid_buf = upload(device, g);
      } else {
        grid_buf = upload(device, map.edges());
      }
      const cl::Buffer start_buf = upload(device, start), parts_buf = upload(device, parts);
      std::vector<double> train(static_cast<std::size_t>(U) * B, 0.0);
      for (std::uint64_t p0 = 0; p0 < n_parts; p0 += hist_parts) {
        const std::uint64_t np = std::min(hist_parts, n_parts - p0);
        int a = 0;
        kernel.setArg(a++, static_cast<cl_ulong>(it * n));
        kernel.setArg(a++, static_cast<cl_uint>(p0));
        kernel.setArg(a++, static_cast<cl_uint>(np));
        kernel.setArg(a++, static_cast<cl_uint>(out.strata.per_axis));
        kernel.setArg(a++, static_cast<cl_uint>(B));
        kernel.setArg(a++, static_cast<cl_uint>(job.seed));
        kernel.setArg(a++, static_cast<cl_uint>(job.seed >> 32));
        kernel.setArg(a++, static_cast<cl_uint>(job.stream()));
        kernel.setArg(a++, data.reals);
        kernel.setArg(a++, data.ints);
        kernel.setArg(a++, parts_buf);
        kernel.setArg(a++, start_buf);
        kernel.setArg(a++, grid_buf);
        kernel.setArg(a++, moments);
        kernel.setArg(a++, counts);
        kernel.setArg(a++, hist_buf);
        if (wg > 0)
          q.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange((np + wg - 1) / wg * wg),
                                 cl::NDRange(wg));
        else
          q.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(np), cl::NullRange);
        q.enqueueReadBuffer(hist_buf, CL_TRUE, 0, np * U * B * sizeof(double), host_hist.data());
        // The training data of the parts, summed in part order.
        for (std::uint64_t p = 0; p < np; ++p)
          for (std::size_t i = 0; i < train.size(); ++i)
            train[i] += host_hist[p * train.size() + i];
      }
      q.enqueueReadBuffer(moments, CL_FALSE, 0, 2 * H * sizeof(double), host_moments.data());
      q.enqueueReadBuffer(counts, CL_TRUE, 0, 2 * H * sizeof(cl_uint), host_counts.data());

      // The iteration's estimate, hypercube by hypercube in order.
      VegasIteration r;
      r.samples = n;
      double sum = 0, var = 0;
      sigma.assign(H, 0.0);
      for (std::uint64_t h = 0; h < H; ++h) {
        const double nf = host_counts[2 * h];
        r.nonfinite += host_counts[2 * h + 1];
        sum += host_moments[2 * h];
        if (nf > 1) {
          const double v = host_moments[2 * h + 1] / (nf - 1);
          sigma[h] = std::sqrt(v);
          var += v / nf;
        }
      }
      const double inv_h = 1.0 / static_cast<double>(H);
      r.estimate = sum * inv_h;
      r.stderr_ = std::sqrt(var) * inv_h;
      if (it >= job.vegas.warmup) averaged.push_back(r);
      r.estimate *= volume;
      r.stderr_ *= volume;
      out.iterations.push_back(r);
      if (it + 1 < T) map.refine(train, job.vegas.alpha);

      done += n;
      if (opts.progress) opts.progress(done, n * T);
      if (it + 1 < T && opts.after_launch && !opts.after_launch(it + 1, Reducer{})) {
        out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        return out;
      }
    }

    out.complete = true;
    out.average = average_iterations(averaged);
    out.doubts = vegas_doubts(out.average, averaged);
    out.reliable = out.doubts.empty();
    Estimate& e = out.estimate;
    e.estimate = out.average.estimate * volume;
    e.stderr_ = out.average.stderr_ * volume;
    e.batches = averaged.size();
    for (const auto& i : averaged) {
      e.used += i.samples - i.nonfinite;
      e.nonfinite += i.nonfinite;
    }
    // The per-sample variance that would give this error with plain
    // sampling of the averaged samples: comparable across samplers.
    e.variance = e.stderr_ * e.stderr_ * static_cast<double>(e.used);
    // Each iteration's error rests on thousands of samples, so the interval
    // is normal.
    e.ci95_factor = 1.959963984540054;
    e.ci95_lo = e.estimate - e.ci95_factor * e.stderr_;
    e.ci95_hi = e.estimate + e.ci95_factor * e.stderr_;
    out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return out;
  } catch (const cl::Error& e) {
    throw ClError(e.what(), e.err());
  }
}

}  // namespace strata
