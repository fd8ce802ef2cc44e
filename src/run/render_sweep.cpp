#include "run/render_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "config/render_names.hpp"
#include "core/plot.hpp"
#include "render/image_reduction.hpp"
#include "run/batch_loop.hpp"
#include "run/kinds.hpp"
#include "run/result_json.hpp"
#include "strata/version.hpp"

namespace strata {

namespace fs = std::filesystem;

bool check_render_plan(Plan& plan, std::string* why) {
  for (const Sampler s : plan.samplers)
    if (!renders_with(s)) {
      const auto& all = render_sampler_names();
      std::string names;
      for (std::size_t k = 0; k < all.size(); ++k)
        names += (k == 0 ? "" : k + 1 == all.size() ? " or " : ", ") + all[k];
      *why = std::string("cannot be swept with the ") + to_string(s) +
             " sampler: a render samples with " + names;
      return false;
    }
  const Render& rd = plan.base.render();
  if (rd.reference.empty()) return true;
  RgbImage ref;
  try {
    ref = read_rgb_image(rd.reference);
  } catch (const std::exception& e) {
    *why = std::string("has a reference image that cannot be read: ") + e.what();
    return false;
  }
  if (ref.width != rd.width || ref.height != rd.height) {
    *why = "has a reference image " + rd.reference + " of " + std::to_string(ref.width) + "x" +
           std::to_string(ref.height) + " pixels, but renders " + std::to_string(rd.width) + "x" +
           std::to_string(rd.height);
    return false;
  }
  plan.reference = std::make_shared<const RgbImage>(std::move(ref));
  return true;
}

namespace {

// The passes of a run that goes on from `first` samples per pixel: the
// largest divisor of `first` up to `pass`, so that one of them starts
// there (passes are alike, and only their length says where they start).
std::uint64_t pass_from(std::uint64_t first, std::uint64_t pass) {
  if (first == 0) return pass;
  for (std::uint64_t d = std::min(first, pass); d > 1; --d)
    if (first % d == 0) return d;
  return 1;
}

}  // namespace

void run_render_points(PreparedJob& pj, const Plan& plan, Sampler s, const Progress& progress,
                       std::vector<Point>& pts) {
  const std::uint64_t pixels = plan.base.render().pixels();
  const std::vector<float>* ref = plan.reference ? &plan.reference->rgb : nullptr;
  auto report = [&](std::uint64_t d, std::uint64_t t) {
    if (progress) progress(d, t);
  };
  // The point of `job` (the run `strata run --spp N` does) from the image
  // its samples made.
  auto point = [&](const Job& job, const Reduction& r, double seconds) {
    Point p{s, job.samples, job.batch, result_of(job, r).estimate, seconds, {}, {}, {}};
    p.e.batches = job.batches();  // as that run counts its passes
    p.image = image_figures(dynamic_cast<const ImageReduction&>(r), ref);
    return p;
  };
  if (!plan.extends(s)) {
    std::uint64_t total = 0, done = 0;
    for (const auto n : plan.ns) total += n * pixels;
    for (const std::uint64_t n : plan.ns) {
      auto at = pj.rebind(plan.at(s, n));
      LoopOptions lo;
      lo.progress = [&](std::uint64_t d, std::uint64_t) { report(done + d, total); };
      const LoopOutcome o = run_batches(*at, lo);
      pts.push_back(point(at->job(), *o.reduction, o.result.seconds));
      done += n * pixels;
    }
    return;
  }
  // One run to the largest spp, a stretch of passes from each point to the
  // next, the image snapshot at each.
  std::unique_ptr<Reduction> image = pj.start();
  std::uint64_t spp = 0;  // merged into `image`, per pixel
  double seconds = 0;
  for (const std::uint64_t n : plan.ns) {
    const Job job = plan.at(s, n);
    if (n > spp) {
      Job stretch = job;
      stretch.resize(n, pass_from(spp, job.batch));
      auto at = pj.rebind(stretch);
      LoopOptions lo;
      lo.first = spp / stretch.batch;
      const std::uint64_t base = spp * pixels;
      lo.progress = [&](std::uint64_t d, std::uint64_t) {
        report(base + d, plan.ns.back() * pixels);
      };
      LoopOutcome o = run_batches(*at, lo, image.get());
      image = std::move(o.reduction);
      seconds += o.result.seconds;
      spp = n;
    }
    pts.push_back(point(job, *image, seconds));
  }
}

WrittenSweep write_render_sweep(const fs::path& out_dir, const Plan& plan,
                                const std::vector<Point>& pts, const std::string& device) {
  const Job& job = plan.base;
  const Render& rd = job.render();
  const bool ref = plan.reference != nullptr;
  std::vector<SweepSlope> slopes;
  std::ostringstream csv;
  csv << "sampler,spp,spp_per_pass,estimate,stderr,rel_variance,variance,rmse,seconds\n";
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& p : pts) {
    const ImageFigures f = p.image.value_or(ImageFigures{NAN, NAN, NAN, 0});
    csv << plan.sampler_name(p.sampler) << "," << p.samples << "," << p.batch << ","
        << csv_number(p.e.estimate) << "," << csv_number(p.e.standard_error) << ","
        << csv_number(f.rel_variance) << "," << csv_number(f.variance) << "," << csv_number(f.rmse)
        << "," << csv_number(p.seconds) << "\n";
    rows.push_back({{"sampler", plan.sampler_name(p.sampler)},
                    {"spp", p.samples},
                    {"spp_per_pass", p.batch},
                    {"estimate", num(p.e.estimate)},
                    {"stderr", num(p.e.standard_error)},
                    {"rel_variance", num(f.rel_variance)},
                    {"rel_variance_pixels", f.pixels},
                    {"variance", num(f.variance)},
                    {"rmse", num(f.rmse)},
                    {"nonfinite", p.e.nonfinite},
                    {"seconds", num(p.seconds)}});
  }

  LogLogPlot plot;
  plot.title = job.name + ": noise against samples per pixel";
  plot.xlabel = "samples per pixel";
  plot.ylabel = ref ? "relative variance (solid), RMSE (dashed)" : "relative variance";
  plot.reference_slope = -1.0;
  plot.reference_label = "spp^-1 reference";
  nlohmann::json fits = nlohmann::json::object();
  for (const Sampler s : plan.samplers) {
    const std::string name = plan.sampler_name(s);
    std::vector<double> x, rel, var, rmse;
    for (const auto& p : pts)
      if (p.sampler == s && p.image) {
        x.push_back(static_cast<double>(p.samples));
        rel.push_back(p.image->rel_variance);
        var.push_back(p.image->variance);
        rmse.push_back(p.image->rmse);
      }
    nlohmann::json f = nlohmann::json::object();
    // Printed: the relative variance and the RMSE; the plain variance's
    // slope is in the JSON only.
    auto fit = [&](const char* key, const char* figure, const std::vector<double>& y,
                   double expected) {
      const SlopeFit sf = fit_loglog(x, y);
      if (figure) {
        SweepSlope sl;
        sl.sampler = name;
        sl.figure = figure;
        sl.fit = sf;
        sl.expected = expected;
        slopes.push_back(sl);
      }
      f[key] = fit_json(sf);
      f[key]["expected_slope"] = expected;
    };
    fit("rel_variance", "relative variance", rel, -1.0);
    fit("variance", nullptr, var, -1.0);
    if (ref) fit("rmse", "RMSE", rmse, -0.5);
    fits[name] = f;
    plot.series.push_back({name + ": relative variance", x, rel, false, true});
    if (ref) plot.series.push_back({name + ": RMSE", x, rmse, true, true});
  }
  nlohmann::json samplers = nlohmann::json::array();
  for (const Sampler s : plan.samplers) samplers.push_back(plan.sampler_name(s));
  nlohmann::json j = {{"name", job.name},
                      {"type", job.type},
                      {"config", job.file},
                      {"config_hash", job.hash()},
                      {"sweep_hash", plan.hash()},
                      {"width", rd.width},
                      {"height", rd.height},
                      {"seed", job.seed},
                      {"spp", plan.ns},
                      {"samplers", samplers},
                      {"reference", ref ? nlohmann::json(rd.reference) : nlohmann::json()},
                      {"points", rows},
                      {"fits", fits},
                      {"device", device},
                      {"strata_version", kVersion}};
  return write_sweep_files(out_dir, job.name, csv.str(), plot, std::move(j),
                           std::move(slopes));
}

}  // namespace strata
