#include "cli/compare_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "core/median.hpp"

namespace strata {
namespace {

using json = nlohmann::ordered_json;

bool finished(const CompareRow& r) { return r.report.status == "ok"; }

// 1 / (sigma^2 t): how much precision a second of sampling buys, when the
// row has a sigma and a time to reckon it from.
std::optional<double> merit(const CompareRow& r) {
  const JobReport& p = r.report;
  if (!finished(r) || !(p.standard_error > 0) || !(p.seconds > 0)) return std::nullopt;
  const double m = 1 / (p.standard_error * p.standard_error * p.seconds);
  if (!std::isfinite(m)) return std::nullopt;
  return m;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// The error of an estimate in its own sigmas, signed.
std::optional<double> error_sigmas(const JobReport& p, std::optional<double> exact) {
  if (!exact || !(p.standard_error > 0)) return std::nullopt;
  return (p.estimate - *exact) / p.standard_error;
}

bool is_vector(const CompareRow& r) { return !r.report.errors.empty(); }

// Component k's 1 / (sigma_k^2 t), NaN where it has none.
double component_merit(const CompareRow& r, std::size_t k) {
  const JobReport& p = r.report;
  if (!finished(r) || k >= p.errors.size() || !(p.errors[k] > 0) || !(p.seconds > 0)) return NAN;
  const double m = 1 / (p.errors[k] * p.errors[k] * p.seconds);
  return std::isfinite(m) ? m : NAN;
}

// Component k's error in its sigmas, NaN where there is no exact value or
// no sigma.
double component_sigmas(const JobReport& p, const CompareJob& job, std::size_t k) {
  if (k >= job.exact_components.size() || k >= p.errors.size() || !(p.errors[k] > 0)) return NAN;
  return (p.estimates[k] - job.exact_components[k]) / p.errors[k];
}

// The least and the most of the finite values.
std::pair<double, double> range_of(const std::vector<double>& v) {
  double lo = NAN, hi = NAN;
  for (double x : v)
    if (std::isfinite(x)) {
      lo = std::isnan(lo) ? x : std::min(lo, x);
      hi = std::isnan(hi) ? x : std::max(hi, x);
    }
  return {lo, hi};
}

std::string efficiency_text(double e) {
  return !std::isfinite(e) ? "-" : e < 1000 ? fmt("%.2f", e) : fmt("%.3g", e);
}

// A vector job's rows: against plain's, component by component.
void rank_vector_rows(std::vector<CompareRow>& rows) {
  const CompareRow* plain = nullptr;
  for (const CompareRow& r : rows)
    if (r.sampler == Sampler::Plain && finished(r)) plain = &r;
  CompareRow* best = nullptr;
  std::size_t ranked = 0;
  for (CompareRow& r : rows) {
    if (!plain || !finished(r)) continue;
    for (std::size_t k = 0; k < r.report.errors.size(); ++k)
      r.efficiencies.push_back(component_merit(r, k) / component_merit(*plain, k));
    const double m = median_of_positive(r.efficiencies);
    if (!std::isfinite(m)) continue;
    r.efficiency = m;
    ++ranked;
    if (!best || m > *best->efficiency) best = &r;
  }
  if (best && ranked >= 2) best->best = true;
}

// What became of a row that did not finish, for the table.
std::string outcome(const JobReport& p) {
  return p.why.empty() ? p.status : p.status + ": " + p.why;
}

// Display width: "χ", "²" and "σ" are one column each but two bytes.
std::size_t width(const std::string& s) {
  std::size_t w = 0;
  for (unsigned char c : s) w += (c & 0xc0) != 0x80;
  return w;
}

}  // namespace

void rank_rows(std::vector<CompareRow>& rows) {
  for (CompareRow& r : rows) {
    r.best = false;
    r.efficiency.reset();
    r.efficiencies.clear();
  }
  if (std::any_of(rows.begin(), rows.end(), is_vector)) return rank_vector_rows(rows);
  std::optional<double> plain;
  for (const CompareRow& r : rows)
    if (r.sampler == Sampler::Plain) plain = merit(r);
  std::size_t with_merit = 0;
  CompareRow* best = nullptr;
  for (CompareRow& r : rows) {
    const std::optional<double> m = merit(r);
    if (!m) continue;
    if (plain) r.efficiency = *m / *plain;
    ++with_merit;
    if (!best || *m > *merit(*best)) best = &r;
  }
  // One row alone is no comparison.
  if (best && with_merit >= 2) best->best = true;
}

void print_compare_table(std::ostream& out, const std::vector<CompareRow>& rows,
                         const CompareJob& job) {
  const bool vec = job.components > 1;
  std::vector<std::string> heads =
      vec ? std::vector<std::string>{"", "sampler", "samples", "seconds", "efficiency", "least",
                                     "most"}
          : std::vector<std::string>{"",        "sampler",    "samples", "estimate", "stderr",
                                     "seconds", "efficiency", "χ²/dof",  "reliable"};
  if (vec && !job.exact_components.empty()) heads.push_back("max |error|/σ");
  if (!vec && job.exact) heads.push_back("error/σ");
  const std::size_t cols = heads.size();
  // Columns 2 on are a finished row's numbers; a row that did not finish
  // says what became of it there instead.
  auto cells = [&](const CompareRow& r) {
    const JobReport& p = r.report;
    std::vector<std::string> c = {r.best ? "*" : "", to_string(r.sampler)};
    if (!finished(r)) {
      c.push_back(outcome(p));
      return c;
    }
    if (vec) {
      c.push_back(std::to_string(p.samples));
      c.push_back(fmt("%.3g", p.seconds));
      c.push_back(efficiency_text(r.efficiency ? *r.efficiency : NAN));
      const auto [lo, hi] = range_of(r.efficiencies);
      c.push_back(efficiency_text(lo));
      c.push_back(efficiency_text(hi));
      if (!job.exact_components.empty()) {
        double worst = NAN;
        for (std::size_t k = 0; k < p.errors.size(); ++k) {
          const double z = std::abs(component_sigmas(p, job, k));
          if (std::isfinite(z)) worst = std::isnan(worst) ? z : std::max(worst, z);
        }
        c.push_back(std::isfinite(worst) ? fmt("%.2f", worst) : "-");
      }
      return c;
    }
    c.push_back(std::to_string(p.samples));
    c.push_back(fmt("%.10g", p.estimate));
    c.push_back(fmt("%.3g", p.standard_error));
    c.push_back(fmt("%.3g", p.seconds));
    // Two decimals where they mean something; plain's row reads 1.00.
    c.push_back(!r.efficiency          ? "-"
                : *r.efficiency < 1000 ? fmt("%.2f", *r.efficiency)
                                       : fmt("%.3g", *r.efficiency));
    c.push_back(p.chi2_dof && std::isfinite(*p.chi2_dof) ? fmt("%.2f", *p.chi2_dof) : "-");
    c.push_back(!p.reliable || *p.reliable ? "yes" : "no");
    if (job.exact) {
      const std::optional<double> e = error_sigmas(p, job.exact);
      c.push_back(e ? fmt("%+.2f", *e) : "-");
    }
    return c;
  };
  std::vector<std::size_t> w(cols);
  for (std::size_t k = 0; k < cols; ++k) w[k] = width(heads[k]);
  for (const CompareRow& r : rows) {
    const std::vector<std::string> c = cells(r);
    for (std::size_t k = 0; k < (finished(r) ? cols : 2); ++k) w[k] = std::max(w[k], width(c[k]));
  }
  // The star's column only when a row has the star.
  const bool star =
      std::any_of(rows.begin(), rows.end(), [](const CompareRow& r) { return r.best; });
  auto line = [&](const std::vector<std::string>& c) {
    std::string s;
    for (std::size_t k = star ? 0 : 1; k < c.size(); ++k) {
      const std::string pad(k < cols && width(c[k]) < w[k] ? w[k] - width(c[k]) : 0, ' ');
      // The sampler and the words of a row that did not finish on the
      // left, numbers on the right (the star's column is one wide).
      const bool left = k <= 1 || c.size() < cols || (!vec && k == 8);
      const bool last = k + 1 == c.size();
      s += left ? c[k] + (last ? "" : pad) : pad + c[k];
      if (!last) s += "  ";
    }
    out << s << "\n";
  };
  line(heads);
  for (const CompareRow& r : rows) line(cells(r));
  if (star)
    out << (vec ? "* most efficient: the largest median over the components of the efficiency "
                  "against plain\n"
                : "* most efficient: the largest 1 / (stderr² · seconds)\n");
}

json compare_json(const std::vector<CompareRow>& rows, const CompareJob& job) {
  auto num = [](std::optional<double> v) {
    return v && std::isfinite(*v) ? json(*v) : json(nullptr);
  };
  auto nums = [&](const std::vector<double>& v) {
    json a = json::array();
    for (double x : v) a.push_back(num(x));
    return a;
  };
  json a = json::array();
  for (const CompareRow& r : rows) {
    const JobReport& p = r.report;
    const bool ok = finished(r);
    if (job.components > 1) {
      std::vector<double> err, sig;
      for (std::size_t k = 0; ok && k < job.exact_components.size() && k < p.errors.size(); ++k) {
        err.push_back(p.estimates[k] - job.exact_components[k]);
        sig.push_back(component_sigmas(p, job, k));
      }
      json j = {{"sampler", to_string(r.sampler)},
                {"status", p.status},
                {"why", p.why.empty() ? json(nullptr) : json(p.why)},
                {"samples", ok ? json(p.samples) : json(nullptr)},
                {"estimate", ok ? nums(p.estimates) : json(nullptr)},
                {"stderr", ok ? nums(p.errors) : json(nullptr)},
                {"seconds", num(ok ? std::optional(p.seconds) : std::nullopt)},
                {"efficiency", num(r.efficiency)},
                {"efficiencies", ok ? nums(r.efficiencies) : json(nullptr)},
                {"chi2_dof", num(ok ? p.chi2_dof : std::nullopt)},
                {"reliable", ok ? json(!p.reliable || *p.reliable) : json(nullptr)},
                {"error", ok && !err.empty() ? nums(err) : json(nullptr)},
                {"error_sigmas", ok && !sig.empty() ? nums(sig) : json(nullptr)},
                {"best", r.best}};
      a.push_back(j);
      continue;
    }
    json j = {{"sampler", to_string(r.sampler)},
              {"status", p.status},
              {"why", p.why.empty() ? json(nullptr) : json(p.why)},
              {"samples", ok ? json(p.samples) : json(nullptr)},
              {"estimate", num(ok ? std::optional(p.estimate) : std::nullopt)},
              {"stderr", num(ok ? std::optional(p.standard_error) : std::nullopt)},
              {"seconds", num(ok ? std::optional(p.seconds) : std::nullopt)},
              {"efficiency", num(r.efficiency)},
              {"chi2_dof", num(ok ? p.chi2_dof : std::nullopt)},
              {"reliable", ok ? json(!p.reliable || *p.reliable) : json(nullptr)},
              {"error", num(ok && job.exact ? std::optional(p.estimate - *job.exact)
                                              : std::nullopt)},
              {"error_sigmas", num(ok ? error_sigmas(p, job.exact) : std::nullopt)},
              {"best", r.best}};
    a.push_back(j);
  }
  return a;
}

}  // namespace strata
