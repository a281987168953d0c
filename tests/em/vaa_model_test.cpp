// Van Atta array model (em/vaa_model.h) against hand calculations and Hawkeye (docs/em-vaa.md).
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "core/units.h"
#include "em/analytic.h"
#include "em/po_solver.h"
#include "em/vaa_model.h"
#include "geometry/spec.h"
#include "geometry/vaa_tag.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::em;
using geometry::VaaTagParams;

namespace {
constexpr double kC0 = 299792458.0;
constexpr double kPiT = 3.14159265358979323846;
constexpr double kF0 = 24.125e9;

VaaTagParams hawkeye() {
  const auto spec = geometry::loadSpec(std::string(TAGFORGE_SOURCE_DIR) + "/examples/hawkeye_vaa_4x4.json");
  return std::get<VaaTagParams>(spec.shape);
}

VaaOptions ideal(double gain) {
  VaaOptions o;
  o.pattern = VaaPattern::Isotropic;
  o.isotropic_gain = gain;
  o.ground_taper = 0.0;
  o.cap_cell_aperture = false;
  o.line_loss = false;
  o.mismatch = false;
  return o;
}

Complex amp(const Solver& s, double th_deg, double ph_deg, Pol p, double f = kF0) {
  return s.solve({degToRad(th_deg), degToRad(ph_deg)}, std::nullopt, {f})[0][p];
}
double sigma(const Solver& s, double th_deg, double ph_deg, Pol p, double f = kF0) {
  return std::norm(amp(s, th_deg, ph_deg, p, f));
}

// PO of a flat rectangular PEC plate (size ax along x, ay along y) in a principal cut
// (phi = 0: along x, phi = 90: along y), both co-polarizations.
double platePo(double ax, double ay, double f, double th_deg, double ph_deg) {
  const double lambda = kC0 / f, k = 2 * kPiT / lambda, th = degToRad(th_deg);
  const double a = std::abs(std::cos(degToRad(ph_deg))) > 0.5 ? ax : ay;
  const double s = analytic::sinc(k * a * std::sin(th));
  return analytic::plateNormal(ax * ay, lambda) * std::cos(th) * std::cos(th) * s * s;
}

// Fig. 4 style mean gain of the VAA over the equal-sized plate in one cut: the mean over
// |theta| in [lo, hi] (0.5 deg steps, both sides) of 10 log10(sigma_vaa / sigma_plate_envelope)
// and, for information, the ratio of the linear means.
struct CutGain {
  double meanDbEnvelope = 0, ratioOfMeansDb = 0, meanDbRaw = 0;
};
// s: any solver of the tag; ax, ay: the board (the equal-sized plate).
CutGain cutGain(const Solver& s, double ax, double ay, double ph_deg, Pol p, double lo, double hi, double step = 0.5) {
  const double lambda = kC0 / kF0, k = 2 * kPiT / lambda;
  const double a = std::abs(std::cos(degToRad(ph_deg))) > 0.5 ? ax : ay;
  double sumDb = 0, sumRaw = 0, sv = 0, sp = 0;
  int n = 0;
  for (int side : {-1, 1})
    for (double th = lo; th <= hi + 1e-9; th += step) {
      const double t = side * th;
      const double phi = t < 0 ? ph_deg + 180 : ph_deg;
      const double vaa = sigma(s, std::abs(t), phi, p);
      const double plate = platePo(ax, ay, kF0, std::abs(t), phi);
      // sidelobe envelope of the plate: sinc^2 -> 1 / (2 x^2) (mean of sin^2 = 1/2)
      const double x = k * a * std::sin(degToRad(th));
      const double env = analytic::plateNormal(ax * ay, lambda) * std::pow(std::cos(degToRad(th)), 2) / (2 * x * x);
      sumDb += 10 * std::log10(vaa / env);
      sumRaw += 10 * std::log10(vaa / plate);
      sv += vaa;
      sp += plate;
      ++n;
    }
  return {sumDb / n, 10 * std::log10(sv / sp), sumRaw / n};
}
CutGain cutGain(const VaaSolver& s, double ph_deg, Pol p, double lo, double hi, double step = 0.5) {
  return cutGain(s, s.boardWidth(), s.boardHeight(), ph_deg, p, lo, hi, step);
}

// Full 10 dB beamwidth of the monostatic response in a cut (deg), scanning out from broadside.
// coarse > 0: scan in coarse steps, then refine the last coarse interval in `step`s (for slow
// solvers; a dip narrower than `coarse` before the crossing is missed).
double beamwidth10(const Solver& s, double ph_deg, Pol p, double step = 0.05, double coarse = 0.0) {
  const double peak = sigma(s, 0, ph_deg, p);
  double w = 0;
  for (double side : {ph_deg, ph_deg + 180}) {
    double th = 0;
    if (coarse > 0) {
      while (th < 90 && sigma(s, th, side, p) >= 0.1 * peak) th += coarse;
      th = std::max(0.0, th - coarse);
    }
    while (th < 90 && sigma(s, th, side, p) >= 0.1 * peak) th += step;
    w += th;
  }
  return w;
}

std::string describe(const VaaTagParams& p, double f) {
  std::ostringstream os;
  os << p.n << "x" << p.m << " VAA at " << f * 1e-9 << " GHz";
  return os.str();
}

VaaTagParams array(int n, int m) {
  VaaTagParams p;
  p.n = n;
  p.m = m;
  return p;
}

// A stand-in structural solver: the same amplitude for every input.
class ConstSolver : public Solver {
 public:
  explicit ConstSolver(Complex v) : v_(v) {}
  std::vector<Amplitudes> solve(const Direction&, const std::optional<Direction>&, const std::vector<double>& f,
                                SolveStats* = nullptr) const override {
    Amplitudes a;
    for (auto& x : a.s) x = v_;
    return std::vector<Amplitudes>(f.size(), a);
  }
  std::string method() const override { return "const"; }

 private:
  Complex v_;
};

void expectComplexNear(Complex actual, Complex expected, double relTol, const std::string& what) {
  EXPECT_LE(std::abs(actual - expected), relTol * std::abs(expected))
      << what << ": actual " << actual << " vs expected " << expected << " (|diff| " << std::abs(actual - expected)
      << ", tolerance " << relTol << " relative)";
}
}  // namespace

// (1) 2 elements, lossless, matched, isotropic gain G: s = lambda/sqrt(4 pi) G T
// (exp(jk(r_r.x1 + r_o.x2)) + exp(jk(r_r.x2 + r_o.x1))), T = exp(-j beta L).
TEST(VaaHandCalc, TwoElementMonostaticAndBistatic) {
  const double g = 2.0;
  VaaSolver s(array(1, 2), ideal(g));
  const auto& L = s.layout();
  ASSERT_EQ(L.pairs.size(), 1u);
  const double lambda = kC0 / kF0, k = 2 * kPiT / lambda;
  const Complex t = std::exp(Complex(0, -s.lineBeta(kF0) * L.pairs[0].line_length));
  const Eigen::Vector2d a = L.elementCentre(0, 0), b = L.elementCentre(0, 1);
  const Vec3 x1(a.x(), a.y(), 0), x2(b.x(), b.y(), 0);
  // The antenna phase reference A (|A| = 1, docs/em-vaa.md) multiplies the whole antenna mode.
  const Complex c = lambda / std::sqrt(4 * kPiT) * s.antennaPhase(kF0);
  EXPECT_NEAR(std::abs(s.antennaPhase(kF0)), 1.0, 1e-12);
  // Monostatic in the xz-plane (the isotropic element is y-polarised: H there), any angle.
  for (double th : {0.0, 20.0, 55.0}) {
    const Complex expect = c * g * 2.0 * t;
    expectComplexNear(amp(s, th, 0, Pol::HH), expect, 1e-9, "2-element monostatic HH at theta " + std::to_string(th));
    EXPECT_LT(std::abs(amp(s, th, 0, Pol::VV)), 1e-12 * std::abs(expect));
  }
  // Monostatic in the yz-plane (the array axis): still retro-directive, V there.
  expectComplexNear(amp(s, 40, 90, Pol::VV), c * g * 2.0 * t, 1e-9, "2-element monostatic VV at theta 40 phi 90");
  // Bistatic: radar (30, 0) transmitting H, observer (40, 90) receiving V.
  const Direction rad{degToRad(30), 0}, obs{degToRad(40), degToRad(90)};
  const Vec3 rr = directionVector(rad), ro = directionVector(obs);
  const Complex expect = c * g * t *
                         (std::exp(Complex(0, k * (rr.dot(x1) + ro.dot(x2)))) + std::exp(Complex(0, k * (rr.dot(x2) + ro.dot(x1)))));
  const auto got = s.solve(rad, obs, {kF0})[0][Pol::VH];
  expectComplexNear(got, expect, 1e-9, "2-element bistatic VH, radar (30, 0), observer (40, 90)");
}

// (1) N elements: monostatic sigma = (N G lambda)^2 / (4 pi) at every angle (retro-directive),
// so the peak scales with N^2.
TEST(VaaHandCalc, NElementPeakScalesAsNSquared) {
  const double g = 3.0, lambda = kC0 / kF0;
  double sigma2 = 0;
  for (auto [n, m] : {std::pair{1, 2}, {2, 2}, {4, 4}, {6, 4}, {3, 6}}) {
    VaaSolver s(array(n, m), ideal(g));
    const int N = n * m;
    const double expect = std::pow(N * g * lambda, 2) / (4 * kPiT);
    for (auto [th, ph, pol] : {std::tuple{0.0, 0.0, Pol::HH}, {35.0, 0.0, Pol::HH}, {60.0, 180.0, Pol::HH},
                               {35.0, 90.0, Pol::VV}, {50.0, 270.0, Pol::VV}}) {
      SCOPED_TRACE(describe(s.layout().params, kF0) + " theta " + std::to_string(th) + " phi " + std::to_string(ph));
      EXPECT_NEAR_REL(sigma(s, th, ph, pol), expect, 1e-9);
    }
    if (N == 2) sigma2 = sigma(s, 0, 0, Pol::HH);
    EXPECT_NEAR_REL(sigma(s, 0, 0, Pol::HH) / sigma2, double(N * N) / 4.0, 1e-9) << describe(s.layout().params, kF0);
  }
}

// (2) Retro-directivity: the Hawkeye tag's monostatic return stays within a few dB of its peak
// out to 30 deg in both cuts, where the equal-sized plate is down by more than 20 dB (30..40 deg).
TEST(VaaRetro, WideAngleVersusPlate) {
  VaaSolver s(hawkeye());
  const double ax = s.boardWidth(), ay = s.boardHeight();
  for (auto [ph, pol] : {std::pair{0.0, Pol::HH}, {90.0, Pol::VV}}) {
    const double peak = sigma(s, 0, ph, pol);
    const double platePeak = platePo(ax, ay, kF0, 0, ph);
    double plateMax = 0;
    for (double th = 30; th <= 40 + 1e-9; th += 0.1) plateMax = std::max(plateMax, platePo(ax, ay, kF0, th, ph));
    for (double th = 0; th <= 30 + 1e-9; th += 5) {
      SCOPED_TRACE("phi " + std::to_string(ph) + " theta " + std::to_string(th));
      EXPECT_GT(sigma(s, th, ph, pol), peak * std::pow(10.0, -0.4));  // within 4 dB
    }
    EXPECT_LT(plateMax, platePeak * 1e-2) << "plate over theta 30..40 deg, phi " << ph;
    EXPECT_GT(sigma(s, 40, ph, pol), peak * std::pow(10.0, -0.8)) << "phi " << ph;  // within 8 dB at 40 deg
  }
}

// (3) Hawkeye Fig. 4: mean gain over the equal-sized flat plate. Definition (docs/em-vaa.md):
// mean over theta in [-60, -10] and [10, 60] deg (0.05 deg steps) of 10 log10(sigma_vaa / sigma_plate),
// monostatic co-pol, azimuth cut = xz-plane (H-plane of the patches, HH), elevation cut =
// yz-plane (E-plane, VV); the plate is the PO pattern of the board-sized PEC plate. The
// reported number is the mean of the two cuts.
TEST(VaaHawkeye, MeanGainOverPlate) {
  VaaSolver s(hawkeye());
  const auto az = cutGain(s, 0, Pol::HH, 10, 60, 0.05);
  const auto el = cutGain(s, 90, Pol::VV, 10, 60, 0.05);
  const double mean = 0.5 * (az.meanDbRaw + el.meanDbRaw);
  std::cout << "[ VaaHawkeye ] mean gain over plate, |theta| 10..60 deg: azimuth " << az.meanDbRaw
            << " dB, elevation " << el.meanDbRaw << " dB, mean " << mean << " dB (Hawkeye: 17.2 dB); "
            << "against the plate's sidelobe envelope: " << az.meanDbEnvelope << " / " << el.meanDbEnvelope
            << " dB; ratio of linear means: " << az.ratioOfMeansDb << " / " << el.ratioOfMeansDb << " dB\n";
  // The dB mean integrates a log singularity at the plate's nulls (integrable): it converges
  // with the step; 0.5 deg steps are within 0.3 dB.
  const double coarse =
      0.5 * (cutGain(s, 0, Pol::HH, 10, 60, 0.5).meanDbRaw + cutGain(s, 90, Pol::VV, 10, 60, 0.5).meanDbRaw);
  std::cout << "[ VaaHawkeye ] same with 0.5 deg steps: " << coarse << " dB\n";
  EXPECT_NEAR(coarse, mean, 0.3);
  EXPECT_GE(mean, 14.0) << "azimuth " << az.meanDbRaw << " dB, elevation " << el.meanDbRaw << " dB";
  EXPECT_LE(mean, 20.0) << "azimuth " << az.meanDbRaw << " dB, elevation " << el.meanDbRaw << " dB";
}

// (3) 10 dB beamwidths of the monostatic co-pol response: Hawkeye 90 deg (azimuth) and 140 deg (elevation).
TEST(VaaHawkeye, TenDbBeamwidths) {
  VaaSolver s(hawkeye());
  const double az = beamwidth10(s, 0, Pol::HH), el = beamwidth10(s, 90, Pol::VV);
  std::cout << "[ VaaHawkeye ] 10 dB beamwidth azimuth " << az << " deg, elevation " << el << " deg\n";
  EXPECT_NEAR(az, 90.0, 20.0) << "azimuth (xz-plane, HH) 10 dB beamwidth";
  EXPECT_NEAR(el, 140.0, 20.0) << "elevation (yz-plane, VV) 10 dB beamwidth";
}

// (4) A 9 lambda_g spread across the 250 MHz band: the phase of the longest line relative to the
// shortest moves by 360 * 9 * (125 MHz / 24.125 GHz) = 16.79 deg at the band edge (Hawkeye: 16.9);
// two equal groups of pairs 16.79 deg apart lose 20 log10 cos(8.39 deg) = 0.094 dB of power
// (Hawkeye's 0.05 dB is 10 log10 of that factor, see docs/em-vaa.md).
TEST(VaaLines, NineLambdaGSpreadPhaseMisalignment) {
  VaaSolver s(hawkeye(), ideal(1.0));
  const double lg = s.layout().params.lambda_g, edge = kF0 + 125e6;
  const double dphi = (s.lineBeta(edge) - s.lineBeta(kF0)) * 9 * lg * 180 / kPiT;
  EXPECT_NEAR_REL(dphi, 360.0 * 9 * 125e6 / kF0, 1e-9);
  EXPECT_NEAR(dphi, 16.9, 0.2) << "phase misalignment at the band edge (deg)";
  const double lossDb = -20 * std::log10(std::cos(0.5 * dphi * kPiT / 180));
  EXPECT_NEAR(lossDb, 0.094, 0.002);
  EXPECT_NEAR(0.5 * lossDb, 0.05, 0.005) << "Hawkeye's 0.05 dB (10 log10 of the amplitude factor)";
  // The solver's own array loss for the Hawkeye table (spread 6 lambda_g) at the band edge,
  // isotropic lossless elements: |sum T_k|^2 / (sum |T_k|)^2 against the hand sum.
  const auto& pairs = s.layout().pairs;
  Complex hand(0, 0);
  for (const auto& p : pairs) hand += std::exp(Complex(0, -s.lineBeta(edge) * p.line_length));
  const double handLoss = std::norm(hand) / std::pow(double(pairs.size()), 2);
  const double lambda0 = kC0 / kF0, lambda1 = kC0 / edge;
  const double ratio = sigma(s, 0, 0, Pol::HH, edge) / sigma(s, 0, 0, Pol::HH, kF0) * std::pow(lambda0 / lambda1, 2);
  EXPECT_NEAR_REL(ratio, handLoss, 1e-9);
  std::cout << "[ VaaLines ] 9 lambda_g: " << dphi << " deg, " << lossDb << " dB (two groups); Hawkeye table at "
            << edge * 1e-9 << " GHz: " << -10 * std::log10(ratio) << " dB\n";
  // With Kirschning-Jansen dispersion the phase slope is the group delay: larger.
  VaaOptions o = ideal(1.0);
  o.dispersion = VaaDispersion::KirschningJansen;
  VaaSolver sd(hawkeye(), o);
  EXPECT_NEAR_REL(sd.lineBeta(kF0), s.lineBeta(kF0), 1e-12);  // calibrated to lambda_g at the design frequency
  const double dphiKj = (sd.lineBeta(edge) - sd.lineBeta(kF0)) * 9 * lg * 180 / kPiT;
  std::cout << "[ VaaLines ] with Kirschning-Jansen dispersion: " << dphiKj << " deg\n";
  EXPECT_GT(dphiKj, dphi);
  EXPECT_LT(dphiKj, 1.3 * dphi);
}

// Line loss formulas (Pozar Eqs. 3.198, 3.199) and the pair transmission.
TEST(VaaLines, LossFormulasAndTransmission) {
  VaaSolver s(hawkeye());
  const auto& p = s.layout().params;
  const double ee = std::pow(kC0 / (kF0 * p.lambda_g), 2), k0 = 2 * kPiT * kF0 / kC0;
  const double ad = k0 * p.permittivity * (ee - 1) * p.loss_tangent / (2 * std::sqrt(ee) * (p.permittivity - 1));
  const double sigmaCu = 5.8e7, mu0 = 4e-7 * kPiT;
  const double skin = std::sqrt(2 / (2 * kPiT * kF0 * mu0 * sigmaCu));
  const double ac = 1 / (sigmaCu * skin) / (p.line_impedance * p.line_width);
  EXPECT_NEAR_REL(s.dielectricAttenuation(kF0), ad, 1e-12);
  EXPECT_NEAR_REL(s.conductorAttenuation(kF0), ac, 1e-12);
  EXPECT_NEAR_REL(skin, 0.4255e-6, 1e-3);  // copper at 24.125 GHz: 0.4255 um
  for (size_t k = 0; k < s.layout().pairs.size(); ++k) {
    const double len = s.layout().pairs[k].line_length;
    EXPECT_NEAR_REL(std::abs(s.lineTransmission(k, kF0)), std::exp(-(ad + ac) * len), 1e-12) << "pair " << k;
  }
}

// Mismatch: parallel RLC with the design Q; matched at the design frequency, |Gamma| = 1/sqrt(5)
// where Q (f/f0 - f0/f) = 1.
TEST(VaaMismatch, ResonantFit) {
  VaaSolver s(hawkeye());
  const double q = s.qFactor();
  EXPECT_NEAR(q, 16.9, 1.0);  // Jackson's VSWR-2 bandwidth for the Hawkeye patch: 4.2 %
  EXPECT_LT(std::abs(s.elementReflection(kF0)), 1e-12);
  const double x = 1.0 / q;  // f/f0 - f0/f = x
  const double f = kF0 * (x + std::sqrt(x * x + 4)) / 2;
  EXPECT_NEAR_REL(std::abs(s.elementReflection(f)), 1 / std::sqrt(5.0), 1e-9);
  // Hawkeye's measured S11 < -10 dB over 24.0 .. 24.25 GHz.
  for (double fe : {24.0e9, 24.25e9}) EXPECT_LT(20 * std::log10(std::abs(s.elementReflection(fe))), -10.0) << fe;
}

// (5) Modulator: state 1 multiplies the antenna mode by -1 and its insertion loss; the
// structural part (the given solver plus the short-to-matched self term) is unchanged.
TEST(VaaModulator, StateOneFlipsSignWithInsertionLoss) {
  const Complex st(1e-3, -2e-3);
  const ConstSolver structural(st);
  VaaOptions o0, o1;
  o0.modulator_loss_db = o1.modulator_loss_db = {0.0, 1.17};
  o1.modulator_state = 1;
  VaaSolver s0(hawkeye(), o0, &structural), s1(hawkeye(), o1, &structural);
  const double il = std::pow(10.0, -1.17 / 20);
  int checked = 0;
  for (auto [th, ph] : {std::pair{0.0, 0.0}, {30.0, 0.0}, {45.0, 90.0}, {25.0, 45.0}})
    for (Pol p : kAllPols) {
      const Direction d{degToRad(th), degToRad(ph)};
      const Complex c0 = s0.shortToMatched(d, std::nullopt, {kF0})[0][p];
      const Complex c1 = s1.shortToMatched(d, std::nullopt, {kF0})[0][p];
      EXPECT_EQ(c0, c1) << "the self term does not depend on the modulator state";
      const Complex a0 = amp(s0, th, ph, p) - st - c0;
      const Complex a1 = amp(s1, th, ph, p) - st - c1;
      if (std::abs(a0) < 1e-9) continue;
      ++checked;
      expectComplexNear(a1, -il * a0, 1e-9,
                        std::string("state 1 vs state 0, pol ") + polName(p) + " theta " + std::to_string(th) +
                            " phi " + std::to_string(ph));
    }
  EXPECT_GE(checked, 6);
}

// (6) A Van Atta array never beats the flat plate of the same aperture at broadside.
TEST(VaaPlate, NeverBeatsPlateAtBroadside) {
  VaaSolver s(hawkeye());
  for (double f : {23.5e9, 24.0e9, 24.125e9, 24.25e9, 25.0e9}) {
    const double plate = platePo(s.boardWidth(), s.boardHeight(), f, 0, 0);
    for (Pol p : {Pol::VV, Pol::HH}) EXPECT_LT(sigma(s, 0, 0, p, f), plate) << describe(s.layout().params, f);
  }
  // Even with absurd element gain the cell-aperture cap holds the broadside value at
  // 4 pi (N A_cell)^2 / lambda^2 <= the plate of the board (which contains the cells).
  for (auto [n, m] : {std::pair{1, 2}, {2, 2}, {4, 4}, {8, 2}}) {
    VaaOptions o = ideal(100.0);
    o.cap_cell_aperture = true;
    VaaSolver sa(array(n, m), o);
    const double lambda = kC0 / kF0, a = n * m * sa.cellArea();
    const double capped = analytic::plateNormal(a, lambda);
    EXPECT_NEAR_REL(sigma(sa, 0, 0, Pol::HH), capped, 1e-9) << describe(sa.layout().params, kF0);
    EXPECT_LE(capped, platePo(sa.boardWidth(), sa.boardHeight(), kF0, 0, 0)) << describe(sa.layout().params, kF0);
  }
}

// Polarization: co-pol only in the principal cuts; off them the y-polarised patch gives
// cross-pol, and the monostatic matrix is symmetric (reciprocity).
TEST(VaaPolarization, PrincipalCutsAndReciprocity) {
  VaaSolver s(hawkeye());
  const double co = sigma(s, 30, 0, Pol::HH);
  EXPECT_LT(sigma(s, 30, 0, Pol::VV), 1e-20 * co);
  EXPECT_LT(sigma(s, 30, 0, Pol::VH), 1e-20 * co);
  EXPECT_LT(sigma(s, 30, 90, Pol::HH), 1e-20 * co);
  const Complex vh = amp(s, 30, 45, Pol::VH), hv = amp(s, 30, 45, Pol::HV);
  EXPECT_GT(std::abs(vh), 0.1 * std::abs(amp(s, 30, 45, Pol::HH)));
  expectComplexNear(vh, hv, 1e-12, "monostatic VH vs HV at (30, 45)");
  // Below the horizon (behind the ground plane) the antenna mode is zero.
  EXPECT_EQ(sigma(s, 120, 0, Pol::HH), 0.0);
}

// The structural part is added coherently: as given (structural_shorted = false), or, by default,
// with the short-to-matched self term -Gamma_sc s_self.
TEST(VaaStructural, AddedCoherently) {
  const Complex st(0.01, 0.02);
  const ConstSolver structural(st);
  VaaOptions asGiven;
  asGiven.structural_shorted = false;
  VaaSolver a(hawkeye()), b(hawkeye(), asGiven, &structural), c(hawkeye(), {}, &structural);
  const Direction d{degToRad(20), degToRad(10)};
  const auto corr = c.shortToMatched(d, std::nullopt, {kF0})[0];
  for (Pol p : kAllPols) {
    expectComplexNear(amp(b, 20, 10, p), amp(a, 20, 10, p) + st, 1e-12, polName(p));
    expectComplexNear(amp(c, 20, 10, p), amp(a, 20, 10, p) + st + corr[p], 1e-12, polName(p));
  }
  EXPECT_GT(std::abs(corr[Pol::HH]), 1e-3);
  EXPECT_EQ(b.method(), "vaa");
}

// (b), (c) Structural mode from PO of the tag's metal (ground at z = -h, patches and lines at
// z = 0; ports shorted) plus the short-to-matched self term: the Fig. 4 mean gain (same definition
// as above, |theta| 10..60 deg in both cuts, 0.5 deg steps here: 0.05 deg steps give 17.10 dB,
// docs/em-vaa.md) and the 10 dB beamwidths (1 deg scan refined to 0.05 deg), next to the broadside values.
TEST(VaaHawkeye, MeanGainWithPoStructuralMode) {
  const auto params = hawkeye();
  const PoSolver po(geometry::makeVaaTag(params), PoOptions{kC0 / kF0 / 8, 1});
  VaaSolver s(params, {}, &po), a(params);
  const auto az = cutGain(s, 0, Pol::HH, 10, 60);
  const auto el = cutGain(s, 90, Pol::VV, 10, 60);
  const double mean = 0.5 * (az.meanDbRaw + el.meanDbRaw);
  const double plate = platePo(s.boardWidth(), s.boardHeight(), kF0, 0, 0);
  const double bwAz = beamwidth10(s, 0, Pol::HH, 0.05, 1.0), bwEl = beamwidth10(s, 90, Pol::VV, 0.05, 1.0);
  const double total = sigma(s, 0, 0, Pol::HH);
  std::cout << "[ VaaHawkeye ] with PO structural mode (matched): azimuth " << az.meanDbRaw << " dB, elevation "
            << el.meanDbRaw << " dB, mean " << mean << " dB; 10 dB beamwidths " << bwAz << " / " << bwEl
            << " deg; broadside total " << 10 * std::log10(total) << " dBsm, antenna mode "
            << 10 * std::log10(sigma(a, 0, 0, Pol::HH)) << " dBsm, PO (shorted) "
            << 10 * std::log10(sigma(po, 0, 0, Pol::HH)) << " dBsm, plate " << 10 * std::log10(plate) << " dBsm\n";
  EXPECT_GE(mean, 14.0) << "azimuth " << az.meanDbRaw << " dB, elevation " << el.meanDbRaw << " dB";
  EXPECT_LE(mean, 20.0) << "azimuth " << az.meanDbRaw << " dB, elevation " << el.meanDbRaw << " dB";
  EXPECT_LT(total, plate);
  // The broadside peak now includes the (matched) structural mode: the azimuth width stays near
  // Hawkeye's 90 deg, the elevation width shrinks (the self term's grating lobe at 37.7 deg,
  // docs/em-vaa.md) but the elevation cut stays the wider one, as measured.
  EXPECT_NEAR(bwAz, 90.0, 20.0);
  EXPECT_GT(bwEl, bwAz);
}

// The modulated (FSK) return (s0 - s1)/2 (em/vaa_line.h ModulatedVaaSolver). With the PO
// structural mode in both states it equals the difference of the full solutions: the structural
// mode and the short-to-matched term cancel (to rounding; at broadside the structural part is the
// larger one).
TEST(VaaModulated, StructuralModeCancels) {
  const auto params = hawkeye();
  const PoSolver po(geometry::makeVaaTag(params), PoOptions{kC0 / kF0 / 8, 1});
  VaaOptions o0, o1;
  o0.modulator_loss_db = o1.modulator_loss_db = {0.3, 1.17};
  o1.modulator_state = 1;
  const VaaSolver f0(params, o0, &po), f1(params, o1, &po), a0(params, o0), a1(params, o1);
  const ModulatedVaaSolver mod(a0, a1);
  EXPECT_EQ(mod.method(), "vaa");
  const std::vector<double> freqs{24.0e9, kF0, 24.25e9};
  int checked = 0;
  for (auto [th, ph] : {std::pair{0.0, 0.0}, {12.0, 0.0}, {35.0, 90.0}, {50.0, 210.0}}) {
    const Direction d{degToRad(th), degToRad(ph)};
    const auto full0 = f0.solve(d, std::nullopt, freqs), full1 = f1.solve(d, std::nullopt, freqs);
    const auto m = mod.solve(d, std::nullopt, freqs);
    for (size_t fi = 0; fi < freqs.size(); ++fi)
      for (Pol p : kAllPols) {
        const Complex want = 0.5 * (full0[fi][p] - full1[fi][p]);
        const double scale = std::abs(full0[fi][p]) + std::abs(full1[fi][p]);
        if (scale < 1e-9) continue;
        ++checked;
        EXPECT_LE(std::abs(m[fi][p] - want), 1e-12 * scale)
            << polName(p) << " theta " << th << " phi " << ph << " f " << freqs[fi] << ": modulated " << m[fi][p]
            << " vs (full0 - full1)/2 " << want;
      }
  }
  EXPECT_GE(checked, 24);
  // Bistatic too (the structural mode is state-independent for any pair of directions).
  const Direction rad{degToRad(20), 0}, obs{degToRad(30), degToRad(60)};
  const auto b0 = f0.solve(rad, obs, {kF0}), b1 = f1.solve(rad, obs, {kF0}), bm = mod.solve(rad, obs, {kF0});
  for (Pol p : kAllPols)
    EXPECT_LE(std::abs(bm[0][p] - 0.5 * (b0[0][p] - b1[0][p])), 1e-12 * (std::abs(b0[0][p]) + std::abs(b1[0][p])) + 1e-18)
        << polName(p);
}

// Hand check: on the matched array at f0 (element matched, so Gamma_L = 0 in both states), an
// ideal 180-degree switch with state-1 insertion loss IL gives s_mod = s0 (1 + 10^(-IL/20)) / 2;
// with no loss s_mod is the antenna mode itself, at every angle.
TEST(VaaModulated, IdealSwitchIsTheAntennaMode) {
  for (double il : {0.0, 1.17}) {
    VaaOptions o0, o1;
    o0.modulator_loss_db = o1.modulator_loss_db = {0.0, il};
    o1.modulator_state = 1;
    const VaaSolver a0(hawkeye(), o0), a1(hawkeye(), o1);
    const ModulatedVaaSolver mod(a0, a1);
    const double factor = 0.5 * (1 + std::pow(10.0, -il / 20));
    for (auto [th, ph] : {std::pair{0.0, 0.0}, {30.0, 0.0}, {45.0, 90.0}, {25.0, 45.0}})
      for (Pol p : kAllPols) {
        const Complex s0 = amp(a0, th, ph, p);
        if (std::abs(s0) < 1e-9) continue;
        expectComplexNear(amp(mod, th, ph, p), factor * s0, 1e-9,
                          "IL " + std::to_string(il) + " dB, " + polName(p) + " theta " + std::to_string(th) + " phi " +
                              std::to_string(ph));
      }
  }
}

// Hawkeye Fig. 4 on the modulated return, the signal Hawkeye's reader sees: HD-FMCW puts every
// unmodulated echo, the tag's structural mode included, in the clutter bins (Hawkeye section 4).
// The 10 dB beamwidths (90 / 140 deg, accept +-20) and the mean gain over the equal-sized plate
// (|theta| 10..60 deg in both cuts; 17.2 dB, accept 14..20) are checked with Hawkeye's modulator
// loss (<= 1.17 dB, here 1.17 in both states). The static total (antenna + structural) is the
// other number printed by VaaHawkeye.MeanGainWithPoStructuralMode.
TEST(VaaHawkeye, ModulatedReturnBeamwidthsAndMeanGain) {
  VaaOptions o0, o1;
  o0.modulator_loss_db = o1.modulator_loss_db = {1.17, 1.17};
  o1.modulator_state = 1;
  const VaaSolver a0(hawkeye(), o0), a1(hawkeye(), o1);
  const ModulatedVaaSolver mod(a0, a1);
  const double az = beamwidth10(mod, 0, Pol::HH), el = beamwidth10(mod, 90, Pol::VV);
  const auto gAz = cutGain(mod, a0.boardWidth(), a0.boardHeight(), 0, Pol::HH, 10, 60, 0.05);
  const auto gEl = cutGain(mod, a0.boardWidth(), a0.boardHeight(), 90, Pol::VV, 10, 60, 0.05);
  const double mean = 0.5 * (gAz.meanDbRaw + gEl.meanDbRaw);
  std::cout << "[ VaaHawkeye ] modulated return (s0 - s1)/2, modulator loss 1.17 dB: 10 dB beamwidths azimuth " << az
            << " deg, elevation " << el << " deg (Hawkeye 90 / 140); mean gain over plate, |theta| 10..60 deg: azimuth "
            << gAz.meanDbRaw << " dB, elevation " << gEl.meanDbRaw << " dB, mean " << mean << " dB (Hawkeye 17.2)\n";
  EXPECT_NEAR(az, 90.0, 20.0) << "azimuth (xz-plane, HH) 10 dB beamwidth of the modulated return";
  EXPECT_NEAR(el, 140.0, 20.0) << "elevation (yz-plane, VV) 10 dB beamwidth of the modulated return";
  EXPECT_GE(mean, 14.0) << "azimuth " << gAz.meanDbRaw << " dB, elevation " << gEl.meanDbRaw << " dB";
  EXPECT_LE(mean, 20.0) << "azimuth " << gAz.meanDbRaw << " dB, elevation " << gEl.meanDbRaw << " dB";
}

// The table in docs/em-vaa.md: Fig. 4 numbers against the ground-taper exponent q and the
// averaging range. The beamwidths narrow as q grows.
TEST(VaaHawkeye, SensitivityTable) {
  double lastAz = 1e9, lastEl = 1e9;
  for (double q : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    VaaOptions o;
    o.ground_taper = q;
    VaaSolver s(hawkeye(), o);
    const double az = beamwidth10(s, 0, Pol::HH), el = beamwidth10(s, 90, Pol::VV);
    std::cout << "| " << q << " | " << 10 * std::log10(s.elementDirectivity(kF0)) << " | "
              << 10 * std::log10(s.elementBroadsideGain(kF0)) << " | " << az << " | " << el;
    for (double lo : {5.0, 10.0, 20.0}) {
      const double a = cutGain(s, 0, Pol::HH, lo, 60, 0.05).meanDbRaw, e = cutGain(s, 90, Pol::VV, lo, 60, 0.05).meanDbRaw;
      std::cout << " | " << a << " / " << e << " / " << 0.5 * (a + e);
    }
    std::cout << " |\n";
    EXPECT_LE(az, lastAz);
    EXPECT_LE(el, lastEl);
    lastAz = az;
    lastEl = el;
  }
}

// Placement (a spec's transform): rotating the tag about z by 90 deg moves its response by 90 deg
// in phi with the same polarization labels; a translation t multiplies the monostatic amplitude
// by exp(2 j k r . t); tilting the tag by 30 deg about y moves the H-plane response by 30 deg.
TEST(VaaPlacement, RotationAndTranslation) {
  const auto p = hawkeye();
  VaaSolver tag(p);
  Eigen::Affine3d rz = Eigen::Affine3d::Identity();
  rz.rotate(Eigen::AngleAxisd(degToRad(90), Vec3::UnitZ()));
  VaaSolver rotated(p, {}, nullptr, rz);
  for (auto [th, ph] : {std::pair{0.0, 0.0}, {30.0, 0.0}, {40.0, 30.0}, {55.0, 100.0}})
    for (Pol pol : kAllPols) {
      const Complex a = amp(tag, th, ph, pol), b = amp(rotated, th, ph + 90, pol);
      if (std::abs(a) < 1e-9) continue;
      expectComplexNear(b, a, 1e-9, std::string("rz 90, pol ") + polName(pol) + " theta " + std::to_string(th) +
                                        " phi " + std::to_string(ph));
    }
  Eigen::Affine3d tr = Eigen::Affine3d::Identity();
  const Vec3 t(0.01, -0.02, 0.3);
  tr.translate(t);
  VaaSolver moved(p, {}, nullptr, tr);
  const double k = 2 * kPiT * kF0 / kC0;
  for (auto [th, ph] : {std::pair{0.0, 0.0}, {25.0, 60.0}}) {
    const Vec3 r = directionVector({degToRad(th), degToRad(ph)});
    expectComplexNear(amp(moved, th, ph, Pol::HH), amp(tag, th, ph, Pol::HH) * std::exp(Complex(0, 2 * k * r.dot(t))),
                      1e-9, "translated, theta " + std::to_string(th));
  }
  Eigen::Affine3d ry = Eigen::Affine3d::Identity();
  ry.rotate(Eigen::AngleAxisd(degToRad(30), Vec3::UnitY()));
  VaaSolver tilted(p, {}, nullptr, ry);
  // Tag normal now at theta = 30 deg, phi = 0: the xz-plane is still its H-plane (co-pol H).
  EXPECT_NEAR_REL(sigma(tilted, 30, 0, Pol::HH), sigma(tag, 0, 0, Pol::HH), 1e-9);
  EXPECT_NEAR_REL(sigma(tilted, 50, 0, Pol::HH), sigma(tag, 20, 0, Pol::HH), 1e-9);
  EXPECT_NEAR_REL(sigma(tilted, 10, 180, Pol::HH), sigma(tag, 40, 180, Pol::HH), 1e-9);
  Eigen::Affine3d scaled = Eigen::Affine3d::Identity();
  scaled.scale(2.0);
  EXPECT_THROW(VaaSolver(p, {}, nullptr, scaled), std::invalid_argument);
}

// Kirschning-Jansen dispersion: eps_eff rises monotonically from the quasi-static value toward er.
TEST(VaaLines, KirschningJansenDispersionIsMonotonic) {
  VaaOptions o;
  o.dispersion = VaaDispersion::KirschningJansen;
  VaaSolver s(hawkeye(), o);
  const auto& p = s.layout().params;
  const double cal = std::pow(kC0 / (kF0 * p.lambda_g), 2) / s.lineEpsEff(kF0);
  EXPECT_NEAR_REL(cal, 1.0, 1e-12);
  double last = 0;
  for (double f : {0.1e9, 1e9, 10e9, 24.125e9, 50e9, 100e9, 300e9}) {
    const double e = s.lineEpsEff(f);
    EXPECT_GT(e, last) << f;
    last = e;
  }
  // Without dispersion eps_eff is the same at every frequency.
  VaaSolver none(hawkeye());
  EXPECT_NEAR_REL(none.lineEpsEff(0.1e9), none.lineEpsEff(kF0), 1e-15);
}

// ---------------------------------------------------------------- structural mode (docs/em-vaa.md)

namespace {
// The board-sized PEC plate at the ground plane (z = -h) of the tag, normal +z.
geometry::Mesh groundPlate(const VaaSolver& s) {
  const auto& L = s.layout();
  const double zg = -L.params.substrate_thickness;
  geometry::Mesh m;
  m.addConvexPolygon({Vec3(L.board_lo.x(), L.board_lo.y(), zg), Vec3(L.board_hi.x(), L.board_lo.y(), zg),
                      Vec3(L.board_hi.x(), L.board_hi.y(), zg), Vec3(L.board_lo.x(), L.board_hi.y(), zg)},
                     m.part("ground"));
  return m;
}
double dB(double x) { return 10 * std::log10(x); }
}  // namespace

// The phase condition: the short-to-matched self term at broadside is -(N A_e / A_board) times the
// PO plate part, and that plate part is what the PO solver gives for the ground plate (the
// convention is the solver's, not a hand constant). Off the design frequency (mismatch on) the
// condition still holds through Gamma_sc = -Z_A* / Z_A.
TEST(VaaStructural, PhaseFromBroadsideAbsorption) {
  for (auto [n, m] : {std::pair{1, 2}, {2, 2}, {4, 4}, {8, 2}}) {
    const VaaSolver s(array(n, m));
    const PoSolver plate(groundPlate(s), PoOptions{0.0, 1});
    for (double f : {23.5e9, 24.125e9, 25.0e9}) {
      SCOPED_TRACE(describe(s.layout().params, f));
      const double lambda = kC0 / f;
      const Complex po = plate.solve({0, 0}, std::nullopt, {f})[0][Pol::HH];
      expectComplexNear(s.platePartBroadside(f), po, 1e-9, "plate part vs PoSolver of the ground plate");
      const double a = s.layout().params.n * s.layout().params.m * s.elementBroadsideGain(f) * lambda * lambda /
                       (4 * kPiT) / (s.boardWidth() * s.boardHeight());
      EXPECT_GT(a, 0.1);
      EXPECT_LT(a, 1.0);
      for (auto [ph, pol] : {std::pair{0.0, Pol::HH}, {90.0, Pol::VV}}) {
        const Complex corr = s.shortToMatched({0, degToRad(ph)}, std::nullopt, {f})[0][pol];
        expectComplexNear(corr, -a * po, 1e-9, std::string("self term at broadside, ") + polName(pol));
      }
    }
  }
  // An element whose effective area fills the board (isotropic gain 4 pi A_board / (N lambda^2),
  // no cap): the matched array over its ground plate absorbs the broadside wave completely.
  VaaOptions o = ideal(1.0);
  const VaaSolver probe(array(2, 2), o);
  const double lambda = kC0 / kF0;
  o.isotropic_gain = 4 * kPiT * probe.boardWidth() * probe.boardHeight() / (4 * lambda * lambda);
  const VaaSolver filled(array(2, 2), o);
  const PoSolver plate(groundPlate(filled), PoOptions{0.0, 1});
  const Complex matched = plate.solve({0, 0}, std::nullopt, {kF0})[0][Pol::HH] +
                          filled.shortToMatched({0, 0}, std::nullopt, {kF0})[0][Pol::HH];
  EXPECT_LT(std::abs(matched), 1e-9 * std::abs(filled.platePartBroadside(kF0))) << "matched structural mode " << matched;
  // The override replaces the derived reference.
  VaaOptions ov;
  ov.antenna_phase_deg = 30.0;
  const VaaSolver fixed(array(2, 2), ov);
  expectComplexNear(fixed.antennaPhase(kF0), std::polar(1.0, degToRad(30.0)), 1e-12, "antenna_phase_deg override");
}

// (a) With the PO structural mode of the tag's metal (makeVaaTag, ports shorted) and the
// short-to-matched term, the broadside total never exceeds the board-sized plate, 23.5 - 25 GHz,
// with and without line loss (the old coherent sum was 2 dB above it for Hawkeye).
TEST(VaaStructural, BroadsideTotalBelowPlate) {
  for (auto [n, m] : {std::pair{1, 2}, {2, 2}, {4, 4}, {8, 2}})
    for (bool loss : {true, false}) {
      VaaOptions o;
      o.line_loss = loss;
      const VaaTagParams p = array(n, m);
      const VaaSolver probe(p, o);
      const PoSolver po(geometry::makeVaaTag(probe.layout().params), PoOptions{kC0 / 25e9 / 6, 1});
      const VaaSolver s(p, o, &po);
      VaaOptions old = o;
      old.structural_shorted = false;
      old.antenna_phase_deg = 0.0;
      const VaaSolver naive(p, old, &po);
      for (double f : {23.5e9, 24.0e9, 24.125e9, 24.25e9, 25.0e9}) {
        const double plate = platePo(s.boardWidth(), s.boardHeight(), f, 0, 0);
        for (Pol pol : {Pol::HH, Pol::VV}) {
          const double total = sigma(s, 0, pol == Pol::HH ? 0 : 90, pol, f);
          EXPECT_LE(total, plate) << describe(p, f) << (loss ? " with" : " without") << " line loss, " << polName(pol)
                                  << ": total " << dB(total) << " dBsm, plate " << dB(plate) << " dBsm";
        }
        if (f == kF0)
          std::cout << "[ VaaStructural ] " << describe(p, f) << (loss ? ", line loss" : ", lossless")
                    << ": broadside total " << dB(sigma(s, 0, 0, Pol::HH, f)) << " dBsm (old sum "
                    << dB(sigma(naive, 0, 0, Pol::HH, f)) << "), antenna mode "
                    << dB(std::norm(s.antennaMode({0, 0}, std::nullopt, {f})[0][Pol::HH])) << ", PO "
                    << dB(sigma(po, 0, 0, Pol::HH, f)) << ", plate " << dB(plate) << " dBsm\n";
      }
    }
}


// The pair network (line + modulator between two mismatched element ports, power waves referenced
// to the element impedance Z_A) against the ABCD cascade: S11 = (Z_in - Z_A*)/(Z_in + Z_A) with
// Z_in = (A Z_A + B)/(C Z_A + D), S21 = 2 Re(Z_A) / (A Z_A + B + C Z_A^2 + D Z_A). Lossless: unitary;
// matched (design frequency): S11 = 0, S21 = exp(-theta).
TEST(VaaMismatch, PairNetworkIsTheExactPassiveTwoPort) {
  for (bool loss : {true, false})
    for (int state : {0, 1}) {
      VaaOptions o;
      o.line_loss = loss;
      o.modulator_state = state;
      o.modulator_loss_db = {0.0, loss ? 1.17 : 0.0};
      const VaaSolver s(hawkeye(), o);
      const double z0 = s.layout().params.line_impedance;
      for (double f : {23.5e9, 24.0e9, kF0, 24.6e9, 25.0e9}) {
        const Complex g = s.elementReflection(f);
        const Complex za = z0 * (1.0 + g) / (1.0 - g);
        for (size_t k = 0; k < s.layout().pairs.size(); ++k) {
          SCOPED_TRACE("pair " + std::to_string(k) + " at " + std::to_string(f * 1e-9) + " GHz, state " +
                       std::to_string(state) + (loss ? ", lossy" : ", lossless"));
          const double modNp = o.modulator_loss_db[size_t(state)] * std::log(10.0) / 20;
          const Complex th = Complex(s.lineAttenuation(f), s.lineBeta(f)) * s.layout().pairs[k].line_length +
                             Complex(modNp, state * kPiT);
          const Complex A = std::cosh(th), B = z0 * std::sinh(th), C = std::sinh(th) / z0, D = A;
          const Complex zin = (A * za + B) / (C * za + D);
          const auto net = s.pairNetwork(k, f);
          // |S| <= 1: absolute tolerance (S11 is ~1e-17 at the design frequency).
          const Complex s11 = (zin - std::conj(za)) / (zin + za), s21 = 2 * za.real() / (A * za + B + C * za * za + D * za);
          EXPECT_LT(std::abs(net[0] - s11), 1e-9) << "S11 " << net[0] << " vs ABCD " << s11;
          EXPECT_LT(std::abs(net[1] - s21), 1e-9) << "S21 " << net[1] << " vs ABCD " << s21;
          const double power = std::norm(net[0]) + std::norm(net[1]);
          if (loss) EXPECT_LT(power, 1.0);
          else EXPECT_NEAR(power, 1.0, 1e-12);
          if (f == kF0) {
            EXPECT_LT(std::abs(net[0]), 1e-12);
            expectComplexNear(net[1], std::exp(-th), 1e-12, "matched S21");
          }
        }
      }
    }
}

// ---------------------------------------------------------------- Hawkeye's real board
// examples/hawkeye_tag.json: the authors' board (66 x 66 mm, pitch 7.494 x 14.988 mm, x-polarised
// patches, the routed line lengths and the modulators' coupler path). Hawkeye stands its tag with
// the patches' resonant axis vertical (docs/em-vaa.md), so for this x-polarised board elevation
// is the xz-plane (phi = 0, VV, E-plane) and azimuth the yz-plane (phi = 90, HH, H-plane).
namespace {
VaaTagParams hawkeyeBoard() {
  const auto spec = geometry::loadSpec(std::string(TAGFORGE_SOURCE_DIR) + "/examples/hawkeye_tag.json");
  return std::get<VaaTagParams>(spec.shape);
}
// Hawkeye's measured modulator (Sec. 3.2, Fig. 7): phase between the states 177..179.8 deg over
// 24.00..24.25 GHz, loss under 1.17 dB in either state.
VaaOptions boardState(int state, double phaseDeg = 178.4, double q = 0.5) {
  VaaOptions o;
  o.modulator_state = state;
  o.modulator_phase_deg = phaseDeg;
  o.modulator_loss_db = {1.17, 1.17};
  o.ground_taper = q;
  return o;
}
}  // namespace

TEST(VaaHawkeyeBoard, RealGeometryEntersTheModel) {
  const VaaSolver s(hawkeyeBoard(), boardState(0));
  const auto& lay = s.layout();
  EXPECT_NEAR(lay.params.pitch_y / (kC0 / kF0), 1.21, 0.01);  // Hawkeye: 1.21 lambda0
  EXPECT_NEAR(lay.params.pitch_x / (kC0 / kF0), 0.60, 0.01);
  EXPECT_NEAR(s.boardWidth(), 66e-3, 1e-9);
  EXPECT_NEAR(s.boardHeight(), 66e-3, 1e-9);
  // x-polarised: broadside co-pol is theta_hat = x at (0, 0); the cross term vanishes.
  const auto p0 = s.elementPattern({0.0, 0.0}, kF0);
  EXPECT_GT(std::abs(p0[0]), 1.0);
  EXPECT_NEAR(p0[1], 0.0, 1e-12);
  // Through transmission of every pair: the line length carries the loss of the real route.
  for (size_t k = 0; k < lay.pairs.size(); ++k) {
    const double want = std::exp(-s.lineAttenuation(kF0) * lay.pairs[k].line_length) * std::pow(10.0, -1.17 / 20);
    const double got = std::abs(s.lineTransmission(k, kF0));
    EXPECT_NEAR(got, want, 0.02 * want) << "pair " << k << " (line " << lay.pairs[k].line_length * 1e3 << " mm)";
  }
}

// Fig. 4 on the real board's modulated return: beamwidths 90 / 140 deg (+-20 deg: the cavity
// model's slot pattern and the fitted ground taper are the uncertainty, docs/em-vaa.md), mean gain
// over the equal 66 x 66 mm plate against 17.2 dB (see the docs for the tolerance). 0.1 deg steps
// for the mean (0.05 deg changes it by < 0.1 dB, checked once) and for the beamwidth (refined).
TEST(VaaHawkeyeBoard, ModulatedReturnBeamwidthsAndMeanGain) {
  const VaaSolver a0(hawkeyeBoard(), boardState(0)), a1(hawkeyeBoard(), boardState(1));
  const ModulatedVaaSolver mod(a0, a1);
  const double el = beamwidth10(mod, 0, Pol::VV, 0.05, 1.0), az = beamwidth10(mod, 90, Pol::HH, 0.05, 1.0);
  const auto gEl = cutGain(mod, a0.boardWidth(), a0.boardHeight(), 0, Pol::VV, 10, 60, 0.1);
  const auto gAz = cutGain(mod, a0.boardWidth(), a0.boardHeight(), 90, Pol::HH, 10, 60, 0.1);
  const double mean = 0.5 * (gAz.meanDbRaw + gEl.meanDbRaw);
  std::cout << "[ VaaHawkeyeBoard ] modulated return, 178.4 deg / 1.17 dB modulator, q = 0.5: 10 dB beamwidths "
            << "azimuth (yz, HH) " << az << " deg, elevation (xz, VV) " << el << " deg (Hawkeye 90 / 140); mean gain "
            << "over the 66 x 66 mm plate, |theta| 10..60: azimuth " << gAz.meanDbRaw << " dB, elevation "
            << gEl.meanDbRaw << " dB, mean " << mean << " dB (Hawkeye 17.2)\n";
  EXPECT_NEAR(az, 90.0, 20.0);
  EXPECT_NEAR(el, 140.0, 20.0);
  EXPECT_GT(el, az);
  // Mean gain: the same model on the generic board (46.15 x 46.20 mm) gives 16.1 dB with this
  // modulator (docs/em-vaa.md, raw mean). On the real board three things change, each a closed form:
  // the equal plate's sidelobe envelope grows as the square of the board side across the cut
  // (PO: 4 pi A^2 / lambda^2 cos^2 / (2 (k a sin t)^2) ~ b^2), the pairs' through sum sum_k |T_k|
  // carries the real lines' loss, and the element gain differs (h = 0.203 mm; compared cut by
  // cut over the same angles). The real-board mean must be the generic one moved by these, to
  // 0.3 dB (the residual: the mean of a dB ratio is not the dB of the mean ratio near the nulls).
  VaaOptions g0 = boardState(0), g1 = boardState(1);
  g0.modulator_phase_deg = g1.modulator_phase_deg = 178.4;
  const VaaSolver b0(hawkeye(), g0), b1(hawkeye(), g1);
  const ModulatedVaaSolver gen(b0, b1);
  // (Against the plate's sidelobe envelope, where the plate term is exactly the b^2 law; the raw
  // mean also samples the plate's nulls, which moves it by a few tenths of a dB with the board size.)
  const double genMean = 0.5 * (cutGain(gen, b0.boardWidth(), b0.boardHeight(), 0, Pol::HH, 10, 60, 0.1).meanDbEnvelope +
                                cutGain(gen, b0.boardWidth(), b0.boardHeight(), 90, Pol::VV, 10, 60, 0.1).meanDbEnvelope);
  const double meanEnv = 0.5 * (gAz.meanDbEnvelope + gEl.meanDbEnvelope);
  auto sumT = [](const VaaSolver& s) {
    double t = 0;
    for (size_t k = 0; k < s.layout().pairs.size(); ++k) t += std::abs(s.lineTransmission(k, kF0));
    return t;
  };
  const double plateDb = 0.5 * (20 * std::log10(a0.boardHeight() / b0.boardHeight()) +
                                20 * std::log10(a0.boardWidth() / b0.boardWidth()));
  const double lineDb = 20 * std::log10(sumT(a0) / sumT(b0));
  // Element gains compared over the same angles and cuts (E-plane: real phi 0, generic phi 90).
  double elementDb = 0;
  int ne = 0;
  for (double th = 10; th <= 60 + 1e-9; th += 0.1, ne += 2)
    elementDb += 20 * std::log10(a0.elementGain({degToRad(th), 0.0}, kF0) / b0.elementGain({degToRad(th), kPiT / 2}, kF0)) +
                 20 * std::log10(a0.elementGain({degToRad(th), kPiT / 2}, kF0) / b0.elementGain({degToRad(th), 0.0}, kF0));
  elementDb /= ne;
  const double predicted = genMean - plateDb + lineDb + elementDb;
  std::cout << "[ VaaHawkeyeBoard ] over the plate envelope: generic board " << genMean << " dB; plate " << -plateDb
            << " dB, lines " << lineDb << " dB, element gain " << elementDb << " dB -> predicted " << predicted
            << " dB, model " << meanEnv << " dB\n";
  EXPECT_NEAR(meanEnv, predicted, 0.3);
  // Fig. 4's 17.2 dB is not reached on the real board with the equal 66 x 66 mm plate (a finding,
  // docs/em-vaa.md): the model sits 3..6 dB below, by the plate and line terms above.
  EXPECT_GT(17.2 - mean, 3.0);
  EXPECT_LT(17.2 - mean, 6.0);
}

// The ground taper on the real board: beamwidths against q (the table in docs/em-vaa.md).
TEST(VaaHawkeyeBoard, GroundTaperTable) {
  double lastAz = 1e9, lastEl = 1e9;
  for (double q : {0.0, 0.25, 0.5, 1.0}) {
    const VaaSolver a0(hawkeyeBoard(), boardState(0, 178.4, q)), a1(hawkeyeBoard(), boardState(1, 178.4, q));
    const ModulatedVaaSolver mod(a0, a1);
    const double el = beamwidth10(mod, 0, Pol::VV, 0.05, 1.0), az = beamwidth10(mod, 90, Pol::HH, 0.05, 1.0);
    const double gEl = cutGain(mod, a0.boardWidth(), a0.boardHeight(), 0, Pol::VV, 10, 60, 0.1).meanDbRaw;
    const double gAz = cutGain(mod, a0.boardWidth(), a0.boardHeight(), 90, Pol::HH, 10, 60, 0.1).meanDbRaw;
    std::cout << "| " << q << " | " << az << " | " << el << " | " << gAz << " / " << gEl << " / " << 0.5 * (gAz + gEl)
              << " |\n";
    EXPECT_LE(az, lastAz);
    EXPECT_LE(el, lastEl);
    lastAz = az;
    lastEl = el;
  }
}

// The measured phase spread (177..179.8 deg) costs at most 10 log10(sin^2(177/2)) = -3e-3 dB of
// modulated power (Hawkeye Sec. 3.2: "3e-3 dB"): the model's modulated return follows.
TEST(VaaHawkeyeBoard, ModulatorPhaseSpreadCostsThreeMillidB) {
  const auto p = hawkeyeBoard();
  const VaaSolver r0(p, boardState(0, 180.0)), r1(p, boardState(1, 180.0));
  const VaaSolver w0(p, boardState(0, 177.0)), w1(p, boardState(1, 177.0));
  const ModulatedVaaSolver ref(r0, r1), worst(w0, w1);
  for (double th : {0.0, 30.0}) {
    const double db = 10 * std::log10(sigma(worst, th, 0, Pol::VV) / sigma(ref, th, 0, Pol::VV));
    const double hand = 10 * std::log10(std::pow(std::sin(degToRad(177.0) / 2), 2));
    EXPECT_NEAR(db, hand, 1e-3) << "theta " << th << " deg";
    EXPECT_GT(db, -4e-3);
  }
}

// The 1.21 lambda0 row pitch in the static return: the short-to-matched self term
// -Gamma_sc s_self (part of the matched structural mode, unmodulated) has its monostatic grating
// lobe where 2 k pitch_y sin(theta) = 2 pi, sin(theta) = lambda0 / (2 pitch_y): 24.4 deg in the
// yz-plane for 14.988 mm (the generic board's 10.152 mm: 37.7 deg). The self term's array
// factor sum_i exp(2 j k y_i sin t) over 4 rows peaks there again (|AF| = 4 of 4).
TEST(VaaHawkeyeBoard, RowPitchGratingLobeInTheSelfTerm) {
  const VaaSolver s(hawkeyeBoard(), boardState(0));
  const double lambda = kC0 / kF0, want = radToDeg(std::asin(lambda / (2 * s.layout().params.pitch_y)));
  double best = 0, at = 0;
  for (double th = 10; th <= 40; th += 0.05) {
    const double v = std::norm(s.shortToMatched({degToRad(th), kPiT / 2}, std::nullopt, {kF0})[0][Pol::HH]);
    if (v > best) best = v, at = th;
  }
  const double broadside = std::norm(s.shortToMatched({0.0, kPiT / 2}, std::nullopt, {kF0})[0][Pol::HH]);
  std::cout << "[ VaaHawkeyeBoard ] self-term grating lobe at " << at << " deg (closed form " << want
            << " deg), level " << 10 * std::log10(best / broadside) << " dB re broadside\n";
  EXPECT_NEAR(at, want, 0.5);
  EXPECT_NEAR(want, 24.4, 0.1);
}

// The static return with the real board's PO structural mode (makeVaaTag mesh: patches, lines,
// the 66 x 66 mm ground; ports shorted, turned matched): broadside co-pol (x: VV at phi = 0)
// stays below the equal plate (the matched array absorbs part of the broadside wave), the
// cross-polarised broadside (HH at phi = 0, which the patches do not receive) equals it to 0.5 dB.
TEST(VaaHawkeyeBoard, StaticTotalWithPoStructuralMode) {
  const auto params = hawkeyeBoard();
  const PoSolver po(geometry::makeVaaTag(params), PoOptions{kC0 / kF0 / 8, 1});
  const VaaSolver s(params, boardState(0), &po);
  const double plate = platePo(s.boardWidth(), s.boardHeight(), kF0, 0, 0);
  const double co = sigma(s, 0, 0, Pol::VV), cross = sigma(s, 0, 0, Pol::HH);
  std::cout << "[ VaaHawkeyeBoard ] broadside static total: co-pol (x) " << 10 * std::log10(co) << " dBsm, other pol "
            << 10 * std::log10(cross) << " dBsm, plate " << 10 * std::log10(plate) << " dBsm\n";
  EXPECT_LT(co, plate);
  EXPECT_PRED_FORMAT3(tagforge::test::nearDb, cross, plate, 0.5);
}

// The authors' uniform outer lanes (`length_rule: "as_routed"`) leave the outer pairs 0.18..0.20
// lambda_g off the lambda_g grid of the inner ones (docs/geometry-vaa.md). At broadside the
// modulated return then drops by |sum_k |T_k| e^{-j 2 pi dL_k / lambda_g}| / sum_k |T_k| (f0, the
// lines' loss exp(-alpha L_k)); the model follows that closed form to 0.05 dB.
TEST(VaaHawkeyeBoard, AsRoutedLanesCostThePhaseOfTheOuterPairs) {
  auto p = hawkeyeBoard();
  auto q = p;
  q.board.pad_to_lambda_g = false;
  const VaaSolver r0(p, boardState(0)), r1(p, boardState(1)), a0(q, boardState(0)), a1(q, boardState(1));
  const ModulatedVaaSolver rule(r0, r1), routed(a0, a1);
  const double model = 10 * std::log10(sigma(routed, 0, 0, Pol::VV) / sigma(rule, 0, 0, Pol::VV));
  const double alpha = a0.lineAttenuation(kF0), lg = q.lambda_g;
  Complex sumRouted = 0;
  double sumRule = 0;
  for (size_t k = 0; k < a0.layout().pairs.size(); ++k) {
    const double L = a0.layout().pairs[k].line_length, Lr = r0.layout().pairs[k].line_length;
    sumRouted += std::exp(-alpha * L) * std::polar(1.0, -2 * kPiT * (L - a0.layout().shortest) / lg);
    sumRule += std::exp(-alpha * Lr);
  }
  const double hand = 20 * std::log10(std::abs(sumRouted) / sumRule);
  std::cout << "[ VaaHawkeyeBoard ] as-routed lanes: broadside modulated return " << model << " dB vs the lambda_g rule"
            << " (closed form " << hand << " dB)\n";
  EXPECT_NEAR(model, hand, 0.05);
  EXPECT_LT(model, -1.0);
}
