#include "report/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"
#include "core/xml.h"

namespace tagforge::report {

std::string fmtNum(double v, int precision) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, v);
  std::string s = buf;
  if (s == "-0") s = "0";
  return s;
}

std::string escapeXml(const std::string& s) { return xmlEscape(s); }

namespace {
std::string attrs(const SvgWriter::Attrs& a) {
  std::string o;
  for (const auto& [k, v] : a) o += " " + k + "=\"" + escapeXml(v) + "\"";
  return o;
}
}  // namespace

void SvgWriter::open(const std::string& tag, const Attrs& a) {
  out_ += "<" + tag + attrs(a) + ">";
  stack_.push_back(tag);
}
void SvgWriter::close() {
  TF_CHECK(!stack_.empty());
  out_ += "</" + stack_.back() + ">\n";
  stack_.pop_back();
}
void SvgWriter::element(const std::string& tag, const Attrs& a) { out_ += "<" + tag + attrs(a) + "/>\n"; }
void SvgWriter::textElement(const std::string& tag, const Attrs& a, const std::string& text) {
  out_ += "<" + tag + attrs(a) + ">" + escapeXml(text) + "</" + tag + ">\n";
}
std::string SvgWriter::str() const {
  TF_CHECK(stack_.empty());
  return out_;
}

std::string Rgb::hex() const {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", std::clamp(r, 0, 255), std::clamp(g, 0, 255), std::clamp(b, 0, 255));
  return buf;
}

Rgb colormap(double t) {
  // Viridis at 9 evenly spaced points.
  static const int k[9][3] = {{68, 1, 84},   {71, 44, 122},  {59, 81, 139},  {44, 113, 142}, {33, 144, 141},
                              {39, 173, 129}, {92, 200, 99}, {170, 220, 50}, {253, 231, 37}};
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0, 1.0) * 8.0;
  const int i = std::min(7, static_cast<int>(std::floor(t)));
  const double f = t - i;
  auto mix = [&](int c) { return static_cast<int>(std::lround(k[i][c] + f * (k[i + 1][c] - k[i][c]))); };
  return {mix(0), mix(1), mix(2)};
}

Rgb paletteColour(int i) {
  static const Rgb p[] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44}, {255, 127, 14},
                          {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {23, 190, 207}};
  constexpr int n = sizeof p / sizeof p[0];
  return p[((i % n) + n) % n];
}

std::vector<double> niceTicks(double lo, double hi, int target) {
  std::vector<double> t;
  if (!(std::isfinite(lo) && std::isfinite(hi)) || hi <= lo) {
    if (std::isfinite(lo)) t.push_back(lo);
    return t;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  const double first = std::ceil(lo / step - 1e-9);
  for (double k = first;; k += 1) {
    double v = k * step;
    if (v > hi + 1e-9 * step) break;
    if (std::abs(v) < 1e-12 * step) v = 0;
    t.push_back(v);
  }
  return t;
}

std::vector<Segment> contourSegments(const std::vector<double>& xs, const std::vector<double>& ys,
                                     const std::vector<double>& z, double level) {
  const size_t nx = xs.size(), ny = ys.size();
  TF_CHECK_EQ(z.size(), nx * ny);
  std::vector<Segment> out;
  if (nx < 2 || ny < 2) return out;
  for (size_t j = 0; j + 1 < ny; ++j) {
    for (size_t i = 0; i + 1 < nx; ++i) {
      // Corners counter-clockwise: (i,j), (i+1,j), (i+1,j+1), (i,j+1).
      const double cx[4] = {xs[i], xs[i + 1], xs[i + 1], xs[i]};
      const double cy[4] = {ys[j], ys[j], ys[j + 1], ys[j + 1]};
      const double cz[4] = {z[j * nx + i], z[j * nx + i + 1], z[(j + 1) * nx + i + 1], z[(j + 1) * nx + i]};
      bool bad = false;
      for (double v : cz) bad = bad || !std::isfinite(v);
      if (bad) continue;
      // Crossing points on the four edges, in edge order.
      double px[4], py[4];
      bool hit[4];
      int n = 0;
      for (int e = 0; e < 4; ++e) {
        const int a = e, b = (e + 1) % 4;
        const bool ia = cz[a] >= level, ib = cz[b] >= level;
        hit[e] = ia != ib;
        if (hit[e]) {
          const double f = (level - cz[a]) / (cz[b] - cz[a]);
          px[e] = cx[a] + f * (cx[b] - cx[a]);
          py[e] = cy[a] + f * (cy[b] - cy[a]);
          ++n;
        }
      }
      if (n == 2) {
        int e0 = -1, e1 = -1;
        for (int e = 0; e < 4; ++e)
          if (hit[e]) (e0 < 0 ? e0 : e1) = e;
        out.push_back({px[e0], py[e0], px[e1], py[e1]});
      } else if (n == 4) {
        // Saddle: decide by the centre value which pairs of edges connect.
        const double c = 0.25 * (cz[0] + cz[1] + cz[2] + cz[3]);
        const bool c0 = cz[0] >= level, cc = c >= level;
        if (cc == c0) {
          out.push_back({px[0], py[0], px[1], py[1]});
          out.push_back({px[2], py[2], px[3], py[3]});
        } else {
          out.push_back({px[0], py[0], px[3], py[3]});
          out.push_back({px[1], py[1], px[2], py[2]});
        }
      }
    }
  }
  return out;
}

Plot::Plot(std::string xlabel, std::string ylabel, double width, double height)
    : xlabel_(std::move(xlabel)), ylabel_(std::move(ylabel)), width_(width), height_(height) {
  TF_CHECK_GT(width, 200.0);
  TF_CHECK_GT(height, 200.0);
}

Plot& Plot::xRange(double lo, double hi) {
  TF_CHECK_LT(lo, hi);
  xset_ = true, xlo_ = lo, xhi_ = hi;
  return *this;
}
Plot& Plot::yRange(double lo, double hi) {
  TF_CHECK_LT(lo, hi);
  yset_ = true, ylo_ = lo, yhi_ = hi;
  return *this;
}
Plot& Plot::equalAspect(bool on) {
  equal_ = on;
  return *this;
}
Plot& Plot::title(std::string t) {
  title_ = std::move(t);
  return *this;
}

int Plot::nextColour(int requested) { return requested >= 0 ? requested : colours_used_++; }

Plot& Plot::line(std::vector<double> xs, std::vector<double> ys, std::string name, LineStyle style) {
  TF_CHECK_EQ(xs.size(), ys.size());
  Series s{Series::Line, std::move(xs), std::move(ys), {}, std::move(name), style, {}, nextColour(style.colour)};
  series_.push_back(std::move(s));
  return *this;
}
Plot& Plot::scatter(std::vector<double> xs, std::vector<double> ys, std::string name, MarkerStyle style) {
  TF_CHECK_EQ(xs.size(), ys.size());
  Series s{Series::Scatter, std::move(xs), std::move(ys), {}, std::move(name), {}, style, nextColour(style.colour)};
  series_.push_back(std::move(s));
  return *this;
}
Plot& Plot::heatMap(HeatMap map) {
  TF_CHECK(!heat_.has_value);  // one colour bar per plot
  TF_CHECK_EQ(map.z.size(), map.xs.size() * map.ys.size());
  TF_CHECK(!map.xs.empty() && !map.ys.empty());
  if (!(map.zlo < map.zhi)) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (double v : map.z)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    if (!std::isfinite(lo)) lo = 0, hi = 1;
    if (!(lo < hi)) lo -= 0.5, hi += 0.5;
    map.zlo = lo, map.zhi = hi;
  }
  heat_.has_value = true;
  heat_.map = std::move(map);
  return *this;
}
Plot& Plot::contour(const std::vector<double>& xs, const std::vector<double>& ys, const std::vector<double>& z,
                    double level, std::string name, LineStyle style) {
  Series s{Series::Contour, {}, {}, contourSegments(xs, ys, z, level), std::move(name), style, {}, nextColour(style.colour)};
  series_.push_back(std::move(s));
  return *this;
}
Plot& Plot::polygon(std::vector<double> xs, std::vector<double> ys, std::string fill, std::string stroke) {
  TF_CHECK_EQ(xs.size(), ys.size());
  polys_.push_back({std::move(xs), std::move(ys), std::move(fill), std::move(stroke)});
  return *this;
}
Plot& Plot::dimension(double x0, double y0, double x1, double y1, std::string label, double offset_px) {
  dims_.push_back({x0, y0, x1, y1, offset_px, std::move(label)});
  return *this;
}
Plot& Plot::vline(double x, std::string name, LineStyle style) {
  Series s{Series::VLine, {x}, {}, {}, std::move(name), style, {}, nextColour(style.colour)};
  series_.push_back(std::move(s));
  return *this;
}
Plot& Plot::hline(double y, std::string name, LineStyle style) {
  Series s{Series::HLine, {}, {y}, {}, std::move(name), style, {}, nextColour(style.colour)};
  series_.push_back(std::move(s));
  return *this;
}
Plot& Plot::text(double x, double y, std::string t) {
  labels_.push_back({x, y, std::move(t)});
  return *this;
}

int Plot::legendEntries() const {
  int n = 0;
  for (const auto& s : series_) n += s.name.empty() ? 0 : 1;
  return n;
}

void Plot::dataBounds(double* xlo, double* xhi, double* ylo, double* yhi) const {
  const double inf = std::numeric_limits<double>::infinity();
  double a = inf, b = -inf, c = inf, d = -inf;
  auto addx = [&](double v) {
    if (std::isfinite(v)) a = std::min(a, v), b = std::max(b, v);
  };
  auto addy = [&](double v) {
    if (std::isfinite(v)) c = std::min(c, v), d = std::max(d, v);
  };
  for (const auto& s : series_) {
    for (double v : s.xs) addx(v);
    for (double v : s.ys) addy(v);
    for (const auto& g : s.segs) addx(g.x0), addx(g.x1), addy(g.y0), addy(g.y1);
  }
  for (const auto& p : polys_) {
    for (double v : p.xs) addx(v);
    for (double v : p.ys) addy(v);
  }
  for (const auto& m : dims_) addx(m.x0), addx(m.x1), addy(m.y0), addy(m.y1);
  if (heat_.has_value) {
    const auto& h = heat_.map;
    auto edges = [](const std::vector<double>& v, double* lo, double* hi) {
      const double w0 = v.size() > 1 ? v[1] - v[0] : 1.0, w1 = v.size() > 1 ? v.back() - v[v.size() - 2] : 1.0;
      *lo = v.front() - 0.5 * w0, *hi = v.back() + 0.5 * w1;
    };
    double l, h2;
    edges(h.xs, &l, &h2);
    addx(l), addx(h2);
    edges(h.ys, &l, &h2);
    addy(l), addy(h2);
  }
  if (!std::isfinite(a)) a = 0, b = 1;
  if (!std::isfinite(c)) c = 0, d = 1;
  if (!(a < b)) a -= 0.5, b += 0.5;
  if (!(c < d)) c -= std::max(0.5, std::abs(c) * 0.1), d += std::max(0.5, std::abs(d) * 0.1);
  *xlo = a, *xhi = b, *ylo = c, *yhi = d;
}

namespace {

constexpr int kColourBands = 64;  // heat-map cells and the colour bar use the same discrete colours

// Cell edges of a cell-centre axis.
std::vector<double> cellEdges(const std::vector<double>& v) {
  std::vector<double> e(v.size() + 1);
  if (v.size() == 1) {
    e[0] = v[0] - 0.5, e[1] = v[0] + 0.5;
    return e;
  }
  for (size_t i = 1; i < v.size(); ++i) e[i] = 0.5 * (v[i - 1] + v[i]);
  e[0] = v[0] - (e[1] - v[0]);
  e.back() = v.back() + (v.back() - e[v.size() - 1]);
  return e;
}

void drawMarker(SvgWriter& w, double x, double y, const MarkerStyle& m, const std::string& colour) {
  const std::string fill = m.filled ? colour : "none";
  const double s = m.size;
  switch (m.shape) {
    case MarkerShape::Circle:
      w.element("circle", {{"cx", fmtNum(x)}, {"cy", fmtNum(y)}, {"r", fmtNum(s)}, {"fill", fill}, {"stroke", colour}});
      break;
    case MarkerShape::Square:
      w.element("rect", {{"x", fmtNum(x - s)}, {"y", fmtNum(y - s)}, {"width", fmtNum(2 * s)}, {"height", fmtNum(2 * s)},
                         {"fill", fill}, {"stroke", colour}});
      break;
    case MarkerShape::Cross:
      w.element("path", {{"d", "M" + fmtNum(x - s) + " " + fmtNum(y - s) + "L" + fmtNum(x + s) + " " + fmtNum(y + s) + "M" +
                                    fmtNum(x - s) + " " + fmtNum(y + s) + "L" + fmtNum(x + s) + " " + fmtNum(y - s)},
                         {"stroke", colour}, {"stroke-width", "2"}, {"fill", "none"}});
      break;
    case MarkerShape::Triangle:
      w.element("polygon", {{"points", fmtNum(x) + "," + fmtNum(y - s * 1.2) + " " + fmtNum(x - s) + "," + fmtNum(y + s * 0.8) +
                                           " " + fmtNum(x + s) + "," + fmtNum(y + s * 0.8)},
                            {"fill", fill}, {"stroke", colour}});
      break;
    case MarkerShape::Diamond:
      w.element("polygon", {{"points", fmtNum(x) + "," + fmtNum(y - s * 1.3) + " " + fmtNum(x + s) + "," + fmtNum(y) + " " +
                                           fmtNum(x) + "," + fmtNum(y + s * 1.3) + " " + fmtNum(x - s) + "," + fmtNum(y)},
                            {"fill", fill}, {"stroke", colour}});
      break;
  }
}

SvgWriter::Attrs lineAttrs(const LineStyle& st, const std::string& colour) {
  SvgWriter::Attrs a = {{"stroke", colour}, {"stroke-width", fmtNum(st.width)}, {"fill", "none"}};
  if (st.dashed) a.push_back({"stroke-dasharray", "6 4"});
  return a;
}

}  // namespace

std::string Plot::svg() const {
  double xlo = xlo_, xhi = xhi_, ylo = ylo_, yhi = yhi_;
  {
    double a, b, c, d;
    dataBounds(&a, &b, &c, &d);
    if (!xset_) {
      const double pad = heat_.has_value || !polys_.empty() ? 0.0 : 0.02 * (b - a);
      xlo = a - pad, xhi = b + pad;
    }
    if (!yset_) {
      const double pad = heat_.has_value || !polys_.empty() ? 0.0 : 0.06 * (d - c);
      ylo = c - pad, yhi = d + pad;
    }
  }
  const bool legend = legendEntries() >= 2;
  const double left = 74, top = title_.empty() ? 16 : 34, bottom = 50;
  // Legend column wide enough for the longest name (about 7 px per character at 12 px).
  size_t longest = 0;
  for (const auto& s : series_) longest = std::max(longest, s.name.size());
  const double legendWidth = std::clamp(40.0 + 7.0 * double(longest), 120.0, 320.0);
  const double right = 20 + (heat_.has_value ? 90 : 0) + (legend ? legendWidth : 0);
  const double pw = width_ - left - right, ph = height_ - top - bottom;
  TF_CHECK_GT(pw, 50.0);
  if (equal_) {
    // Grow the shorter range so one data unit has the same length on both axes; with room
    // for the dimension labels around the drawing.
    if (!heat_.has_value) {
      const double padx = 0.12 * (xhi - xlo), pady = 0.18 * (yhi - ylo) + 0.02 * (xhi - xlo);
      xlo -= padx, xhi += padx, ylo -= pady, yhi += pady;
    }
    const double sx = (xhi - xlo) / pw, sy = (yhi - ylo) / ph;
    if (sx > sy) {
      const double m = 0.5 * (ylo + yhi), h = 0.5 * sx * ph;
      ylo = m - h, yhi = m + h;
    } else {
      const double m = 0.5 * (xlo + xhi), h = 0.5 * sy * pw;
      xlo = m - h, xhi = m + h;
    }
  }
  auto X = [&](double x) { return left + (x - xlo) / (xhi - xlo) * pw; };
  auto Y = [&](double y) { return top + ph - (y - ylo) / (yhi - ylo) * ph; };
  auto colourOf = [](int i) { return paletteColour(i).hex(); };

  SvgWriter w;
  // Inline SVG in HTML needs no namespace attribute (and the page references nothing external).
  w.open("svg", {{"width", fmtNum(width_)},
                 {"height", fmtNum(height_)},
                 {"viewBox", "0 0 " + fmtNum(width_) + " " + fmtNum(height_)},
                 {"font-family", "sans-serif"},
                 {"font-size", "12"},
                 {"role", "img"}});
  w.element("rect", {{"x", "0"}, {"y", "0"}, {"width", fmtNum(width_)}, {"height", fmtNum(height_)}, {"fill", "#ffffff"}});
  if (!title_.empty())
    w.textElement("text", {{"x", fmtNum(left + pw / 2)}, {"y", "20"}, {"text-anchor", "middle"}, {"font-size", "14"},
                           {"font-weight", "bold"}},
                  title_);
  // Grid and ticks.
  const auto xt = niceTicks(xlo, xhi, std::max(3, static_cast<int>(pw / 80)));
  const auto yt = niceTicks(ylo, yhi, std::max(3, static_cast<int>(ph / 60)));
  w.open("g", {{"stroke", "#e0e0e0"}, {"stroke-width", "1"}});
  for (double v : xt) w.element("line", {{"x1", fmtNum(X(v))}, {"y1", fmtNum(top)}, {"x2", fmtNum(X(v))}, {"y2", fmtNum(top + ph)}});
  for (double v : yt) w.element("line", {{"x1", fmtNum(left)}, {"y1", fmtNum(Y(v))}, {"x2", fmtNum(left + pw)}, {"y2", fmtNum(Y(v))}});
  w.close();

  // The plot area clips everything drawn in data coordinates (a nested svg clips by default).
  w.open("svg", {{"x", fmtNum(left)},
                 {"y", fmtNum(top)},
                 {"width", fmtNum(pw)},
                 {"height", fmtNum(ph)},
                 {"viewBox", fmtNum(left) + " " + fmtNum(top) + " " + fmtNum(pw) + " " + fmtNum(ph)}});
  if (heat_.has_value) {
    const HeatMap& h = heat_.map;
    const auto ex = cellEdges(h.xs), ey = cellEdges(h.ys);
    const size_t nx = h.xs.size();
    // Cells take one of the colour bar's kColourBands colours; runs of equal colour along a row
    // become one rectangle (large smooth images stay small).
    auto band = [&](double v) {
      if (!std::isfinite(v)) return -1;
      return std::clamp(static_cast<int>(std::floor((v - h.zlo) / (h.zhi - h.zlo) * kColourBands)), 0, kColourBands - 1);
    };
    w.open("g", {{"shape-rendering", "crispEdges"}});
    for (size_t j = 0; j < h.ys.size(); ++j)
      for (size_t i = 0; i < nx;) {
        const int b = band(h.z[j * nx + i]);
        size_t k = i + 1;
        while (k < nx && band(h.z[j * nx + k]) == b) ++k;
        const std::string fill = b >= 0 ? colormap((b + 0.5) / kColourBands).hex() : "#bdbdbd";
        const double x0 = X(ex[i]), x1 = X(ex[k]), y0 = Y(ey[j + 1]), y1 = Y(ey[j]);
        w.element("rect", {{"x", fmtNum(std::min(x0, x1), 5)},
                           {"y", fmtNum(std::min(y0, y1), 5)},
                           {"width", fmtNum(std::abs(x1 - x0) + 0.5, 4)},
                           {"height", fmtNum(std::abs(y1 - y0) + 0.5, 4)},
                           {"fill", fill}});
        i = k;
      }
    w.close();
  }
  for (const auto& p : polys_) {
    std::string pts;
    for (size_t i = 0; i < p.xs.size(); ++i) {
      if (i) pts += ' ';
      pts += fmtNum(X(p.xs[i]));
      pts += ',';
      pts += fmtNum(Y(p.ys[i]));
    }
    w.element("polygon", {{"points", pts}, {"fill", p.fill}, {"stroke", p.stroke}, {"stroke-width", "0.6"},
                          {"stroke-linejoin", "round"}});
  }
  for (const auto& s : series_) {
    const std::string col = colourOf(s.colour);
    switch (s.kind) {
      case Series::Line: {
        // Break the polyline at non-finite values.
        std::string d;
        bool pen = false;
        for (size_t i = 0; i < s.xs.size(); ++i) {
          if (!std::isfinite(s.xs[i]) || !std::isfinite(s.ys[i])) {
            pen = false;
            continue;
          }
          d += (pen ? "L" : "M") + fmtNum(X(s.xs[i])) + " " + fmtNum(Y(s.ys[i]));
          pen = true;
        }
        if (!d.empty()) {
          auto a = lineAttrs(s.line, col);
          a.insert(a.begin(), {"d", d});
          a.push_back({"stroke-linejoin", "round"});
          w.element("path", a);
        }
        break;
      }
      case Series::Scatter:
        for (size_t i = 0; i < s.xs.size(); ++i)
          if (std::isfinite(s.xs[i]) && std::isfinite(s.ys[i])) drawMarker(w, X(s.xs[i]), Y(s.ys[i]), s.marker, col);
        break;
      case Series::Contour: {
        std::string d;
        for (const auto& g : s.segs)
          d += "M" + fmtNum(X(g.x0)) + " " + fmtNum(Y(g.y0)) + "L" + fmtNum(X(g.x1)) + " " + fmtNum(Y(g.y1));
        if (!d.empty()) {
          auto a = lineAttrs(s.line, col);
          a.insert(a.begin(), {"d", d});
          a.push_back({"stroke-linecap", "round"});
          w.element("path", a);
        }
        break;
      }
      case Series::VLine: {
        auto a = lineAttrs(s.line, col);
        a.insert(a.begin(), {{"x1", fmtNum(X(s.xs[0]))}, {"y1", fmtNum(top)}, {"x2", fmtNum(X(s.xs[0]))}, {"y2", fmtNum(top + ph)}});
        w.element("line", a);
        break;
      }
      case Series::HLine: {
        auto a = lineAttrs(s.line, col);
        a.insert(a.begin(), {{"x1", fmtNum(left)}, {"y1", fmtNum(Y(s.ys[0]))}, {"x2", fmtNum(left + pw)}, {"y2", fmtNum(Y(s.ys[0]))}});
        w.element("line", a);
        break;
      }
    }
  }
  for (const auto& m : dims_) {
    const double ax = X(m.x0), ay = Y(m.y0), bx = X(m.x1), by = Y(m.y1);
    const double len = std::hypot(bx - ax, by - ay);
    if (len < 1e-9) continue;
    const double ux = (bx - ax) / len, uy = (by - ay) / len, nx = -uy * m.offset, ny = ux * m.offset;
    const double pax = ax + nx, pay = ay + ny, pbx = bx + nx, pby = by + ny;
    w.open("g", {{"stroke", "#333333"}, {"stroke-width", "1"}, {"fill", "#333333"}});
    w.element("line", {{"x1", fmtNum(ax)}, {"y1", fmtNum(ay)}, {"x2", fmtNum(pax + 0.3 * nx)}, {"y2", fmtNum(pay + 0.3 * ny)},
                       {"stroke-dasharray", "2 2"}});
    w.element("line", {{"x1", fmtNum(bx)}, {"y1", fmtNum(by)}, {"x2", fmtNum(pbx + 0.3 * nx)}, {"y2", fmtNum(pby + 0.3 * ny)},
                       {"stroke-dasharray", "2 2"}});
    w.element("line", {{"x1", fmtNum(pax)}, {"y1", fmtNum(pay)}, {"x2", fmtNum(pbx)}, {"y2", fmtNum(pby)}});
    auto arrow = [&](double tx, double ty, double dx, double dy) {
      const double s = 7, h = 3;
      w.element("polygon", {{"points", fmtNum(tx) + "," + fmtNum(ty) + " " + fmtNum(tx - dx * s - dy * h) + "," +
                                           fmtNum(ty - dy * s + dx * h) + " " + fmtNum(tx - dx * s + dy * h) + "," +
                                           fmtNum(ty - dy * s - dx * h)},
                            {"stroke", "none"}});
    };
    arrow(pax, pay, -ux, -uy);
    arrow(pbx, pby, ux, uy);
    w.close();
    const double on = m.offset >= 0 ? 1.0 : -1.0;
    const double lx = 0.5 * (pax + pbx) - uy * 10 * on, ly = 0.5 * (pay + pby) + ux * 10 * on + 4;
    SvgWriter::Attrs ta = {{"x", fmtNum(lx)}, {"y", fmtNum(ly)}, {"text-anchor", "middle"}, {"fill", "#111111"}};
    if (std::abs(uy) > 0.9) ta.push_back({"transform", "rotate(-90 " + fmtNum(lx) + " " + fmtNum(ly) + ")"});
    w.textElement("text", ta, m.label);
  }
  for (const auto& l : labels_)
    w.textElement("text", {{"x", fmtNum(X(l.x) + 4)}, {"y", fmtNum(Y(l.y) - 4)}, {"fill", "#111111"}, {"font-size", "11"}}, l.text);
  w.close();  // plot area

  // Frame, tick labels, axis labels.
  w.element("rect", {{"x", fmtNum(left)}, {"y", fmtNum(top)}, {"width", fmtNum(pw)}, {"height", fmtNum(ph)}, {"fill", "none"},
                     {"stroke", "#444444"}});
  for (double v : xt)
    w.textElement("text", {{"x", fmtNum(X(v))}, {"y", fmtNum(top + ph + 16)}, {"text-anchor", "middle"}}, fmtNum(v, 5));
  for (double v : yt)
    w.textElement("text", {{"x", fmtNum(left - 6)}, {"y", fmtNum(Y(v) + 4)}, {"text-anchor", "end"}}, fmtNum(v, 5));
  w.textElement("text", {{"x", fmtNum(left + pw / 2)}, {"y", fmtNum(height_ - 10)}, {"text-anchor", "middle"}, {"font-size", "13"}},
                xlabel_);
  const double ylx = 16, yly = top + ph / 2;
  w.textElement("text", {{"x", fmtNum(ylx)}, {"y", fmtNum(yly)}, {"text-anchor", "middle"}, {"font-size", "13"},
                         {"transform", "rotate(-90 " + fmtNum(ylx) + " " + fmtNum(yly) + ")"}},
                ylabel_);

  double rx = left + pw + 18;
  if (heat_.has_value) {
    // Colour bar: kColourBands bands from zlo (bottom) to zhi (top), ticks on its right.
    const HeatMap& h = heat_.map;
    const double bw = 16, n = kColourBands;
    w.open("g", {{"shape-rendering", "crispEdges"}});
    for (int k = 0; k < kColourBands; ++k) {
      const double y0 = top + ph - (k + 1) * ph / n;
      w.element("rect", {{"x", fmtNum(rx)}, {"y", fmtNum(y0)}, {"width", fmtNum(bw)}, {"height", fmtNum(ph / n + 0.5)},
                         {"fill", colormap((k + 0.5) / n).hex()}});
    }
    w.close();
    w.element("rect", {{"x", fmtNum(rx)}, {"y", fmtNum(top)}, {"width", fmtNum(bw)}, {"height", fmtNum(ph)}, {"fill", "none"},
                       {"stroke", "#444444"}});
    for (double v : niceTicks(h.zlo, h.zhi, 6)) {
      const double y = top + ph - (v - h.zlo) / (h.zhi - h.zlo) * ph;
      w.element("line", {{"x1", fmtNum(rx + bw)}, {"y1", fmtNum(y)}, {"x2", fmtNum(rx + bw + 4)}, {"y2", fmtNum(y)}, {"stroke", "#444444"}});
      w.textElement("text", {{"x", fmtNum(rx + bw + 6)}, {"y", fmtNum(y + 4)}}, fmtNum(v, 4));
    }
    const double cx = rx + bw + 62, cy = top + ph / 2;
    w.textElement("text", {{"x", fmtNum(cx)}, {"y", fmtNum(cy)}, {"text-anchor", "middle"},
                           {"transform", "rotate(-90 " + fmtNum(cx) + " " + fmtNum(cy) + ")"}},
                  h.zlabel);
    rx += 90;
  }
  if (legend) {
    double y = top + 8;
    w.open("g", {{"class", "legend"}});
    for (const auto& s : series_) {
      if (s.name.empty()) continue;
      const std::string col = colourOf(s.colour);
      if (s.kind == Series::Scatter) {
        drawMarker(w, rx + 12, y, s.marker, col);
      } else {
        auto a = lineAttrs(s.line, col);
        a.insert(a.begin(), {{"x1", fmtNum(rx)}, {"y1", fmtNum(y)}, {"x2", fmtNum(rx + 24)}, {"y2", fmtNum(y)}});
        w.element("line", a);
      }
      w.textElement("text", {{"x", fmtNum(rx + 30)}, {"y", fmtNum(y + 4)}}, s.name);
      y += 18;
    }
    w.close();
  }
  w.close();
  return w.str();
}

}  // namespace tagforge::report
