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

namespace {
// A user's own mesh must be a valid solid before it is unioned: a self-intersecting or
// non-manifold file is bad input (exit 2), not an internal error.
void checkUserSolid(const Mesh& m, const std::string& file) {
  if (!cgalIsClosed(m))
    throw InputError(file, "", "mesh is not a closed 2-manifold surface; a fabrication solid needs one");
  if (cgalSelfIntersects(m))
    throw InputError(file, "", "mesh intersects itself; a fabrication solid needs a surface without self-intersections");
}
}  // namespace

Solid buildSolid(const Input& in) {
  if (in.spec) {
    std::vector<SolidPiece> pieces = buildPieces(*in.spec);
    if (const auto* mf = std::get_if<MeshFileParams>(&in.spec->shape))
      for (const auto& p : pieces) checkUserSolid(p.mesh, mf->path);
    return unionPieces(pieces);
  }
  if (!in.surface.isClosed())
    throw InputError(in.path, "", "mesh is not a closed surface; a fabrication solid needs a closed mesh");
  checkUserSolid(in.surface, in.path);
  Mesh m = in.surface;
  if (m.signedVolume() < 0)
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
  return unionPieces({{std::move(m), "imported", in.density}});
}

}  // namespace tagforge::cli
