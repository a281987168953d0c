#include "em/po_solver.h"

#include <omp.h>

#include "core/error.h"
#include "core/parallel.h"
#include "em/po.h"

namespace tagforge::em {

namespace {
constexpr size_t kChunkFacets = 1024;
}

PoSolver::PoSolver(const geometry::Mesh& mesh, PoOptions options)
    : facets_(options.facet_size > 0 ? mesh.subdivided(options.facet_size) : mesh), options_(options), scene_(mesh) {
  normals_.resize(facets_.numTriangles());
  for (size_t t = 0; t < facets_.numTriangles(); ++t) normals_[t] = facets_.triangleNormal(t);
  eps_ = 1e-6 * mesh.bbox().diagonal().norm() + 1e-9;
}

std::vector<Amplitudes> PoSolver::solve(const Direction& radar, const std::optional<Direction>& observer,
                                        const std::vector<double>& freqs, SolveStats* stats) const {
  TF_CHECK(!freqs.empty());
  const Direction obs = observer.value_or(radar);
  const Vec3 rHat = directionVector(radar), sHat = directionVector(obs), kInc = -rHat;
  const Vec3 eV = thetaHat(radar), eH = phiHat(radar), pV = thetaHat(obs), pH = phiHat(obs);
  const bool bistatic = observer.has_value();
  const size_t nf = freqs.size(), nt = facets_.numTriangles();
  const size_t nChunks = (nt + kChunkFacets - 1) / kChunkFacets;
  ChunkResults chunks(nChunks, nf);
  const int threads = options_.threads > 0 ? options_.threads : omp_get_max_threads();
  ParallelErrors errors;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (size_t c = 0; c < nChunks; ++c) errors.run([&] {
    const size_t begin = c * kChunkFacets, end = std::min(nt, begin + kChunkFacets);
    std::vector<uint32_t> lit;
    std::vector<RayQuery> q;
    for (size_t t = begin; t < end; ++t) {
      const Vec3& n = normals_[t];
      const double nr = n.dot(rHat);
      if (nr == 0.0) continue;
      // Two-sided metal: the face toward the radar is lit; the observer must see that face.
      if (sHat.dot(nr > 0 ? n : Vec3(-n)) <= 0) continue;
      lit.push_back(static_cast<uint32_t>(t));
    }
    // Shadowing: an occlusion ray from the centroid toward the radar (and the observer).
    const int tests = bistatic ? 2 : 1;
    q.resize(lit.size() * tests);
    for (size_t i = 0; i < lit.size(); ++i) {
      const Vec3 ctr = facets_.triangleCentroid(lit[i]);
      for (int k = 0; k < tests; ++k) {
        RayQuery& r = q[i * tests + k];
        r.org = ctr.cast<float>();
        r.dir = (k == 0 ? rHat : sHat).cast<float>();
        r.tnear = static_cast<float>(eps_);
        r.tfar = std::numeric_limits<float>::infinity();
      }
    }
    std::vector<Amplitudes> local(nf);
    std::vector<uint8_t> occ(q.size());
    if (!q.empty()) scene_.occluded(q.data(), occ.data(), q.size(), false);
    SolveStats st;  // local: adjacent chunkStats entries would share a cache line
    st.occlusion_rays += q.size();
    for (size_t i = 0; i < lit.size(); ++i) {
      bool shadowed = false;
      for (int k = 0; k < tests; ++k) shadowed = shadowed || occ[i * tests + k];
      if (shadowed) continue;
      const uint32_t t = lit[i];
      ++st.rays;
      const Vec3 n = normals_[t].dot(rHat) > 0 ? normals_[t] : Vec3(-normals_[t]);
      const Vec3 a = facets_.corner(t, 0), b = facets_.corner(t, 1), cc = facets_.corner(t, 2);
      for (size_t f = 0; f < nf; ++f) {
        const double k = wavenumber(freqs[f]);
        Amplitudes& acc = local[f];
        acc[Pol::VV] += poFacetAmplitude(a, b, cc, n, k, kInc, eV, sHat, pV);
        acc[Pol::HH] += poFacetAmplitude(a, b, cc, n, k, kInc, eH, sHat, pH);
        acc[Pol::VH] += poFacetAmplitude(a, b, cc, n, k, kInc, eH, sHat, pV);
        acc[Pol::HV] += poFacetAmplitude(a, b, cc, n, k, kInc, eV, sHat, pH);
      }
    }
    chunks.amplitudes[c] = local;
    chunks.stats[c] = st;
  });
  errors.rethrow();
  return chunks.reduce(stats);
}

}  // namespace tagforge::em
