#pragma once
// A tag spec: one JSON object with "type" (CONVENTIONS.md, Spec JSON). Parsed here into typed,
// validated SI parameters; units are converted once, unknown keys rejected with their pointer.
#include <string>
#include <variant>
#include <vector>

#include "core/json_reader.h"
#include "geometry/generators.h"
#include "geometry/mesh.h"
#include "geometry/vaa_linear_tag.h"
#include "geometry/vaa_tag.h"

namespace tagforge::geometry {

struct MeshFileParams {
  std::string path;           // resolved relative to the spec's folder
  double metres_per_unit = 1.0;
};

using Shape = std::variant<PlateParams, DihedralParams, TrihedralParams, SphereParams, CrArrayParams,
                           VaaTagParams, MeshFileParams, VaaLinearTagParams>;

struct Spec {
  std::string file;   // where it came from (for messages)
  std::string type;
  Shape shape;
  Eigen::Affine3d worldFromShape = Eigen::Affine3d::Identity();  // the spec's "transform"
  FabricationParams fabrication;
};

// Metres per unit for a --units / "units" value: mm, cm, m, in. Throws std::invalid_argument.
double metresPerUnit(const std::string& unit);

Spec parseSpec(const Json& j, const std::string& file);
// A {"rotate_deg": [rx, ry, rz], "translate": [L, L, L]} object (R = Rz Ry Rx, then translate);
// unknown keys are rejected.
Eigen::Affine3d parseTransform(ObjectReader& t);
Spec loadSpec(const std::string& path);
// True when the path looks like a spec (".json"), false for a mesh file.
bool isSpecPath(const std::string& path);

// The EM surface, with the spec's transform applied.
Mesh buildSurface(const Spec& spec);
// The pieces whose union is the fabrication solid, transform applied.
std::vector<SolidPiece> buildPieces(const Spec& spec);

}  // namespace tagforge::geometry
