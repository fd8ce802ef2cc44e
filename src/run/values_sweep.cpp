#include "run/values_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/fit.hpp"
#include "core/median.hpp"
#include "core/plot.hpp"
#include "run/grid_output.hpp"
#include "run/result_json.hpp"

namespace strata {

namespace fs = std::filesystem;

bool sweeps_many_values(const Job& job) {
  return !job.is_render() && (job.integral().components > 1 || !job.integral().grid.empty());
}

std::uint64_t sweep_samples_of(const Job& job) {
  return !job.is_render() && !job.integral().grid.empty() ? job.integral().grid.point_samples
                                                          : job.samples;
}

namespace {

// A point's values in order: each grid point's components in turn (or its
// one estimate), or the components of a job without a grid.
std::vector<const Estimate*> values_of(const Point& p) {
  std::vector<const Estimate*> v;
  if (p.grid) {
    for (std::size_t g = 0; g < p.grid->points.size(); ++g)
      if (p.grid->components.empty())
        v.push_back(&p.grid->points[g]);
      else
        for (const Estimate& c : p.grid->components[g].components) v.push_back(&c);
  } else if (p.components) {
    for (const Estimate& c : p.components->components) v.push_back(&c);
  }
  return v;
}

// The exact value of each component, where the config gives them (never
// for a grid, whose points have none).
std::vector<double> exact_values(const Job& job) {
  const auto& x = job.integral().exact_components;
  if (!job.integral().grid.empty() ||
      x.size() != static_cast<std::size_t>(job.integral().components))
    return {};
  return x;
}

// One sampler's series: x the samples of its points, y[i] value i's figure
// at each (its stderr, or |estimate - exact|).
struct Series {
  std::vector<double> x;
  std::vector<std::vector<double>> y;
};

Series series_of(const std::vector<Point>& pts, Sampler s, const std::vector<double>& exact) {
  Series out;
  for (const Point& p : pts) {
    if (p.sampler != s) continue;
    const auto v = values_of(p);
    if (out.x.empty()) out.y.resize(v.size());
    if (v.size() != out.y.size())
      throw std::runtime_error("its " + std::string(to_string(s)) + " point at " +
                               std::to_string(p.samples) + " samples has " +
                               std::to_string(v.size()) + " values, not " +
                               std::to_string(out.y.size()));
    out.x.push_back(static_cast<double>(p.samples));
    for (std::size_t i = 0; i < v.size(); ++i)
      out.y[i].push_back(exact.empty() ? v[i]->standard_error
                                       : std::abs(v[i]->estimate - exact[i]));
  }
  return out;
}

// The median over the values at each point.
std::vector<double> medians(const Series& s) {
  std::vector<double> m;
  for (std::size_t k = 0; k < s.x.size(); ++k) {
    std::vector<double> at;
    for (const auto& y : s.y) at.push_back(y[k]);
    m.push_back(median_of_positive(at));
  }
  return m;
}

// The median's fit, each value's, and the range of their slopes.
struct Fits {
  SlopeFit median;
  std::vector<SlopeFit> values;
  double low = NAN, high = NAN;
};

Fits fits_of(const Series& s) {
  Fits f;
  f.median = fit_loglog(s.x, medians(s));
  for (const auto& y : s.y) {
    f.values.push_back(fit_loglog(s.x, y));
    const double sl = f.values.back().slope;
    if (f.values.back().points < 2 || !std::isfinite(sl)) continue;
    f.low = std::isnan(f.low) ? sl : std::min(f.low, sl);
    f.high = std::isnan(f.high) ? sl : std::max(f.high, sl);
  }
  return f;
}

nlohmann::json fits_json(const Fits& f, std::size_t values, const char* figure) {
  nlohmann::json j = fit_json(f.median);
  j["of"] = std::string("the median ") + figure + " over " + std::to_string(values) + " values";
  j["slope_low"] = num(f.low);
  j["slope_high"] = num(f.high);
  nlohmann::json each = nlohmann::json::array();
  for (const SlopeFit& v : f.values) each.push_back(fit_json(v));
  j["values"] = each;
  return j;
}

}  // namespace

WrittenSweep write_values_sweep(const fs::path& out_dir, const Plan& plan,
                                const std::vector<Point>& pts, const std::string& device) {
  const Job& job = plan.base;
  const Grid& grid = job.integral().grid;
  const int K = job.integral().components;
  const std::vector<double> exact = exact_values(job);
  const std::size_t V = (grid.empty() ? 1 : grid.size()) * static_cast<std::size_t>(K);
  const std::string value_name = grid.empty() ? "components" : K == 1 ? "grid points" : "values";

  std::ostringstream csv;
  csv << "sampler,samples,batch,batches,";
  for (const auto& n : grid.names) csv << n << ",";
  for (int k = 0; k < K; ++k) {
    const std::string at = K == 1 ? "" : "[" + std::to_string(k) + "]";
    csv << "estimate" << at << ",stderr" << at << ",";
    if (!exact.empty()) csv << "error" << at << ",";
  }
  csv << "seconds\n";
  nlohmann::json rows = nlohmann::json::array();
  for (const Point& p : pts) {
    const auto v = values_of(p);
    const std::string head = std::string(to_string(p.sampler)) + "," + std::to_string(p.samples) +
                             "," + std::to_string(p.batch) + ",";
    const std::size_t rows_of = grid.empty() ? 1 : grid.size();
    for (std::size_t g = 0; g < rows_of && (g + 1) * K <= v.size(); ++g) {
      // A grid's row: its point's batches, as samples and batch are its.
      csv << head << (p.grid ? p.grid->points[g].batches : p.e.batches) << ",";
      if (!grid.empty())
        for (double x : grid.points[g]) csv << csv_number(x) << ",";
      for (int k = 0; k < K; ++k) {
        const Estimate& e = *v[g * K + k];
        csv << csv_number(e.estimate) << "," << csv_number(e.standard_error) << ",";
        if (!exact.empty()) csv << csv_number(e.estimate - exact[k]) << ",";
      }
      csv << csv_number(p.seconds) << "\n";
    }
    nlohmann::json row = {{"sampler", to_string(p.sampler)},
                          {"samples", p.samples},
                          {"batch", p.batch},
                          // a grid's: each point's
                          {"batches", p.grid && !p.grid->points.empty()
                                          ? p.grid->points.front().batches
                                          : p.e.batches},
                          {"nonfinite", p.e.nonfinite},
                          {"seconds", num(p.seconds)}};
    if (p.grid) {
      row["grid"] = grid_json(job, *p.grid).at("points");
    } else if (p.components) {
      component_fields(*p.components, row);
      if (!exact.empty()) {
        nlohmann::json err = nlohmann::json::array();
        for (int k = 0; k < K; ++k) err.push_back(num(v[k]->estimate - exact[k]));
        row["error"] = err;
      }
    }
    rows.push_back(row);
  }

  std::vector<SweepSlope> slopes;
  nlohmann::json fits = nlohmann::json::object();
  LogLogPlot plot;
  plot.title = job.name + ": error against samples, the median over " + std::to_string(V) + " " +
               (grid.empty() ? "components" : K == 1 ? "grid points" : "values");
  plot.xlabel = grid.empty() ? "samples N" : "samples N at each grid point";
  plot.ylabel = exact.empty() ? "median standard error"
                              : "median standard error (solid), median |error| (dashed)";
  plot.reference_slope = -0.5;
  for (auto s : plan.samplers) {
    const Series se = series_of(pts, s, {});
    const Fits f = fits_of(se);
    SweepSlope sl;
    sl.sampler = to_string(s);
    sl.figure = "median stderr";
    sl.fit = f.median;
    sl.values = V;
    sl.value_name = value_name;
    sl.low = f.low;
    sl.high = f.high;
    slopes.push_back(sl);
    nlohmann::json fj = fits_json(f, V, "stderr");
    PlotSeries ps{std::string(to_string(s)) + ": median stderr", se.x, medians(se), false, true};
    plot.series.push_back(ps);
    if (!exact.empty()) {
      const Series er = series_of(pts, s, exact);
      fj["error"] = fits_json(fits_of(er), V, "|error|");
      plot.series.push_back(
          {std::string(to_string(s)) + ": median |error|", er.x, medians(er), true, true});
    }
    fits[to_string(s)] = fj;
  }
  nlohmann::json j = integral_sweep_json(plan, std::move(rows), std::move(fits), device);
  j["values"] = V;
  if (K > 1) j["components"] = K;
  if (!grid.empty()) {
    j["parameters"] = grid.names;
    j["grid_points"] = grid.size();
    j["common_random_numbers"] = grid.common_random_numbers;
  }
  if (!exact.empty()) j["exact"] = exact;
  return write_sweep_files(out_dir, job.name, csv.str(), plot, std::move(j),
                           std::move(slopes));
}

}  // namespace strata
