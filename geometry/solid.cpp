// Fabrication solid by CGAL Polygon Mesh Processing corefinement. This is the only translation
// unit of tagforge that includes CGAL.
//
// unionPieces strategy (a CR-array tag has ~100 small pieces plus one large base plate):
//  1. Every piece becomes a CGAL::Surface_mesh (exactly equal coordinates are joined); it must
//     be a closed, outward-oriented, self-intersection-free triangle mesh. Coordinates are first
//     snapped to a power-of-two grid 2^-40 of the largest coordinate (< 1e-12 relative), so
//     that faces meant to touch but computed along different rounding paths
//     (0.03 - 0.002 vs. -0.002 + 0.03, a rotated corner at z = 1e-19) coincide exactly.
//  2. Corefinement uses exact constructions (Epeck). With inexact constructions the rounded
//     intersection points of nearly concurrent planes become distinct vertices at one double
//     position, and the next corefinement sees a self-intersecting input.
//  3. Per material, the pieces are reduced by `Reducer`:
//     - "hubs" (pieces whose bounding box touches many others, e.g. the base plate) are set
//       aside; the overlap graph of the remaining pieces' boxes falls into connected components
//       (one per corner reflector, or a chain of CRs whose walls overlap);
//     - each component is unioned by a balanced tree (median split along its longest axis), so
//       every corefinement joins two small neighbouring meshes; halves whose boxes are apart are
//       simply appended (no corefinement needed);
//     - the components' results are mutually disjoint, so they are appended into one mesh and
//       unioned with the hubs in a single corefinement.
//     The material results are unioned the same way into the final solid.
//  4. Exact results carry slivers where features of different pieces nearly coincide (a vertex
//     1e-18 m from an edge, edges of 1e-16 m; rotated pieces have many nearly coplanar faces).
//     After every corefinement the result is rounded to doubles, faces that became degenerate
//     are removed, slivers are removed (CGAL's remove_almost_degenerate_faces: caps lower than
//     tol flipped, edges shorter than tol collapsed; tol = 1e-11 of the bounding-box diagonal)
//     and, if that is still a closed, manifold, self-intersection-free mesh, it replaces the
//     exact one. This keeps every corefinement's input at double coordinates: on the MilliSign
//     tag tilted 20 deg it cuts the union from 2.8 s (GMP rationals deciding near-degenerate
//     cases of deep constructions) to 0.7 s. A rounding that fails the checks is not taken.
//  5. The final mesh is produced the same way (`Finisher`): rounded and cleaned in doubles;
//     where that fails, slivers near the failure, then everywhere, are first removed in exact
//     arithmetic; last, with 100 tol. It is verified with CGAL exactly as returned: closed,
//     manifold, no self-intersection, bounds a volume, positive volume.
//  Single-threaded and deterministic for a given input and heap history (see Reducer).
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
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/log.h"

namespace tagforge::geometry {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;

constexpr double kPi = 3.14159265358979323846;

// Checks run on the double coordinates we return; corefinement constructs exactly.
using CheckK = CGAL::Exact_predicates_inexact_constructions_kernel;
using UnionK = CGAL::Exact_predicates_exact_constructions_kernel;

template <class K>
using SurfaceMesh = CGAL::Surface_mesh<typename K::Point_3>;
using DoubleMesh = SurfaceMesh<CheckK>;
using ExactMesh = SurfaceMesh<UnionK>;

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string describe(const Mesh& m) {
  std::ostringstream os;
  os << m.numTriangles() << " triangles, " << m.numVertices() << " vertices";
  return os.str();
}

// ---------------------------------------------------------------- tagforge Mesh -> CGAL

// A triangle soup with exactly equal coordinates joined (triangles that then use one point
// twice are dropped: they had zero area).
struct Soup {
  std::vector<std::array<double, 3>> points;
  std::vector<std::vector<std::size_t>> polygons;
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
    const auto [it, inserted] = index.emplace(p, s.points.size());
    if (inserted) s.points.push_back(p);
    remap[i] = it->second;
  }
  s.polygons.reserve(m.triangles.size());
  for (const Tri& t : m.triangles) {
    const std::size_t a = remap[t[0]], b = remap[t[1]], c = remap[t[2]];
    if (a != b && b != c && c != a) s.polygons.push_back({a, b, c});
  }
  return s;
}

template <class K>
std::vector<typename K::Point_3> soupPoints(const Soup& s) {
  std::vector<typename K::Point_3> pts;
  pts.reserve(s.points.size());
  for (const auto& p : s.points) pts.emplace_back(p[0], p[1], p[2]);
  return pts;
}

// Converts a mesh whose soup is a valid polygon mesh (manifold, consistently oriented);
// returns false otherwise.
template <class K>
bool toSurfaceMesh(const Mesh& m, SurfaceMesh<K>& out, double grid = 0.0) {
  const Soup s = toSoup(m, grid);
  if (!PMP::is_polygon_soup_a_polygon_mesh(s.polygons)) return false;
  out.clear();
  PMP::polygon_soup_to_polygon_mesh(soupPoints<K>(s), s.polygons, out);
  return true;
}

// Every edge used by exactly two triangles, once in each direction (non-manifold vertices,
// e.g. two bodies sharing a corner, are allowed).
bool soupIsClosed(const Soup& s) {
  if (s.polygons.empty()) return false;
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

// A closed mesh as a CGAL mesh (vertices where bodies touch are split); throws otherwise.
DoubleMesh closedSurfaceMesh(const Mesh& m, const char* caller) {
  Soup s = toSoup(m);
  if (!soupIsClosed(s))
    throw InternalError(std::string(caller) + ": the mesh (" + describe(m) +
                        ") is not closed (every edge used by two triangles, once in each "
                        "direction)");
  auto pts = soupPoints<CheckK>(s);
  if (!PMP::is_polygon_soup_a_polygon_mesh(s.polygons)) PMP::orient_polygon_soup(pts, s.polygons);
  DoubleMesh sm;
  PMP::polygon_soup_to_polygon_mesh(pts, s.polygons, sm);
  return sm;
}

// ---------------------------------------------------------------- CGAL -> doubles

// Nearest double (within an ulp or two) of a coordinate: the lazy-exact interval when it is
// tight, else the exact value (CGAL::to_double accepts intervals up to 1e-5 relative width).
template <class FT>
double roundCoordinate(const FT& x) {
  if constexpr (std::is_same_v<FT, double>) {
    return x;
  } else {
    const auto& i = x.approx();
    const double lo = i.inf(), hi = i.sup();
    if (lo == hi) return lo;
    if (std::nextafter(std::nextafter(lo, hi), hi) >= hi) return 0.5 * (lo + hi);
    return CGAL::to_double(x.exact());
  }
}

template <class P>
Vec3 roundPoint(const P& p) {
  return Vec3(roundCoordinate(p.x()), roundCoordinate(p.y()), roundCoordinate(p.z()));
}

template <class SM>
std::array<Vec3, 3> corners(const SM& sm, typename SM::Face_index f) {
  std::array<Vec3, 3> c;
  int k = 0;
  for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) c[k++] = roundPoint(sm.point(v));
  return c;
}

// The same connectivity with double coordinates (coinciding points stay distinct vertices).
DoubleMesh roundMesh(const ExactMesh& sm) {
  DoubleMesh out;
  out.reserve(sm.number_of_vertices(), sm.number_of_edges(), sm.number_of_faces());
  std::vector<DoubleMesh::Vertex_index> vid(sm.number_of_vertices() + sm.number_of_removed_vertices());
  for (auto v : sm.vertices()) {
    const Vec3 p = roundPoint(sm.point(v));
    vid[v.idx()] = out.add_vertex(CheckK::Point_3(p.x(), p.y(), p.z()));
  }
  for (auto f : sm.faces()) {
    std::vector<DoubleMesh::Vertex_index> ring;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) ring.push_back(vid[v.idx()]);
    TF_CHECK(out.add_face(ring) != DoubleMesh::null_face());
  }
  return out;
}

Mesh toMesh(DoubleMesh sm, const std::string& part) {
  if (!CGAL::is_triangle_mesh(sm)) PMP::triangulate_faces(sm);
  Mesh m;
  const uint32_t pid = m.part(part);
  std::vector<uint32_t> vid(sm.number_of_vertices() + sm.number_of_removed_vertices(), 0);
  m.vertices.reserve(sm.number_of_vertices());
  for (auto v : sm.vertices()) {
    const auto& p = sm.point(v);
    vid[v.idx()] = m.addVertex(Vec3(p.x(), p.y(), p.z()));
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

// CGAL's corefinement visits intersecting boxes in address order, so the same union comes out
// with its vertices and triangles in an order that depends on the heap history of the process
// (1 vs 2 OpenMP threads earlier in a `design` run gave three orders of one triangle set). Sorting
// vertices lexicographically, starting each triangle at its smallest vertex (orientation kept)
// and sorting the triangles makes the written solid a function of the geometry only.
void canonicalOrder(Mesh& m) {
  std::vector<uint32_t> order(m.vertices.size());
  for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto key = [&](uint32_t i) { return std::array<double, 3>{m.vertices[i].x(), m.vertices[i].y(), m.vertices[i].z()}; };
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key(a) < key(b); });
  std::vector<uint32_t> newId(order.size());
  std::vector<Vec3> verts(order.size());
  for (uint32_t i = 0; i < order.size(); ++i) {
    newId[order[i]] = i;
    verts[i] = m.vertices[order[i]];
  }
  std::vector<std::pair<std::array<uint32_t, 3>, uint32_t>> tris(m.triangles.size());
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    std::array<uint32_t, 3> v{newId[m.triangles[t][0]], newId[m.triangles[t][1]], newId[m.triangles[t][2]]};
    std::rotate(v.begin(), std::min_element(v.begin(), v.end()), v.end());
    tris[t] = {v, m.triPart[t]};
  }
  std::sort(tris.begin(), tris.end());
  m.vertices = std::move(verts);
  for (size_t t = 0; t < tris.size(); ++t) {
    m.triangles[t] = tris[t].first;
    m.triPart[t] = tris[t].second;
  }
}

// Enclosed volume from the rounded points (relative error ~1e-15; PMP::volume on lazy-exact
// points can cost more than a corefinement).
double roundedVolume(const ExactMesh& sm) {
  double v = 0.0;
  for (auto f : sm.faces()) {
    const auto c = corners(sm, f);
    v += c[0].dot(c[1].cross(c[2]));
  }
  return v / 6.0;
}

// ---------------------------------------------------------------- slivers

// Faces with an edge or a height below `limit` (judged in doubles): the only candidates for
// sliver removal, so that the costly predicates run on few faces.
template <class SM>
std::vector<typename SM::Face_index> nearlyDegenerateFaces(const SM& sm, double limit) {
  std::vector<typename SM::Face_index> out;
  for (auto f : sm.faces()) {
    const auto c = corners(sm, f);
    const double twiceArea = (c[1] - c[0]).cross(c[2] - c[0]).norm();
    double longest = 0.0, shortest = 1e300;
    for (int k = 0; k < 3; ++k) {
      const double l = (c[(k + 1) % 3] - c[k]).norm();
      longest = std::max(longest, l);
      shortest = std::min(shortest, l);
    }
    // The smallest height is twice the area over the longest edge.
    if (shortest < limit || twiceArea < limit * longest) out.push_back(f);
  }
  return out;
}

// Caps (an angle over 170 deg) lower than tol are flipped, edges shorter than tol collapsed.
template <class SM>
void removeSlivers(const std::vector<typename SM::Face_index>& faces, SM& sm, double tol) {
  if (faces.empty()) return;
  PMP::experimental::remove_almost_degenerate_faces(
      faces, sm, std::cos(170.0 * kPi / 180.0), 100.0, tol,
      CGAL::parameters::flip_triangle_height_threshold(tol));
  sm.collect_garbage();
}

// Rounds to doubles, removes faces that became degenerate, then slivers (exact predicates on
// the rounded points: fast).
DoubleMesh roundAndClean(const ExactMesh& exact, double tol) {
  DoubleMesh rounded = roundMesh(exact);
  PMP::remove_degenerate_faces(rounded);
  rounded.collect_garbage();
  removeSlivers(nearlyDegenerateFaces(rounded, 2 * tol), rounded, tol);
  return rounded;
}

// Replaces an exact intermediate result by its rounded, sliver-free version when that is still
// a closed, manifold, self-intersection-free mesh; returns whether it did. Later corefinements
// then start from double coordinates instead of deep exact constructions (far cheaper where
// the exact kernel must decide near-degenerate cases); a rounding that would break the mesh is
// not taken.
bool roundInPlace(ExactMesh& sm, double tol) {
  const DoubleMesh r = roundAndClean(sm, tol);
  if (!CGAL::is_valid_polygon_mesh(r) || !CGAL::is_triangle_mesh(r) || !CGAL::is_closed(r))
    return false;
  std::set<std::array<double, 3>> seen;
  for (auto v : r.vertices()) {
    const auto& p = r.point(v);
    if (!seen.insert({p.x(), p.y(), p.z()}).second) return false;  // two vertices at one point
  }
  std::vector<DoubleMesh::Halfedge_index> nmv;
  PMP::non_manifold_vertices(r, std::back_inserter(nmv));
  if (!nmv.empty() || PMP::does_self_intersect(r)) return false;
  ExactMesh out;
  out.reserve(r.number_of_vertices(), r.number_of_edges(), r.number_of_faces());
  std::vector<ExactMesh::Vertex_index> vid(r.number_of_vertices());
  for (auto v : r.vertices()) {
    const auto& p = r.point(v);
    vid[v.idx()] = out.add_vertex(UnionK::Point_3(p.x(), p.y(), p.z()));
  }
  for (auto f : r.faces()) {
    std::array<ExactMesh::Vertex_index, 3> t;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(r.halfedge(f), r)) t[k++] = vid[v.idx()];
    if (out.add_face(t[0], t[1], t[2]) == ExactMesh::null_face()) return false;
  }
  sm = std::move(out);
  return true;
}

// Where a rounded mesh is broken: self-intersecting or degenerate faces, vertices at one point.
std::vector<CGAL::Bbox_3> badSpots(const DoubleMesh& sm) {
  std::vector<CGAL::Bbox_3> out;
  auto faceBox = [&](DoubleMesh::Face_index f) {
    CGAL::Bbox_3 b;
    for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) b += sm.point(v).bbox();
    return b;
  };
  std::vector<std::pair<DoubleMesh::Face_index, DoubleMesh::Face_index>> pairs;
  PMP::self_intersections(sm, std::back_inserter(pairs));  // degenerate faces included
  for (const auto& [f, g] : pairs) {
    out.push_back(faceBox(f));
    if (g != f) out.push_back(faceBox(g));
  }
  std::map<std::array<double, 3>, int> seen;
  for (auto v : sm.vertices()) {
    const auto& p = sm.point(v);
    if (++seen[{p.x(), p.y(), p.z()}] == 2) out.push_back(p.bbox());
  }
  return out;
}

bool boxesTouch(const CGAL::Bbox_3& a, const CGAL::Bbox_3& b, double eps) {
  for (int i = 0; i < 3; ++i)
    if (a.max(i) + eps < b.min(i) || b.max(i) + eps < a.min(i)) return false;
  return true;
}

// Faces of `sm` with an edge or height below `limit` and, unless `spots` is empty, within
// `radius` of one of them.
std::vector<ExactMesh::Face_index> sliverCandidates(const ExactMesh& sm, double limit,
                                                    const std::vector<CGAL::Bbox_3>& spots,
                                                    double radius) {
  std::vector<ExactMesh::Face_index> out;
  for (auto f : nearlyDegenerateFaces(sm, limit)) {
    bool near = spots.empty();
    if (!near) {
      CGAL::Bbox_3 box;
      for (const Vec3& p : corners(sm, f)) box += CGAL::Bbox_3(p.x(), p.y(), p.z(), p.x(), p.y(), p.z());
      for (const auto& s : spots) near = near || boxesTouch(box, s, radius);
    }
    if (near) out.push_back(f);
  }
  return out;
}

// ---------------------------------------------------------------- verification

// Fills the check fields of r from the mesh exactly as it will be returned; returns "" when
// every check passes, else which check failed.
std::string verify(const Mesh& mesh, SolidReport& r) {
  const std::string what = "the result (" + describe(mesh) + ")";
  DoubleMesh check;
  if (!toSurfaceMesh<CheckK>(mesh, check))
    return what + " is not a valid polygon mesh (a non-manifold edge, an inconsistently "
                  "oriented triangle, or two vertices rounded to one point)";
  r.closed = CGAL::is_closed(check);
  if (!r.closed) return "check is_closed failed on " + what;
  std::vector<DoubleMesh::Halfedge_index> nmv;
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

// ---------------------------------------------------------------- union

struct Body {
  ExactMesh mesh;
  CGAL::Bbox_3 box;
};

Body pieceBody(const SolidPiece& piece, size_t index, double grid) {
  auto fail = [&](const std::string& why) {
    throw InternalError("unionPieces: piece " + std::to_string(index) + " (material '" +
                        piece.material + "', part '" +
                        (piece.mesh.partNames.empty() ? std::string() : piece.mesh.partNames[0]) +
                        "'): " + why);
  };
  if (piece.mesh.empty()) fail("empty mesh");
  Body b;
  if (!toSurfaceMesh<UnionK>(piece.mesh, b.mesh, grid))
    fail("not a valid polygon mesh (non-manifold or inconsistently oriented triangles)");
  if (!CGAL::is_closed(b.mesh)) fail("not closed");
  if (PMP::does_self_intersect(b.mesh)) fail("self-intersecting");
  if (roundedVolume(b.mesh) <= 0.0) fail("not outward oriented (volume <= 0)");
  b.box = PMP::bbox(b.mesh);
  return b;
}

class Reducer {
 public:
  // Single-threaded on purpose: unioning components on two threads made the MilliSign tag
  // slower (the lazy exact kernel switches to its synchronised paths once a second thread
  // exists) and the triangulation run-dependent (CGAL orders intersecting boxes by address,
  // and per-thread allocation arenas vary). Serial, one program run gives one result.
  // eps: boxes closer than this count as touching; tol: sliver tolerance.
  Reducer(double eps, double tol) : eps_(eps), tol_(tol) {}

  // Union of all bodies (consumed). `what` names the group in error messages.
  Body run(std::vector<Body> bodies, const std::string& what) {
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
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n / 2), sorted.end());
    const size_t hubDegree = std::max<size_t>(8, 4 * sorted[n / 2]);
    std::vector<char> hub(n, 0);
    std::vector<size_t> hubs;
    for (size_t i = 0; i < n; ++i)
      if (degree[i] > hubDegree) {
        hub[i] = 1;
        hubs.push_back(i);
      }
    hubs_ += hubs.size();

    // Connected components of the other bodies.
    std::vector<char> seen(n, 0);
    std::vector<std::vector<size_t>> comps;
    for (size_t s = 0; s < n; ++s) {
      if (hub[s] || seen[s]) continue;
      comps.emplace_back();
      std::vector<size_t> stack = {s};
      seen[s] = 1;
      while (!stack.empty()) {
        const size_t i = stack.back();
        stack.pop_back();
        comps.back().push_back(i);
        for (size_t j : adj[i])
          if (!hub[j] && !seen[j]) {
            seen[j] = 1;
            stack.push_back(j);
          }
      }
    }
    components_ += comps.size();

    // Each component by a spatial tree; the components are disjoint, so their unions are
    // appended into one mesh, which is unioned with the hubs' union.
    Body rest;
    for (size_t c = 0; c < comps.size(); ++c) {
      Body part = tree(bodies, comps[c]);
      if (c == 0)
        rest = std::move(part);
      else
        append(rest, part);
    }
    if (hubs.empty()) return rest;
    Body h = tree(bodies, hubs);
    if (comps.empty()) return h;
    return merge(std::move(h), std::move(rest));
  }

  // Statistics for the debug log.
  std::string summary() const {
    return std::to_string(components_) + " components, " + std::to_string(hubs_) + " hubs, " +
           std::to_string(corefinements_) + " corefinements (" + std::to_string(rounded_) +
           " results rounded, " + std::to_string(corefinements_ - rounded_) + " kept exact), " +
           std::to_string(appends_) + " appends";
  }

 private:
  Body tree(std::vector<Body>& bodies, std::vector<size_t> ids) {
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
    const auto half = static_cast<std::ptrdiff_t>(ids.size() / 2);
    std::nth_element(ids.begin(), ids.begin() + half, ids.end(),
                     [&](size_t a, size_t b) { return centre(a, axis) < centre(b, axis); });
    const std::vector<size_t> left(ids.begin(), ids.begin() + half), right(ids.begin() + half, ids.end());
    return merge(tree(bodies, left), tree(bodies, right));
  }

  void append(Body& a, const Body& b) {
    appends_++;
    CGAL::copy_face_graph(b.mesh, a.mesh);
    a.box += b.box;
  }

  Body merge(Body a, Body b) {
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
      throw InternalError("unionPieces: CGAL corefinement failed for " + what_ + " (meshes of " +
                          std::to_string(fa) + " and " + std::to_string(fb) +
                          " triangles): " + e.what());
    }
    if (!ok)
      throw InternalError("unionPieces: the union of " + what_ +
                          " is not a manifold solid (CGAL corefine_and_compute_union refused "
                          "meshes of " + std::to_string(fa) + " and " + std::to_string(fb) +
                          " triangles: pieces touching along an edge or at a vertex only?)");
    a.mesh.collect_garbage();
    a.box += b.box;
    if (roundInPlace(a.mesh, tol_)) rounded_++;
    return a;
  }

  double eps_, tol_;
  std::string what_;
  size_t corefinements_ = 0, rounded_ = 0, appends_ = 0, components_ = 0, hubs_ = 0;
};

// The final mesh from the (mostly already rounded) union: see step 5 at the top.
Mesh finish(const ExactMesh& exact, double tol, double diag, SolidReport& report) {
  std::string failure;
  std::vector<CGAL::Bbox_3> spots;
  for (int attempt = 1; attempt <= 4; ++attempt) {
    const auto t0 = std::chrono::steady_clock::now();
    const double tolHere = attempt < 4 ? tol : 100 * tol;
    std::vector<ExactMesh::Face_index> exactFaces;
    if (attempt == 2) {
      if (spots.empty() || spots.size() > 2000) continue;
      exactFaces = sliverCandidates(exact, 2 * tol, spots, 1e-8 * diag);
    } else if (attempt >= 3) {
      exactFaces = sliverCandidates(exact, 2 * tolHere, {}, 0.0);
    }
    DoubleMesh rounded;
    if (exactFaces.empty()) {
      rounded = roundAndClean(exact, tolHere);
    } else {
      ExactMesh sm = exact;
      removeSlivers(exactFaces, sm, tolHere);
      rounded = roundAndClean(sm, tolHere);
    }
    Mesh mesh = toMesh(rounded, "solid");
    canonicalOrder(mesh);  // before verify(): the reported volume is summed in this order too
    SolidReport r = report;
    failure = verify(mesh, r);
    log::debug("unionPieces: finishing attempt " + std::to_string(attempt) + " (" +
               std::to_string(exactFaces.size()) + " faces cleaned in exact arithmetic, tol " +
               std::to_string(tolHere * 1e12) + " pm): " + std::to_string(secondsSince(t0)) +
               " s, " + std::to_string(exact.number_of_faces()) + " -> " +
               std::to_string(mesh.numTriangles()) + " triangles" +
               (failure.empty() ? std::string() : "; " + failure));
    if (failure.empty()) {
      report = r;
      return mesh;
    }
    if (attempt == 1) spots = badSpots(rounded);
  }
  throw InternalError("unionPieces: " + failure);
}

}  // namespace

// ---------------------------------------------------------------- public API

Solid unionPiecesInProcess(const std::vector<SolidPiece>& pieces) {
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
  // Only decides corefinement vs. appending: generous is safe.
  const double eps = std::max(1e-12, 1e-7 * diag);
  const double tol = 1e-11 * diag;

  Solid solid;
  std::vector<Body> groupBodies;
  for (size_t g = 0; g < groups.size(); ++g) {
    MaterialVolume mv;
    mv.material = materials[g];
    mv.density = pieces[groups[g][0]].density;
    std::vector<Body> bodies;
    for (size_t i : groups[g]) {
      if (pieces[i].density != mv.density) {
        std::ostringstream os;
        os.precision(17);
        os << "unionPieces: material '" << mv.material << "' has two densities: " << mv.density
           << " and " << pieces[i].density << " kg/m^3 (piece " << i << ")";
        throw InternalError(os.str());
      }
      bodies.push_back(pieceBody(pieces[i], i, grid));
    }
    const auto t0 = std::chrono::steady_clock::now();
    Reducer reducer(eps, tol);
    Body body = reducer.run(std::move(bodies), "material '" + mv.material + "'");
    log::debug("unionPieces: material '" + mv.material + "': " + std::to_string(groups[g].size()) +
               " pieces, " + reducer.summary() + ", " + std::to_string(body.mesh.number_of_faces()) +
               " triangles, " + std::to_string(secondsSince(t0)) + " s");
    mv.volume_m3 = roundedVolume(body.mesh);
    mv.mass_kg = mv.density * mv.volume_m3;
    solid.report.mass_kg += mv.mass_kg;
    solid.report.materials.push_back(mv);
    groupBodies.push_back(std::move(body));
  }
  const auto t0 = std::chrono::steady_clock::now();
  Reducer reducer(eps, tol);
  const Body whole = reducer.run(std::move(groupBodies), "all materials");
  if (groups.size() > 1)
    log::debug("unionPieces: union of the materials: " + reducer.summary() + ", " +
               std::to_string(secondsSince(t0)) + " s");
  solid.mesh = finish(whole.mesh, tol, diag, solid.report);
  return solid;
}

bool cgalIsClosed(const Mesh& m) {
  if (m.empty()) return false;
  const Soup s = toSoup(m);
  if (PMP::is_polygon_soup_a_polygon_mesh(s.polygons)) {
    DoubleMesh sm;
    PMP::polygon_soup_to_polygon_mesh(soupPoints<CheckK>(s), s.polygons, sm);
    return CGAL::is_closed(sm);
  }
  // Not a polygon mesh as given (two bodies sharing a vertex, or a defect).
  return soupIsClosed(s);
}

bool cgalSelfIntersects(const Mesh& m) {
  if (m.empty()) return false;
  Soup s = toSoup(m);
  auto pts = soupPoints<CheckK>(s);
  // A soup that is not a polygon mesh has its non-manifold edges and vertices split: the split
  // copies touch, which counts as an intersection of the triangles concerned.
  if (!PMP::is_polygon_soup_a_polygon_mesh(s.polygons)) PMP::orient_polygon_soup(pts, s.polygons);
  DoubleMesh sm;
  PMP::polygon_soup_to_polygon_mesh(pts, s.polygons, sm);
  return PMP::does_self_intersect(sm);
}

double cgalVolume(const Mesh& m) { return PMP::volume(closedSurfaceMesh(m, "cgalVolume")); }

std::vector<int> cgalSideOfMesh(const Mesh& m, const std::vector<Vec3>& points) {
  const DoubleMesh sm = closedSurfaceMesh(m, "cgalSideOfMesh");
  const CGAL::Side_of_triangle_mesh<DoubleMesh, CheckK> side(sm);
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
