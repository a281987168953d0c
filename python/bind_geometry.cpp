// tagforge.Mesh (vertices N x 3 in metres, faces M x 3, one part label per face), meshes and
// fabrication solids from specs, mesh files in and out.
#include <algorithm>
#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "core/sha256.h"
#include "geometry/mesh_io.h"
#include "geometry/solid.h"
#include "geometry/spec.h"
#include "python/convert.h"
#include "python/mesh_arg.h"

namespace tagforge::py {

using geometry::Mesh;

namespace {

double unitScale(const std::string& name, const std::string& unit) {
  try {
    return geometry::metresPerUnit(unit);
  } catch (const std::invalid_argument& e) {
    throw InputError(name, "", e.what());
  }
}

Mesh meshFromArrays(const pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>& v,
                    const pyb::array_t<int64_t, pyb::array::c_style | pyb::array::forcecast>& f,
                    const pyb::object& parts) {
  if (v.ndim() != 2 || v.shape(1) != 3) throw InputError("vertices", "", "expected an N x 3 array of vertices (m)");
  if (f.ndim() != 2 || f.shape(1) != 3) throw InputError("faces", "", "expected an M x 3 array of vertex indices");
  Mesh m;
  const auto vv = v.unchecked<2>();
  for (pyb::ssize_t i = 0; i < vv.shape(0); ++i) {
    const geometry::Vec3 p(vv(i, 0), vv(i, 1), vv(i, 2));
    if (!p.allFinite()) throw InputError("vertices", "/" + std::to_string(i), "vertex coordinates must be finite");
    m.addVertex(p);
  }
  std::vector<std::string> labels;
  if (!parts.is_none()) {
    if (pyb::isinstance<pyb::str>(parts)) {
      labels.assign(size_t(f.shape(0)), parts.cast<std::string>());
    } else {
      labels = parts.cast<std::vector<std::string>>();
      if (labels.size() != size_t(f.shape(0)))
        throw InputError("parts", "", "needs one label per face: " + std::to_string(labels.size()) + " labels for " +
                                          std::to_string(f.shape(0)) + " faces");
    }
  }
  const auto ff = f.unchecked<2>();
  const int64_t nv = int64_t(m.numVertices());
  for (pyb::ssize_t i = 0; i < ff.shape(0); ++i) {
    for (int k = 0; k < 3; ++k)
      if (ff(i, k) < 0 || ff(i, k) >= nv)
        throw InputError("faces", "/" + std::to_string(i) + "/" + std::to_string(k),
                         "vertex index " + std::to_string(ff(i, k)) + " out of range [0, " + std::to_string(nv) + ")");
    const uint32_t part = m.part(labels.empty() ? std::string("surface") : labels[size_t(i)]);
    m.addTriangle(uint32_t(ff(i, 0)), uint32_t(ff(i, 1)), uint32_t(ff(i, 2)), part);
  }
  return m;
}

pyb::array_t<double> verticesArray(const Mesh& m) {
  pyb::array_t<double> a({pyb::ssize_t(m.numVertices()), pyb::ssize_t(3)});
  auto w = a.mutable_unchecked<2>();
  for (size_t i = 0; i < m.numVertices(); ++i)
    for (int k = 0; k < 3; ++k) w(pyb::ssize_t(i), k) = m.vertices[i][k];
  return a;
}

pyb::array_t<uint32_t> facesArray(const Mesh& m) {
  pyb::array_t<uint32_t> a({pyb::ssize_t(m.numTriangles()), pyb::ssize_t(3)});
  auto w = a.mutable_unchecked<2>();
  for (size_t i = 0; i < m.numTriangles(); ++i)
    for (int k = 0; k < 3; ++k) w(pyb::ssize_t(i), k) = m.triangles[i][size_t(k)];
  return a;
}

pyb::dict solidReportDict(const geometry::SolidReport& r) {
  pyb::list mats;
  for (const auto& mv : r.materials) {
    pyb::dict d;
    d["material"] = mv.material;
    d["density_kg_m3"] = mv.density;
    d["volume_m3"] = mv.volume_m3;
    d["mass_kg"] = mv.mass_kg;
    mats.append(d);
  }
  pyb::dict d;
  d["closed"] = r.closed;
  d["manifold"] = r.manifold;
  d["self_intersecting"] = r.self_intersecting;
  d["outward"] = r.outward;
  d["volume_m3"] = r.volume_m3;
  d["mass_kg"] = r.mass_kg;
  d["materials"] = mats;
  return d;
}

geometry::Spec specInput(const pyb::handle& obj) {
  const JsonInput in = jsonInput(obj, "<spec>");
  return geometry::parseSpec(in.json, in.file);
}

}  // namespace

GeometryInput geometryInput(const pyb::handle& obj, const std::string& units, bool unitsGiven) {
  GeometryInput g;
  if (pyb::isinstance<Mesh>(obj)) {
    g.surface = obj.cast<Mesh>();
    g.input = "<mesh>";
    // The mesh's own bytes identify it: vertices, then triangles, then part ids.
    std::string bytes(g.surface.vertices.size() * 3 * sizeof(double), '\0');
    for (size_t i = 0; i < g.surface.vertices.size(); ++i)
      std::memcpy(&bytes[i * 3 * sizeof(double)], g.surface.vertices[i].data(), 3 * sizeof(double));
    bytes.append(reinterpret_cast<const char*>(g.surface.triangles.data()), g.surface.triangles.size() * sizeof(geometry::Tri));
    bytes.append(reinterpret_cast<const char*>(g.surface.triPart.data()), g.surface.triPart.size() * sizeof(uint32_t));
    g.input_sha256 = sha256Hex(bytes);
    return g;
  }
  if (isPathLike(obj) && !isJsonText(obj)) {
    const std::string path = pathString(obj);
    g.input = path;
    if (geometry::isSpecPath(path)) {
      g.spec = geometry::loadSpec(path);
      g.surface = geometry::buildSurface(*g.spec);
    } else {
      std::string unit = units;
      std::string ext = std::filesystem::path(path).extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
      if (!unitsGiven && ext == ".3mf") unit = "mm";
      g.surface = geometry::readMesh(path, unitScale("units", unit));
      g.input_units = unit;
    }
    g.input_sha256 = sha256FileHex(path);
    return g;
  }
  const JsonInput in = jsonInput(obj, "<spec>");
  g.input = in.file;
  g.spec = geometry::parseSpec(in.json, in.file);
  g.surface = geometry::buildSurface(*g.spec);
  g.input_sha256 = sha256Hex(in.json.dump(2) + "\n");
  return g;
}

void bindGeometry(pyb::module_& m) {
  pyb::class_<Mesh>(m, "Mesh", "Triangle mesh: vertices (m), faces (vertex index triples, counter-clockwise about the "
                               "normal), one part label per face")
      .def(pyb::init(&meshFromArrays), pyb::arg("vertices"), pyb::arg("faces"), pyb::arg("parts") = pyb::none(),
           "Mesh(vertices N x 3 (m), faces M x 3, parts=None | str | list of M labels)")
      .def_property_readonly("vertices", &verticesArray, "N x 3 float64 array (m), a copy")
      .def_property_readonly("faces", &facesArray, "M x 3 uint32 array of vertex indices, a copy")
      .def_property_readonly(
          "part_ids",
          [](const Mesh& me) {
            pyb::array_t<uint32_t> a(pyb::ssize_t(me.triPart.size()));
            std::copy(me.triPart.begin(), me.triPart.end(), a.mutable_data());
            return a;
          },
          "M uint32 array: each face's index into part_names")
      .def_property_readonly("part_names", [](const Mesh& me) { return me.partNames; })
      .def_property_readonly(
          "labels",
          [](const Mesh& me) {
            std::vector<std::string> l;
            l.reserve(me.numTriangles());
            for (size_t i = 0; i < me.numTriangles(); ++i) l.push_back(me.partOf(i));
            return l;
          },
          "one part label per face")
      .def_property_readonly(
          "normals",
          [](const Mesh& me) {
            pyb::array_t<double> a({pyb::ssize_t(me.numTriangles()), pyb::ssize_t(3)});
            auto w = a.mutable_unchecked<2>();
            for (size_t i = 0; i < me.numTriangles(); ++i) {
              const geometry::Vec3 n = me.triangleNormal(i);
              for (int k = 0; k < 3; ++k) w(pyb::ssize_t(i), k) = n[k];
            }
            return a;
          },
          "M x 3 unit face normals")
      .def_property_readonly("num_vertices", &Mesh::numVertices)
      .def_property_readonly("num_faces", &Mesh::numTriangles)
      .def_property_readonly("area_m2", &Mesh::area)
      .def_property_readonly("signed_volume_m3", &Mesh::signedVolume)
      .def_property_readonly("is_closed", &Mesh::isClosed)
      .def_property_readonly(
          "bbox",
          [](const Mesh& me) {
            const auto b = me.bbox();
            pyb::array_t<double> a({pyb::ssize_t(2), pyb::ssize_t(3)});
            auto w = a.mutable_unchecked<2>();
            for (int k = 0; k < 3; ++k) {
              w(0, k) = b.min()[k];
              w(1, k) = b.max()[k];
            }
            return a;
          },
          "2 x 3 array: min and max corner (m)")
      .def(
          "parts",
          [](const Mesh& me) {
            pyb::list l;
            for (const auto& p : me.parts()) {
              pyb::dict d;
              d["name"] = p.name;
              d["triangles"] = p.triangles;
              d["area_m2"] = p.area_m2;
              l.append(d);
            }
            return l;
          },
          "per-part summaries: name, triangles, area_m2")
      .def(
          "write",
          [](const Mesh& me, const pyb::object& path, const std::string& units) {
            geometry::writeMesh(me, pathString(path), unitScale("units", units));
          },
          pyb::arg("path"), pyb::arg("units") = "m",
          "Writes .stl/.obj/.ply/.glb/.3mf atomically; coordinates in the given unit (m, cm, mm, in)")
      .def("__repr__", [](const Mesh& me) {
        return "<tagforge.Mesh " + std::to_string(me.numVertices()) + " vertices, " + std::to_string(me.numTriangles()) +
               " faces, " + std::to_string(me.partNames.size()) + " parts>";
      });

  m.def(
      "build_mesh", [](const pyb::object& spec) { return geometry::buildSurface(specInput(spec)); }, pyb::arg("spec"),
      "The EM surface of a tag spec (path to a .json spec, dict or JSON string), transform applied");
  m.def(
      "build_solid",
      [](const pyb::object& spec) {
        const geometry::Solid s = geometry::unionPieces(geometry::buildPieces(specInput(spec)));
        return pyb::make_tuple(s.mesh, solidReportDict(s.report));
      },
      pyb::arg("spec"), "The fabrication solid of a spec (CGAL union): (Mesh, report dict)");
  m.def(
      "read_mesh", [](const pyb::object& path, const std::string& units) {
        return geometry::readMesh(pathString(path), unitScale("units", units));
      },
      pyb::arg("path"), pyb::arg("units") = "m", "Reads any mesh file assimp reads; file units -> metres");
}

}  // namespace tagforge::py
