#include "render/render_job.hpp"

#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include "cl/kernel_source.hpp"
#include "core/launch_pacer.hpp"
#include "render/image_reduction.hpp"
#include "render/scene_data.hpp"
#include "strata/error.hpp"

namespace strata {

namespace {

using Clock = std::chrono::steady_clock;
// Paths a work-item traces at once, one per pixel: the lanes of
// render/path.cl.
constexpr int kLanes = 16;
// Surface tests per ray (a box counts as two patches) up to which testing
// every surface against a work-item's rays beat the BVH on a CPU.
constexpr std::uint32_t kBruteForceTests = 128;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// A pass's samples of every pixel: [first, end) of the spp.
std::uint64_t pass_first(const Job& j, std::uint64_t b) { return std::min(b * j.batch, j.samples); }
std::uint64_t pass_end(const Job& j, std::uint64_t b) {
  return std::min((b + 1) * j.batch, j.samples);
}

cl::Buffer read_only(Device& d, const void* data, std::size_t bytes) {
  // OpenCL refuses empty buffers: an absent table is one unused entry of
  // zeros, as wide as the widest (a patch), which lanes that compute
  // without a hit may read.
  static const std::uint32_t none[16] = {};
  if (bytes == 0) return cl::Buffer(d.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                    sizeof none, const_cast<std::uint32_t*>(none));
  return cl::Buffer(d.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, bytes,
                    const_cast<void*>(data));
}
template <class T>
cl::Buffer read_only(Device& d, const std::vector<T>& v) {
  return read_only(d, v.data(), v.size() * sizeof(T));
}

cl_float4 float4_at(const std::vector<float>& v, std::size_t i) {
  cl_float4 f;
  for (int k = 0; k < 4; ++k) f.s[k] = v[4 * i + k];
  return f;
}

// The scene's buffers on the device, shared by the jobs a sweep rebinds.
struct SceneBuffers {
  SceneData data;
  cl::Buffer tris, tri_shape, nodes, spheres, shapes, materials, light_cdf, light_prim;
  cl::Buffer planes, patches, boxes;  // render/scene_lanes.cl's
};

// Whether the kernel tests every surface (patches and boxes) against each
// ray, or traverses the BVH: by the scene alone, so that its bits are too.
bool brute_force(const SceneData& d, SurfaceQueries q) {
  if (q != SurfaceQueries::ByScene) return q == SurfaceQueries::BruteForce;
  return d.nplain + 2 * d.nboxes() <= kBruteForceTests;
}

class RenderJob : public PreparedJob {
 public:
  RenderJob(Device& device, cl::Program program, bool brute,
            std::shared_ptr<const SceneBuffers> scene, const Job& job, std::size_t wg,
            BuildInfo info, std::uint64_t first_pixel = 0, std::uint64_t pixels = UINT64_MAX)
      : device_(device), program_(std::move(program)), brute_(brute), scene_(std::move(scene)),
        job_(job), wg_(wg), info_(std::move(info)), first_pixel_(first_pixel),
        pixels_(std::min(pixels, job.render().pixels())) {}

  const Job& job() const override { return job_; }
  std::uint64_t batches() const override { return job_.batches(); }
  std::size_t tallies() const override { return pixels_ * 3; }
  // Shards split the rows (tally_shard), not the passes: a pixel's samples
  // merge one by one in order, so only the shard that owns a pixel can hold
  // its moments, and a shard's partial result is its rows' state, not a
  // record of every pass.
  Capabilities can() const override { return {true, true, false}; }
  std::string describe() const override {
    const Render& r = job_.render();
    std::ostringstream s;
    s << r.width << "x" << r.height << ", " << job_.samples << " spp in " << batches()
      << " passes, " << (job_.sampler == Sampler::Plain ? "independent" : to_string(job_.sampler))
      << ", " << scene_->data.ntris() << " triangles, " << scene_->data.nspheres() << " spheres, "
      << lights() << " light" << (lights() == 1 ? "" : "s") << ", "
      << (brute_ ? "every surface against 16 rays at once" : "a BVH walk per ray");
    return s.str();
  }
  const BuildInfo& build() const override { return info_; }
  // Emitting shapes (NEE samples their triangles).
  std::size_t lights() const {
    std::size_t n = 0;
    for (const Shape& s : job_.render().shapes) n += s.emits() ? 1 : 0;
    return n;
  }
  void warm_up() override {
    // PoCL finishes its compile for a work-group size at the first launch:
    // one pass of no samples keeps that out of the sampling time.
    const auto t0 = Clock::now();
    ImageReduction scratch(pixels_, first_pixel_);
    launch(scratch, 0, 0, /*upload=*/true, /*read_back=*/false);
    info_.seconds += since(t0);
  }
  std::unique_ptr<PreparedJob> rebind(const Job& j) const override {
    return std::make_unique<RenderJob>(device_, program_, brute_, scene_, j, wg_, info_);
  }
  std::string refusal(const Job&) const override { return ""; }
  std::unique_ptr<PreparedJob> tally_shard(const Shard& s) const override {
    const Render& r = job_.render();
    const auto h = static_cast<std::uint64_t>(r.height), w = static_cast<std::uint64_t>(r.width);
    const std::uint64_t first = s.first_batch(h), end = s.end_batch(h);
    return std::make_unique<RenderJob>(device_, program_, brute_, scene_, job_, wg_, info_,
                                       first * w, (end - first) * w);
  }
  std::unique_ptr<Reduction> start() const override {
    return std::make_unique<ImageReduction>(pixels_, first_pixel_);
  }
  std::unique_ptr<Reduction> restore(const nlohmann::json& saved) const override {
    return std::make_unique<ImageReduction>(
        ImageReduction::restore(saved, pixels_, first_pixel_));
  }
  // A pass runs in launches of a few samples per pixel each, sized from the
  // measured rate (core/launch_pacer.hpp), two in flight; each pixel merges
  // its samples in order whatever the launches, so they do not change the
  // bits. The hooks see the state after each pass, and a stop after any
  // launch: a pass it cuts short is not merged (img keeps the passes
  // before it, and the next call uploads that).
  std::uint64_t run(std::uint64_t first, std::uint64_t end, Reduction& r,
                    const BatchHooks& hooks) override {
    ImageReduction& img = dynamic_cast<ImageReduction&>(r);
    end = std::min(end, batches());
    std::uint64_t done = 0;
    const std::uint64_t total = work(first, end);
    LaunchPacer pacer(1, 1, std::max<std::uint64_t>(job_.batch, 1));
    struct InFlight {
      cl::Event done;
      std::uint64_t spp = 0;
      Clock::time_point enqueued;
    };
    std::optional<InFlight> flying;
    auto last_done = Clock::now();
    auto finish = [&] {
      flying->done.wait();
      const auto now = Clock::now();
      pacer.measured(
          flying->spp,
          std::chrono::duration<double>(now - std::max(flying->enqueued, last_done)).count());
      last_done = now;
      done += pixels_ * flying->spp;
      flying.reset();
    };
    try {
      for (std::uint64_t b = first; b < end; ++b) {
        const std::uint64_t pe = pass_end(job_, b);
        bool stopping = false;
        for (std::uint64_t x = pass_first(job_, b), k = 0; x < pe; x += k) {
          k = std::min(pacer.size(), pe - x);
          InFlight next{{}, k, Clock::now()};
          // The device keeps the state between the launches of one call.
          launch(img, x, x + k, /*upload=*/b == first && x == pass_first(job_, b),
                 /*read_back=*/x + k == pe, &next.done);
          if (flying) {
            finish();
            stopping = hooks.launch && !hooks.launch(done, total);
          }
          flying = std::move(next);
          if (stopping && x + k < pe) {
            finish();
            return b;
          }
          if (stopping) break;  // the pass's last launch is in flight: it ends the pass
        }
        finish();  // and the read-back of the pass, which the last launch's event follows
        img.set_merged(b + 1);
        const bool stop = hooks.batch && hooks.batch(b, BatchRecord{}, img);
        const bool go_on = !stopping && (!hooks.launch || hooks.launch(done, total));
        if (stop || !go_on) return b + 1;
      }
    } catch (const cl::Error& e) {
      throw ClError(e.what(), e.err());
    }
    return end;
  }
  std::uint64_t work(std::uint64_t first, std::uint64_t end) const override {
    end = std::min(end, batches());
    if (first >= end) return 0;
    return pixels_ * (pass_end(job_, end - 1) - pass_first(job_, first));
  }
  bool target_met(const Reduction&) const override { return false; }
  Result result(const Reduction& r) const override {
    Result out = render_result(job_, r);
    out.build_seconds = info_.seconds;
    out.lanes = info_.lanes;
    out.cache = info_.cache;
    out.device = device_.info().name;
    return out;
  }

 private:
  // Samples [first, end) of every pixel, merged into the device's state:
  // img's (upload), or else the one the launch before left. With read_back,
  // img's state then holds it (a non-blocking read, which `done` follows);
  // without `done` the call waits for the launch.
  void launch(ImageReduction& img, std::uint64_t first, std::uint64_t end, bool upload,
              bool read_back, cl::Event* done = nullptr) {
    const Render& rd = job_.render();
    const SceneData& d = scene_->data;
    const std::uint64_t pixels = pixels_;
    const std::size_t bytes = img.state().size() * sizeof(double);
    try {
      if (state_() == nullptr || state_pixels_ != pixels) {
        state_ = cl::Buffer(device_.context(), CL_MEM_READ_WRITE, bytes);
        state_pixels_ = pixels;
        upload = true;
      }
      cl::CommandQueue& q = device_.queue();
      if (upload) q.enqueueWriteBuffer(state_, CL_FALSE, 0, bytes, img.state().data());
      cl::Kernel k(program_, "strata_render");
      const std::vector<float> cam = camera_data(rd);
      int a = 0;
      k.setArg(a++, scene_->tris);
      k.setArg(a++, scene_->tri_shape);
      k.setArg(a++, static_cast<cl_uint>(d.ntris()));
      k.setArg(a++, scene_->nodes);
      k.setArg(a++, scene_->spheres);
      k.setArg(a++, static_cast<cl_uint>(d.nspheres()));
      k.setArg(a++, scene_->shapes);
      k.setArg(a++, scene_->materials);
      k.setArg(a++, scene_->light_cdf);
      k.setArg(a++, scene_->light_prim);
      k.setArg(a++, static_cast<cl_uint>(d.nlights()));
      for (int i = 0; i < 4; ++i) k.setArg(a++, float4_at(cam, i));
      cl_int4 settings;
      settings.s[0] = rd.max_depth;
      settings.s[1] = rd.rr_depth;
      settings.s[2] = rd.nee ? 1 : 0;
      settings.s[3] = static_cast<int>(job_.sampler);
      k.setArg(a++, settings);
      cl_float4 bg;
      for (int i = 0; i < 3; ++i) bg.s[i] = static_cast<float>(rd.background[i]);
      bg.s[3] = 0;
      k.setArg(a++, bg);
      k.setArg(a++, static_cast<cl_uint>(rd.width));
      k.setArg(a++, static_cast<cl_uint>(rd.height));
      k.setArg(a++, static_cast<cl_uint>(first_pixel_));
      k.setArg(a++, static_cast<cl_uint>(pixels));
      k.setArg(a++, static_cast<cl_uint>(first));
      k.setArg(a++, static_cast<cl_uint>(end));
      k.setArg(a++, static_cast<cl_uint>(job_.samples));
      k.setArg(a++, static_cast<cl_uint>(job_.stream()));
      k.setArg(a++, static_cast<cl_uint>(job_.seed));
      k.setArg(a++, static_cast<cl_uint>(job_.seed >> 32));
      k.setArg(a++, static_cast<cl_float>(job_.target_rel.value_or(0.0)));
      k.setArg(a++, static_cast<cl_uint>(rd.min_spp));
      k.setArg(a++, state_);
      // Brute force tests the patches and boxes; the BVH's lane-by-lane
      // queries read the triangles' planes for their normals and shapes.
      k.setArg(a++, brute_ ? scene_->patches : scene_->planes);
      k.setArg(a++, static_cast<cl_uint>(brute_ ? d.nplain : d.ntris()));
      k.setArg(a++, scene_->boxes);
      k.setArg(a++, static_cast<cl_uint>(brute_ ? d.nboxes() : 0));
      k.setArg(a++, static_cast<cl_int>(brute_ ? 1 : 0));
      const std::uint64_t items = (pixels + kLanes - 1) / kLanes;
      const std::size_t wg = wg_ ? wg_ : (device_.info().type == "cpu" ? 16 : 64);
      q.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange((items + wg - 1) / wg * wg),
                             cl::NDRange(wg), nullptr, read_back ? nullptr : done);
      if (read_back)
        q.enqueueReadBuffer(state_, CL_FALSE, 0, bytes, img.state().data(), nullptr, done);
      if (done)
        q.flush();
      else
        q.finish();
    } catch (const cl::Error& e) {
      throw ClError(e.what(), e.err());
    }
  }

  Device& device_;
  cl::Program program_;
  bool brute_;
  std::shared_ptr<const SceneBuffers> scene_;
  Job job_;
  std::size_t wg_;
  BuildInfo info_;
  std::uint64_t first_pixel_, pixels_;  // this job's rows: all, or a shard's
  cl::Buffer state_;
  std::uint64_t state_pixels_ = 0;
};

}  // namespace

std::string render_source() {
  std::ostringstream s;
  s << kernel_text("common/shared.h");
  s << "#line 1 \"<strata prelude>\"\n#define STRATA_WIDTH " << kLanes
    << "\n#define STRATA_DOUBLE 0\n";
  for (const char* f : {"common/lanes.cl", "common/philox.cl", "render/points.cl",
                        "render/bvh.cl", "render/scene.cl", "render/vec3_lanes.cl",
                        "render/scene_lanes.cl", "render/path.cl"})
    s << kernel_text(f);
  return s.str();
}

std::unique_ptr<PreparedJob> prepare_render(Device& device, ProgramCache& cache, const Job& job,
                                            std::size_t work_group_size, SurfaceQueries queries) {
  const auto t0 = Clock::now();
  if (!device.info().fp64)
    throw std::runtime_error("device " + device.info().name +
                             " has no double precision (cl_khr_fp64), which strata needs to "
                             "accumulate each pixel's moments; pick another device with --device");
  const CacheStats before = cache.stats();
  cl::Program program = cache.build(device, render_source(), build_options());
  const CacheStats& now = cache.stats();
  BuildInfo info;
  info.cache = now.compiles > before.compiles     ? "compiled"
               : now.disk_hits > before.disk_hits ? "disk"
                                                  : "memory";
  auto scene = std::make_shared<SceneBuffers>();
  scene->data = scene_data(job.render());
  const SceneData& d = scene->data;
  try {
    scene->tris = read_only(device, d.tris);
    scene->tri_shape = read_only(device, d.tri_shape);
    scene->nodes = read_only(device, d.nodes);
    scene->spheres = read_only(device, d.spheres);
    scene->shapes = read_only(device, d.shapes);
    scene->materials = read_only(device, d.materials);
    scene->light_cdf = read_only(device, d.light_cdf);
    scene->light_prim = read_only(device, d.light_prim);
    scene->planes = read_only(device, d.planes);
    scene->patches = read_only(device, d.patches);
    scene->boxes = read_only(device, d.boxes);
  } catch (const cl::Error& e) {
    throw ClError(e.what(), e.err());
  }
  info.seconds = since(t0);
  info.lanes = kLanes;
  const bool brute = brute_force(scene->data, queries);
  return std::make_unique<RenderJob>(device, std::move(program), brute, std::move(scene), job,
                                     work_group_size, info);
}

std::unique_ptr<Reduction> render_reduction(const Job& job) {
  return std::make_unique<ImageReduction>(job.render().pixels());
}

std::unique_ptr<Reduction> render_join(const Job& job, const std::vector<nlohmann::json>& saved) {
  return std::make_unique<ImageReduction>(
      ImageReduction::join(saved, job.render().pixels(), job.batches()));
}

Result render_result(const Job& job, const Reduction& r) {
  const ImageReduction& img = dynamic_cast<const ImageReduction&>(r);
  const Render& rd = job.render();
  auto image = std::make_shared<Image>();
  const std::uint64_t P = img.pixels();
  image->width = rd.width;
  image->height = static_cast<int>(P / static_cast<std::uint64_t>(rd.width));
  image->mean.resize(P * 3);
  image->variance.resize(P * 3);
  image->spp.resize(P);
  std::array<double, 4> sum{}, var{};
  for (std::uint64_t i = 0; i < P; ++i) {
    const double* s = img.pixel(i);
    const double n = s[STRATA_PIXEL_N];
    const double nonfinite = s[STRATA_PIXEL_NONFINITE];
    image->spp[i] = static_cast<std::uint32_t>(n + nonfinite);
    image->paths += static_cast<std::uint64_t>(n + nonfinite);
    image->nonfinite += static_cast<std::uint64_t>(nonfinite);
    if (job.target_rel && n + nonfinite < static_cast<double>(job.samples)) ++image->converged;
    for (int c = 0; c < 4; ++c) {
      const double mean = s[STRATA_PIXEL_MEAN + c];
      const double v = n > 1 ? s[STRATA_PIXEL_M2 + c] / ((n - 1) * n) : 0.0;
      sum[c] += mean;
      var[c] += v;
      if (c < 3) {
        image->mean[3 * i + c] = static_cast<float>(mean);
        image->variance[3 * i + c] = static_cast<float>(v);
      }
    }
  }
  const double Pd = static_cast<double>(P);
  for (int c = 0; c < 3; ++c) {
    image->mean_rgb[c] = sum[c] / Pd;
    image->standard_error_rgb[c] = std::sqrt(var[c]) / Pd;
  }
  Result out;
  out.job = job;
  Estimate& e = out.estimate;
  e.estimate = sum[3] / Pd;
  e.standard_error = std::sqrt(var[3]) / Pd;
  e.ci95_factor = 1.959963984540054;
  e.ci95_lo = e.estimate - e.ci95_factor * e.standard_error;
  e.ci95_hi = e.estimate + e.ci95_factor * e.standard_error;
  e.used = image->paths - image->nonfinite;
  e.nonfinite = image->nonfinite;
  e.batches = img.merged();
  e.variance = e.standard_error * e.standard_error * static_cast<double>(e.used);
  out.complete = img.merged() >= job.batches();
  out.next_batch = img.merged();
  out.converged = job.target_rel && image->converged == P;
  if (image->nonfinite)
    out.warnings.push_back(std::to_string(image->nonfinite) +
                           " path samples were NaN or Inf and were left out of their pixels");
  out.sampler_params = {{"spp_per_pass", job.batch}};
  out.image = std::move(image);
  return out;
}

}  // namespace strata
