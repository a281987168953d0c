// writeDesignFolder: see design/output.h.
#include "design/output.h"

#include <cstdio>
#include <filesystem>
#include <variant>

#include "core/atomic_file.h"
#include "core/sha256.h"
#include "em/sbr.h"
#include "em/sweep.h"
#include "geometry/fab_layout.h"
#include "geometry/mesh_io.h"
#include "geometry/solid.h"
#include "geometry/spec.h"
#include "tagforge/version.h"

namespace tagforge::design {

void writeDesignFolder(const Design& d, const std::string& outdir) {
  namespace fs = std::filesystem;
  const Requirements& req = d.requirements;
  const std::string reqFile = req.file;
  const std::string reqSha = !reqFile.empty() && fs::is_regular_file(reqFile) ? sha256FileHex(reqFile) : "";
  const Json dj = designJson(d);
  const Json spec = designSpecJson(d);
  // The tag as built from its own spec: exactly what a user gets from `tagforge mesh tag.json`.
  const geometry::Spec tagSpec = geometry::parseSpec(spec, (fs::path(outdir) / "tag.json").string());
  const geometry::Mesh surface = geometry::buildSurface(tagSpec);
  const geometry::Solid solid = geometry::unionPieces(geometry::buildPieces(tagSpec));

  // RCS of the whole tag over the required region (the map the design's numbers refer to).
  em::SbrSolver sbr(surface, em::SbrOptions{10.0, 10, 0});
  em::SweepSpec sw;
  sw.freqs_hz = {req.radar.center_freq_hz};
  const double step = 5.0 * kPi / 180.0;
  for (double t = req.region.theta_min; t <= req.region.theta_max + 1e-9; t += step) sw.theta.push_back(t);
  for (double p = req.region.phi_min; p <= req.region.phi_max + 1e-9; p += step) sw.phi.push_back(p);
  sw.pols = {em::Pol::VV, em::Pol::HH};
  em::SweepResult rcs = em::runSweep(sbr, sw);
  rcs.map.meta.tool_version = kVersion;
  rcs.map.meta.input = (fs::path(outdir) / "tag.json").string();
  rcs.map.meta.input_sha256 = sha256Hex(spec.dump(2) + "\n");
  rcs.map.meta.rays_per_lambda = 10.0;
  rcs.map.meta.max_bounces = 10;

  fs::create_directories(outdir);
  const fs::path dir(outdir);
  writeFileAtomic((dir / "design.json").string(), dj.dump(2) + "\n");
  writeFileAtomic((dir / "tag.json").string(), spec.dump(2) + "\n");
  writeFileAtomic((dir / "tradeoff.json").string(), tradeoffJson(d).dump(2) + "\n");
  geometry::writeMesh(surface, (dir / "tag_surface.stl").string(), 1.0);
  geometry::writeMesh(solid.mesh, (dir / "tag_solid_mm.stl").string(), 1e-3);
  em::writeRcsMap(rcs.map, (dir / "tag_rcs.csv").string());
  // Workshop files from the same spec and solid (in the tag frame: the design spec has no transform).
  TF_CHECK(tagSpec.worldFromShape.isApprox(Eigen::Affine3d::Identity()));
  const auto& crParams = std::get<geometry::CrArrayParams>(tagSpec.shape);
  const geometry::CrArrayDrawing drawing = geometry::crArrayDrawing(crParams);
  writeFileAtomic((dir / "layout.svg").string(), geometry::crLayoutSvg(drawing, tagSpec.fabrication));
  writeFileAtomic((dir / "layout.dxf").string(), geometry::crLayoutDxf(drawing, tagSpec.fabrication));
  writeFileAtomic((dir / "bom.json").string(),
                  geometry::crBomJson(geometry::crArrayBom(crParams, tagSpec.fabrication, solid)).dump(2) + "\n");
  // The single mounted CR over the region, the map the n_y step used.
  em::RcsMap cr = d.array_size.cr_region_map;
  if (!cr.s.empty()) {
    cr.meta.tool_version = kVersion;
    cr.meta.input = reqFile;
    cr.meta.input_sha256 = reqSha;
    em::writeRcsMap(cr, (dir / "cr_rcs.csv").string());
  }

  // The side-ratio step's maps, one set per candidate, so the trade-off can be re-derived.
  for (const auto& c : d.side_ratio.curve) {
    char stem[64];
    std::snprintf(stem, sizeof stem, "s1_%.2f_tilt_%.0f", c.s1, radToDeg(c.tilt));
    const std::pair<const char*, const em::RcsMap*> maps[] = {
        {"theta", &c.theta_map}, {"phi", &c.phi_map}, {"region", &c.region_map}};
    for (const auto& [cut, m] : maps) {
      if (m->s.empty()) continue;
      em::RcsMap copy = *m;
      copy.meta.tool_version = kVersion;
      copy.meta.input = reqFile;
      copy.meta.input_sha256 = reqSha;
      fs::create_directories(dir / "s1_sweep");
      em::writeRcsMap(copy, (dir / "s1_sweep" / (std::string(stem) + "_" + cut + ".csv")).string());
    }
  }

}

}  // namespace tagforge::design
