#pragma once
// Physical optics on triangles.
//
// triangleIntegral: I(q) = \int_T exp(j q . r) dS over a flat triangle T (vertices r0, r1, r2),
// exact for any real vector q: Gordon's closed form (edge sums) where it is well conditioned,
// and a Taylor-series branch where |q_t| * size is small or the edge terms cancel (the branch
// where the widely copied POFACETS code has its recurrence bug, using the order n where the
// loop index belongs). Both branches are tested against brute-force quadrature.
//
// poFacetAmplitude: the PO scattering amplitude (CONVENTIONS normalisation) of one PEC
// triangle lit from direction k_inc by a unit field along e_inc, observed along s_hat, received
// along p_rec:  s = (-j k / sqrt(pi)) * p_rec . [n x (k_inc x e_inc)] * I(q), q = k (s_hat - k_inc):
// the phase of each point is exp(-j k (k_inc - s_hat) . r) = exp(j q . r):
// path from the incident reference plane to r and back out to the observer's plane.
// For normal incidence on a flat plate of area A this gives |s|^2 = 4 pi A^2 / lambda^2.
#include "em/types.h"

namespace tagforge::em {

// Exact \int_T exp(j q . r) dS.
Complex triangleIntegral(const Vec3& r0, const Vec3& r1, const Vec3& r2, const Vec3& q);
// The two branches, exposed for tests (each valid everywhere, but each is accurate only in its
// own regime; triangleIntegral picks).
Complex triangleIntegralClosedForm(const Vec3& r0, const Vec3& r1, const Vec3& r2, const Vec3& q);
Complex triangleIntegralSeries(const Vec3& r0, const Vec3& r1, const Vec3& r2, const Vec3& q, int terms = 0);

// PO amplitude of one lit PEC facet with normal n (unit, toward the incident side):
// k = wavenumber, kInc = unit propagation direction of the incident wave, eInc = unit incident
// polarization (perpendicular to kInc), sHat = unit direction to the observer, pRec = receive
// polarization (perpendicular to sHat). The incident phase reference is the origin.
Complex poFacetAmplitude(const Vec3& r0, const Vec3& r1, const Vec3& r2, const Vec3& n, double k, const Vec3& kInc,
                         const Vec3& eInc, const Vec3& sHat, const Vec3& pRec);

}  // namespace tagforge::em
