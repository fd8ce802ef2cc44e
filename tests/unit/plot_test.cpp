// The SVG convergence plot: well-formed XML, escaped text, no non-finite
// numbers on degenerate input, decade ticks covering the data, and points
// placed in order along both axes.
#include "core/plot.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace strata {
namespace {

namespace fs = std::filesystem;

bool well_formed_svg(const std::string& svg) {
  // Per process: ctest runs tests in parallel.
  const fs::path file =
      fs::path(::testing::TempDir()) / ("strata_plot_" + std::to_string(::getpid()) + ".svg");
  std::ofstream(file) << svg;
  const std::string cmd =
      "python3 -c \"import sys,xml.etree.ElementTree as E; r=E.parse(sys.argv[1]).getroot(); "
      "sys.exit(0 if r.tag.endswith('svg') else 1)\" '" +
      file.string() + "' 2>/dev/null";
  const int rc = std::system(cmd.c_str());
  fs::remove(file);
  return rc == 0;
}

bool has_non_finite(std::string svg) {
  std::transform(svg.begin(), svg.end(), svg.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return svg.find("nan") != std::string::npos || svg.find("inf") != std::string::npos;
}

// The exponents of the decade labels on both axes, written as 10<tspan ...>E</tspan>.
std::multiset<int> decade_labels(const std::string& svg) {
  static const std::regex label(R"(>10<tspan[^>]*>(-?\d+)</tspan>)");
  std::multiset<int> out;
  for (std::sregex_iterator it(svg.begin(), svg.end(), label), end; it != end; ++it)
    out.insert(std::stoi((*it)[1]));
  return out;
}

struct Point {
  double x, y;
};

std::vector<std::vector<Point>> polylines(const std::string& svg) {
  static const std::regex polyline(R"re(<polyline[^>]* points="([^"]*)")re");
  static const std::regex pair(R"((-?[0-9.]+),(-?[0-9.]+))");
  std::vector<std::vector<Point>> out;
  for (std::sregex_iterator it(svg.begin(), svg.end(), polyline), end; it != end; ++it) {
    const std::string points = (*it)[1];
    std::vector<Point>& line = out.emplace_back();
    for (std::sregex_iterator p(points.begin(), points.end(), pair); p != end; ++p)
      line.push_back({std::stod((*p)[1]), std::stod((*p)[2])});
  }
  return out;
}

std::vector<Point> markers(const std::string& svg) {
  static const std::regex circle(R"re(<circle cx="([^"]*)" cy="([^"]*)")re");
  std::vector<Point> out;
  for (std::sregex_iterator it(svg.begin(), svg.end(), circle), end; it != end; ++it)
    out.push_back({std::stod((*it)[1]), std::stod((*it)[2])});
  return out;
}

LogLogPlot convergence_plot() {
  LogLogPlot p;
  p.title = "gauss-8d: convergence";
  p.xlabel = "samples N";
  p.ylabel = "standard error";
  std::vector<double> n, se, err;
  for (int e = 3; e <= 8; ++e) {
    n.push_back(std::pow(10.0, e));
    se.push_back(0.3 / std::sqrt(n.back()));
    err.push_back(0.2 / std::sqrt(n.back()));
  }
  p.series.push_back({"plain: stderr", n, se});
  p.series.push_back({"plain: |error|", n, err, true, false});
  p.reference_slope = -0.5;
  return p;
}

TEST(Plot, ConvergencePlotIsWellFormedSvg) {
  const std::string svg = render_loglog_svg(convergence_plot());
  EXPECT_TRUE(well_formed_svg(svg));
  EXPECT_FALSE(has_non_finite(svg));
}

TEST(Plot, WellFormedCheckRejectsBrokenXml) {
  // Guards the check above: a truncated document must not pass.
  const std::string svg = render_loglog_svg(convergence_plot());
  EXPECT_FALSE(well_formed_svg(svg.substr(0, svg.size() / 2)));
}

TEST(Plot, TitleAxisLabelsAndLegendAppear) {
  const std::string svg = render_loglog_svg(convergence_plot());
  for (const char* text : {">gauss-8d: convergence<", ">samples N<", ">standard error<",
                           ">plain: stderr<", ">plain: |error|<", ">N^-1/2 reference<"})
    EXPECT_NE(svg.find(text), std::string::npos) << text;
}

TEST(Plot, TextIsEscaped) {
  LogLogPlot p = convergence_plot();
  p.title = "t<'x'>";
  p.xlabel = "x & y";
  p.series[0].label = "a<b & \"c\"";
  const std::string svg = render_loglog_svg(p);
  EXPECT_TRUE(well_formed_svg(svg));
  EXPECT_NE(svg.find("a&lt;b &amp; &quot;c&quot;"), std::string::npos);
  EXPECT_NE(svg.find("t&lt;&apos;x&apos;&gt;"), std::string::npos);
  EXPECT_NE(svg.find("x &amp; y"), std::string::npos);
  EXPECT_EQ(svg.find("a<b"), std::string::npos);
}

TEST(Plot, DecadeLabelsCoverTheData) {
  const std::multiset<int> labels = decade_labels(render_loglog_svg(convergence_plot()));
  // x runs over 10^3..10^8; y (stderr, |error| and the reference) lies in 10^-5..10^-2.
  for (int e = 3; e <= 8; ++e) EXPECT_TRUE(labels.count(e)) << "10^" << e;
  for (int e = -5; e <= -2; ++e) EXPECT_TRUE(labels.count(e)) << "10^" << e;
  EXPECT_FALSE(labels.count(2));
  EXPECT_FALSE(labels.count(9));
}

TEST(Plot, ReferenceLineWidensTheRange) {
  LogLogPlot p;
  p.series.push_back({"flat", {1e2, 1e4}, {1.0, 1.0}});
  p.reference_slope = -1.0;  // from 1 at 10^2 down to 10^-2 at 10^4
  const std::multiset<int> labels = decade_labels(render_loglog_svg(p));
  EXPECT_TRUE(labels.count(-2));
  EXPECT_NE(render_loglog_svg(p).find(">N^-1/2 reference<"), std::string::npos);
}

TEST(Plot, PointsMapMonotonically) {
  LogLogPlot p;
  p.series.push_back({"s", {10, 100, 1000, 1e4}, {1, 0.1, 0.01, 0.001}});
  const std::string svg = render_loglog_svg(p);
  const auto lines = polylines(svg);
  ASSERT_EQ(lines.size(), 1u);
  ASSERT_EQ(lines[0].size(), 4u);
  for (std::size_t i = 1; i < lines[0].size(); ++i) {
    EXPECT_GT(lines[0][i].x, lines[0][i - 1].x);  // larger x further right
    EXPECT_GT(lines[0][i].y, lines[0][i - 1].y);  // smaller y further down
  }
  // Equal steps in log10 are equal steps on the page.
  const double dx = lines[0][1].x - lines[0][0].x;
  EXPECT_NEAR(lines[0][3].x - lines[0][2].x, dx, 0.02);
  const auto dots = markers(svg);
  ASSERT_EQ(dots.size(), 4u + 1u);  // four points and the legend swatch
  EXPECT_DOUBLE_EQ(dots[0].x, lines[0][0].x);
  EXPECT_DOUBLE_EQ(dots[0].y, lines[0][0].y);
}

TEST(Plot, ReferenceLinePassesThroughFirstPoint) {
  LogLogPlot p;
  p.series.push_back({"s", {1e3, 1e5}, {1e-2, 1e-4}});
  p.reference_slope = -0.5;
  const std::string svg = render_loglog_svg(p);
  static const std::regex reference_line(
      R"re(<line x1="([^"]*)" y1="([^"]*)" x2="[^"]*" y2="[^"]*" )re"
      R"re(stroke="#cccccc" stroke-width="7.00")re");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, reference_line));
  const auto dots = markers(svg);
  ASSERT_FALSE(dots.empty());
  EXPECT_DOUBLE_EQ(std::stod(m[1]), dots[0].x);
  EXPECT_DOUBLE_EQ(std::stod(m[2]), dots[0].y);
}

TEST(Plot, PaletteGivesDistinctColours) {
  LogLogPlot p;
  for (int i = 0; i < 8; ++i) p.series.push_back({"s" + std::to_string(i), {1, 10}, {1, 2}});
  const std::string svg = render_loglog_svg(p);
  static const std::regex group(R"re(<g stroke="(#[0-9a-f]{6})")re");
  std::set<std::string> colours;
  for (std::sregex_iterator it(svg.begin(), svg.end(), group), end; it != end; ++it)
    colours.insert((*it)[1]);
  EXPECT_EQ(colours.size(), 8u);
}

TEST(Plot, EdgeCasesStayFinite) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<LogLogPlot> cases(5);
  cases[0].series.push_back({"single", {1e4}, {3e-3}});
  cases[1].series.push_back({"equal", {100, 100, 100}, {0.5, 0.5, 0.5}});
  // cases[2]: no series at all.
  cases[3].series.push_back({"unusable", {nan, inf, -1, 0, 5}, {1, 1, 1, 1, -inf}});
  cases[4].series.push_back({"unusable", {nan}, {nan}});
  cases[4].series.push_back({"fine", {1, 10}, {1, 0.1}});
  cases[4].reference_slope = -0.5;  // series[0] has no point to anchor it
  for (LogLogPlot& p : cases) {
    p.title = "edge";
    if (!p.reference_slope) p.reference_slope = -0.5;
    const std::string svg = render_loglog_svg(p);
    EXPECT_TRUE(well_formed_svg(svg)) << svg;
    EXPECT_FALSE(has_non_finite(svg)) << svg;
    EXPECT_NE(svg.find(">edge<"), std::string::npos);
    EXPECT_GE(decade_labels(svg).size(), 4u) << svg;  // at least two decades per axis
  }
}

TEST(Plot, EqualValuesGetADecadeOfRange) {
  LogLogPlot p;
  p.series.push_back({"equal", {100, 100}, {0.5, 0.5}});
  const std::multiset<int> labels = decade_labels(render_loglog_svg(p));
  // x sits on 10^2 and is centred between the decades either side; y = 0.5 lies in 10^-1..10^0.
  EXPECT_EQ(labels, (std::multiset<int>{-1, 0, 1, 2, 3}));
}

TEST(Plot, ExtremeSlopeIsNotDrawn) {
  LogLogPlot p;
  p.series.push_back({"s", {1, 1e10}, {1, 1e-5}});
  p.reference_slope = -1e6;  // would need 10^-10000000: no double is that small
  const std::string svg = render_loglog_svg(p);
  EXPECT_FALSE(has_non_finite(svg));
  EXPECT_EQ(svg.find("reference"), std::string::npos);
  const std::multiset<int> labels = decade_labels(svg);
  EXPECT_EQ(*labels.begin(), -5);
  EXPECT_EQ(*labels.rbegin(), 10);
}

}  // namespace
}  // namespace strata
