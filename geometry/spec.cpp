// Spec dispatch: "type" selects the generator; "transform" and "fabrication" are common to all.
//
// | key                   | unit | default   | valid range                 |
// |-----------------------|------|-----------|-----------------------------|
// | type                  | -    | required  | plate, dihedral, trihedral, sphere, cr_array_tag, vaa_tag, vaa_linear_tag, mesh |
// | transform.rotate_deg  | deg  | [0, 0, 0] | finite; applied x, then y, then z (R = Rz Ry Rx) |
// | transform.translate   | m    | [0, 0, 0] | finite lengths; applied after the rotation |
// | fabrication           | -    | see prism.cpp (wall_thickness, density, material) |
// | file (type mesh)      | -    | required  | any assimp-readable file, relative to the spec's folder |
// | units (type mesh)     | -    | "m"       | mm, cm, m, in |
#include "geometry/spec.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "geometry/mesh_io.h"

namespace tagforge::geometry {

double metresPerUnit(const std::string& unit) {
  if (unit == "m") return 1.0;
  if (unit == "cm") return 1e-2;
  if (unit == "mm") return 1e-3;
  if (unit == "in") return 0.0254;
  throw std::invalid_argument("unknown length unit '" + unit + "'; allowed: mm, cm, m, in");
}

bool isSpecPath(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".json";
}

Eigen::Affine3d parseTransform(ObjectReader& t) {
  Eigen::Affine3d xf = Eigen::Affine3d::Identity();
  if (const Json* rot = t.rawOptional("rotate_deg")) {
    const std::string ptr = t.pointer("rotate_deg");
    if (!rot->is_array() || rot->size() != 3)
      throw InputError(t.file(), ptr, "expected an array of 3 angles in degrees [rx, ry, rz]");
    double a[3];
    for (size_t i = 0; i < 3; ++i) {
      if (!(*rot)[i].is_number())
        throw InputError(t.file(), jsonPointerChild(ptr, i), "expected a number (degrees), got " + jsonTypeName((*rot)[i]));
      a[i] = degToRad((*rot)[i].get<double>());
    }
    xf.linear() = (Eigen::AngleAxisd(a[2], Vec3::UnitZ()) * Eigen::AngleAxisd(a[1], Vec3::UnitY()) *
                   Eigen::AngleAxisd(a[0], Vec3::UnitX()))
                      .toRotationMatrix();
  }
  if (const Json* tr = t.rawOptional("translate")) {
    const std::string ptr = t.pointer("translate");
    if (!tr->is_array() || tr->size() != 3)
      throw InputError(t.file(), ptr, "expected an array of 3 lengths [x, y, z]");
    for (size_t i = 0; i < 3; ++i)
      xf.translation()[static_cast<Eigen::Index>(i)] =
          ObjectReader::quantityValue((*tr)[i], Quantity::Length, t.file(), jsonPointerChild(ptr, i));
  }
  t.finish();
  return xf;
}

namespace {

MeshFileParams parseMeshFile(ObjectReader& r) {
  MeshFileParams p;
  const std::string file = r.string("file");
  if (file.empty()) r.fail("file", "empty file name");
  namespace fs = std::filesystem;
  fs::path path(file);
  if (path.is_relative() && !r.file().empty()) path = fs::path(r.file()).parent_path() / path;
  p.path = path.lexically_normal().string();
  const std::string units = r.string("units", "m");
  try {
    p.metres_per_unit = metresPerUnit(units);
  } catch (const std::invalid_argument& e) {
    r.fail("units", e.what());
  }
  r.finish();
  return p;
}

}  // namespace

Spec parseSpec(const Json& j, const std::string& file) {
  ObjectReader r(j, file, "");
  Spec s;
  s.file = file;
  s.type = r.string("type");
  if (auto t = r.objectOptional("transform")) s.worldFromShape = parseTransform(*t);
  if (auto f = r.objectOptional("fabrication")) s.fabrication = parseFabrication(*f);
  if (s.type == "plate") s.shape = parsePlate(r);
  else if (s.type == "dihedral") s.shape = parseDihedral(r);
  else if (s.type == "trihedral") s.shape = parseTrihedral(r);
  else if (s.type == "sphere") s.shape = parseSphere(r);
  else if (s.type == "cr_array_tag") s.shape = parseCrArray(r);
  else if (s.type == "vaa_tag") s.shape = parseVaaTag(r);
  else if (s.type == "vaa_linear_tag") s.shape = parseVaaLinearTag(r);
  else if (s.type == "mesh") s.shape = parseMeshFile(r);
  else
    r.fail("type", "unknown spec type '" + s.type +
                       "'; allowed: plate, dihedral, trihedral, sphere, cr_array_tag, vaa_tag, vaa_linear_tag, mesh");
  return s;
}

Spec loadSpec(const std::string& path) { return parseSpec(loadJsonFile(path), path); }

Mesh buildSurface(const Spec& spec) {
  struct Visitor {
    Mesh operator()(const PlateParams& p) const { return makePlate(p); }
    Mesh operator()(const DihedralParams& p) const { return makeDihedral(p); }
    Mesh operator()(const TrihedralParams& p) const { return makeTrihedral(p); }
    Mesh operator()(const SphereParams& p) const { return makeIcosphere(p); }
    Mesh operator()(const CrArrayParams& p) const { return makeCrArrayTag(p); }
    Mesh operator()(const VaaTagParams& p) const { return makeVaaTag(p); }
    Mesh operator()(const VaaLinearTagParams& p) const { return makeVaaLinearTag(p); }
    Mesh operator()(const MeshFileParams& p) const { return readMesh(p.path, p.metres_per_unit); }
  };
  try {
    Mesh m = std::visit(Visitor{}, spec.shape);
    m.transform(spec.worldFromShape);
    return m;
  } catch (const InputError& e) {
    throw e.withFile(spec.file);
  }
}

std::vector<SolidPiece> buildPieces(const Spec& spec) {
  const FabricationParams& fab = spec.fabrication;
  struct Visitor {
    const Spec& spec;
    const FabricationParams& fab;
    std::vector<SolidPiece> operator()(const PlateParams& p) const { return platePieces(p, fab); }
    std::vector<SolidPiece> operator()(const DihedralParams& p) const { return dihedralPieces(p, fab); }
    std::vector<SolidPiece> operator()(const TrihedralParams& p) const { return trihedralPieces(p, fab); }
    std::vector<SolidPiece> operator()(const SphereParams& p) const { return spherePieces(p, fab); }
    std::vector<SolidPiece> operator()(const CrArrayParams& p) const { return crArrayPieces(p, fab); }
    std::vector<SolidPiece> operator()(const VaaTagParams& p) const { return vaaPieces(p, fab); }
    std::vector<SolidPiece> operator()(const VaaLinearTagParams& p) const { return vaaLinearPieces(p, fab); }
    std::vector<SolidPiece> operator()(const MeshFileParams& p) const {
      Mesh m = readMesh(p.path, p.metres_per_unit);
      if (!m.isClosed())
        throw InputError(spec.file, "/file",
                         "mesh '" + p.path + "' is not a closed surface; a fabrication solid needs a closed mesh");
      if (m.signedVolume() < 0)
        for (auto& t : m.triangles) std::swap(t[1], t[2]);
      return {{std::move(m), fab.material, fab.density}};
    }
  };
  try {
    std::vector<SolidPiece> pieces = std::visit(Visitor{spec, fab}, spec.shape);
    for (auto& piece : pieces) piece.mesh.transform(spec.worldFromShape);
    return pieces;
  } catch (const InputError& e) {
    throw e.withFile(spec.file);
  }
}

}  // namespace tagforge::geometry
