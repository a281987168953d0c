// Linear (1-D) Van Atta array: retro-directivity in the xz-plane, the narrow two-way column beam in
// the yz-plane against the |AF|^4 closed form, MilliSign's 1.27 deg baseline, N^2 scaling and
// lossless hand checks (em/vaa_linear.h, docs/em-vaa.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "em/vaa_linear.h"
#include "geometry/vaa_tag.h"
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
  // s = lambda/sqrt(4 pi) G (e^{j k d (ux_r - ux_o)/2} + e^{-j k d (ux_r - ux_o)/2}) = lambda/sqrt(4 pi) G 2 cos(k d du / 2).
  const double k = wavenumber(kF), d = lambda / 2;
  const double du = std::sin(deg(30)) - std::sin(deg(10));
  const Complex got = s.solve({deg(30), 0}, Direction{deg(10), 0}, {kF})[0][Pol::HH];
  const double want = lambda / std::sqrt(4 * kPi) * 2.0 * 2 * std::cos(k * d * du / 2);
  EXPECT_NEAR(got.real(), want, 1e-12 * std::abs(want));
  EXPECT_NEAR(got.imag(), 0.0, 1e-12 * std::abs(want));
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
