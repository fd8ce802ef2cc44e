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

template <class V>
cl::Buffer upload_vector(Device& d, const std::vector<V>& v) {
  return cl::Buffer(d.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, v.size() * sizeof(V),
                    const_cast<V*>(v.data()));
}

}  // namespace

VegasOutcome run_vegas(Device& device, const PreparedJob& pj, const RunOptions& opts) {
  const Job& job = pj.job;
  const auto t0 = Clock::now();
  VegasOutcome out;
  const int U = job.point_dims();
  const int B = vegas_bins(job);
  const int T = job.vegas.total_iterations();
  // The hypercubes of each kind of iteration; buffers fit the larger.
  const VegasStrata warm = plan_vegas_strata(job.vegas.warmup_samples, U, B);
  const VegasStrata main = plan_vegas_strata(job.batch, U, B);
  out.strata = main;
  const std::uint64_t max_h = std::max(job.vegas.warmup ? warm.hypercubes : 1, main.hypercubes);
  const std::uint64_t max_n = std::max(job.vegas.warmup_samples, job.batch);
  const double volume = job.volume();
  const bool single = job.precision == Precision::Single;
  try {
    cl::Kernel kernel(pj.program, "strata_vegas");
    const DataBuffers data = upload_job_data(device, job);
    auto& q = device.queue();
    cl::Buffer sigma_buf(device.context(), CL_MEM_WRITE_ONLY, max_h * sizeof(double));
    // Parts per launch: their histograms under 32 MiB.
    const std::uint64_t per_launch =
        std::max<std::uint64_t>(1, (std::uint64_t{1} << 22) / (static_cast<std::uint64_t>(U) * B));
    const std::uint64_t most_parts = max_n / kVegasPart + 1;
    const std::uint64_t hist_parts = std::min(per_launch, most_parts);
    cl::Buffer hist_buf(device.context(), CL_MEM_WRITE_ONLY, hist_parts * U * B * sizeof(double));
    cl::Buffer parts_out(device.context(), CL_MEM_WRITE_ONLY, hist_parts * 2 * sizeof(double));
    cl::Buffer parts_counts(device.context(), CL_MEM_WRITE_ONLY, hist_parts * 2 * sizeof(cl_uint));
    std::vector<double> host_hist(hist_parts * U * B), host_parts(hist_parts * 2);
    std::vector<cl_uint> host_part_counts(hist_parts * 2);
    const std::size_t wg = vegas_work_group_size(device, opts.work_group_size);

    VegasMap map(U, B);
    std::vector<double> sigma;  // per hypercube, from the iteration before
    std::uint64_t done = 0, first_sample = 0;
    std::vector<VegasIteration> averaged;
    for (int it = 0; it < T; ++it) {
      const std::uint64_t n = job.vegas_iteration_samples(it);
      const VegasStrata& strata = it < job.vegas.warmup ? warm : main;
      const std::uint64_t H = strata.hypercubes;
      // The first averaged iteration may cut the cube differently from the
      // warm-up: its sigmas do not carry over.
      if (sigma.size() != H) sigma.clear();
      const std::vector<std::uint32_t> alloc = allocate_vegas(n, H, sigma, job.vegas.beta);
      std::vector<cl_uint> start(H + 1, 0);
      for (std::uint64_t h = 0; h < H; ++h) start[h + 1] = start[h] + alloc[h];
      const std::vector<cl_uint> parts = make_parts(start);
      const std::uint64_t n_parts = parts.size() - 1;

      cl::Buffer grid_buf;
      if (single) {
        std::vector<cl_float> g(map.edges().begin(), map.edges().end());
        grid_buf = upload_vector(device, g);
      } else {
        grid_buf = upload_vector(device, map.edges());
      }
      const cl::Buffer start_buf = upload_vector(device, start),
                       parts_buf = upload_vector(device, parts);
      // The next iteration moves samples by this one's sigmas only if it has
      // the same hypercubes and samples to spare beyond 2 each.
      const bool next_adapts = it + 1 < T && job.vegas.beta > 0 &&
                               (it + 1 < job.vegas.warmup ? warm : main).hypercubes == H &&
                               job.vegas_iteration_samples(it + 1) > 2 * H;
      std::vector<double> train(static_cast<std::size_t>(U) * B, 0.0);
      VegasIteration r;
      r.samples = n;
      double sum = 0, var = 0;
      for (std::uint64_t p0 = 0; p0 < n_parts; p0 += hist_parts) {
        const std::uint64_t np = std::min(hist_parts, n_parts - p0);
        int a = 0;
        kernel.setArg(a++, static_cast<cl_ulong>(first_sample));
        kernel.setArg(a++, static_cast<cl_uint>(p0));
        kernel.setArg(a++, static_cast<cl_uint>(np));
        kernel.setArg(a++, static_cast<cl_uint>(strata.per_axis));
        kernel.setArg(a++, static_cast<cl_uint>(B));
        kernel.setArg(a++, static_cast<cl_uint>(strata.per_axis >= B && strata.per_axis % B == 0
                                                    ? strata.per_axis / B
                                                    : 0));
        kernel.setArg(a++, static_cast<cl_uint>(next_adapts));
        kernel.setArg(a++, static_cast<cl_uint>(job.seed));
        kernel.setArg(a++, static_cast<cl_uint>(job.seed >> 32));
        kernel.setArg(a++, static_cast<cl_uint>(job.stream()));
        kernel.setArg(a++, data.reals);
        kernel.setArg(a++, data.ints);
        kernel.setArg(a++, parts_buf);
        kernel.setArg(a++, start_buf);
        kernel.setArg(a++, grid_buf);
        kernel.setArg(a++, sigma_buf);
        kernel.setArg(a++, parts_out);
        kernel.setArg(a++, parts_counts);
        kernel.setArg(a++, hist_buf);
        if (wg > 0)
          q.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange((np + wg - 1) / wg * wg),
                                 cl::NDRange(wg));
        else
          q.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(np), cl::NullRange);
        q.enqueueReadBuffer(parts_out, CL_FALSE, 0, np * 2 * sizeof(double), host_parts.data());
        q.enqueueReadBuffer(parts_counts, CL_FALSE, 0, np * 2 * sizeof(cl_uint),
                            host_part_counts.data());
        q.enqueueReadBuffer(hist_buf, CL_TRUE, 0, np * U * B * sizeof(double), host_hist.data());
        // The parts' sums and training data, in part order.
        for (std::uint64_t p = 0; p < np; ++p) {
          sum += host_parts[2 * p];
          var += host_parts[2 * p + 1];
          r.nonfinite += host_part_counts[2 * p + 1];
          for (std::size_t i = 0; i < train.size(); ++i)
            train[i] += host_hist[p * train.size() + i];
        }
      }
      if (next_adapts) {
        sigma.resize(H);
        q.enqueueReadBuffer(sigma_buf, CL_TRUE, 0, H * sizeof(double), sigma.data());
      } else {
        sigma.clear();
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
      first_sample += n;
      if (opts.progress) opts.progress(done, job.samples);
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
