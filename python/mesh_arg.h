#pragma once
// The geometry a Python call names: a tagforge.Mesh, a spec (path or dict) or a mesh file path,
// with what the RCS sidecar records about it (input name and SHA-256).
#include <optional>
#include <string>

#include "geometry/spec.h"
#include "python/convert.h"

namespace tagforge::py {

struct GeometryInput {
  std::string input;         // as the sidecar records it
  std::string input_sha256;
  std::string input_units;   // the unit a mesh file was read in; "" for a spec or arrays
  std::optional<geometry::Spec> spec;
  geometry::Mesh surface;
};

// units: length unit of a mesh file ("m", "mm", ...; 3MF defaults to mm like the CLI).
GeometryInput geometryInput(const pyb::handle& obj, const std::string& units, bool unitsGiven);

}  // namespace tagforge::py
