#include "cli/json_out.h"

#include <cstdio>
#include <iostream>
#include <sstream>

#include "geometry/vaa_tag.h"

namespace tagforge::cli {

using namespace tagforge::geometry;

namespace {
Json vec(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }
std::string mm(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", m * 1e3);
  return buf;
}
}  // namespace

Json meshSummaryJson(const Mesh& mesh, double density, const SolidReport* solid) {
  Json j;
  const auto box = mesh.bbox();
  j["triangles"] = mesh.numTriangles();
  j["area_m2"] = mesh.area();
  j["bbox_min_m"] = vec(box.min());
  j["bbox_max_m"] = vec(box.max());
  const bool closed = solid ? solid->closed : mesh.isClosed();
  j["closed"] = closed;
  if (solid) {
    j["volume_m3"] = solid->volume_m3;
    j["mass_kg"] = solid->mass_kg;
    Json mats = Json::array();
    for (const auto& m : solid->materials)
      mats.push_back({{"material", m.material}, {"density_kg_m3", m.density}, {"volume_m3", m.volume_m3},
                      {"mass_kg", m.mass_kg}});
    j["materials"] = mats;
    j["self_intersecting"] = solid->self_intersecting;
  } else if (closed) {
    const double v = std::abs(mesh.signedVolume());
    j["volume_m3"] = v;
    j["mass_kg"] = v * density;
  } else {
    j["volume_m3"] = nullptr;
    j["mass_kg"] = nullptr;
  }
  Json parts = Json::array();
  for (const auto& p : mesh.parts())
    parts.push_back({{"name", p.name}, {"triangles", p.triangles}, {"area_m2", p.area_m2}});
  j["parts"] = parts;
  return j;
}

Json specFactsJson(const Spec& spec) {
  if (const auto* p = std::get_if<CrArrayParams>(&spec.shape)) {
    const auto fp = crArrayFootprint(*p);
    const Vec3 size = fp.sizes();
    // Height of the built tag: base thickness plus the CR's highest point above the base top.
    const Mesh surface = makeCrArrayTag(*p);
    const double height = surface.bbox().max().z() + p->base_thickness;
    return {{"type", "cr_array_tag"},
            {"bits", p->bits},
            {"cr_count", crCount(*p)},
            {"d_x_m", p->d_x},
            {"n_y", p->n_y},
            {"p_y_m", p->p_y},
            {"cr_edges_m", {p->a1, p->a2, p->a3}},
            {"s1", p->a3 / p->a1},
            {"tilt_deg", radToDeg(p->tilt)},
            {"footprint_m", {size.x(), size.y()}},
            {"height_m", height}};
  }
  if (const auto* p = std::get_if<VaaTagParams>(&spec.shape)) {
    Json pairs = Json::array();
    for (const auto& pr : vaaPairTable(*p))
      pairs.push_back({{"a", {pr.i0, pr.j0}}, {"b", {pr.i1, pr.j1}}, {"line_length_m", pr.line_length},
                       {"extra_lambda_g", pr.extra_lambda_g}});
    return {{"type", "vaa_tag"}, {"elements", {p->n, p->m}}, {"frequency_hz", p->frequency},
            {"lambda_g_m", p->lambda_g}, {"pairs", pairs}};
  }
  if (const auto* p = std::get_if<VaaLinearTagParams>(&spec.shape)) {
    const VaaLinearLayout lay = vaaLinearLayout(*p);
    Json pairs = Json::array();
    for (size_t q = 0; q < lay.line_length.size(); ++q)
      pairs.push_back({{"columns", {lay.leftColumn(q), p->n - 1 - lay.leftColumn(q)}},
                       {"line_length_m", lay.line_length[q]}, {"extra_lambda_g", lay.extra_lambda_g[q]}});
    return {{"type", "vaa_linear_tag"}, {"columns", p->n}, {"patches_per_column", p->k},
            {"frequency_hz", p->frequency}, {"lambda_g_m", p->lambda_g},
            {"board_m", {lay.board_hi.x() - lay.board_lo.x(), lay.board_hi.y() - lay.board_lo.y()}}, {"pairs", pairs}};
  }
  return nullptr;
}

std::string meshSummaryText(const Json& s) {
  std::ostringstream os;
  const auto& lo = s["bbox_min_m"];
  const auto& hi = s["bbox_max_m"];
  os << "  triangles " << s["triangles"].get<size_t>() << ", area " << s["area_m2"].get<double>() << " m^2, "
     << s["parts"].size() << " parts\n";
  os << "  bbox " << mm(hi[0].get<double>() - lo[0].get<double>()) << " x "
     << mm(hi[1].get<double>() - lo[1].get<double>()) << " x " << mm(hi[2].get<double>() - lo[2].get<double>())
     << " mm (x from " << mm(lo[0].get<double>()) << " to " << mm(hi[0].get<double>()) << ")\n";
  os << "  closed " << (s["closed"].get<bool>() ? "yes" : "no");
  if (!s["volume_m3"].is_null())
    os << ", volume " << s["volume_m3"].get<double>() * 1e6 << " cm^3, mass " << s["mass_kg"].get<double>() << " kg";
  os << "\n";
  return os.str();
}

std::string specFactsText(const Json& f) {
  if (f.is_null()) return "";
  std::ostringstream os;
  if (f["type"] == "cr_array_tag") {
    const auto& fp = f["footprint_m"];
    os << "  CR-array tag: bits " << f["bits"].get<std::string>() << ", " << f["cr_count"].get<int>()
       << " corner reflectors (n_y = " << f["n_y"].get<int>() << "), s1 = " << f["s1"].get<double>() << "\n";
    os << "  footprint " << mm(fp[1].get<double>()) << " x " << mm(fp[0].get<double>()) << " x "
       << mm(f["height_m"].get<double>()) << " mm (y x x x height; MilliSign's tag: 292 x 600 x 19 mm)\n";
  } else if (f["type"] == "vaa_tag") {
    os << "  Van Atta array " << f["elements"][0].get<int>() << " x " << f["elements"][1].get<int>() << ", "
       << f["pairs"].size() << " pairs, lambda_g " << mm(f["lambda_g_m"].get<double>()) << " mm\n";
  } else if (f["type"] == "vaa_linear_tag") {
    os << "  linear Van Atta array " << f["columns"].get<int>() << " columns x " << f["patches_per_column"].get<int>()
       << " patches, " << f["pairs"].size() << " pairs, lambda_g " << mm(f["lambda_g_m"].get<double>()) << " mm\n";
  }
  return os.str();
}

void printJson(const Json& j) { std::cout << j.dump(2) << std::endl; }

}  // namespace tagforge::cli
