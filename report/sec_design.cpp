// The design summary: the parameters of design.json with their reasons and the warnings.
#include "report/sections.h"
#include "report/svg_plot.h"

namespace tagforge::report {

Section designSummarySection(const Json& d, const std::string& source) {
  Section s{"design", "Design summary", {}};
  Table t{{"parameter", "value", "reason"}, {}, {}, "The parameters tagforge design chose, with their reasons (" + source + ")."};
  auto val = [&](const char* k) -> std::string {
    if (!d.contains(k)) return "";
    const Json& v = d.at(k);
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number()) {
      const std::string key = k;
      const double x = v.get<double>();
      if (key.size() > 2 && key.substr(key.size() - 2) == "_m") return fmtMm(x);
      return fmtNum(x, 6);
    }
    if (v.is_array()) {
      std::string o;
      for (const auto& e : v) o += (o.empty() ? "" : " x ") + (e.is_number() ? fmtMm(e.get<double>()) : e.dump());
      return o;
    }
    return v.dump();
  };
  for (const char* k : {"a1_m", "a2_m", "a3_m", "s1", "tilt_deg", "d_x_m", "p_y_m", "n_y", "bits", "footprint_m", "height_m",
                        "predicted_range_m"}) {
    if (!d.contains(k)) continue;
    std::string reason;
    if (d.contains("reasons") && d["reasons"].is_object() && d["reasons"].contains(k) && d["reasons"][k].is_string())
      reason = d["reasons"][k].get<std::string>();
    std::string v = val(k);
    if (std::string(k) == "predicted_range_m" && d.at(k).is_number()) v = fmtFixed(d.at(k).get<double>(), 2) + " m";
    t.rows.push_back({k, v, reason});
  }
  s.add(t);
  if (d.contains("warnings") && d["warnings"].is_array())
    for (const auto& w : d["warnings"])
      if (w.is_string()) s.add(Paragraph{"Warning: " + w.get<std::string>()});
  return s;
}

}  // namespace tagforge::report
