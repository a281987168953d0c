// Bistatic SBR (one-way traces and the reciprocal mean) against an independent PO-PO reference
// on a 90-degree dihedral (tests/em/ipo_reference.h; docs/em.md, "Bistatic reciprocity").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "em/analytic.h"
#include "em/sbr.h"
#include "geometry/generators.h"
#include "ipo_reference.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::em;
using namespace tagforge::geometry;

namespace {
constexpr double kFreq = 10e9;
const double kLambda = 299792458.0 / kFreq;
const double kA = 10 * kLambda, kB = 12 * kLambda;

Direction dir(double theta_deg, double phi_deg) { return {degToRad(theta_deg), degToRad(phi_deg)}; }
double dB(Complex x, Complex ref) { return 10 * std::log10(std::norm(x) / std::norm(ref)); }

struct Pair {
  double ti, pi, to, po;  // deg
};
// In the principal plane (1, 2, 5 deg) and out of it; none on the dihedral's specular cone
// (phi_o = -phi_i, theta_o = theta_i), where the mirror y -> -y makes the one-way trace
// reciprocal by symmetry.
const Pair kPairs[] = {{45.5, 0, 44.5, 0}, {46, 0, 44, 0}, {47.5, 0, 42.5, 0}, {46, 2, 44.5, -1}, {43.5, 1.5, 45.5, 0.5}};
}  // namespace

// Normalisation and physics of the reference: at 45 deg the PO-PO double bounce lies below the
// GO-PO closed form 8 pi a^2 b^2 / lambda^2 by the Fresnel diffraction of the beam between the
// faces (its edges lose field where the second face ends), a deficit that shrinks with size
// (~ sqrt(lambda / a)); measured (lambda/8): VV -1.26, -0.92, -0.65, -0.51 dB at a = b = 5, 10,
// 20, 40 lambda. A wrong normalisation or kernel would miss this band or the trend.
TEST(IpoReference, DihedralPeakBelowGoByEdgeDiffraction) {
  double gap[2][2];
  const double sizes[2] = {10, 20};
  for (int k = 0; k < 2; ++k) {
    const double a = sizes[k] * kLambda;
    const auto r = reference::dihedralIpo({a, a, kFreq, 8}, dir(45, 0), dir(45, 0));
    const double peak = analytic::dihedralPeak(a, a, kLambda);
    gap[k][0] = 10 * std::log10(std::norm(r.total[Pol::VV]) / peak);
    gap[k][1] = 10 * std::log10(std::norm(r.total[Pol::HH]) / peak);
    for (int q = 0; q < 2; ++q) {
      SCOPED_TRACE("a = b = " + std::to_string(sizes[k]) + " lambda, " + (q ? "HH" : "VV") + ": PO-PO - GO = " +
                   std::to_string(gap[k][q]) + " dB");
      EXPECT_LT(gap[k][q], -0.2);
      EXPECT_GT(gap[k][q], -1.5);
    }
  }
  for (int q = 0; q < 2; ++q) EXPECT_GT(gap[1][q], gap[0][q] + 0.1) << "deficit at 20 lambda " << gap[1][q] << " dB, at 10 lambda " << gap[0][q];
}

// Sampling: lambda/8 against lambda/16 (the step used below); measured this session against
// lambda/32: 5e-3 (lambda/8) and 1.2e-3 (lambda/16) in field.
TEST(IpoReference, SamplingConvergence) {
  const Direction i = dir(47.5, 0), o = dir(42.5, 0);
  const auto r8 = reference::dihedralIpo({kA, kB, kFreq, 8}, i, o);
  const auto r16 = reference::dihedralIpo({kA, kB, kFreq, 16}, i, o);
  for (Pol q : {Pol::VV, Pol::HH}) {
    const double e = std::abs(r8.total[q] - r16.total[q]) / std::abs(r16.total[q]);
    EXPECT_LT(e, 0.01) << polName(q) << ": |s| lambda/8 " << std::abs(r8.total[q]) << ", lambda/16 " << std::abs(r16.total[q]);
  }
}

// Bistatic pairs against PO-PO (the table in docs/em.md is this test's output). What the numbers support (docs/em.md, "Bistatic reciprocity"):
//  * PO-PO is reciprocal to <= 0.012 dB (asserted <= 0.05 dB): reciprocity is the right demand;
//  * the one-way trace's defect out of the principal plane (0.11 dB) is far above the
//    reference's (asserted >= 3x);
//  * every SBR estimator differs from PO-PO by 0.2 .. 1.4 dB (the diffraction deficit above),
//    far more than the defect, so the reference cannot rank the mean against the one-way
//    traces at the 0.1 dB level: asserted is only that the mean stays within 1.5 dB of PO-PO
//    where the return is within 20 dB of the monostatic peak.
TEST(SbrBistatic, DihedralAgainstPoPo) {
  const Mesh m = makeDihedral({kA, kB});
  SbrOptions oneWay;
  oneWay.bistatic = BistaticMode::OneWay;
  SbrSolver sbr1(m, oneWay), sbrR(m, {});
  const reference::DihedralIpo p{kA, kB, kFreq, 16};
  const double peak = analytic::dihedralPeak(kA, kB, kLambda);
  double worstRefDefect = 0, worstOneWayDefect = 0;
  std::printf("pair (theta_i phi_i -> theta_o phi_o) pol | PO-PO |s|^2 dBsm | PO-PO defect | SBR fwd - ref | SBR rev^T - ref | "
              "one-way defect | mean - ref (dB)\n");
  for (const Pair& c : kPairs) {
    const Direction i = dir(c.ti, c.pi), o = dir(c.to, c.po);
    const auto refIO = reference::dihedralIpo(p, i, o), refOI = reference::dihedralIpo(p, o, i);
    const auto fwd = sbr1.solve(i, o, {kFreq});
    const auto rev = sbr1.solve(o, i, {kFreq});
    const auto mean = sbrR.solve(i, o, {kFreq});
    for (auto [q, t] : {std::pair{Pol::VV, Pol::VV}, std::pair{Pol::HH, Pol::HH}, std::pair{Pol::VH, Pol::HV}, std::pair{Pol::HV, Pol::VH}}) {
      const Complex ref = refIO.total[q];
      const double defRef = dB(refIO.total[q], refOI.total[t]);
      const double eF = dB(fwd[0][q], ref), eR = dB(rev[0][t], ref), eM = dB(mean[0][q], ref), defOne = dB(fwd[0][q], rev[0][t]);
      if (std::norm(ref) < 1e-6 * peak) continue;  // cross-pol in the principal plane: zero
      char line[256];
      std::snprintf(line, sizeof line, "(%.1f %.1f -> %.1f %.1f) %s | %.3f | %+.3f | %+.3f | %+.3f | %+.3f | %+.3f", c.ti, c.pi, c.to,
                    c.po, polName(q), 10 * std::log10(std::norm(ref)), defRef, eF, eR, defOne, eM);
      std::printf("%s | phase(ref io / ref oi^T) %+.2f deg, phase(fwd / rev^T) %+.2f deg\n", line,
                  radToDeg(std::arg(refIO.total[q] / refOI.total[t])), radToDeg(std::arg(fwd[0][q] / rev[0][t])));
      SCOPED_TRACE(line);
      // The estimator is the mean of the forward trace and the transposed reverse trace.
      EXPECT_LE(std::abs(mean[0][q] - 0.5 * (fwd[0][q] + rev[0][t])), 1e-12 * std::abs(mean[0][q]) + 1e-300);
      if (q == Pol::VH || q == Pol::HV) {
        // Reciprocity in the CONVENTIONS basis carries no sign on the cross-pol terms: PO-PO's
        // s_VH(i -> o) and s_HV(o -> i) agree in phase (measured within 5.3 deg; a sign would
        // show as 180 deg), and so do the one-way traces (measured within 44 deg).
        EXPECT_LT(std::abs(std::arg(refIO.total[q] / refOI.total[t])), degToRad(20));
        EXPECT_LT(std::abs(std::arg(fwd[0][q] / rev[0][t])), degToRad(90));
      }
      if (std::norm(ref) < 0.01 * peak) continue;
      worstRefDefect = std::max(worstRefDefect, std::abs(defRef));
      worstOneWayDefect = std::max(worstOneWayDefect, std::abs(defOne));
      EXPECT_LE(std::abs(defRef), 0.05);
      EXPECT_LE(std::abs(eM), 1.5);
    }
  }
  std::printf("worst defect (returns within 20 dB of the peak): PO-PO %.4f dB, one-way SBR %.4f dB\n", worstRefDefect, worstOneWayDefect);
  EXPECT_GE(worstOneWayDefect, 3 * worstRefDefect);
}
