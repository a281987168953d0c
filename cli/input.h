#pragma once
// Turning a command-line INPUT (a spec .json or any mesh file) into geometry.
#include <optional>
#include <string>

#include "geometry/solid.h"
#include "geometry/spec.h"

namespace tagforge::cli {

struct Input {
  std::string path;
  std::optional<geometry::Spec> spec;  // set for a .json spec
  geometry::Mesh surface;              // EM surface (or the imported mesh)
  double density = 2700.0;             // kg/m^3 for a closed imported mesh
};

// Parses the unit flag (mm, cm, m, in); InputError naming the flag otherwise.
double unitsFlag(const std::string& flag, const std::string& value);
// The unit to read a mesh file in: the flag if given, else mm for 3MF (which declares
// millimetres), else the flag's default.
std::string defaultUnitsFor(const std::string& path, const std::string& flagValue, bool flagGiven);
// Loads a spec or a mesh file; mesh files are scaled by metres_per_unit.
Input loadInput(const std::string& path, double metres_per_unit);
// The fabrication solid of a spec, or of a closed imported mesh.
geometry::Solid buildSolid(const Input& in);

}  // namespace tagforge::cli
