// The plot module: ticks, colour map, contours, legend rule, escaping, heat-map cells, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "report/svg_plot.h"

using namespace tagforge::report;

namespace {
size_t count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST(SvgPlot, FmtNumIsLocaleFreeAndNormalisesNegativeZero) {
  EXPECT_EQ(fmtNum(-0.0), "0");
  EXPECT_EQ(fmtNum(0.1 + 0.2), "0.3");
  EXPECT_EQ(fmtNum(12000.0), "12000");
  EXPECT_EQ(fmtNum(std::nan("")), "nan");
}

TEST(SvgPlot, EscapeXml) { EXPECT_EQ(escapeXml("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;"); }

TEST(SvgPlot, NiceTicksCoverTheRangeWithOneTwoFiveSteps) {
  const auto t = niceTicks(0, 10, 5);
  ASSERT_EQ(t.size(), 6u);
  for (size_t i = 0; i < t.size(); ++i) EXPECT_DOUBLE_EQ(t[i], 2.0 * double(i)) << "tick " << i;
  const double lo = -17.3, hi = 42.1;
  const auto u = niceTicks(lo, hi, 6);
  ASSERT_GE(u.size(), 3u);
  const double step = u[1] - u[0];
  const double mant = step / std::pow(10.0, std::floor(std::log10(step)));
  EXPECT_TRUE(std::abs(mant - 1) < 1e-9 || std::abs(mant - 2) < 1e-9 || std::abs(mant - 2.5) < 1e-9 || std::abs(mant - 5) < 1e-9)
      << "step " << step;
  for (size_t i = 0; i < u.size(); ++i) {
    EXPECT_GE(u[i], lo - 1e-9) << i;
    EXPECT_LE(u[i], hi + 1e-9) << i;
    if (i) {
      EXPECT_NEAR(u[i] - u[i - 1], step, 1e-9 * step) << i;
    }
  }
  EXPECT_LT(u.front() - lo, step);
  EXPECT_LT(hi - u.back(), step);
}

TEST(SvgPlot, ColormapEndsAndMonotoneLuminance) {
  EXPECT_EQ(colormap(0).hex(), "#440154");
  EXPECT_EQ(colormap(1).hex(), "#fde725");
  EXPECT_EQ(colormap(-3).hex(), colormap(0).hex());
  EXPECT_EQ(colormap(7).hex(), colormap(1).hex());
  double prev = -1;
  for (int i = 0; i <= 40; ++i) {
    const Rgb c = colormap(i / 40.0);
    const double y = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
    EXPECT_GE(y, prev - 0.5) << "t = " << i / 40.0;
    prev = y;
  }
}

TEST(SvgPlot, ContourOfAParaboloidIsTheCircle) {
  std::vector<double> xs, ys;
  for (int i = 0; i <= 40; ++i) xs.push_back(-2 + 0.1 * i), ys.push_back(-2 + 0.1 * i);
  std::vector<double> z;
  for (double y : ys)
    for (double x : xs) z.push_back(x * x + y * y);
  const auto segs = contourSegments(xs, ys, z, 1.0);
  ASSERT_GT(segs.size(), 40u);
  int quadrant[4] = {0, 0, 0, 0};
  for (const auto& s : segs) {
    // Linear interpolation of r^2 along a 0.1 cell edge: the radius is within 0.01 of 1.
    EXPECT_NEAR(std::hypot(s.x0, s.y0), 1.0, 0.01) << s.x0 << ", " << s.y0;
    EXPECT_NEAR(std::hypot(s.x1, s.y1), 1.0, 0.01) << s.x1 << ", " << s.y1;
    quadrant[(s.x0 >= 0 ? 0 : 1) + (s.y0 >= 0 ? 0 : 2)]++;
  }
  for (int q = 0; q < 4; ++q) EXPECT_GT(quadrant[q], 5) << "quadrant " << q;
  EXPECT_TRUE(contourSegments(xs, ys, z, 100.0).empty());
  // A NaN corner removes the four cells around it, nothing else.
  z[20 * 41 + 30] = std::nan("");  // (x, y) = (1, 0): on the circle
  const auto holed = contourSegments(xs, ys, z, 1.0);
  EXPECT_LT(holed.size(), segs.size());
  EXPECT_GE(holed.size() + 4, segs.size());
}

TEST(SvgPlot, LegendOnlyWithTwoOrMoreNamedSeries) {
  Plot one("x (m)", "y (m)");
  one.line({0, 1, 2}, {0, 1, 4}, "only");
  one.scatter({0, 1}, {1, 2}, "");
  EXPECT_EQ(one.legendEntries(), 1);
  EXPECT_EQ(one.svg().find("class=\"legend\""), std::string::npos);
  Plot two("x (m)", "y (m)");
  two.line({0, 1, 2}, {0, 1, 4}, "first");
  two.line({0, 1, 2}, {1, 2, 3}, "second");
  const std::string s = two.svg();
  EXPECT_NE(s.find("class=\"legend\""), std::string::npos);
  EXPECT_NE(s.find(">first<"), std::string::npos);
  EXPECT_NE(s.find(">second<"), std::string::npos);
}

TEST(SvgPlot, AxisLabelsAndTitleAreEscaped) {
  Plot p("range <R> (m)", "P & Q (dBm)");
  p.title("a \"b\"").line({0, 1}, {0, 1}, "");
  const std::string s = p.svg();
  EXPECT_NE(s.find("range &lt;R&gt; (m)"), std::string::npos);
  EXPECT_NE(s.find("P &amp; Q (dBm)"), std::string::npos);
  EXPECT_NE(s.find("a &quot;b&quot;"), std::string::npos);
  EXPECT_EQ(s.find("<R>"), std::string::npos);
  EXPECT_EQ(count(s, "<svg"), 2u);  // the figure and its clipping plot area
  EXPECT_EQ(count(s, "<svg"), count(s, "</svg>"));
}

TEST(SvgPlot, NonFiniteValuesBreakTheLineAndNeverReachTheSvg) {
  Plot p("x (-)", "y (-)");
  p.line({0, 1, 2, 3, 4}, {0, 1, std::nan(""), 3, 4}, "");
  const std::string s = p.svg();
  EXPECT_EQ(s.find("nan"), std::string::npos);
  EXPECT_EQ(s.find("inf"), std::string::npos);
  // Two sub-paths: M..L and M..L.
  const size_t d = s.find(" d=\"M");
  ASSERT_NE(d, std::string::npos);
  const std::string path = s.substr(d, s.find('"', d + 4) - d);
  EXPECT_EQ(count(path, "M"), 2u) << path;
}

TEST(SvgPlot, HeatMapMergesEqualColourRunsAndDrawsOneColourBar) {
  auto rects = [](const std::vector<double>& z) {
    Plot p("theta (deg)", "phi (deg)");
    std::vector<double> xs, ys;
    for (int i = 0; i < 10; ++i) xs.push_back(i);
    for (int j = 0; j < 5; ++j) ys.push_back(j);
    p.heatMap({xs, ys, z, "RCS (dBsm)", 0.0, 10.0});
    EXPECT_TRUE(p.hasHeatMap());
    const std::string s = p.svg();
    EXPECT_NE(s.find(">RCS (dBsm)<"), std::string::npos);
    return count(s, "<rect");
  };
  std::vector<double> uniform(50, 5.0), ramp;
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 10; ++i) ramp.push_back(i);
  // The ramp has 10 distinct colours per row, the uniform map one: 5 x 9 more rectangles.
  EXPECT_EQ(rects(ramp) - rects(uniform), 45u);
  Plot p("x", "y");
  p.heatMap({{0, 1}, {0, 1}, {0, 1, 2, 3}, "z", 0, 0});
  EXPECT_THROW(p.heatMap({{0, 1}, {0, 1}, {0, 1, 2, 3}, "z", 0, 0}), tagforge::InternalError);
}

TEST(SvgPlot, SameInputSameBytes) {
  auto make = [] {
    Plot p("theta (deg)", "RCS (dBsm)");
    p.line({30, 40, 50}, {-10.123456789, -3.3, -7}, "VV").line({30, 40, 50}, {-11, -4, -8}, "HH", {-1, true, 1.5});
    p.dimension(30, -10, 50, -10, "20 deg").vline(45, "peak").text(40, -3.3, "max");
    return p.svg();
  };
  EXPECT_EQ(make(), make());
}

TEST(SvgPlot, WriterRejectsUnclosedElements) {
  SvgWriter w;
  w.open("g", {});
  EXPECT_THROW(w.str(), tagforge::InternalError);
  w.close();
  EXPECT_EQ(w.str(), "<g></g>\n");
}
