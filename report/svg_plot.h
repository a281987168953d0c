#pragma once
// The one plot module of the report: every figure of every section is a Plot rendered to inline
// SVG (no scripts, no fonts beyond the generic families, no external references).
//
// A Plot has two linear axes (label with unit, range from the data unless set), and layers drawn
// in the order added: heat maps (with one colour bar), contours (marching squares at one level),
// lines, scatter markers, polygons (mesh views), dimension arrows, reference lines and text.
// The legend lists the named series and appears only when there are at least two of them.
//
// | parameter      | unit | default | valid range                                     |
// |----------------|------|---------|-------------------------------------------------|
// | width, height  | px   | 860x400 | > 200 each (the plot area is what the margins leave) |
// | equal_aspect   | -    | false   | true: one data unit is as long on x as on y (drawings) |
// | heat map zlo/zhi | z unit | data min/max | zlo < zhi; 64 discrete colours (NaN cells grey) |
//
// Numbers in the SVG are printed with fmtNum (%.6g, "C" locale), so the same plot gives the
// same bytes.
#include <string>
#include <utility>
#include <vector>

namespace tagforge::report {

// "%.*g" with "-0" printed as "0"; NaN as "nan".
std::string fmtNum(double v, int precision = 6);
// Escapes & < > " ' for XML/HTML text and attribute values.
std::string escapeXml(const std::string& s);

// A tiny XML element writer: every SVG element of a plot goes through it, so attribute values
// are always escaped and elements always closed.
class SvgWriter {
 public:
  using Attrs = std::vector<std::pair<std::string, std::string>>;
  void open(const std::string& tag, const Attrs& attrs);
  void close();
  void element(const std::string& tag, const Attrs& attrs);            // self-closing
  void textElement(const std::string& tag, const Attrs& attrs, const std::string& text);
  std::string str() const;  // throws if an element is still open
 private:
  std::string out_;
  std::vector<std::string> stack_;
};

struct Rgb {
  int r = 0, g = 0, b = 0;
  std::string hex() const;
};
// Perceptually ordered colour map (viridis control points, linear in between), t in [0, 1]
// (clamped).
Rgb colormap(double t);
// The i-th colour of the series palette (cycles).
Rgb paletteColour(int i);

// "Nice" tick values (1, 2, 5 x 10^k steps) covering [lo, hi], about `target` of them.
std::vector<double> niceTicks(double lo, double hi, int target = 6);

// Contour segments of z (ny rows x nx columns, row-major, z[j * nx + i] at (xs[i], ys[j])) at
// `level`, by marching squares with linear interpolation along the cell edges. Each segment is
// {x0, y0, x1, y1}. Cells with a NaN corner are skipped.
struct Segment {
  double x0, y0, x1, y1;
};
std::vector<Segment> contourSegments(const std::vector<double>& xs, const std::vector<double>& ys,
                                     const std::vector<double>& z, double level);

struct LineStyle {
  int colour = -1;        // palette index, -1: next series colour
  bool dashed = false;
  double width = 1.8;     // px
};
enum class MarkerShape { Circle, Cross, Square, Triangle, Diamond };
struct MarkerStyle {
  int colour = -1;
  MarkerShape shape = MarkerShape::Circle;
  double size = 4.0;      // px (radius / half-width)
  bool filled = true;
};

struct HeatMap {
  std::vector<double> xs, ys;  // cell centres, increasing
  std::vector<double> z;       // ny x nx, row-major (z[j * nx + i])
  std::string zlabel;          // colour bar label with unit, e.g. "RCS (dBsm)"
  double zlo = 0, zhi = 0;     // colour range; zlo == zhi: the data's finite min/max
};

class Plot {
 public:
  Plot(std::string xlabel, std::string ylabel, double width = 860, double height = 400);

  Plot& xRange(double lo, double hi);
  Plot& yRange(double lo, double hi);
  Plot& equalAspect(bool on = true);
  Plot& title(std::string t);

  Plot& line(std::vector<double> xs, std::vector<double> ys, std::string name, LineStyle style = {});
  Plot& scatter(std::vector<double> xs, std::vector<double> ys, std::string name, MarkerStyle style = {});
  Plot& heatMap(HeatMap map);
  Plot& contour(const std::vector<double>& xs, const std::vector<double>& ys, const std::vector<double>& z,
                double level, std::string name, LineStyle style = {});
  // A filled polygon in data coordinates (mesh views); fill and stroke as CSS colours.
  Plot& polygon(std::vector<double> xs, std::vector<double> ys, std::string fill, std::string stroke);
  // A dimension: arrows between two data points, offset perpendicular by offset_px, with a label.
  Plot& dimension(double x0, double y0, double x1, double y1, std::string label, double offset_px = 14);
  Plot& vline(double x, std::string name, LineStyle style = {});
  Plot& hline(double y, std::string name, LineStyle style = {});
  Plot& text(double x, double y, std::string text);

  // Number of series that appear in the legend (named lines, scatters, contours, reference lines).
  int legendEntries() const;
  bool hasHeatMap() const { return heat_.has_value; }
  std::string svg() const;

 private:
  struct Series {
    enum Kind { Line, Scatter, Contour, VLine, HLine } kind;
    std::vector<double> xs, ys;
    std::vector<Segment> segs;
    std::string name;
    LineStyle line;
    MarkerStyle marker;
    int colour = 0;
  };
  struct Poly {
    std::vector<double> xs, ys;
    std::string fill, stroke;
  };
  struct Dim {
    double x0, y0, x1, y1, offset;
    std::string label;
  };
  struct Label {
    double x, y;
    std::string text;
  };
  struct Heat {
    bool has_value = false;
    HeatMap map;
  };
  int nextColour(int requested);
  void dataBounds(double* xlo, double* xhi, double* ylo, double* yhi) const;

  std::string xlabel_, ylabel_, title_;
  double width_, height_;
  bool xset_ = false, yset_ = false, equal_ = false;
  double xlo_ = 0, xhi_ = 1, ylo_ = 0, yhi_ = 1;
  std::vector<Series> series_;
  std::vector<Poly> polys_;
  std::vector<Dim> dims_;
  std::vector<Label> labels_;
  Heat heat_;
  int colours_used_ = 0;
};

}  // namespace tagforge::report
