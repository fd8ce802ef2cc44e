#pragma once
// Log-log convergence plots written as standalone SVG text, so that a run can
// leave a picture beside its results without any plotting library.
#include <optional>
#include <string>
#include <vector>

namespace strata {

struct PlotSeries {
  std::string label;         // legend text, e.g. "plain: stderr"
  std::vector<double> x, y;  // points; pairs with non-finite or non-positive x or y are skipped
  bool dashed = false;       // dashed line (used e.g. for |error| series)
  bool markers = true;       // draw a marker at each point
};

struct LogLogPlot {
  std::string title;   // e.g. "gauss-8d: convergence"
  std::string xlabel;  // e.g. "samples N"
  std::string ylabel;  // e.g. "standard error"
  std::vector<PlotSeries> series;
  // If set, draws the reference line y = c * x^reference_slope, with c chosen so that it
  // passes through the first point of series[0]; labelled e.g. "N^-1/2 reference".
  std::optional<double> reference_slope;
  std::string reference_label = "N^-1/2 reference";
};

// A complete, standalone SVG 1.1 document, 800x560 px. Both axes span whole
// decades covering every usable point and the reference line over the data's
// x range; an axis whose data sit on a single power of ten gets the decades
// either side of it.
std::string render_loglog_svg(const LogLogPlot& plot);

}  // namespace strata
