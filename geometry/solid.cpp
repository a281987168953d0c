// Fabrication solid by CGAL Polygon Mesh Processing corefinement. This is the only translation
// unit of tagforge that includes CGAL.
//
// unionPieces strategy (a CR-array tag has ~100 small pieces plus one large base plate):
//  1. Every piece becomes a CGAL::Surface_mesh (exactly equal coordinates are joined); it must
//     be a closed, outward-oriented, self-intersection-free triangle mesh. Coordinates are first
//     snapped to a power-of-two grid 2^-40 of the largest coordinate (< 1e-12 relative), so
//     that faces meant to be coplanar or touching but computed along different rounding paths
//     (0.03 - 0.002 vs. -0.002 + 0.03, a rotated corner at z = 1e-19) coincide exactly.
//  2. The union is computed with exact constructions (Epeck): with inexact constructions the
//     rounded intersection points of three nearly concurrent planes become distinct vertices
//     at one double position, and later corefinements see a self-intersecting input.
//  3. Per material, the pieces are reduced by `Reducer`:
//     - "hubs" (pieces whose bounding box touches many others, e.g. the base plate) are set
//       aside; the overlap graph of the remaining pieces' boxes falls into connected components
//       (one per corner reflector, typically);
//     - each component is unioned by a balanced tree (median split along its longest axis), so
//       every corefinement joins two small neighbouring meshes; halves whose boxes are apart are
//       simply appended (no corefinement needed);
//     - the components' results are mutually disjoint, so they are appended into one mesh and
//       unioned with the hubs in a single corefinement.
//     The material results are unioned the same way into the final solid.
//  4. Exact results carry slivers where features of different pieces nearly coincide (a vertex
//     1e-18 m from an edge). They are removed before rounding to doubles (CGAL's
//     remove_almost_degenerate_faces: caps lower than tol are flipped, edges shorter than tol
//     collapsed; tol = 1e-11 of the bounding-box diagonal, 1e-9 on a second attempt).
//  5. The final mesh, exactly as returned, is verified with CGAL: closed, manifold, no
//     self-intersection, bounds a volume, positive volume.
#include "geometry/solid.h"

#include <CGAL/Bbox_3.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_degeneracies.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/copy_face_graph.h>
#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"

namespace tagforge::geometry {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;

constexpr double kPi = 3.14159265358979323846;

// Checks run on the double coordinates we return; the union itself is exact (see above).
using CheckK = CGAL::Exact_predicates_inexact_constructions_kernel;
using UnionK = CGAL::Exact_predicates_exact_constructions_kernel;

template <class K>
using SurfaceMesh = CGAL::Surface_mesh<typename K::Point_3>;

// ---------------------------------------------------------------- conversion

// A triangle soup with exactly equal coordinates joined.
struct Soup {
  std::vector<std::array<double, 3>> points;
  std::vector<std::vector<std::size_t>> polygons;
  size_t droppedDegenerate = 0;  // triangles that used one point twice
};

// grid > 0 (a power of two): coordinates are rounded to its multiples (exact arithmetic).
Soup toSoup(const Mesh& m, double grid = 0.0) {
  m.validate();
  Soup s;
  std::map<std::array<double, 3>, std::size_t> index;
  std::vector<std::size_t> remap(m.vertices.size());
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    std::array<double, 3> p = {m.vertices[i].x(), m.vertices[i].y(), m.vertices[i].z()};
    TF_CHECK(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]));
    if (grid > 0)
      for (double& c : p) c = std::nearbyint(c / grid) * grid;
    auto [it, inserted] = index.emplace(p, s.points.size());
    if (inserted) s.points.push_back(p);
    remap[i] = it->second;
  }
  s.polygons.reserve(m.triangles.size());
  for (const Tri& t : m.triangles) {
    const std::size_t a = remap[t[0]], b = remap[t[1]], c = remap[t[2]];
    if (a == b || b == c || c == a) {
      s.droppedDegenerate++;
      continue;
    }
    s.polygons.push_back({a, b, c});
  }
  return s;
}

template <class K>
SurfaceMesh<K> soupToSurfaceMesh(const Soup& s) {
  std::vector<typename K::Point_3> pts;
  pts.reserve(s.points.size());
  for (const auto& p : s.points) pts.emplace_back(p[0], p[1], p[2]);
  SurfaceMesh<K> sm;
  PMP::polygon_soup_to_polygon_mesh(pts, s.polygons, sm);
  return sm;
}

// Converts a mesh whose soup is a valid polygon mesh (consistent orientation, manifold);
// returns false otherwise.
template <class K>
bool toSurfaceMesh(const Mesh& m, SurfaceMesh<K>& out, double grid = 0.0) {
  const Soup s = toSoup(m, grid);
  if (!PMP::is_polygon_soup_a_polygon_mesh(s.polygons)) return false;
  out = soupToSurfaceMesh<K>(s);
  return true;
}

template <class K>
Mesh toMesh(SurfaceMesh<K> sm, const std::string& part) {
  if (!CGAL::is_triangle_mesh(sm)) PMP::triangulate_faces(sm);
  Mesh m;
  const uint32_t pid = m.part(part);
  std::vector<uint32_t> vid(sm.number_of_vertices() + sm.number_of_removed_vertices(), 0);
  m.vertices.reserve(sm.number_of_vertices());
  for (auto v : sm.vertices()) {
    const auto& p = sm.point(v);
    vid[v.idx()] = m.addVertex(Vec3(CGAL::to_double(p.x()), CGAL::to_double(p.y()),
                                    CGAL::to_double(p.z())));
  }
  m.triangles.reserve(sm.number_of_faces());
  m.triPart.reserve(sm.number_of_faces());
  for (auto f : sm.faces()) {
    std::array<uint32_t, 3> t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) t[k++] = vid[v.idx()];
    m.addTriangle(t[0], t[1], t[2], pid);
  }
  return m;
}

// ---------------------------------------------------------------- union

template <class K>
struct Body {
  SurfaceMesh<K> mesh;
  CGAL::Bbox_3 box;
};

bool boxesTouch(const CGAL::Bbox_3& a, const CGAL::Bbox_3& b, double eps) {
  for (int i = 0; i < 3; ++i)
    if (a.max(i) + eps < b.min(i) || b.max(i) + eps < a.min(i)) return false;
  return true;
}

template <class K>
class Reducer {
 public:
  explicit Reducer(double eps) : eps_(eps) {}

  // Union of all bodies (consumed). `what` names the group in error messages.
  Body<K> run(std::vector<Body<K>> bodies, const std::string& what) {
    what_ = what;
    TF_CHECK(!bodies.empty());
    const size_t n = bodies.size();
    if (n == 1) return std::move(bodies[0]);

    // Bounding-box overlap graph (touching counts: coplanar contact must be unioned).
    std::vector<std::vector<size_t>> adj(n);
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 1; j < n; ++j)
        if (boxesTouch(bodies[i].box, bodies[j].box, eps_)) {
          adj[i].push_back(j);
          adj[j].push_back(i);
        }

    // Hubs: far more neighbours than a typical piece (e.g. the base plate under every CR).
    std::vector<size_t> degree(n);
    for (size_t i = 0; i < n; ++i) degree[i] = adj[i].size();
    std::vector<size_t> sorted = degree;
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const size_t median = sorted[n / 2];
    const size_t hubDegree = std::max<size_t>(8, 4 * median);
    std::vector<char> hub(n, 0);
    for (size_t i = 0; i < n; ++i) hub[i] = degree[i] > hubDegree;

    // Connected components of the non-hub bodies.
    std::vector<int> comp(n, -1);
    std::vector<std::vector<size_t>> comps;
    for (size_t s = 0; s < n; ++s) {
      if (hub[s] || comp[s] >= 0) continue;
      comps.emplace_back();
      std::vector<size_t> stack = {s};
      comp[s] = static_cast<int>(comps.size() - 1);
      while (!stack.empty()) {
        const size_t i = stack.back();
        stack.pop_back();
        comps.back().push_back(i);
        for (size_t j : adj[i])
          if (!hub[j] && comp[j] < 0) {
            comp[j] = comp[s];
            stack.push_back(j);
          }
      }
    }

    // Each component by a spatial tree; components are disjoint, so they are appended.
    std::vector<Body<K>> parts;
    for (auto& c : comps) parts.push_back(tree(bodies, c));
    std::vector<size_t> hubs;
    for (size_t i = 0; i < n; ++i)
      if (hub[i]) hubs.push_back(i);
    Body<K> rest;
    bool haveRest = false;
    for (auto& p : parts) {
      if (!haveRest) {
        rest = std::move(p);
        haveRest = true;
      } else {
        append(rest, p);
      }
    }
    if (hubs.empty()) return rest;
    Body<K> h = tree(bodies, hubs);
    if (!haveRest) return h;
    return merge(std::move(h), std::move(rest));
  }

  size_t corefinements() const { return corefinements_; }

 private:
  Body<K> tree(std::vector<Body<K>>& bodies, std::vector<size_t> ids) {
    if (ids.size() == 1) return std::move(bodies[ids[0]]);
    // Median split of the box centres along the axis where they spread most.
    auto centre = [&](size_t i, int axis) {
      return 0.5 * (bodies[i].box.min(axis) + bodies[i].box.max(axis));
    };
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (size_t i : ids)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], centre(i, a));
        hi[a] = std::max(hi[a], centre(i, a));
      }
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
    const size_t half = ids.size() / 2;
    std::nth_element(ids.begin(), ids.begin() + static_cast<std::ptrdiff_t>(half), ids.end(),
                     [&](size_t a, size_t b) { return centre(a, axis) < centre(b, axis); });
    std::vector<size_t> left(ids.begin(), ids.begin() + static_cast<std::ptrdiff_t>(half));
    std::vector<size_t> right(ids.begin() + static_cast<std::ptrdiff_t>(half), ids.end());
    return merge(tree(bodies, left), tree(bodies, right));
  }

  static void append(Body<K>& a, const Body<K>& b) {
    CGAL::copy_face_graph(b.mesh, a.mesh);
    a.box += b.box;
  }

  Body<K> merge(Body<K> a, Body<K> b) {
    if (!boxesTouch(a.box, b.box, eps_)) {
      append(a, b);
      return a;
    }
    corefinements_++;
    const size_t fa = a.mesh.number_of_faces(), fb = b.mesh.number_of_faces();
    bool ok = false;
    try {
      ok = PMP::corefine_and_compute_union(a.mesh, b.mesh, a.mesh);
    } catch (const std::exception& e) {
      throw InternalError("unionPieces: CGAL corefinement failed for " + what_ + " (" +
                          std::to_string(fa) + " and " + std::to_string(fb) +
                          " triangles): " + e.what());
    }
    if (!ok) {
      std::ostringstream os;
      os << "unionPieces: union of " << what_ << " is not a manifold solid (CGAL "
         << "corefine_and_compute_union refused meshes of " << fa << " and " << fb
         << " triangles: pieces touching along an edge or at a vertex only?)";
      throw InternalError(os.str());
    }
    a.mesh.collect_garbage();
    a.box += b.box;
    return a;
  }

  double eps_;
  std::string what_;
  size_t corefinements_ = 0;
};

template <class K>
Body<K> pieceBody(const SolidPiece& piece, size_t index, double grid) {
  auto fail = [&](const std::string& why) {
    throw InternalError("unionPieces: piece " + std::to_string(index) + " (material '" +
                        piece.material + "', part '" +
                        (piece.mesh.partNames.empty() ? std::string() : piece.mesh.partNames[0]) +
                        "'): " + why);
  };
  if (piece.mesh.empty()) fail("empty mesh");
  Body<K> b;
  if (!toSurfaceMesh<K>(piece.mesh, b.mesh, grid))
    fail("not a valid polygon mesh (non-manifold or inconsistently oriented triangles)");
  if (!CGAL::is_closed(b.mesh)) fail("not closed");
  if (PMP::does_self_intersect(b.mesh)) fail("self-intersecting");
  if (CGAL::to_double(PMP::volume(b.mesh)) <= 0.0) fail("not outward oriented (volume <= 0)");
  b.box = PMP::bbox(b.mesh);
  return b;
}

std::string describeBody(const Mesh& m) {
  std::ostringstream os;
  os << m.numTriangles() << " triangles, " << m.numVertices() << " vertices";
  return os.str();
}

// Fills the check fields of r from the mesh as it will be returned; returns "" when all checks
// pass, else which check failed.
std::string verify(const Mesh& mesh, SolidReport& r) {
  const std::string what = "the result (" + describeBody(mesh) + ")";
  SurfaceMesh<CheckK> check;
  if (!toSurfaceMesh<CheckK>(mesh, check))
    return what + " is not a valid polygon mesh (a non-manifold edge, an inconsistently "
                  "oriented triangle, or two vertices rounded to one point)";
  r.closed = CGAL::is_closed(check);
  if (!r.closed) return "check is_closed failed on " + what;
  std::vector<SurfaceMesh<CheckK>::Halfedge_index> nmv;
  PMP::non_manifold_vertices(check, std::back_inserter(nmv));
  r.manifold = nmv.empty();
  if (!r.manifold) return what + " has " + std::to_string(nmv.size()) + " non-manifold vertices";
  r.self_intersecting = PMP::does_self_intersect(check);
  if (r.self_intersecting) return "check does_self_intersect failed: " + what + " self-intersects";
  if (!PMP::does_bound_a_volume(check)) return "check does_bound_a_volume failed on " + what;
  r.volume_m3 = PMP::volume(check);
  r.outward = r.volume_m3 > 0.0;
  if (!r.outward) {
    std::ostringstream os;
    os.precision(17);
    os << what << " encloses a non-positive volume " << r.volume_m3 << " m^3";
    return os.str();
  }
  return "";
}

}  // namespace

// ---------------------------------------------------------------- public API

Solid unionPieces(const std::vector<SolidPiece>& pieces) {
  if (pieces.empty()) throw InternalError("unionPieces: no pieces to union");

  // Group by material, in order of first appearance.
  std::vector<std::string> materials;
  std::vector<std::vector<size_t>> groups;
  Eigen::AlignedBox3d all;
  for (size_t i = 0; i < pieces.size(); ++i) {
    const auto it = std::find(materials.begin(), materials.end(), pieces[i].material);
    if (it == materials.end()) {
      materials.push_back(pieces[i].material);
      groups.push_back({i});
    } else {
      groups[static_cast<size_t>(it - materials.begin())].push_back(i);
    }
    all.extend(pieces[i].mesh.bbox());
  }
  const double diag = all.diagonal().norm();
  // Snapping grid: a power of two about 2^-40 of the largest coordinate magnitude.
  const double maxAbs = std::max(all.min().cwiseAbs().maxCoeff(), all.max().cwiseAbs().maxCoeff());
  const double grid = maxAbs > 0 ? std::ldexp(1.0, std::ilogb(maxAbs) - 40) : 0.0;
  // Boxes closer than eps count as touching (only decides corefine vs. append; generous is safe).
  const double eps = std::max(1e-12, 1e-7 * diag);

  Solid solid;
  std::vector<Body<UnionK>> groupBodies;
  for (size_t g = 0; g < groups.size(); ++g) {
    MaterialVolume mv;
    mv.material = materials[g];
    mv.density = pieces[groups[g][0]].density;
    std::vector<Body<UnionK>> bodies;
    for (size_t i : groups[g]) {
      if (pieces[i].density != mv.density) {
        std::ostringstream os;
        os.precision(17);
        os << "unionPieces: material '" << mv.material << "' has two densities: " << mv.density
           << " and " << pieces[i].density << " kg/m^3 (piece " << i << ")";
        throw InternalError(os.str());
      }
      bodies.push_back(pieceBody<UnionK>(pieces[i], i, grid));
    }
    Reducer<UnionK> reducer(eps);
    Body<UnionK> body = reducer.run(std::move(bodies), "material '" + mv.material + "'");
    mv.volume_m3 = CGAL::to_double(PMP::volume(body.mesh));
    mv.mass_kg = mv.density * mv.volume_m3;
    solid.report.mass_kg += mv.mass_kg;
    solid.report.materials.push_back(mv);
    groupBodies.push_back(std::move(body));
  }
  Reducer<UnionK> reducer(eps);
  const Body<UnionK> exact = reducer.run(std::move(groupBodies), "all materials");

  // Remove slivers, round to doubles and verify; a second attempt with a larger tolerance.
  std::string failure;
  for (const double relTol : {1e-11, 1e-9}) {
    SurfaceMesh<UnionK> sm = exact.mesh;
    const double tol = relTol * diag;
    PMP::experimental::remove_almost_degenerate_faces(
        sm, std::cos(170.0 * kPi / 180.0), 100.0, tol,
        CGAL::parameters::flip_triangle_height_threshold(tol));
    sm.collect_garbage();
    Mesh mesh = toMesh<UnionK>(std::move(sm), "solid");
    SolidReport r = solid.report;
    failure = verify(mesh, r);
    if (failure.empty()) {
      solid.mesh = std::move(mesh);
      solid.report = r;
      return solid;
    }
  }
  throw InternalError("unionPieces: " + failure);
}

bool cgalIsClosed(const Mesh& m) {
  if (m.empty()) return false;
  Soup s = toSoup(m);
  if (PMP::is_polygon_soup_a_polygon_mesh(s.polygons))
    return CGAL::is_closed(soupToSurfaceMesh<CheckK>(s));
  // Not a polygon mesh as given (e.g. two bodies sharing a vertex, or a defect): closed means
  // every edge is used by exactly two triangles, once in each direction.
  std::map<std::pair<std::size_t, std::size_t>, std::pair<int, int>> uses;
  for (const auto& poly : s.polygons)
    for (size_t k = 0; k < 3; ++k) {
      const std::size_t a = poly[k], b = poly[(k + 1) % 3];
      auto& u = uses[{std::min(a, b), std::max(a, b)}];
      (a < b ? u.first : u.second)++;
    }
  for (const auto& [edge, u] : uses)
    if (u.first != 1 || u.second != 1) return false;
  return true;
}

bool cgalSelfIntersects(const Mesh& m) {
  if (m.empty()) return false;
  Soup s = toSoup(m);
  SurfaceMesh<CheckK> sm;
  if (PMP::is_polygon_soup_a_polygon_mesh(s.polygons)) {
    sm = soupToSurfaceMesh<CheckK>(s);
  } else {
    // Split non-manifold edges and vertices; the split copies touch, which counts as an
    // intersection of the triangles concerned.
    std::vector<CheckK::Point_3> pts;
    for (const auto& p : s.points) pts.emplace_back(p[0], p[1], p[2]);
    PMP::orient_polygon_soup(pts, s.polygons);
    PMP::polygon_soup_to_polygon_mesh(pts, s.polygons, sm);
  }
  return PMP::does_self_intersect(sm);
}

double cgalVolume(const Mesh& m) {
  SurfaceMesh<CheckK> sm;
  if (m.empty() || !toSurfaceMesh<CheckK>(m, sm) || !CGAL::is_closed(sm))
    throw InternalError("cgalVolume: the mesh (" + describeBody(m) +
                        ") is not a closed, consistently oriented 2-manifold");
  return PMP::volume(sm);
}

std::vector<int> cgalSideOfMesh(const Mesh& m, const std::vector<Vec3>& points) {
  SurfaceMesh<CheckK> sm;
  if (m.empty() || !toSurfaceMesh<CheckK>(m, sm) || !CGAL::is_closed(sm))
    throw InternalError("cgalSideOfMesh: the mesh (" + describeBody(m) +
                        ") is not a closed, consistently oriented 2-manifold");
  CGAL::Side_of_triangle_mesh<SurfaceMesh<CheckK>, CheckK> side(sm);
  std::vector<int> out;
  out.reserve(points.size());
  for (const Vec3& p : points) {
    switch (side(CheckK::Point_3(p.x(), p.y(), p.z()))) {
      case CGAL::ON_BOUNDED_SIDE: out.push_back(1); break;
      case CGAL::ON_UNBOUNDED_SIDE: out.push_back(-1); break;
      default: out.push_back(0); break;
    }
  }
  return out;
}

}  // namespace tagforge::geometry
