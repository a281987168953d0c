#include "cli/input.h"

#include <algorithm>
#include <filesystem>

#include "geometry/mesh_io.h"

namespace tagforge::cli {

using namespace tagforge::geometry;

double unitsFlag(const std::string& flag, const std::string& value) {
  try {
    return metresPerUnit(value);
  } catch (const std::invalid_argument& e) {
    throw InputError(flag, "", e.what());
  }
}

std::string defaultUnitsFor(const std::string& path, const std::string& flagValue, bool flagGiven) {
  if (flagGiven || isSpecPath(path)) return flagValue;
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".3mf" ? "mm" : flagValue;
}

Input loadInput(const std::string& path, double metres_per_unit) {
  Input in;
  in.path = path;
  if (isSpecPath(path)) {
    in.spec = loadSpec(path);
    in.surface = buildSurface(*in.spec);
    in.density = in.spec->fabrication.density;
  } else {
    in.surface = readMesh(path, metres_per_unit);
  }
  return in;
}

Solid buildSolid(const Input& in) {
  if (in.spec) return unionPieces(buildPieces(*in.spec));
  if (!in.surface.isClosed())
    throw InputError(in.path, "", "mesh is not a closed surface; a fabrication solid needs a closed mesh");
  Mesh m = in.surface;
  if (m.signedVolume() < 0)
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
  return unionPieces({{std::move(m), "imported", in.density}});
}

}  // namespace tagforge::cli
