// MilliSign Fig. 5b (CR RCS against edge length) and Fig. 5d (s1 trade-off: theta_max against
// phi_width) from the tradeoff.json that `tagforge design` writes (design::tradeoffJson).
#include <cmath>

#include "core/error.h"
#include "design/design.h"
#include "report/sections.h"
#include "report/svg_plot.h"

namespace tagforge::report {

namespace {
double num(const Json& j, const char* key, const std::string& file, const std::string& ptr) {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_number())
    throw InputError(file, ptr + "/" + key, "expected a number");
  return j.at(key).get<double>();
}
const Json& arr(const Json& j, const char* key, const std::string& file, const std::string& ptr) {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_array()) throw InputError(file, ptr + "/" + key, "expected an array");
  return j.at(key);
}
}  // namespace

Section tradeoffSection(const Json& t, const std::string& source) {
  Section s{"tradeoff", "Design trade-offs (CR size and side ratio)", {}};
  const design::DesignOptions defaults;
  const std::string sbr = "SBR with tagforge design's settings (" + fmtNum(defaults.sbr.rays_per_lambda, 4) +
                          " rays per wavelength, up to " + std::to_string(defaults.sbr.max_bounces) + " bounces)";
  if (t.contains("cr_size")) {
    const Json& c = t.at("cr_size");
    const double f = num(c, "freq_hz", source, "/cr_size"), lambda = num(c, "lambda_m", source, "/cr_size");
    std::vector<double> x, ys, yc;
    const Json& curve = arr(c, "curve", source, "/cr_size");
    for (size_t i = 0; i < curve.size(); ++i) {
      const std::string ptr = "/cr_size/curve/" + std::to_string(i);
      x.push_back(num(curve[i], "a_over_lambda", source, ptr));
      ys.push_back(num(curve[i], "rcs_sbr_dbsm", source, ptr));
      yc.push_back(num(curve[i], "rcs_closed_form_dbsm", source, ptr));
    }
    Plot p("edge length a / lambda (-)", "RCS (dBsm)");
    p.title("Trihedral RCS against edge length (MilliSign Fig. 5b)");
    p.line(x, ys, "SBR", {0, false, 2});
    p.scatter(x, ys, "", {0, MarkerShape::Circle, 2.5, true});
    p.line(x, yc, "4 pi a^4 / (3 lambda^2)", {1, true, 1.6});
    p.vline(defaults.cr_size.min_edge_lambdas, "a = " + fmtNum(defaults.cr_size.min_edge_lambdas, 3) + " lambda", {2, true, 1.2});
    s.add(Figure{p.svg(), "Peak RCS of one triangular trihedral (a1 = a2 = a3 = a) against a / lambda at " + fmtNum(f / 1e9, 6) +
                              " GHz (lambda " + fmtMm(lambda) + "): " + sbr + " against the closed form; the design takes a >= " +
                              fmtNum(defaults.cr_size.min_edge_lambdas, 3) + " lambda, above the resonance region. From " + source + "."});
  }
  if (t.contains("side_ratio")) {
    const Json& sr = t.at("side_ratio");
    // "chosen" is the index of the chosen entry of the curve (design::SideRatioResult::chosen).
    const Json& curve = arr(sr, "curve", source, "/side_ratio");
    const double chosenIndex = num(sr, "chosen", source, "/side_ratio");
    if (!(chosenIndex >= 0 && chosenIndex < double(curve.size()) && chosenIndex == std::floor(chosenIndex)))
      throw InputError(source, "/side_ratio/chosen", "expected an index into /side_ratio/curve");
    const double chosen = num(curve[size_t(chosenIndex)], "s1", source, "/side_ratio/curve/" + fmtNum(chosenIndex));
    const Json& tg = arr(sr, "theta_grid_deg", source, "/side_ratio");
    std::vector<double> w, tmax, tmin, cw, ct;
    Plot cuts("theta (deg)", "RCS at phi = 0 (dBsm)");
    cuts.title("Theta cuts per side ratio s1");
    int shown = 0;
    for (size_t i = 0; i < curve.size(); ++i) {
      const std::string ptr = "/side_ratio/curve/" + std::to_string(i);
      const double s1 = num(curve[i], "s1", source, ptr);
      w.push_back(num(curve[i], "phi_width_deg", source, ptr));
      tmax.push_back(num(curve[i], "theta_max_deg", source, ptr));
      tmin.push_back(num(curve[i], "theta_min_deg", source, ptr));
      if (std::abs(s1 - chosen) < 1e-9) cw.push_back(w.back()), ct.push_back(tmax.back());
      // Theta cuts of every integer s1 and of the chosen one.
      const bool isChosen = std::abs(s1 - chosen) < 1e-9;
      if ((std::abs(s1 - std::round(s1)) < 1e-9 || isChosen) && curve[i].contains("theta_cut_dbsm")) {
        const Json& cut = arr(curve[i], "theta_cut_dbsm", source, ptr);
        if (cut.size() == tg.size()) {
          std::vector<double> x, y;
          for (size_t k = 0; k < cut.size(); ++k) {
            x.push_back(tg[k].get<double>());
            y.push_back(cut[k].is_number() ? cut[k].get<double>() : std::nan(""));
          }
          cuts.line(x, y, "s1 = " + fmtNum(s1, 3) + (isChosen ? " (chosen)" : ""), {-1, !isChosen, isChosen ? 2.6 : 1.4});
          ++shown;
        }
      }
    }
    Plot p("phi_width (deg)", "theta (deg)");
    p.title("Side-ratio trade-off (MilliSign Fig. 5d)");
    p.line(w, tmax, "theta_max", {0, false, 2});
    p.scatter(w, tmax, "", {0, MarkerShape::Circle, 3, true});
    p.line(w, tmin, "theta_min", {2, true, 1.4});
    p.scatter(cw, ct, "chosen s1 = " + fmtNum(chosen, 3), {1, MarkerShape::Diamond, 7, true});
    for (size_t i = 0; i < curve.size(); ++i)
      if (i % 2 == 0) p.text(w[i], tmax[i], "s1=" + fmtNum(num(curve[i], "s1", source, ""), 3));
    const std::string tilt = !curve.empty() && curve[0].contains("tilt_deg") ? fmtNum(curve[0]["tilt_deg"].get<double>(), 3) : "0";
    s.add(Figure{p.svg(), "For each side ratio s1 = a3 / a1 (mounted CR, tilt " + tilt +
                              " deg): the theta range (theta_min..theta_max, phi = 0 cut) and the phi width (cut at the peak theta) "
                              "within 5 dB of the triple-bounce maximum, " + sbr + ", 1-degree cuts. Larger s1 moves the "
                              "operating range to grazing angles at the cost of phi width. From " + source + "."});
    if (shown > 0)
      s.add(Figure{cuts.svg(), "RCS of the mounted CR against theta at phi = 0 for the integer side ratios and the chosen one, " +
                                   sbr + ". From " + source + "."});
  }
  if (s.blocks.empty()) s.add(Paragraph{source + " has neither cr_size nor side_ratio."});
  return s;
}

}  // namespace tagforge::report
