// Shooting and bouncing rays. Formulation, normalisation and references: docs/em.md.
//
// Per ray tube (launch spacing delta, tube edge vectors a, b with |a| = |b| = delta):
//   at every hit m with incident direction d, unit field E_q (q = V, H transmit), facet normal
//   n_e facing the ray and observer direction s_hat (visible, s_hat . n_e > 0):
//     footprint edges  a_f = a - (n.a)/(n.d) d,  b_f likewise,  A_f = |a_f x b_f| = delta^2 / |n.d|
//     w = s_hat - d,   alpha = w.a_f / 2,   beta = w.b_f / 2
//     s_pq += (-j k / sqrt(pi)) [p_p . (n_e x (d x E_q))] A_f sinc(k alpha) sinc(k beta) e^{-j k L}
//   with L = k_inc . p_1 + sum of segment lengths up to p_m - s_hat . p_m (phase reference: the
//   tag-frame origin), which is the exact PO integral of the tube's parallelogram footprint.
//   Then the ray reflects: d' = d - 2 (n.d) n, E' = 2 (n.E) n - E, a' = a - 2 (n.a) n.
// Bistatic: on the first bounce the polarization factor is the mean of the above and the
//   reversed one, [p_p . (n_e x (d x E_q)) + E_q . (n_e x (-s_hat x p_p))] / 2 (symmetric
//   obliquity: single bounce exactly reciprocal), and by default solve() returns the
//   reciprocal mean of the traces launched from both ends (SbrOptions::bistatic).
#include "em/sbr.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/parallel.h"
#include "em/fastmath.h"

namespace tagforge::em {

namespace {
constexpr size_t kChunkRays = 2048;
const double kInvSqrtPi = 1.0 / std::sqrt(3.14159265358979323846);

struct RayState {
  Vec3 o, d, eV, eH, a, b;
  double L = 0.0;         // phase path so far (m), up to o
  int32_t pending = -1;   // contribution waiting for this ray's trace to prove visibility
};

struct Contribution {
  double amp[4];  // VV, HH, VH, HV geometric factors times footprint area
  double alpha, beta, L;
};
}  // namespace

SbrSolver::SbrSolver(const geometry::Mesh& mesh, SbrOptions options)
    : mesh_(mesh), options_(options), scene_(mesh_) {
  TF_CHECK_GE(options_.rays_per_lambda, 1.0);
  TF_CHECK_GE(options_.max_bounces, 1);
  normals_.resize(mesh.numTriangles());
  planeOffset_.resize(mesh.numTriangles());
  for (size_t t = 0; t < mesh.numTriangles(); ++t) {
    normals_[t] = mesh.triangleNormal(t);
    planeOffset_[t] = normals_[t].dot(mesh.corner(t, 0));
  }
  const auto box = mesh.bbox();
  center_ = box.center();
  radius_ = 0.5 * box.diagonal().norm();
}

SbrSolver::Grid SbrSolver::launchGrid(const Direction& radar, double maxFreq_hz) const {
  Grid g;
  const Vec3 r = directionVector(radar), u = thetaHat(radar), v = phiHat(radar);
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  for (const auto& p : mesh_.vertices) {
    const Vec3 q = p - center_;
    umin = std::min(umin, q.dot(u));
    umax = std::max(umax, q.dot(u));
    vmin = std::min(vmin, q.dot(v));
    vmax = std::max(vmax, q.dot(v));
  }
  const double lambda = 299792458.0 / maxFreq_hz;
  const double target = lambda / options_.rays_per_lambda;
  // Cells tile the projected extent exactly (spacing <= the requested one), so that faces
  // aligned with the extent are covered without a partial column of tubes.
  const double eu = std::max(umax - umin, 1e-12), ev = std::max(vmax - vmin, 1e-12);
  const double nuD = std::ceil(eu / target - 1e-9), nvD = std::ceil(ev / target - 1e-9);
  // The mask and cell list grow with the grid: refuse absurd grids before allocating them.
  if (!(nuD * nvD <= std::min(maxRays_, 4.0e9))) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the ray grid of %.0f x %.0f = %.3g rays for one direction exceeds the limit of %.3g",
                  nuD, nvD, nuD * nvD, std::min(maxRays_, 4.0e9));
    throw InputError("", "",
                     std::string(buf) + " (" + std::to_string(mesh_.numTriangles()) +
                         " triangles); lower --rays-per-lambda or the frequency, check the mesh units, or raise the limit "
                         "with --max-rays (at most 4e9)");
  }
  g.nu = std::max(1, static_cast<int>(nuD));
  g.nv = std::max(1, static_cast<int>(nvD));
  const double su = eu / g.nu, sv = ev / g.nv;
  g.spacing = std::max(su, sv);
  const double back = radius_ * 1.5 + lambda;
  g.origin0 = center_ + (umin + 0.5 * su) * u + (vmin + 0.5 * sv) * v + back * r;
  g.du = su * u;
  g.dv = sv * v;
  // Coverage: a cell is launched when its centre lies within one cell diagonal of a projected
  // triangle. On tags most of the bounding rectangle of the projection is empty (a rotated
  // rectangle fills half of its bounding box), and those rays would only miss.
  const double margin = std::sqrt(su * su + sv * sv);
  const double uc = umin + 0.5 * su, vc = vmin + 0.5 * sv;  // centre of cell (0, 0)
  struct Raster {
    int i0, i1, j0, j1;
    bool degenerate;
    double en[3][3];  // edge lines: n_u, n_v, c with n . p + c <= 0 inside
  };
  std::vector<Raster> tris(mesh_.numTriangles());
  for (size_t t = 0; t < mesh_.numTriangles(); ++t) {
    double pu[3], pv[3];
    for (int k = 0; k < 3; ++k) {
      const Vec3 q = mesh_.corner(t, k) - center_;
      pu[k] = q.dot(u);
      pv[k] = q.dot(v);
    }
    Raster& R = tris[t];
    const double area2 = (pu[1] - pu[0]) * (pv[2] - pv[0]) - (pu[2] - pu[0]) * (pv[1] - pv[0]);
    const double orient = area2 >= 0 ? 1.0 : -1.0;
    // Edge-on triangles (area ~ 0) keep their bounding box plus the margin.
    R.degenerate = std::abs(area2) <= 1e-12 * su * sv;
    for (int k = 0; k < 3; ++k) {
      const int l = (k + 1) % 3;
      const double du = pu[l] - pu[k], dv = pv[l] - pv[k], len = std::hypot(du, dv);
      if (len == 0) {
        R.en[k][0] = R.en[k][1] = 0;
        R.en[k][2] = -1;
        continue;
      }
      R.en[k][0] = orient * dv / len;  // outward normal of a counter-clockwise edge
      R.en[k][1] = -orient * du / len;
      R.en[k][2] = -(R.en[k][0] * pu[k] + R.en[k][1] * pv[k]);
    }
    // Clamped in double before the cast: with a degenerate extent (edge-on, su or sv = 1e-12)
    // the cell index of a far corner overflows int (UBSan float-cast-overflow).
    auto cell = [](double x, int n) { return static_cast<int>(std::clamp(x, -1.0, static_cast<double>(n))); };
    R.i0 = std::max(0, cell(std::floor((std::min({pu[0], pu[1], pu[2]}) - margin - uc) / su), g.nu));
    R.i1 = std::min(g.nu - 1, cell(std::ceil((std::max({pu[0], pu[1], pu[2]}) + margin - uc) / su), g.nu));
    R.j0 = std::max(0, cell(std::floor((std::min({pv[0], pv[1], pv[2]}) - margin - vc) / sv), g.nv));
    R.j1 = std::min(g.nv - 1, cell(std::ceil((std::max({pv[0], pv[1], pv[2]}) + margin - vc) / sv), g.nv));
  }
  // Rows in bands, one band per task; cells are collected per band and joined in band order,
  // so the list (and the ray order) does not depend on the thread count.
  const int bands = std::min(g.nv, 64);
  std::vector<std::vector<uint32_t>> bandCells(bands);
#pragma omp parallel for schedule(dynamic, 1)
  for (int b = 0; b < bands; ++b) {
    const int jb0 = static_cast<int>(static_cast<int64_t>(g.nv) * b / bands);
    const int jb1 = static_cast<int>(static_cast<int64_t>(g.nv) * (b + 1) / bands);
    std::vector<uint8_t> mask(static_cast<size_t>(jb1 - jb0) * static_cast<size_t>(g.nu), 0);
    for (const Raster& R : tris) {
      const int j0 = std::max(R.j0, jb0), j1 = std::min(R.j1, jb1 - 1);
      for (int j = j0; j <= j1; ++j) {
        const double pvj = vc + j * sv;
        uint8_t* row = mask.data() + static_cast<size_t>(j - jb0) * static_cast<size_t>(g.nu);
        for (int i = R.i0; i <= R.i1; ++i) {
          if (row[i]) continue;
          const double pui = uc + i * su;
          bool inside = true;
          if (!R.degenerate)
            for (int k = 0; k < 3 && inside; ++k) inside = R.en[k][0] * pui + R.en[k][1] * pvj + R.en[k][2] <= margin;
          if (inside) row[i] = 1;
        }
      }
    }
    for (size_t m = 0; m < mask.size(); ++m)
      if (mask[m]) bandCells[b].push_back(static_cast<uint32_t>(static_cast<size_t>(jb0) * static_cast<size_t>(g.nu) + m));
  }
  size_t total = 0;
  for (const auto& c : bandCells) total += c.size();
  g.cells.reserve(total);
  for (const auto& c : bandCells) g.cells.insert(g.cells.end(), c.begin(), c.end());
  g.dir = -r;
  return g;
}

std::vector<Amplitudes> SbrSolver::solve(const Direction& radar, const std::optional<Direction>& observer,
                                         const std::vector<double>& freqs, SolveStats* stats) const {
  TF_CHECK(!freqs.empty());
  if (!observer || options_.bistatic == BistaticMode::OneWay) return solveOneWay(radar, observer, freqs, stats);
  // Reciprocal mean (docs/em.md, "Bistatic reciprocity"): the trace launched from the radar and
  // the trace launched from the receiver, s_pq(i -> o) = (s_pq(i -> o) + s_qp(o -> i)) / 2. The
  // V/H vectors of a direction are the same for transmit and receive, so reciprocity carries no
  // sign: the co-pol terms pair with themselves, VH with HV.
  const std::vector<Amplitudes> fwd = solveOneWay(radar, observer, freqs, stats);
  const std::vector<Amplitudes> rev = solveOneWay(*observer, radar, freqs, stats);
  std::vector<Amplitudes> out(freqs.size());
  for (size_t f = 0; f < freqs.size(); ++f) {
    out[f][Pol::VV] = 0.5 * (fwd[f][Pol::VV] + rev[f][Pol::VV]);
    out[f][Pol::HH] = 0.5 * (fwd[f][Pol::HH] + rev[f][Pol::HH]);
    out[f][Pol::VH] = 0.5 * (fwd[f][Pol::VH] + rev[f][Pol::HV]);
    out[f][Pol::HV] = 0.5 * (fwd[f][Pol::HV] + rev[f][Pol::VH]);
  }
  return out;
}

std::vector<Amplitudes> SbrSolver::solveOneWay(const Direction& radar, const std::optional<Direction>& observer,
                                               const std::vector<double>& freqs, SolveStats* stats) const {
  TF_CHECK(!freqs.empty());
  const double fmax = *std::max_element(freqs.begin(), freqs.end());
  const Grid g = launchGrid(radar, fmax);
  const bool bistatic = observer.has_value();
  const Direction obs = observer.value_or(radar);
  const Vec3 kInc = -directionVector(radar);
  const Vec3 sHat = directionVector(obs);
  const Vec3 eV0 = thetaHat(radar), eH0 = phiHat(radar);
  const Vec3 pV = thetaHat(obs), pH = phiHat(obs);
  const size_t nf = freqs.size();
  std::vector<double> ks(nf);
  for (size_t f = 0; f < nf; ++f) ks[f] = wavenumber(freqs[f]);
  const float eps = static_cast<float>(1e-6 * radius_ + 1e-9);

  const size_t nRays = g.cells.size();
  const size_t nChunks = (nRays + kChunkRays - 1) / kChunkRays;
  ChunkResults chunks(nChunks, nf);

  const int threads = options_.threads > 0 ? options_.threads : omp_get_max_threads();
  auto accumulate = [&](std::vector<Amplitudes>& acc, const Contribution& k) {
    for (size_t f = 0; f < nf; ++f) {
      const double kk = ks[f];
      const double mag = kk * kInvSqrtPi * sinc(kk * k.alpha) * sinc(kk * k.beta);
      // (-j) e^{-j k L} = -sin kL - j cos kL
      double sn, cs;
      fastSinCos(kk * k.L, &sn, &cs);
      const Complex phase(-sn * mag, -cs * mag);
      for (int p = 0; p < 4; ++p) acc[f].s[p] += k.amp[p] * phase;
    }
  };
  // First bounce, monostatic: every ray arrives with the same direction, fields and tube, so
  // everything but the hit point depends only on the facet. Tabulate it per facet once
  // (amplitude x sinc factors per frequency, reflected state) when the mesh is not much larger
  // than the ray count.
  struct FirstBounce {
    bool usable = false, visible = false;
    Vec3 dr, eV, eH, a, b;
  };
  const size_t nTri = mesh_.numTriangles();
  const bool tabulate = !bistatic && nTri <= 4 * nRays;
  std::vector<FirstBounce> first(tabulate ? nTri : 0);
  std::vector<double> firstAmp(tabulate ? nTri * nf * 4 : 0);
  if (tabulate) {
    for (size_t t = 0; t < nTri; ++t) {
      const Vec3& n = normals_[t];
      const double nd = n.dot(kInc);
      FirstBounce& fb = first[t];
      if (std::abs(nd) < 1e-12) continue;
      fb.usable = true;
      const Vec3 ne = nd < 0 ? n : Vec3(-n);
      fb.visible = sHat.dot(ne) > 0;
      fb.dr = kInc - 2.0 * nd * n;
      fb.eV = 2.0 * n.dot(eV0) * n - eV0;
      fb.eH = 2.0 * n.dot(eH0) * n - eH0;
      fb.a = g.du - 2.0 * n.dot(g.du) * n;
      fb.b = g.dv - 2.0 * n.dot(g.dv) * n;
      if (!fb.visible) continue;
      const Vec3 af = g.du - (n.dot(g.du) / nd) * kInc, bf = g.dv - (n.dot(g.dv) / nd) * kInc;
      const double area = af.cross(bf).norm();
      const Vec3 w = sHat - kInc;
      const Vec3 jV = ne.cross(kInc.cross(eV0)), jH = ne.cross(kInc.cross(eH0));
      const double amp[4] = {pV.dot(jV) * area, pH.dot(jH) * area, pV.dot(jH) * area, pH.dot(jV) * area};
      const double alpha = 0.5 * w.dot(af), beta = 0.5 * w.dot(bf);
      for (size_t f = 0; f < nf; ++f) {
        const double mag = ks[f] * kInvSqrtPi * sinc(ks[f] * alpha) * sinc(ks[f] * beta);
        for (int q = 0; q < 4; ++q) firstAmp[(t * nf + f) * 4 + q] = amp[q] * mag;
      }
    }
  }
  ParallelErrors errors;
#pragma omp parallel num_threads(threads)
  {
    // Per-thread buffers, reused across chunks (no allocation or page faults in the loop).
    std::vector<RayState> active, next;
    std::vector<RayQuery> queries, occQueries;
    std::vector<RayResult> hits;
    std::vector<Contribution> contribs, pending;
    std::vector<uint8_t> needsTest, occ;
    std::vector<Amplitudes> accLocal;
    active.reserve(kChunkRays);
    next.reserve(kChunkRays);
#pragma omp for schedule(dynamic, 1)
    for (size_t c = 0; c < nChunks; ++c) errors.run([&] {
      const size_t begin = c * kChunkRays, end = std::min(nRays, begin + kChunkRays);
      active.clear();
      pending.clear();
      for (size_t ci = begin; ci < end; ++ci) {
        const uint32_t id = g.cells[ci];
        const int i = static_cast<int>(id % static_cast<uint32_t>(g.nu));
        const int j = static_cast<int>(id / static_cast<uint32_t>(g.nu));
        RayState s;
        s.o = g.origin0 + i * g.du + j * g.dv;
        s.d = g.dir;
        s.eV = eV0;
        s.eH = eH0;
        s.a = g.du;
        s.b = g.dv;
        s.L = kInc.dot(s.o);
        active.push_back(s);
      }
      // Accumulate in thread-local storage and publish once per chunk (no false sharing).
      accLocal.assign(nf, Amplitudes{});
      std::vector<Amplitudes>& acc = accLocal;
      SolveStats st;
      st.rays = end - begin;
      for (int bounce = 1; bounce <= options_.max_bounces && !active.empty(); ++bounce) {
        queries.resize(active.size());
        hits.resize(active.size());
        for (size_t r = 0; r < active.size(); ++r) {
          queries[r].org = active[r].o.cast<float>();
          queries[r].dir = active[r].d.cast<float>();
          queries[r].tnear = bounce == 1 ? 0.0f : eps;
          queries[r].tfar = std::numeric_limits<float>::infinity();
        }
        scene_.intersect(queries.data(), hits.data(), active.size(), bounce == 1);
        contribs.clear();
        needsTest.clear();
        occQueries.clear();
        next.clear();
        for (size_t r = 0; r < active.size(); ++r) {
          const RayState& s = active[r];
          // A contribution that left along s_hat waited for this trace: a miss means the way
          // back to the receiver is clear (the occlusion ray it saves is this very ray).
          if (s.pending >= 0 && hits[r].prim == EmbreeScene::kNoHit) accumulate(acc, pending[static_cast<size_t>(s.pending)]);
          if (hits[r].prim == EmbreeScene::kNoHit) continue;
          const uint32_t prim = hits[r].prim;
          const Vec3& n = normals_[prim];
          if (bounce == 1 && tabulate) {
            const FirstBounce& fb = first[prim];
            if (!fb.usable) continue;
            const double t = std::max(0.0, (planeOffset_[prim] - n.dot(s.o)) / n.dot(s.d));
            const Vec3 p = s.o + t * s.d;
            const double L = s.L + t;
            ++st.ray_bounces;
            if (fb.visible) {
              const double Lk = L - sHat.dot(p);
              const double* amp = &firstAmp[static_cast<size_t>(prim) * nf * 4];
              for (size_t f = 0; f < nf; ++f, amp += 4) {
                double sn, cs;
                fastSinCos(ks[f] * Lk, &sn, &cs);
                const Complex phase(-sn, -cs);  // (-j) e^{-j k L}
                for (int q = 0; q < 4; ++q) acc[f].s[q] += amp[q] * phase;
              }
            }
            if (options_.max_bounces > 1) {
              RayState ns;
              ns.o = p;
              ns.d = fb.dr;
              ns.eV = fb.eV;
              ns.eH = fb.eH;
              ns.a = fb.a;
              ns.b = fb.b;
              ns.L = L;
              next.push_back(ns);
            }
            continue;
          }
          const double nd = n.dot(s.d);
          if (std::abs(nd) < 1e-12) continue;  // exactly grazing: no footprint
          // Double-precision hit on the facet plane (Embree's float t only picks the facet).
          const double t = std::max(0.0, (planeOffset_[prim] - n.dot(s.o)) / nd);
          const Vec3 p = s.o + t * s.d;
          const double L = s.L + t;
          ++st.ray_bounces;
          const Vec3 ne = nd < 0 ? n : Vec3(-n);
          const bool more = bounce < options_.max_bounces;
          const Vec3 dr = s.d - 2.0 * nd * n;
          int32_t deferred = -1;
          if (sHat.dot(ne) > 0) {
            const Vec3 af = s.a - (n.dot(s.a) / nd) * s.d, bf = s.b - (n.dot(s.b) / nd) * s.d;
            const double area = af.cross(bf).norm();
            const Vec3 w = sHat - s.d;
            const Vec3 jV = ne.cross(s.d.cross(s.eV)), jH = ne.cross(s.d.cross(s.eH));
            Contribution k;
            k.amp[0] = pV.dot(jV) * area;
            k.amp[1] = pH.dot(jH) * area;
            k.amp[2] = pV.dot(jH) * area;
            k.amp[3] = pH.dot(jV) * area;
            if (bistatic && bounce == 1) {
              // Symmetric obliquity on the first bounce: the mean of this polarization factor and
              // the one of the reversed path (lit from s_hat by p, observed along -d with E), so
              // that single bounce is exactly reciprocal. Not on later bounces: there the one-sided
              // factor is the PO of the field arriving from the previous bounce (as in PO-PO), and
              // the symmetric one measured no better (docs/em.md). Monostatic: the two are equal.
              const Vec3 rV = ne.cross((-sHat).cross(pV)), rH = ne.cross((-sHat).cross(pH));
              k.amp[0] = 0.5 * (k.amp[0] + s.eV.dot(rV) * area);
              k.amp[1] = 0.5 * (k.amp[1] + s.eH.dot(rH) * area);
              k.amp[2] = 0.5 * (k.amp[2] + s.eH.dot(rV) * area);
              k.amp[3] = 0.5 * (k.amp[3] + s.eV.dot(rH) * area);
            }
            k.alpha = 0.5 * w.dot(af);
            k.beta = 0.5 * w.dot(bf);
            k.L = L - sHat.dot(p);
            const bool test = bistatic || bounce > 1;
            if (!test) {
              contribs.push_back(k);
              needsTest.push_back(0);
            } else if (more && dr.dot(sHat) > 1.0 - 1e-12) {
              deferred = static_cast<int32_t>(pending.size());
              pending.push_back(k);
            } else {
              contribs.push_back(k);
              needsTest.push_back(1);
              RayQuery q;
              q.org = p.cast<float>();
              q.dir = sHat.cast<float>();
              q.tnear = eps;
              q.tfar = std::numeric_limits<float>::infinity();
              occQueries.push_back(q);
            }
          }
          if (more) {
            RayState ns;
            ns.o = p;
            ns.d = dr;
            ns.eV = 2.0 * n.dot(s.eV) * n - s.eV;
            ns.eH = 2.0 * n.dot(s.eH) * n - s.eH;
            ns.a = s.a - 2.0 * n.dot(s.a) * n;
            ns.b = s.b - 2.0 * n.dot(s.b) * n;
            ns.L = L;
            ns.pending = deferred;
            next.push_back(ns);
          }
        }
        if (!occQueries.empty()) {
          occ.resize(occQueries.size());
          scene_.occluded(occQueries.data(), occ.data(), occQueries.size(), false);
          st.occlusion_rays += occQueries.size();
        }
        size_t oi = 0;
        for (size_t q = 0; q < contribs.size(); ++q) {
          if (needsTest[q] && occ[oi++]) continue;
          accumulate(acc, contribs[q]);
        }
        std::swap(active, next);
      }
      chunks.amplitudes[c] = acc;
      chunks.stats[c] = st;
    });
  }
  errors.rethrow();
  return chunks.reduce(stats);
}

}  // namespace tagforge::em
