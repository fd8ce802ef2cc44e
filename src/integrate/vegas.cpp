#include "integrate/vegas.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace strata {

VegasMap::VegasMap(int dims, int bins) : dims_(dims), bins_(bins) {
  edges_.resize(static_cast<std::size_t>(dims) * (bins + 1));
  for (int d = 0; d < dims; ++d)
    for (int i = 0; i <= bins; ++i)
      edges_[static_cast<std::size_t>(d) * (bins + 1) + i] = static_cast<double>(i) / bins;
}

void VegasMap::refine(const std::vector<double>& hist, double alpha) {
  const int B = bins_;
  std::vector<double> s(B), r(B);
  for (int d = 0; d < dims_; ++d) {
    const double* h = hist.data() + static_cast<std::size_t>(d) * B;
    // Smoothed over neighbours, so that one lucky sample moves no edge far.
    double total = 0;
    for (int i = 0; i < B; ++i) {
      const double left = i > 0 ? h[i - 1] : h[i], right = i + 1 < B ? h[i + 1] : h[i];
      s[i] =
          i == 0 || i + 1 == B ? (h[i] + (i == 0 ? right : left)) / 2 : (left + h[i] + right) / 3;
      total += s[i];
    }
    if (!(total > 0) || !std::isfinite(total)) continue;
    for (int i = 0; i < B; ++i) {
      const double x = s[i] / total;
      r[i] = x <= 0 ? 0 : x >= 1 ? 1 : std::pow((1 - x) / -std::log(x), alpha);
    }
    rebin_axis(d, r);
    cap_neighbour_ratio(d, kVegasMaxWidthRatio);
  }
}

void VegasMap::cap_neighbour_ratio(int d, double K) {
  const int B = bins_;
  const double* e = edges_.data() + static_cast<std::size_t>(d) * (B + 1);
  // Intervals per unit length, raised where a neighbour's is more than K
  // times higher (one sweep each way), then the axis rebinned to equal
  // shares of it: a wide interval beside narrow ones is cut into pieces at
  // most K times as wide as they are, and the narrow ones stay where they
  // were, a few fewer.
  std::vector<double> dens(B), r(B);
  for (int i = 0; i < B; ++i) dens[i] = 1 / (e[i + 1] - e[i]);
  for (int i = 1; i < B; ++i) dens[i] = std::max(dens[i], dens[i - 1] / K);
  for (int i = B - 2; i >= 0; --i) dens[i] = std::max(dens[i], dens[i + 1] / K);
  bool raised = false;
  for (int i = 0; i < B; ++i) {
    r[i] = dens[i] * (e[i + 1] - e[i]);
    raised = raised || r[i] > 1;
  }
  if (raised) rebin_axis(d, r);
}

void VegasMap::rebin_axis(int d, const std::vector<double>& r) {
  const int B = bins_;
  std::vector<double> row(B + 1);
  double sum_r = 0;
  for (int i = 0; i < B; ++i) sum_r += r[i];
  if (!(sum_r > 0) || !std::isfinite(sum_r)) return;
  // New edges at equal steps of the cumulative r, taken as uniform inside
  // each old interval.
  double* e = edges_.data() + static_cast<std::size_t>(d) * (B + 1);
  const double step = sum_r / B;
  row[0] = 0;
  row[B] = 1;
  double acc = 0;
  int i = 0;
  for (int k = 1; k < B; ++k) {
    const double target = step * k;
    while (i < B - 1 && acc + r[i] < target) acc += r[i++];
    const double frac = r[i] > 0 ? std::clamp((target - acc) / r[i], 0.0, 1.0) : 0.0;
    row[k] = e[i] + frac * (e[i + 1] - e[i]);
  }
  // Rounding must never leave an interval empty: a zero width is a zero
  // density where f may not vanish.
  for (int k = 1; k <= B; ++k)
    if (!(row[k] > row[k - 1])) row[k] = std::nextafter(row[k - 1], 2.0);
  if (row[B] > 1 || row[B - 1] >= 1) return;  // could not keep the intervals apart
  row[B] = 1;
  std::copy(row.begin(), row.end(), e);
}

void VegasMap::blend(const VegasMap& old, double keep) {
  for (std::size_t i = 0; i < edges_.size(); ++i)
    edges_[i] = (1 - keep) * edges_[i] + keep * old.edges_[i];
}

int vegas_step_axis(const std::vector<double>& hist, int dims, int bins) {
  const int q = kVegasStepRun;
  for (int d = 0; d < dims; ++d) {
    const double* h = hist.data() + static_cast<std::size_t>(d) * bins;
    double total = 0;
    for (int i = 0; i < bins; ++i) total += h[i];
    if (!(total > 0) || !std::isfinite(total)) continue;
    const double mean = total / bins;
    // Intervals i .. i + q - 1 on one side of the edge, q more beyond it on
    // the other, in either order, and between them the interval that holds
    // the edge, if it is not one of theirs.
    for (int gap = 0; gap < 2; ++gap)
      for (int i = 0; i + 2 * q + gap <= bins; ++i)
        for (int side = 0; side < 2; ++side) {
          const double* heavy = h + i + (side ? q + gap : 0);
          const double* light = h + i + (side ? 0 : q + gap);
          double lo = heavy[0], hi = heavy[0], sum = 0, top = 0;
          for (int k = 0; k < q; ++k) {
            lo = std::min(lo, heavy[k]);
            hi = std::max(hi, heavy[k]);
            sum += heavy[k];
            top = std::max(top, light[k]);
          }
          if (sum / q >= kVegasStepWeight * mean && hi <= kVegasStepEven * lo &&
              top <= kVegasStepRatio * lo)
            return d;
        }
  }
  return -1;
}

VegasMap tabulated_map(int dims, int bins, const std::vector<double>& hist, double floor) {
  VegasMap m(dims, bins);
  std::vector<double> w(bins);
  for (int d = 0; d < dims; ++d) {
    const double* h = hist.data() + static_cast<std::size_t>(d) * bins;
    double total = 0;
    for (int i = 0; i < bins; ++i) total += h[i];
    if (!(total > 0) || !std::isfinite(total)) continue;  // nothing seen: stay uniform
    for (int i = 0; i < bins; ++i) w[i] = (1 - floor) * h[i] / total + floor / bins;
    m.rebin_axis(d, w);
  }
  return m;
}

std::vector<std::uint64_t> VegasMap::packed() const {
  std::vector<std::uint64_t> out(static_cast<std::size_t>(dims_) * bins_);
  const double scale = 1 / kVegasEdgeUnit;
  for (int d = 0; d < dims_; ++d) {
    // Rounding is monotone, so the widths are never negative, and they sum
    // to the whole axis.
    std::uint64_t lo = 0;
    for (int i = 0; i < bins_; ++i) {
      const std::uint64_t hi =
          i + 1 == bins_ ? static_cast<std::uint64_t>(scale)
                         : static_cast<std::uint64_t>(std::llround(edge(d, i + 1) * scale));
      out[static_cast<std::size_t>(d) * bins_ + i] = lo | (hi - lo) << 32;
      lo = hi;
    }
  }
  return out;
}

int most_vegas_per_axis(std::uint64_t n, int dims) {
  const std::uint64_t most =
      std::min(kMaxVegasHypercubes, std::max<std::uint64_t>(1, n / kVegasPerHypercube));
  // The largest m with m^dims <= most, stepping up: m is small except in
  // one or two dimensions, where the loop is still short next to an
  // iteration.
  int best = 1;
  for (int m = 2;; ++m) {
    std::uint64_t h = 1;
    bool over = false;
    for (int d = 0; d < dims && !over; ++d) {
      h *= static_cast<std::uint64_t>(m);
      over = h > most;
    }
    if (over) return best;
    best = m;
  }
}

int deep_vegas_bins(int mw, int m) {
  const int hi = std::max(2, std::min(mw, kDefaultVegasBins)), lo = std::max(2, hi / 2);
  int best = 0;
  for (int b = lo; b <= hi; ++b) best = std::max(best, b * (m / b));
  for (int b = hi; b > lo; --b)
    if (100LL * b * (m / b) >= 99LL * best) return b;
  return lo;
}

int vegas_bins_target(int dims) {
  return dims <= 5 ? kDefaultVegasBins : kDefaultVegasBins * 5 / dims;
}

int default_vegas_bins(std::uint64_t n, int dims) {
  const int m = most_vegas_per_axis(n, dims);
  const int b0 = vegas_bins_target(dims);
  if (m >= b0) {
    // A divisor of m (or of a little less) near b0, so that the strata can
    // be as many as n allows.
    for (int mm = m; mm > m / 2; --mm)
      for (int b = b0; b >= b0 / 2; --b)
        if (mm % b == 0) return b;
    return b0;
  }
  return m * (b0 / m);
}

VegasHypercubes plan_vegas_hypercubes(std::uint64_t n, int dims, int bins) {
  const int most = most_vegas_per_axis(n, dims);
  int m = 1;
  if (bins == 0) {
    m = most;  // the uniform map: no intervals to fit
  } else if (most >= bins) {
    m = bins * (most / bins);  // whole intervals cut into equal strata
  } else {
    for (int k = most; k >= 1; --k)  // strata made of whole intervals
      if (bins % k == 0) {
        m = k;
        break;
      }
  }
  VegasHypercubes s;
  s.per_axis = m;
  s.axes = dims;
  if (m == 1) {
    // Not 2 per axis on every axis: 2 on as many axes as allow 2 samples
    // to a hypercube.
    s.axes = 0;
    s.per_axis = 2;
    while (s.axes < dims && s.hypercubes * 2 * kVegasPerHypercube <= n &&
           s.hypercubes * 2 <= kMaxVegasHypercubes) {
      s.hypercubes *= 2;
      ++s.axes;
    }
    if (s.axes == 0) s.per_axis = 1;
    return s;
  }
  for (int d = 0; d < dims; ++d) s.hypercubes *= static_cast<std::uint64_t>(m);
  return s;
}

std::vector<std::uint32_t> allocate_vegas(std::uint64_t n, std::uint64_t H,
                                          const std::vector<double>& sigma, double beta) {
  std::vector<std::uint32_t> out(H);
  std::vector<double> w;
  double total = 0;
  if (sigma.size() == H) {
    w.resize(H);
    for (std::uint64_t h = 0; h < H; ++h) {
      const double sg = sigma[h];
      w[h] = !(sg > 0) || !std::isfinite(sg) ? 0.0
             : beta == 0.75                  ? std::sqrt(sg * std::sqrt(sg))  // the default, fast
                                             : std::pow(sg, beta);
      total += w[h];
    }
  }
  if (!(total > 0) || !std::isfinite(total)) {
    // Even: the first n mod H hypercubes get one more.
    const std::uint64_t base = n / H, extra = n % H;
    for (std::uint64_t h = 0; h < H; ++h) out[h] = static_cast<std::uint32_t>(base + (h < extra));
    return out;
  }
  const double spare = static_cast<double>(n - 2 * H);
  double cum = 0;
  std::uint64_t given = 0;  // of the spare samples, through hypercube h
  for (std::uint64_t h = 0; h < H; ++h) {
    cum += w[h];
    const std::uint64_t upto =
        h + 1 == H ? n - 2 * H
                   : std::min(n - 2 * H, static_cast<std::uint64_t>(spare * (cum / total)));
    const std::uint64_t mine = upto > given ? upto - given : 0;
    out[h] = static_cast<std::uint32_t>(2 + mine);
    given = std::max(given, upto);
  }
  return out;
}

VegasLayout vegas_layout(const std::vector<std::uint32_t>& count, int W,
                         std::uint64_t part_samples) {
  const std::size_t H = count.size();
  VegasLayout L;
  std::uint32_t most = 0;
  for (auto c : count) most = std::max(most, c);
  std::vector<std::uint32_t> first(static_cast<std::size_t>(most) + 2, 0);
  for (auto c : count) ++first[most - c + 1];
  for (std::size_t i = 1; i < first.size(); ++i) first[i] += first[i - 1];
  L.order.resize(H);
  for (std::size_t h = 0; h < H; ++h)
    L.order[first[most - count[h]]++] = static_cast<std::uint32_t>(h);

  std::vector<std::uint64_t> cum(H + 1, 0);  // counts through the order
  for (std::size_t q = 0; q < H; ++q) cum[q + 1] = cum[q] + count[L.order[q]];
  L.part_first.push_back(0);
  std::uint64_t in_part = 0;
  for (std::size_t q = 0; q < H;) {
    const std::uint64_t c = count[L.order[q]];
    const std::size_t end = std::min(H, q + static_cast<std::size_t>(W));
    const std::uint64_t useful = cum[end] - cum[q], draws = static_cast<std::uint64_t>(W) * c;
    const bool alone = c >= 2 * static_cast<std::uint64_t>(W) && 3 * draws > 4 * useful;
    L.groups.push_back(static_cast<std::uint32_t>(q) | (alone ? 0x80000000u : 0u));
    in_part += alone ? c : useful;
    q = alone ? q + 1 : end;
    if (in_part >= part_samples && q < H) {
      L.part_first.push_back(static_cast<std::uint32_t>(L.groups.size()));
      in_part = 0;
    }
  }
  L.part_first.push_back(static_cast<std::uint32_t>(L.groups.size()));
  return L;
}

VegasAverage average_iterations(const std::vector<VegasIteration>& its) {
  VegasAverage a;
  if (its.empty()) return a;
  // An iteration with no variance (a constant integrand, or an exact map)
  // would take infinite weight: then the average is that of those
  // iterations, with no error.
  std::vector<const VegasIteration*> exact;
  for (const auto& i : its)
    if (i.standard_error == 0) exact.push_back(&i);
  if (!exact.empty()) {
    double sum = 0;
    for (auto* i : exact) sum += i->estimate;
    a.estimate = sum / static_cast<double>(exact.size());
    a.dof = static_cast<int>(its.size()) - 1;
    return a;
  }
  double sw = 0, swi = 0;
  for (const auto& i : its) {
    const double w = 1 / (i.standard_error * i.standard_error);
    sw += w;
    swi += w * i.estimate;
  }
  a.estimate = swi / sw;
  a.standard_error = std::sqrt(1 / sw);
  for (const auto& i : its) {
    const double z = (i.estimate - a.estimate) / i.standard_error;
    a.chi2 += z * z;
  }
  a.dof = static_cast<int>(its.size()) - 1;
  if (a.dof > 0) {
    a.chi2_dof = a.chi2 / a.dof;
    a.q = chi2_upper_tail(a.chi2, a.dof);
  }
  return a;
}

double chi2_upper_tail(double x, int k) {
  if (k <= 0) return 1;
  if (!(x > 0)) return 1;
  if (k == 1) return std::erfc(std::sqrt(x / 2));  // exact: chi^2_1 is a squared normal
  const double v = 2.0 / (9.0 * k);
  const double z = (std::cbrt(x / k) - (1 - v)) / std::sqrt(v);
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

std::vector<std::string> vegas_doubts(const VegasAverage& a,
                                      const std::vector<VegasIteration>& averaged) {
  std::vector<std::string> why;
  char buf[160];
  if (averaged.size() < 2)
    why.push_back(
        "one iteration was averaged, so nothing checks that its error is honest; set "
        "iterations to 5 or more");
  else if (a.q < kVegasMinQ) {
    std::snprintf(buf, sizeof buf,
                  "the iterations disagree beyond their errors (chi2/dof = %.3g on %d degrees "
                  "of freedom, p = %.2g)",
                  a.chi2_dof, a.dof, a.q);
    why.push_back(std::string(buf) +
                  ": the error is likely underestimated; raise warmup or samples, or look for a "
                  "discontinuity or a peak the map has not found");
  }
  // Leading iterations whose error more than halves in the next are the
  // map still converging (each iteration trains it; docs/SAMPLERS.md has a
  // narrow 8-d peak's errors): the spread is judged after them.
  std::size_t settled = 0;
  while (settled + 1 < averaged.size() &&
         averaged[settled].standard_error > 2 * averaged[settled + 1].standard_error)
    ++settled;
  if (averaged.size() - settled >= 2) {
    std::vector<double> err;
    for (std::size_t i = settled; i < averaged.size(); ++i)
      err.push_back(averaged[i].standard_error);
    std::sort(err.begin(), err.end());
    // The lower median: of two iterations, the smaller error.
    const double median = err[(err.size() - 1) / 2];
    if (median > 0 && err.back() > kVegasMaxErrorSpread * median) {
      std::snprintf(buf, sizeof buf, "one iteration's error is %.3g times the median iteration's",
                    err.back() / median);
      why.push_back(std::string(buf) +
                    ": it drew rare large values that the others missed (a discontinuity or a "
                    "peak the map has not resolved), so their errors, and the average's, are "
                    "likely underestimated; raise warmup or samples");
    }
  }
  // Iterations without variance carry the average alone, with no error:
  // right for an integrand the map or the strata make exact, wrong when
  // they only saw nothing (a peak every sample missed).
  std::size_t exact = 0;
  bool disagree = false;
  double first = 0;
  for (const auto& i : averaged)
    if (i.standard_error == 0) {
      if (exact == 0) first = i.estimate;
      disagree = disagree || i.estimate != first;
      ++exact;
    }
  if (exact > 0 && (exact < averaged.size() || disagree))
    why.push_back(std::to_string(exact) + " of " + std::to_string(averaged.size()) +
                  " iterations had no variance at all and " +
                  (disagree ? "disagree with one another" : "the others do not") +
                  ": their samples likely all missed where the integrand lives, so the error of 0 "
                  "is not to be trusted; raise samples");
  std::uint64_t bad = 0;
  for (const auto& i : averaged) bad += i.nonfinite;
  if (bad > 0)
    why.push_back(std::to_string(bad) +
                  " samples were NaN or Inf and were left out, so the hypercubes they fell in "
                  "are misjudged");
  return why;
}

bool vegas_map_got_worse(const VegasIteration& before, const VegasIteration& now) {
  const double a = before.standard_error, b = now.standard_error;
  if (!(a > 0) || !(b > a * (1 + kVegasWorseMap)) || !(b < 2 * a)) return false;
  return std::abs(now.estimate - before.estimate) < 3 * std::sqrt(a * a + b * b);
}

VegasHypercubes uniform_vegas_hypercubes(std::uint64_t n, int dims) {
  return plan_vegas_hypercubes(n, dims, 0);
}

bool vegas_map_useless(const VegasIteration& first, const std::vector<VegasIteration>& trained) {
  const double a = first.standard_error;
  if (trained.empty() || !(a > 0) || !std::isfinite(a)) return false;
  for (const auto& t : trained) {
    const double b = t.standard_error;
    if (!(b > 0) || !std::isfinite(b)) return false;
    const double gain = (a * a) / (b * b);
    if (!(gain < kVegasUselessMap) || !(gain > 1 / kVegasUselessMap)) return false;
    if (!(std::abs(t.estimate - first.estimate) < 3 * std::sqrt(a * a + b * b))) return false;
  }
  return true;
}

VegasNets plan_vegas_nets(std::uint64_t n, std::uint64_t at_least) {
  VegasNets v;
  if (at_least == 0 || n / at_least < kMinVegasNet) return v;
  v.net = std::uint64_t{1};
  while (v.net * 2 <= n / at_least) v.net *= 2;
  v.count = n / v.net;
  return v;
}

bool vegas_still_improving(const std::vector<VegasIteration>& its) {
  if (its.size() < 2) return false;
  const auto relative = [](const VegasIteration& i) {
    const double r = i.standard_error / std::abs(i.estimate);
    return std::isfinite(r) && r > 0 ? r : NAN;
  };
  const double now = relative(its.back());
  if (std::isnan(now)) return false;
  if (now > kVegasLostError) return true;
  // Below most of the (up to) three before it: one noisy iteration on a map
  // still converging does not end the warm-up, and on a settled map every
  // next iteration ends it with even odds.
  const std::size_t k = std::min<std::size_t>(3, its.size() - 1);
  std::size_t worse = 0;
  for (std::size_t i = its.size() - 1 - k; i + 1 < its.size(); ++i) {
    const double r = relative(its[i]);
    if (std::isnan(r) || now < r) ++worse;
  }
  return worse >= (k + 1) / 2;
}

double vegas_map_movement(const VegasMap& before, const VegasMap& after) {
  double worst = 0;
  for (int d = 0; d < before.dims(); ++d) {
    // Both densities are constant between the merged edges of the two maps.
    int i = 0, j = 0;
    double x = 0, tv = 0;
    while (i < before.bins() && j < after.bins()) {
      const double bi = before.edge(d, i + 1), aj = after.edge(d, j + 1);
      const double next = std::min(bi, aj);
      const double pb = 1 / (before.bins() * (bi - before.edge(d, i)));
      const double pa = 1 / (after.bins() * (aj - after.edge(d, j)));
      tv += std::abs(pa - pb) * (next - x);
      x = next;
      if (bi <= next) ++i;
      if (aj <= next) ++j;
    }
    worst = std::max(worst, tv / 2);
  }
  return worst;
}

bool vegas_iterations_done_training(double movement, bool frozen, bool on_variances,
                                    const std::vector<VegasIteration>& averaged) {
  if (movement <= kVegasSettledMap || frozen || on_variances) return true;
  const std::size_t k = averaged.size();
  return k >= 2 && !(averaged[k - 1].standard_error < averaged[k - 2].standard_error);
}

double vegas_net_gain(const VegasIteration& last, std::uint64_t last_samples, double net_estimate,
                      double net_error, std::uint64_t net_samples) {
  const double a = last.standard_error, b = net_error;
  if (!(a > 0) || !std::isfinite(a) || !(b >= 0) || !std::isfinite(b)) return 0;
  if (!(std::abs(net_estimate - last.estimate) <= 3 * std::sqrt(a * a + b * b))) return 0;
  const double v_last = a * a * static_cast<double>(last_samples);
  const double v_net = b * b * static_cast<double>(net_samples);
  const double gain = v_net > 0 ? v_last / v_net : HUGE_VAL;
  return gain >= kVegasNetsMargin ? gain : 0;
}

std::vector<std::string> vegas_net_doubts(double estimate, double error, const VegasIteration& last,
                                          std::uint64_t nonfinite) {
  std::vector<std::string> why;
  char buf[160];
  const double a = last.standard_error;
  if (std::isfinite(a) &&
      !(std::abs(estimate - last.estimate) <= 4 * std::sqrt(a * a + error * error))) {
    std::snprintf(
        buf, sizeof buf,
        "the nets' estimate lies %.3g combined sigma from the random iteration's before them",
        std::abs(estimate - last.estimate) / std::sqrt(a * a + error * error));
    why.push_back(std::string(buf) +
                  ": one of them missed part of the integrand; raise warmup or samples");
  }
  if (nonfinite > 0)
    why.push_back(std::to_string(nonfinite) + " samples were NaN or Inf and were left out");
  return why;
}

}  // namespace strata
