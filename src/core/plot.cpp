#include "core/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string_view>
#include <utility>

namespace strata {
namespace {

constexpr double kWidth = 800, kHeight = 560;
constexpr double kMarginLeft = 80, kMarginTop = 48, kMarginBottom = 62;
constexpr double kLegendGap = 18, kLegendRow = 20;

// Matplotlib's "tab10": distinct hues that stay apart in print and for most colour-blind readers.
constexpr const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
constexpr std::size_t kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);
constexpr const char* kSeriesDash = "7,4";
// The reference is a wide pale band under the data rather than a thin line:
// plain Monte Carlo follows N^-1/2 so closely that a thin line would hide
// beneath its series.
constexpr const char* kReferenceDash = "";
constexpr const char* kReferenceColour = "#cccccc";
constexpr double kReferenceWidth = 7;

// log10 of an exact power of ten may come out an ulp or so away from the integer; without this
// slack 1e3 could open an extra, empty decade below it.
constexpr double kSnap = 1e-9;
// More decade labels than this would collide along the x axis, so they are thinned.
constexpr int kMaxDecadeLabels = 10;
// Minor ticks at 2..9 only help while a decade is wide enough to tell them apart.
constexpr int kMaxDecadesWithMinorTicks = 6;

using LogPoint = std::pair<double, double>;  // (log10 x, log10 y)

std::string escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // XML 1.0 forbids the other C0 controls even as character references, so they are dropped.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') break;
        out += c;
    }
  }
  return out;
}

// Every coordinate goes through here: a fixed, locale-free width keeps the output small and
// byte-for-byte reproducible.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// Rough width of a label in 12 px sans-serif, counting UTF-8 code points rather than bytes.
double text_width(std::string_view s) {
  const auto chars = std::count_if(
      s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; });
  return 6.8 * static_cast<double>(chars);
}

// Whether 10^v is a positive finite double: the reference line is drawn only where it stands
// for values a caller could have measured, which also keeps the axis ranges bounded.
bool representable(double v) {
  static const double lo = std::log10(std::numeric_limits<double>::denorm_min());
  static const double hi = std::log10(std::numeric_limits<double>::max());
  return v >= lo && v <= hi;
}

struct Span {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return lo > hi; }
};

struct Decades {
  int lo, hi;  // log10 bounds of an axis, hi > lo
};

Decades decades_covering(const Span& s) {
  if (s.empty()) return {0, 1};
  const int lo = static_cast<int>(std::floor(s.lo + kSnap));
  const int hi = static_cast<int>(std::ceil(s.hi - kSnap));
  // Data on a single power of ten: put it in the middle of two decades rather than on the frame.
  if (hi <= lo) return {lo - 1, lo + 1};
  return {lo, hi};
}

struct Axes {
  double left, top, width, height;
  Decades x, y;
  double px(double lx) const { return left + (lx - x.lo) / (x.hi - x.lo) * width; }
  double py(double ly) const { return top + height - (ly - y.lo) / (y.hi - y.lo) * height; }
};

struct LegendEntry {
  std::string label;
  std::string colour;
  std::string dash;  // stroke-dasharray, empty for a solid line
  bool marker;
  double stroke_width = 1.8;
};

std::vector<LogPoint> usable_points(const PlotSeries& s) {
  std::vector<LogPoint> out;
  const std::size_t n = std::min(s.x.size(), s.y.size());
  for (std::size_t i = 0; i < n; ++i) {
    const double x = s.x[i], y = s.y[i];
    if (std::isfinite(x) && std::isfinite(y) && x > 0 && y > 0)
      out.emplace_back(std::log10(x), std::log10(y));
  }
  return out;
}

void line(std::string& out, double x1, double y1, double x2, double y2, std::string_view attrs) {
  out += "<line x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x2) + "\" y2=\"" +
         num(y2) + "\" " + std::string(attrs) + "/>\n";
}

std::string dash_attr(const std::string& dash) {
  return dash.empty() ? std::string() : " stroke-dasharray=\"" + dash + "\"";
}

// "10" with the exponent raised by dy rather than baseline-shift, which some renderers ignore.
std::string decade_label(double x, double y, std::string_view anchor, int exponent) {
  return "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" text-anchor=\"" + std::string(anchor) +
         "\">10<tspan dy=\"-6\" font-size=\"9\">" + std::to_string(exponent) + "</tspan></text>\n";
}

// Grid lines, tick marks and decade labels for both axes.
void draw_axes(std::string& out, const Axes& a) {
  const double right = a.left + a.width, bottom = a.top + a.height;
  auto draw = [&](const Decades& d, bool is_x) {
    const int span = d.hi - d.lo;
    const int step = std::max(1, (span + kMaxDecadeLabels - 1) / kMaxDecadeLabels);
    if (step == 1 && span <= kMaxDecadesWithMinorTicks) {
      for (int e = d.lo; e < d.hi; ++e) {
        for (int m = 2; m <= 9; ++m) {
          const double v = e + std::log10(m);
          if (is_x) {
            const double x = a.px(v);
            line(out, x, a.top, x, bottom, "stroke=\"#f0f0f0\"");
            line(out, x, bottom, x, bottom + 3, "stroke=\"#333333\"");
          } else {
            const double y = a.py(v);
            line(out, a.left, y, right, y, "stroke=\"#f0f0f0\"");
            line(out, a.left - 3, y, a.left, y, "stroke=\"#333333\"");
          }
        }
      }
    }
    for (int e = d.lo; e <= d.hi; e += step) {
      if (is_x) {
        const double x = a.px(e);
        line(out, x, a.top, x, bottom, "stroke=\"#dddddd\"");
        line(out, x, bottom, x, bottom + 6, "stroke=\"#333333\"");
        out += decade_label(x, bottom + 22, "middle", e);
      } else {
        const double y = a.py(e);
        line(out, a.left, y, right, y, "stroke=\"#dddddd\"");
        line(out, a.left - 6, y, a.left, y, "stroke=\"#333333\"");
        out += decade_label(a.left - 9, y + 5, "end", e);
      }
    }
  };
  out += "<g font-size=\"12\" fill=\"#333333\">\n";
  draw(a.x, true);
  draw(a.y, false);
  out += "</g>\n";
  out += "<rect x=\"" + num(a.left) + "\" y=\"" + num(a.top) + "\" width=\"" + num(a.width) +
         "\" height=\"" + num(a.height) + "\" fill=\"none\" stroke=\"#333333\"/>\n";
}

void draw_series(std::string& out, const Axes& a, const std::vector<LogPoint>& pts,
                 const LegendEntry& style) {
  out += "<g stroke=\"" + style.colour + "\" fill=\"" + style.colour + "\">\n";
  if (pts.size() >= 2) {
    out += "<polyline fill=\"none\" stroke-width=\"1.8\" stroke-linejoin=\"round\"" +
           dash_attr(style.dash) + " points=\"";
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (i > 0) out += ' ';
      out += num(a.px(pts[i].first)) + "," + num(a.py(pts[i].second));
    }
    out += "\"/>\n";
  }
  if (style.marker) {
    for (const auto& [lx, ly] : pts)
      out += "<circle cx=\"" + num(a.px(lx)) + "\" cy=\"" + num(a.py(ly)) + "\" r=\"3\"/>\n";
  }
  out += "</g>\n";
}

void draw_legend(std::string& out, double x, double y, double width,
                 const std::vector<LegendEntry>& entries) {
  const double height = 8 + kLegendRow * static_cast<double>(entries.size());
  out += "<g font-size=\"12\">\n";
  out += "<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(width) + "\" height=\"" +
         num(height) + "\" fill=\"#ffffff\" stroke=\"#999999\"/>\n";
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const double cy = y + 4 + kLegendRow * (static_cast<double>(i) + 0.5);
    line(out, x + 10, cy, x + 34, cy,
         "stroke=\"" + e.colour + "\" stroke-width=\"" + num(e.stroke_width) + "\"" +
             dash_attr(e.dash));
    if (e.marker)
      out += "<circle cx=\"" + num(x + 22) + "\" cy=\"" + num(cy) + "\" r=\"3\" fill=\"" +
             e.colour + "\"/>\n";
    out += "<text x=\"" + num(x + 42) + "\" y=\"" + num(cy + 4) + "\" fill=\"#222222\">" +
           escape(e.label) + "</text>\n";
  }
  out += "</g>\n";
}

}  // namespace

std::string render_loglog_svg(const LogLogPlot& plot) {
  std::vector<std::vector<LogPoint>> points;
  Span xs, ys;
  for (const PlotSeries& s : plot.series) {
    points.push_back(usable_points(s));
    for (const auto& [lx, ly] : points.back()) {
      xs.add(lx);
      ys.add(ly);
    }
  }

  struct Segment {
    double x0, y0, x1, y1;  // log10 coordinates
  };
  std::optional<Segment> reference;
  if (plot.reference_slope && std::isfinite(*plot.reference_slope) && !points.empty() &&
      !points[0].empty()) {
    const auto [lx0, ly0] = points[0].front();
    const double k = *plot.reference_slope;
    const Segment seg{xs.lo, ly0 + k * (xs.lo - lx0), xs.hi, ly0 + k * (xs.hi - lx0)};
    if (representable(seg.y0) && representable(seg.y1)) {
      reference = seg;
      ys.add(seg.y0);
      ys.add(seg.y1);
    }
  }

  std::vector<LegendEntry> legend;
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const PlotSeries& s = plot.series[i];
    legend.push_back({s.label, kPalette[i % kPaletteSize], s.dashed ? kSeriesDash : "", s.markers});
  }
  if (reference)
    legend.push_back(
        {plot.reference_label, kReferenceColour, kReferenceDash, false, kReferenceWidth});

  double legend_width = 0;
  for (const LegendEntry& e : legend) legend_width = std::max(legend_width, text_width(e.label));
  // Bounded so that long labels cannot squeeze the plot away; such labels run past the box.
  legend_width = legend.empty() ? 0 : std::clamp(legend_width + 52, 110.0, 280.0);
  const double plot_right = legend.empty() ? kWidth - 24 : kWidth - 12 - legend_width - kLegendGap;

  const Axes axes{kMarginLeft,
                  kMarginTop,
                  plot_right - kMarginLeft,
                  kHeight - kMarginTop - kMarginBottom,
                  decades_covering(xs),
                  decades_covering(ys)};

  std::string out;
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + num(kWidth) +
         "\" height=\"" + num(kHeight) + "\" viewBox=\"0 0 " + num(kWidth) + " " + num(kHeight) +
         "\" font-family=\"sans-serif\">\n";
  out += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  out += "<text x=\"" + num(kWidth / 2) + "\" y=\"28\" text-anchor=\"middle\" font-size=\"16\">" +
         escape(plot.title) + "</text>\n";

  draw_axes(out, axes);
  const double mid_x = axes.left + axes.width / 2, mid_y = axes.top + axes.height / 2;
  out += "<text x=\"" + num(mid_x) + "\" y=\"" + num(kHeight - 16) +
         "\" text-anchor=\"middle\" font-size=\"13\">" + escape(plot.xlabel) + "</text>\n";
  out += "<text x=\"22\" y=\"" + num(mid_y) + "\" transform=\"rotate(-90 22 " + num(mid_y) +
         ")\" text-anchor=\"middle\" font-size=\"13\">" + escape(plot.ylabel) + "</text>\n";

  // The reference goes under the data it is compared with.
  if (reference)
    line(out, axes.px(reference->x0), axes.py(reference->y0), axes.px(reference->x1),
         axes.py(reference->y1),
         std::string("stroke=\"") + kReferenceColour + "\" stroke-width=\"" + num(kReferenceWidth) +
             "\" stroke-linecap=\"round\"" + dash_attr(kReferenceDash));
  for (std::size_t i = 0; i < points.size(); ++i) draw_series(out, axes, points[i], legend[i]);

  if (!legend.empty()) draw_legend(out, plot_right + kLegendGap, axes.top, legend_width, legend);
  out += "</svg>\n";
  return out;
}

}  // namespace strata
