// Linear (1-D) Van Atta array: retro-directivity in the xz-plane, the narrow two-way column beam in
// the yz-plane against the |AF|^4 closed form, MilliSign's 1.27 deg baseline, N^2 scaling and
// lossless hand checks (em/vaa_linear.h, docs/em-vaa.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "em/rcs_map.h"
#include "em/po_solver.h"
#include "em/sbr.h"
#include "em/vaa_linear.h"
#include "geometry/spec.h"
#include "geometry/vaa_linear_tag.h"
#include "geometry/vaa_tag.h"
#include "support/cli.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::em;

namespace {
constexpr double kC0 = 299792458.0;
constexpr double kF = 79e9;

double deg(double d) { return d * kPi / 180; }

double sigma(const Solver& s, Direction d, Pol p, std::optional<Direction> obs = std::nullopt) {
  return std::norm(s.solve(d, obs, {kF})[0][p]);
}

// Full 3-dB width (rad) of the monostatic co-pol pattern in the yz-plane (phi = 90 deg), by bisection.
double yzBeamwidth(const LinearVaaSolver& s, Pol pol) {
  const double peak = sigma(s, {0.0, kPi / 2}, pol);
  double lo = 0.0, hi = deg(30);
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (sigma(s, {mid, kPi / 2}, pol) > 0.5 * peak ? lo : hi) = mid;
  }
  return lo + hi;  // twice the half width
}

double rosPitchY() {
  // One guided wavelength of a 50-ohm line on RO3003 (er 3.0, h 0.127 mm) at 79 GHz: the pitch
  // of an in-phase series-fed column.
  const double w = geometry::microstripWidth(50.0, 3.0, 0.127e-3);
  return geometry::guidedWavelength(kF, w, 3.0, 0.127e-3);
}
}  // namespace

TEST(VaaLinear, LosslessHandCheckTwoColumnsOnePatch) {
  // n = 2, k = 1, isotropic-like element (q = 0, G = 2, no cap): s = lambda/sqrt(4 pi) G sum_i e^{...}.
  LinearVaaParams p;
  p.n = 2;
  p.k = 1;
  p.cos_q = 0;
  p.element_gain = 2.0;
  p.cap_cell_aperture = false;
  p.polarization = LinearVaaPolarization::Y;
  const LinearVaaSolver s(p);
  const double lambda = kC0 / kF;
  // Broadside: sigma = lambda^2/(4 pi) (2 * G)^2 = 4 pi (2 A_e)^2 / lambda^2.
  const double ae = 2.0 * lambda * lambda / (4 * kPi);
  EXPECT_NEAR_REL(sigma(s, {0, deg(90)}, Pol::VV), 4 * kPi * std::pow(2 * ae, 2) / (lambda * lambda), 1e-12);
  // Bistatic, radar at (30, 0), observer at (10, 0) deg, in the xz-plane (H = phi_hat = y: HH co-pol):
  // s = lambda/sqrt(4 pi) A G (e^{j k d (ux_r - ux_o)/2} + e^{-j k d (ux_r - ux_o)/2}) = lambda/sqrt(4 pi) A G 2 cos(k d du / 2),
  // A the antenna phase reference (|A| = 1, from the broadside absorption condition).
  const double k = wavenumber(kF), d = lambda / 2;
  const double du = std::sin(deg(30)) - std::sin(deg(10));
  const Complex a = s.antennaPhase(kF);
  EXPECT_NEAR(std::abs(a), 1.0, 1e-12);
  const Complex got = s.solve({deg(30), 0}, Direction{deg(10), 0}, {kF})[0][Pol::HH] / a;
  const double want = lambda / std::sqrt(4 * kPi) * 2.0 * 2 * std::cos(k * d * du / 2);
  EXPECT_NEAR(got.real(), want, 1e-12 * std::abs(want)) << "s / A " << got;
  EXPECT_NEAR(got.imag(), 0.0, 1e-12 * std::abs(want)) << "s / A " << got;
  EXPECT_EQ(std::norm(s.solve({deg(30), 0}, Direction{deg(10), 0}, {kF})[0][Pol::VV]), 0.0);  // no cross-pol in the plane
}

TEST(VaaLinear, PeakScalesWithNSquaredAndK) {
  // Broadside sigma = lambda^2/(4 pi) (n k G)^2: N^2 in columns, and k^2 in patches per column.
  const double lambda = kC0 / kF;
  for (int n : {2, 4, 8, 16})
    for (int k : {1, 3, 8}) {
      LinearVaaParams p;
      p.n = n;
      p.k = k;
      p.cos_q = 1;
      p.cap_cell_aperture = false;
      const LinearVaaSolver s(p);
      const double g = s.elementBroadsideGain(kF);
      EXPECT_NEAR_REL(g, 4.0, 1e-12);  // D0 = 2 (q + 1)
      EXPECT_NEAR_REL(sigma(s, {0, deg(90)}, Pol::VV), lambda * lambda / (4 * kPi) * std::pow(n * k * g, 2), 1e-12);
      // Retro-directive in x: at theta = 40 deg in the xz-plane still n^2 (times the element pattern).
      const double ct = std::cos(deg(40));
      EXPECT_NEAR_REL(sigma(s, {deg(40), 0}, Pol::HH), lambda * lambda / (4 * kPi) * std::pow(n * k * g * ct, 2), 1e-12);
    }
}

TEST(VaaLinear, NeverAbovePlateAtBroadside) {
  // With the aperture cap, sigma(0) <= 4 pi (n pitch_x k pitch_y)^2 / lambda^2 (equality when capped).
  const double lambda = kC0 / kF;
  for (double gain : {0.0, 100.0}) {
    LinearVaaParams p;
    p.n = 6;
    p.k = 10;
    p.element_gain = gain;
    const LinearVaaSolver s(p);
    const double plate = 4 * kPi * std::pow(s.boardWidth() * s.boardHeight(), 2) / (lambda * lambda);
    const double v = sigma(s, {0, deg(90)}, Pol::VV);
    EXPECT_LE(v, plate * (1 + 1e-12));
    if (gain == 100.0) {
      EXPECT_NEAR_REL(v, plate, 1e-12);
    }
  }
}

TEST(VaaLinear, RetroDirectiveInXzPlaneOnly) {
  LinearVaaParams p;
  p.n = 16;
  p.k = 16;
  const LinearVaaSolver s(p);
  const double peak = sigma(s, {0, 0}, Pol::HH);
  // xz-plane (phi = 0): the array factor of the columns stays coherent; only the element pattern
  // cos^q squared (two-way) remains: sigma(t)/sigma(0) = cos^2 t for q = 1.
  for (double t : {10.0, 30.0, 50.0, 70.0})
    EXPECT_NEAR_REL(sigma(s, {deg(t), 0}, Pol::HH) / peak, std::pow(std::cos(deg(t)), 2), 1e-9) << t;
  // A same-size plate (PO, 4 pi A^2/lambda^2 cos^2 t sinc^2(k a sin t)) is down by > 25 dB at 30 deg;
  // the VAA only by 1.25 dB.
  EXPECT_GT(10 * std::log10(sigma(s, {deg(30), 0}, Pol::HH) / peak), -1.3);
  // Bistatic away from the retro direction the columns' sum decoheres (the array factor in x).
  const double bi = sigma(s, {deg(30), 0}, Pol::HH, Direction{deg(20), 0});
  EXPECT_LT(bi / sigma(s, {deg(30), 0}, Pol::HH), 0.05);
  // yz-plane (phi = 90): the fixed column beam, 10 deg off broadside far below.
  EXPECT_LT(sigma(s, {deg(10), deg(90)}, Pol::VV) / peak, 1e-2);
}

TEST(VaaLinear, NonRetroPlaneBeamwidthMatchesTwoWayArrayFactor) {
  // yz-plane monostatic: sigma(t)/sigma(0) = (cos^q t)^2 |AF(psi)/k|^4, psi = k0 pitch_y sin t.
  for (int k : {4, 8, 16, 45}) {
    LinearVaaParams p;
    p.n = 4;
    p.k = k;
    p.pitch_y = rosPitchY();
    p.cos_q = 0;  // isolate the column factor
    p.cap_cell_aperture = false;
    const LinearVaaSolver s(p);
    const double peak = sigma(s, {0, deg(90)}, Pol::VV);
    for (double t : {0.3, 1.0, 2.5, 7.0}) {
      const double psi = wavenumber(kF) * p.pitch_y * std::sin(deg(t));
      EXPECT_NEAR(sigma(s, {deg(t), deg(90)}, Pol::VV) / peak, LinearVaaSolver::twoWayColumnFactor(k, psi), 1e-9);
    }
    const double bw = yzBeamwidth(s, Pol::VV);
    EXPECT_NEAR_REL(bw, LinearVaaSolver::twoWayBeamwidth(k, p.pitch_y, kF), 1e-6) << k;
    // Large-k closed form 2 x0 lambda / (pi k pitch_y), x0 = 1.00190: within 2 % for k >= 8.
    if (k >= 8) {
      EXPECT_NEAR_REL(bw, 2 * 1.00190 * (kC0 / kF) / (kPi * k * p.pitch_y), 0.02) << k;
    }
  }
  // x0 is the root of sin(x)/x = 2^{-1/4}.
  const double x0 = 1.00190;
  EXPECT_NEAR(std::sin(x0) / x0, std::pow(2.0, -0.25), 2e-5);
}

TEST(VaaLinear, MilliSignBaselineBeam127Deg) {
  // MilliSign (Sec. 7.3.2) quotes a narrow beam of 1.27 deg for its Van Atta (RoS-style)
  // baseline. Read as the two-way (monostatic RCS) 3-dB width in the non-retro plane: k = 45
  // series-fed patches at one guided wavelength (RO3003, 2.42 mm) give a 109 mm column and 1.27 deg.
  LinearVaaParams p;
  p.n = 8;
  p.k = 45;
  p.pitch_y = rosPitchY();
  p.cos_q = 1;
  const LinearVaaSolver s(p);
  const double bw = yzBeamwidth(s, Pol::VV) * 180 / kPi;
  std::printf("linear VAA k = %d, pitch_y = %.4f mm (column %.1f mm): two-way 3-dB beamwidth %.3f deg "
              "(closed form %.3f deg; one-way 3-dB width of the same column %.3f deg)\n",
              p.k, p.pitch_y * 1e3, s.boardHeight() * 1e3, bw,
              LinearVaaSolver::twoWayBeamwidth(p.k, p.pitch_y, kF) * 180 / kPi,
              2 * std::asin(0.442946 * (kC0 / kF) / (p.k * p.pitch_y)) * 180 / kPi);
  EXPECT_NEAR(p.pitch_y, 2.42e-3, 0.03e-3);
  EXPECT_NEAR(bw, 1.27, 0.02);
}

TEST(VaaLinear, RejectsBadParams) {
  LinearVaaParams p;
  p.n = 3;
  EXPECT_THROW(LinearVaaSolver{p}, std::invalid_argument);
  p.n = 4;
  p.k = 0;
  EXPECT_THROW(LinearVaaSolver{p}, std::invalid_argument);
  p.k = 2;
  p.efficiency = 0;
  EXPECT_THROW(LinearVaaSolver{p}, std::invalid_argument);
  p.efficiency = 1;
  p.line_loss_db = -1;
  EXPECT_THROW(LinearVaaSolver{p}, std::invalid_argument);
}

TEST(VaaLinear, LineLossEntersOnce) {
  // The received wave crosses one line: sigma drops by line_loss_db.
  LinearVaaParams p;
  p.line_loss_db = 1.5;
  const LinearVaaSolver lossy(p);
  p.line_loss_db = 0;
  const LinearVaaSolver ideal(p);
  EXPECT_NEAR_DB(sigma(lossy, {deg(20), 0}, Pol::HH), sigma(ideal, {deg(20), 0}, Pol::HH) / std::pow(10.0, 0.15), 1e-9);
}

// ---------------------------------------------------------------- line model (lines.enabled)

namespace {
constexpr double kMu0 = 4e-7 * kPi;

// 8 columns x 4 patches on RO3003, lines L0 + p lambda_g (p = 0..3), isotropic-like element
// (q = 0, gain 2, no cap) so that at broadside s_VV = lambda/sqrt(4 pi) G k 2 sum_p T_p.
LinearVaaParams lined() {
  LinearVaaParams p;
  p.n = 8;
  p.k = 4;
  p.cos_q = 0;
  p.element_gain = 2.0;
  p.cap_cell_aperture = false;
  p.pitch_y = rosPitchY();
  LinearVaaLines& l = p.lines;
  l.enabled = true;
  l.lambda_g = rosPitchY();
  for (int q = 0; q < 4; ++q) l.lengths.push_back(5e-3 + q * l.lambda_g);
  l.mismatch = false;
  l.series_feed_squint = false;
  return p;
}

Complex broadsideVV(const LinearVaaSolver& s, double f) { return s.solve({0, deg(90)}, std::nullopt, {f})[0][Pol::VV]; }

// Hand form of the broadside sum with per-pair transmissions t_p (no self term).
Complex handBroadside(const LinearVaaParams& p, double f, const std::vector<Complex>& t) {
  Complex sum(0, 0);
  for (const Complex& x : t) sum += 2.0 * x;
  return (kC0 / f) / std::sqrt(4 * kPi) * p.element_gain * p.k * sum;
}
}  // namespace

TEST(VaaLinearLines, LossEntersOncePerPath) {
  LinearVaaParams p = lined();
  const LinearVaaSolver lossy(p);
  p.lines.line_loss = false;
  const LinearVaaSolver ideal(p);
  // Pozar 3.198 / 3.199 by hand, eps_eff from lambda_g.
  const LinearVaaLines& l = lossy.params().lines;
  const double ee = std::pow(kC0 / (kF * l.lambda_g), 2), er = l.permittivity;
  const double ad = wavenumber(kF) * er * (ee - 1) * l.loss_tangent / (2 * std::sqrt(ee) * (er - 1));
  const double ac = std::sqrt(kPi * kF * kMu0 / l.conductivity) / (l.line_impedance * l.line_width);
  EXPECT_NEAR_REL(lossy.lineAttenuation(kF), ad + ac, 1e-12);
  double mean = 0;
  for (double len : l.lengths) mean += std::exp(-(ad + ac) * len) / static_cast<double>(l.lengths.size());
  // At f0 the lines are in phase (whole lambda_g apart): sigma ratio = (mean e^{-alpha L_p})^2, i.e.
  // every path crosses one line once.
  const double ratio = std::norm(broadsideVV(lossy, kF)) / std::norm(broadsideVV(ideal, kF));
  std::printf("alpha = %.3f dB/m, broadside loss %.4f dB (hand %.4f dB)\n", 20 * std::log10(std::exp(1.0)) * (ad + ac),
              -10 * std::log10(ratio), -20 * std::log10(mean));
  EXPECT_NEAR_REL(ratio, mean * mean, 1e-9);
  // Ideal lines: |T| = 1, the pattern of the old ideal model at f0 (line_loss_db path unchanged).
  LinearVaaParams q = lined();
  q.lines.enabled = false;
  EXPECT_NEAR_REL(std::norm(broadsideVV(ideal, kF)), std::norm(broadsideVV(LinearVaaSolver(q), kF)), 1e-9);
}

TEST(VaaLinearLines, DispersionPhaseDriftBetweenPairsAcrossTheBand) {
  LinearVaaParams p = lined();
  p.lines.line_loss = false;
  const LinearVaaSolver none(p);
  p.lines.dispersion = VaaDispersion::KirschningJansen;
  const LinearVaaSolver kj(p);
  for (double f : {77e9, 78e9, 80e9, 81e9}) {
    std::vector<Complex> t;
    for (size_t q = 0; q < 4; ++q) {
      // Constant eps_eff: pair q drifts by -2 pi q (f/f0 - 1) from the innermost pair.
      const Complex rel = none.lineTransmission(q, f) / none.lineTransmission(0, f);
      const double want = -2 * kPi * static_cast<double>(q) * (f / kF - 1);
      EXPECT_NEAR(std::arg(rel * std::polar(1.0, -want)), 0.0, 1e-9) << f << " " << q;
      t.push_back(none.lineTransmission(q, f));
      // Kirschning-Jansen: beta(f) from the solver's eps_eff(f) (meets lambda_g at f0), larger drift above f0.
      const double bkj = 2 * kPi * f * std::sqrt(kj.lineEpsEff(f)) / kC0;
      const Complex relKj = kj.lineTransmission(q, f) / kj.lineTransmission(0, f);
      EXPECT_NEAR(std::arg(relKj * std::polar(1.0, bkj * static_cast<double>(q) * p.lines.lambda_g)), 0.0, 1e-9) << f << " " << q;
    }
    EXPECT_NEAR_REL(std::abs(broadsideVV(none, f)), std::abs(handBroadside(p, f, t)), 1e-9) << f;
  }
  EXPECT_NEAR_REL(kj.lineEpsEff(kF), none.lineEpsEff(kF), 1e-12);
  EXPECT_GT(kj.lineEpsEff(81e9), kj.lineEpsEff(77e9));
  // The band edge loses coherence: 3 lambda_g spread at +2 GHz = 27.3 deg.
  EXPECT_LT(std::norm(broadsideVV(none, 81e9)) / std::pow(81e9 / kF, -2), std::norm(broadsideVV(none, kF)));
}

namespace {
// Pair q of s as the ABCD cascade of its line between two ports of impedance za (power waves
// referenced to za): S11 = (Z_in - Z_A*)/(Z_in + Z_A), Z_in = (A Z_A + B)/(C Z_A + D),
// S21 = 2 Re(Z_A) / (A Z_A + B + C Z_A^2 + D Z_A). theta from the solver's line constants.
std::array<Complex, 2> abcdPair(const LinearVaaSolver& s, size_t q, double f) {
  const LinearVaaParams& p = s.params();
  const double z0 = p.lines.line_impedance;
  const Complex g = s.elementReflection(f), za = z0 * (1.0 + g) / (1.0 - g);
  const double beta = 2 * kPi * f * std::sqrt(s.lineEpsEff(f)) / kC0;
  const int st = p.modulator_state;
  const Complex th = Complex(s.lineAttenuation(f), beta) * p.lines.lengths.at(q) +
                     Complex((p.modulator_loss_db[size_t(st)] + p.line_loss_db) * std::log(10.0) / 20,
                             st * p.modulator_phase_deg * kPi / 180);
  const Complex A = std::cosh(th), B = z0 * std::sinh(th), C = std::sinh(th) / z0, D = A;
  const Complex zin = (A * za + B) / (C * za + D);
  return {(zin - std::conj(za)) / (zin + za), 2 * za.real() / (A * za + B + C * za * za + D * za)};
}

// Monostatic HH in the xz-plane of the lined() array (q = 0, gain G, k patches, |AF| = k): the
// explicit column sum lambda/sqrt(4 pi) A G k sum_i (S21 + S11 e^{2 j k0 sin t x_i}).
Complex handRetro(const LinearVaaSolver& s, double theta, double f) {
  const LinearVaaParams& p = s.params();
  Complex sum(0, 0);
  for (int i = 0; i < p.n; ++i) {
    const double x = (i - 0.5 * (p.n - 1)) * p.pitch_x;
    const size_t q = size_t(i < p.n / 2 ? p.n / 2 - 1 - i : i - p.n / 2);
    const auto net = abcdPair(s, q, f);
    sum += net[1] + net[0] * std::polar(1.0, 2 * wavenumber(f) * std::sin(theta) * x);
  }
  return (kC0 / f) / std::sqrt(4 * kPi) * s.antennaPhase(f) * (p.element_gain * p.k) * sum;
}
}  // namespace

// The column pairs use the planar solver's exact pair network (em/vaa_line.h): against the ABCD
// cascade by hand, passive (|S11|^2 + |S21|^2 <= 1, = 1 lossless), S11 = 0 and S21 = e^{-theta} at f0.
TEST(VaaLinearLines, PairNetworkIsTheExactPassiveTwoPort) {
  for (bool loss : {true, false})
    for (int state : {0, 1}) {
      LinearVaaParams p = lined();
      p.lines.mismatch = true;
      p.lines.line_loss = loss;
      p.modulator_state = state;
      p.modulator_loss_db = {0.0, loss ? 1.0 : 0.0};
      const LinearVaaSolver s(p);
      for (double f : {76e9, 77e9, 78.5e9, kF, 80e9, 82e9})
        for (size_t q = 0; q < 4; ++q) {
          SCOPED_TRACE("pair " + std::to_string(q) + " at " + std::to_string(f * 1e-9) + " GHz, state " +
                       std::to_string(state) + (loss ? ", lossy" : ", lossless"));
          const auto net = s.pairNetwork(q, f), want = abcdPair(s, q, f);
          EXPECT_LT(std::abs(net[0] - want[0]), 1e-9) << "S11 " << net[0] << " vs ABCD " << want[0];
          EXPECT_LT(std::abs(net[1] - want[1]), 1e-9) << "S21 " << net[1] << " vs ABCD " << want[1];
          EXPECT_EQ(s.lineTransmission(q, f), net[1]);
          EXPECT_EQ(s.portReflection(q, f), net[0]);
          const double power = std::norm(net[0]) + std::norm(net[1]);
          if (loss) {
            EXPECT_LT(power, 1.0);
          } else {
            EXPECT_NEAR(power, 1.0, 1e-12);
          }
          if (f == kF) {
            EXPECT_LT(std::abs(net[0]), 1e-12) << "S11 at f0 " << net[0];
          }
        }
    }
}

TEST(VaaLinearLines, MismatchReducesTheBandEdges) {
  LinearVaaParams p = lined();
  p.lines.line_loss = false;
  const LinearVaaSolver matched(p);
  p.lines.mismatch = true;
  const LinearVaaSolver mm(p);
  // Jackson & Alexopoulos Q of the transmission-line patch, by hand.
  const LinearVaaLines& l = mm.params().lines;
  const double bw = 3.77 * (l.permittivity - 1) / std::pow(l.permittivity, 2) * (l.patch_width / l.patch_length) *
                    (l.substrate_thickness / (kC0 / kF));
  EXPECT_NEAR_REL(mm.qFactor(), 1 / (std::sqrt(2.0) * bw), 1e-12);
  EXPECT_NEAR(std::abs(mm.elementReflection(kF)), 0.0, 1e-15);
  EXPECT_NEAR_REL(std::norm(broadsideVV(mm, kF)), std::norm(broadsideVV(matched, kF)), 1e-12);
  for (double f : {76e9, 82e9}) {
    const double x = mm.qFactor() * (f / kF - kF / f);
    const Complex z = 1.0 / Complex(1.0, x), g = (z - 1.0) / (z + 1.0);  // z0 = 1
    EXPECT_NEAR(std::abs(mm.elementReflection(f) - g), 0.0, 1e-12) << f;
    // Through (S21) and self (S11) terms of the exact pair network, by hand, at broadside and in
    // the retro-directive plane.
    for (double t : {0.0, 15.0, 40.0}) {
      const Complex want = handRetro(mm, deg(t), f), got = mm.solve({deg(t), 0}, std::nullopt, {f})[0][Pol::HH];
      EXPECT_NEAR(std::abs(got - want), 0.0, 1e-9 * std::abs(want)) << f << " theta " << t << ": " << got << " vs " << want;
    }
    // The retro response off broadside falls at the band edges (S21 < 1, the self terms dephase).
    const Direction d{deg(15), 0};
    const double r = std::norm(mm.solve(d, std::nullopt, {f})[0][Pol::HH]) /
                     std::norm(matched.solve(d, std::nullopt, {f})[0][Pol::HH]);
    std::printf("f = %.0f GHz: |Gamma| = %.3f, retro (15 deg) mismatched / matched %.2f dB\n", f * 1e-9,
                std::abs(g), 10 * std::log10(r));
    EXPECT_LT(r, 0.9) << f;
  }
}

TEST(VaaLinearLines, ModulatorStateOneFlipsSignWithInsertionLoss) {
  LinearVaaParams p = lined();
  p.lines.mismatch = false;
  p.modulator_loss_db = {0.5, 1.2};
  const LinearVaaSolver s0(p);
  p.modulator_state = 1;
  const LinearVaaSolver s1(p);
  for (double f : {78e9, 79e9, 80e9})
    for (Direction d : {Direction{0, deg(90)}, Direction{deg(25), 0}, Direction{deg(3), deg(60)}}) {
      const auto a0 = s0.solve(d, std::nullopt, {f})[0], a1 = s1.solve(d, std::nullopt, {f})[0];
      for (Pol pol : {Pol::VV, Pol::HH}) {
        const Complex want = -a0[pol] * std::pow(10.0, -(1.2 - 0.5) / 20);
        EXPECT_NEAR(std::abs(a1[pol] - want), 0.0, 1e-12 * std::abs(a0[pol]) + 1e-30) << f << " " << d.theta;
      }
    }
}

TEST(VaaLinearLines, SeriesFeedSquintMovesTheColumnBeam) {
  LinearVaaParams p = lined();
  p.k = 16;
  p.lines.series_feed_squint = true;
  const LinearVaaSolver s(p);
  const double f = 80e9;
  // Constant eps_eff: the per-patch step is 2 pi (f/f0 - 1); the beam peaks where k0 pitch_y sin t = step.
  EXPECT_NEAR(s.seriesFeedPhaseStep(f), 2 * kPi * (f / kF - 1), 1e-9);
  const double want = std::asin(2 * kPi * (f / kF - 1) / (wavenumber(f) * p.pitch_y));
  double lo = 0, hi = deg(5);  // golden-section maximum of the yz-plane VV pattern
  auto v = [&](double t) { return std::norm(s.solve({t, deg(90)}, std::nullopt, {f})[0][Pol::VV]); };
  for (int it = 0; it < 200; ++it) {
    const double a = lo + 0.382 * (hi - lo), b = lo + 0.618 * (hi - lo);
    (v(a) > v(b) ? hi : lo) = v(a) > v(b) ? b : a;
  }
  std::printf("squint at 80 GHz: %.4f deg (hand %.4f deg)\n", 0.5 * (lo + hi) * 180 / kPi, want * 180 / kPi);
  EXPECT_NEAR(0.5 * (lo + hi), want, 1e-6);
  EXPECT_NEAR(s.seriesFeedPhaseStep(kF), 0.0, 1e-12);
}

TEST(VaaLinearLines, PlacementRotatesAndShifts) {
  LinearVaaParams p = lined();
  const LinearVaaSolver tag(p);
  Eigen::Affine3d xf = Eigen::Affine3d::Identity();
  xf.linear() = Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ()).toRotationMatrix();
  xf.translation() = Vec3(1e-3, -2e-3, 3e-3);
  const LinearVaaSolver placed(p, nullptr, xf);
  // World direction (t, phi + 90 deg) is the tag's (t, phi); theta_hat maps to theta_hat, phi_hat to phi_hat.
  for (Direction d : {Direction{deg(20), deg(10)}, Direction{deg(2), deg(80)}}) {
    const Direction w{d.theta, d.phi + kPi / 2};
    const auto a = tag.solve(d, std::nullopt, {kF})[0], b = placed.solve(w, std::nullopt, {kF})[0];
    const Complex shift = std::polar(1.0, wavenumber(kF) * 2 * directionVector(w).dot(xf.translation()));
    for (Pol pol : {Pol::VV, Pol::HH, Pol::VH})
      EXPECT_NEAR(std::abs(b[pol] - a[pol] * shift), 0.0, 1e-9 * (std::abs(a[pol]) + 1e-12)) << d.theta;
  }
  Eigen::Affine3d scaled = Eigen::Affine3d::Identity();
  scaled.scale(2.0);
  EXPECT_THROW(LinearVaaSolver(p, nullptr, scaled), std::invalid_argument);
  p.lines.lengths.pop_back();
  EXPECT_THROW(LinearVaaSolver{p}, std::invalid_argument);
}

// ---------------------------------------------------------------- structural mode (planar convention)

namespace {
// The n pitch_x x k pitch_y PEC plate at the ground (z = -h) of the linear array, normal +z.
geometry::Mesh gridPlate(const LinearVaaSolver& s) {
  const double x = 0.5 * s.boardWidth(), y = 0.5 * s.boardHeight(), z = -s.params().lines.substrate_thickness;
  geometry::Mesh m;
  m.addConvexPolygon({Vec3(-x, -y, z), Vec3(x, -y, z), Vec3(x, y, z), Vec3(-x, y, z)}, m.part("ground"));
  return m;
}
}  // namespace

// The antenna phase reference: the short-to-matched self term at broadside is -(n |P(0)|^2 lambda^2 /
// (4 pi) / A_grid) times the plate part, and the plate part is what the PO solver gives for the
// grid-sized ground plate; an array whose effective area fills the grid absorbs the broadside wave.
TEST(VaaLinearStructural, PhaseFromBroadsideAbsorption) {
  for (auto pol : {LinearVaaPolarization::Y, LinearVaaPolarization::X}) {
    LinearVaaParams p = lined();
    p.lines.mismatch = true;
    p.lines.series_feed_squint = true;
    p.polarization = pol;
    const LinearVaaSolver s(p);
    const PoSolver plate(gridPlate(s), PoOptions{0.0, 1});
    const Pol co = pol == LinearVaaPolarization::Y ? Pol::HH : Pol::VV;  // (0, 0): theta_hat = x, phi_hat = y
    for (double f : {77e9, kF, 81e9}) {
      SCOPED_TRACE(std::string(pol == LinearVaaPolarization::Y ? "Y" : "X") + " at " + std::to_string(f * 1e-9) + " GHz");
      const Complex po = plate.solve({0, 0}, std::nullopt, {f})[0][co];
      EXPECT_LT(std::abs(s.platePartBroadside(f) - po), 1e-9 * std::abs(po)) << s.platePartBroadside(f) << " vs PO " << po;
      const double lambda = kC0 / f;
      const Complex af = s.columnArrayFactor({0, 0}, f);
      const double a = p.n * s.elementBroadsideGain(f) * std::norm(af) / p.k * lambda * lambda / (4 * kPi) /
                       (s.boardWidth() * s.boardHeight());
      const Complex corr = s.shortToMatched({0, 0}, std::nullopt, {f})[0][co];
      EXPECT_LT(std::abs(corr + a * po), 1e-9 * a * std::abs(po)) << "self term " << corr << " vs " << -a * po;
      EXPECT_NEAR(std::abs(s.antennaPhase(f)), 1.0, 1e-12);
    }
  }
  // Element gain at the cell-aperture cap, f0 (|AF| = k): n k A_e = the grid, the matched structural
  // mode (PO of the grid plate - Gamma_sc s_self) vanishes at broadside.
  LinearVaaParams p = lined();
  p.cap_cell_aperture = true;
  p.element_gain = 100.0;
  const LinearVaaSolver filled(p);
  const PoSolver plate(gridPlate(filled), PoOptions{0.0, 1});
  const Complex po = plate.solve({0, 0}, std::nullopt, {kF})[0][Pol::HH];
  const Complex matched = po + filled.shortToMatched({0, 0}, std::nullopt, {kF})[0][Pol::HH];
  EXPECT_LT(std::abs(matched), 1e-9 * std::abs(po)) << "matched structural mode " << matched;
  // The override replaces the derived reference.
  p.antenna_phase_deg = 30.0;
  EXPECT_LT(std::abs(LinearVaaSolver(p).antennaPhase(kF) - std::polar(1.0, deg(30))), 1e-12);
}

// With the PO structural mode of the generated vaa_linear_tag mesh (ports shorted) and the
// short-to-matched term, the broadside total never exceeds the board-sized plate over 77 - 81 GHz,
// with and without line loss, in both polarizations; structural_shorted = false adds PO as given.
TEST(VaaLinearStructural, BroadsideTotalBelowPlate) {
  geometry::VaaLinearTagParams tag;
  tag.n = 4;
  tag.k = 2;
  const geometry::VaaLinearLayout lay = geometry::vaaLinearLayout(tag);
  const double area = (lay.board_hi.x() - lay.board_lo.x()) * (lay.board_hi.y() - lay.board_lo.y());
  const PoSolver po(geometry::makeVaaLinearTag(tag), PoOptions{kC0 / 81e9 / 8, 1});
  for (bool loss : {true, false}) {
    LinearVaaParams p = linearVaaParams(tag);
    p.lines.line_loss = loss;
    const LinearVaaSolver s(p, &po);
    p.structural_shorted = false;
    const LinearVaaSolver asGiven(p, &po);
    p.antenna_phase_deg = 0.0;
    const LinearVaaSolver oldSum(p, &po);  // the earlier convention: PO as given, A = 1
    double worst = -1e9, worstCo = -1e9, worstOld = -1e9;
    for (double f = 77e9; f <= 81e9 + 1; f += 0.5e9) {
      const double lambda = kC0 / f;
      const double plate = 4 * kPi * area * area / (lambda * lambda);
      for (auto [phi, pol] : {std::pair{0.0, Pol::HH}, {90.0, Pol::VV}, {0.0, Pol::VV}}) {
        const double total = std::norm(s.solve({0, deg(phi)}, std::nullopt, {f})[0][pol]);
        worst = std::max(worst, 10 * std::log10(total / plate));
        if (pol == Pol::HH) {
          worstCo = std::max(worstCo, 10 * std::log10(total / plate));
          worstOld = std::max(worstOld, 10 * std::log10(std::norm(oldSum.solve({0, 0}, std::nullopt, {f})[0][pol]) / plate));
        }
        EXPECT_LE(total, plate) << "f " << f * 1e-9 << " GHz, " << polName(pol) << " phi " << phi << (loss ? ", lossy" : ", lossless")
                                << ": total " << 10 * std::log10(total) << " dBsm, plate " << 10 * std::log10(plate);
      }
      const auto a = s.solve({0, 0}, std::nullopt, {f})[0], b = asGiven.solve({0, 0}, std::nullopt, {f})[0],
                 c = s.shortToMatched({0, 0}, std::nullopt, {f})[0];
      EXPECT_LT(std::abs(a[Pol::HH] - b[Pol::HH] - c[Pol::HH]), 1e-12 * std::abs(a[Pol::HH]) + 1e-15);
    }
    std::printf("linear 4 x 2 tag (%.2f x %.2f mm board), %s lines: largest broadside total / plate over 77 - 81 GHz "
                "%.2f dB (co-pol HH %.2f dB; PO as given + antenna mode with A = 1: %.2f dB)\n",
                (lay.board_hi.x() - lay.board_lo.x()) * 1e3, (lay.board_hi.y() - lay.board_lo.y()) * 1e3,
                loss ? "lossy" : "lossless", worst, worstCo, worstOld);
  }
}

// ---------------------------------------------------------------- the spec and `tagforge rcs`

#ifdef TAGFORGE_CLI
class VaaLinearCli : public tagforge::test::TempDirTest {
 protected:
  VaaLinearCli() : TempDirTest("tagforge_vaal_") {}
};

TEST_F(VaaLinearCli, RcsMapFromTheCliMatchesTheSolverCalledDirectly) {
  const std::string spec = std::string(TAGFORGE_SOURCE_DIR) + "/examples/vaa_linear_79ghz.json";
  const geometry::Spec sp = geometry::loadSpec(spec);
  const auto& tag = std::get<geometry::VaaLinearTagParams>(sp.shape);
  const std::vector<double> freqs{78e9, 79e9, 80e9};
  const std::vector<double> thetaDeg{0, 20, 40, 60}, phiDeg{0, 1, 90};
  auto check = [&](const std::string& extra, const std::string& name, const Solver& direct) {
    const tagforge::test::RunResult r = run("rcs " + spec + " --freq 78GHz:80GHz:1GHz --theta 0:60:20 --phi 0,1,90 " +
                                            "--pol VV,HH,VH -o " + (dir_ / name).string() + " " + extra);
    ASSERT_EQ(r.code, 0) << r.err;
    const RcsMap map = readRcsMap((dir_ / name).string());
    EXPECT_EQ(map.meta.method, "vaa-linear");
    ASSERT_EQ(map.meta.frequencies_hz.size(), 3u);
    double peak = 0;
    for (size_t ti = 0; ti < thetaDeg.size(); ++ti)
      for (size_t pi = 0; pi < phiDeg.size(); ++pi) {
        const auto a = direct.solve({deg(thetaDeg[ti]), deg(phiDeg[pi])}, std::nullopt, freqs);
        for (size_t fi = 0; fi < freqs.size(); ++fi)
          for (size_t k = 0; k < map.meta.pols.size(); ++k) {
            const Complex want = a[fi][map.meta.pols[k]], got = map.at(fi, ti, pi, k);
            peak = std::max(peak, std::abs(want));
            EXPECT_NEAR(std::abs(got - want), 0.0, 1e-9 * std::abs(want) + 1e-15)
                << extra << " f " << freqs[fi] << " theta " << thetaDeg[ti] << " phi " << phiDeg[pi] << ": CLI " << got
                << " direct " << want;
          }
      }
    EXPECT_GT(peak, 0.1);  // the 22 x 18 board: sigma ~ +5 dBsm at broadside
  };
  const LinearVaaSolver s0(linearVaaParams(tag, 0)), s1(linearVaaParams(tag, 1));
  check("--no-structural", "m0.csv", s0);
  check("--no-structural --method vaa --modulator-state 1", "m1.csv", s1);
  // With the structural mode: the metal's SBR, as the planar path (rays at 1 per lambda keep it fast).
  const geometry::Mesh mesh = geometry::buildSurface(sp);
  const SbrSolver sbr(mesh, SbrOptions{1.0, 10, 0});
  const LinearVaaSolver withStructure(linearVaaParams(tag, 0), &sbr, sp.worldFromShape);
  check("--rays-per-lambda 1", "ms.csv", withStructure);
  // The map differs from the antenna mode alone (the board's specular lobe at broadside).
  const RcsMap a = readRcsMap((dir_ / "m0.csv").string()), b = readRcsMap((dir_ / "ms.csv").string());
  EXPECT_GT(std::abs(b.at(1, 0, 0, 0) - a.at(1, 0, 0, 0)), 1e-3 * std::abs(a.at(1, 0, 0, 0)));
}

TEST_F(VaaLinearCli, MeshWritesTheTagAndBadSpecsExitTwo) {
  const std::string spec = std::string(TAGFORGE_SOURCE_DIR) + "/examples/vaa_linear_79ghz.json";
  const tagforge::test::RunResult r = run("mesh " + spec + " -o " + (dir_ / "t.stl").string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["tag"]["type"], "vaa_linear_tag");
  EXPECT_EQ(j["tag"]["pairs"].size(), 11u);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "t.stl"));
  const auto bad = write("bad.json", R"({"type": "vaa_linear_tag", "n": 7})");
  const tagforge::test::RunResult e =
      run("rcs " + bad.string() + " --freq 79GHz --theta 0 -o " + (dir_ / "x.csv").string());
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find(bad.string() + ": /n: "), std::string::npos) << e.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "x.csv"));
}
#endif

TEST(VaaLinearLines, ElementEfficiencyEntersTwice) {
  // Received and re-radiated through the same kind of element: sigma scales by efficiency^2.
  LinearVaaParams p = lined();
  p.lines.mismatch = false;
  const LinearVaaSolver full(p);
  p.efficiency = 0.7;
  const LinearVaaSolver lossy(p);
  for (double f : {78e9, 80e9})
    EXPECT_NEAR_REL(std::norm(lossy.solve({deg(20), 0}, std::nullopt, {f})[0][Pol::HH]),
                    0.49 * std::norm(full.solve({deg(20), 0}, std::nullopt, {f})[0][Pol::HH]), 1e-12)
        << f;
}
