// Microstrip line and element-port formulas of the Van Atta solvers. Sources: em/vaa_line.h.
#include "em/vaa_line.h"

#include <algorithm>
#include <cmath>

#include "em/po.h"
#include "geometry/vaa_tag.h"

namespace tagforge::em {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kC0 = 299792458.0;
constexpr double kMu0 = 4e-7 * kPi;
}  // namespace

double kirschningJansenEpsEff(const MicrostripLine& line, double freq_hz) {
  const double er = line.permittivity, h = line.thickness, w = line.width;
  const double e0 = geometry::microstripEpsEff(w, er, h);
  const double u = w / h;
  const double fn = freq_hz * 1e-9 * h * 1e3;  // GHz * mm
  const double p1 = 0.27488 + (0.6315 + 0.525 / std::pow(1 + 0.0157 * fn, 20)) * u - 0.065683 * std::exp(-8.7513 * u);
  const double p2 = 0.33622 * (1 - std::exp(-0.03442 * er));
  const double p3 = 0.0363 * std::exp(-4.6 * u) * (1 - std::exp(-std::pow(fn / 38.7, 4.97)));
  const double p4 = 1 + 2.751 * (1 - std::exp(-std::pow(er / 15.916, 8)));
  const double pf = p1 * p2 * std::pow((0.1844 + p3 * p4) * fn, 1.5763);
  return er - (er - e0) / (1 + pf);
}

double lineEpsEff(const MicrostripLine& line, double eps_eff0, double f0_hz, bool dispersive, double freq_hz) {
  if (!dispersive) return eps_eff0;
  const double cal = eps_eff0 / kirschningJansenEpsEff(line, f0_hz);
  return cal * kirschningJansenEpsEff(line, freq_hz);
}

double lineBeta(double freq_hz, double eps_eff) { return 2 * kPi * freq_hz * std::sqrt(eps_eff) / kC0; }

double dielectricAttenuation(const MicrostripLine& line, double eps_eff, double freq_hz) {
  const double er = line.permittivity, ee = eps_eff;
  if (er <= 1.0) return 0.0;
  return wavenumber(freq_hz) * er * (ee - 1) * line.loss_tangent / (2 * std::sqrt(ee) * (er - 1));
}

double conductorAttenuation(const MicrostripLine& line, double freq_hz) {
  const double rs = std::sqrt(kPi * freq_hz * kMu0 / line.conductivity);
  return rs / (line.impedance * line.width);
}

double jacksonPatchQ(double er, double h, double patch_width, double patch_length, double f0_hz) {
  const double lambda0 = kC0 / f0_hz;
  const double bw = 3.77 * (er - 1) / (er * er) * (patch_width / patch_length) * (h / lambda0);
  return bw > 0 ? 1.0 / (std::sqrt(2.0) * bw) : 1e6;
}

Complex rlcReflection(double freq_hz, double f0_hz, double q, double z0) {
  const Complex z = z0 / Complex(1.0, q * (freq_hz / f0_hz - f0_hz / freq_hz));
  return (z - z0) / (z + z0);
}

Complex antennaImpedance(Complex gamma, double z0) { return z0 * (1.0 + gamma) / (1.0 - gamma); }

Complex shortReflection(Complex za) {
  // Power-wave reflection of Z_L = 0 referenced to Z_A: (Z_L - Z_A*) / (Z_L + Z_A).
  return -std::conj(za) / za;
}

Complex pairElectricalLength(double alpha, double beta, double len, int state, double phase_deg,
                             const std::array<double, 2>& loss_db) {
  const double modLossNp = loss_db[static_cast<size_t>(state)] * std::log(10.0) / 20.0;
  return Complex(alpha, beta) * len + Complex(modLossNp, state * phase_deg * kPi / 180.0);
}

std::array<Complex, 2> pairNetwork(Complex theta, double z0, Complex za) {
  // Even mode: the half line open at the middle, Z_e = Z0 coth(theta/2); odd mode: shorted,
  // Z_o = Z0 tanh(theta/2); G = (Z - Z_A*)/(Z + Z_A), S11 = (G_e + G_o)/2, S21 = (G_e - G_o)/2.
  const Complex zac = std::conj(za);
  const Complex ch = std::cosh(0.5 * theta), sh = std::sinh(0.5 * theta);
  // Written without coth/tanh: no pole when theta/2 is a multiple of j pi (whole-lambda_g lines).
  const Complex ge = (z0 * ch - zac * sh) / (z0 * ch + za * sh);
  const Complex go = (z0 * sh - zac * ch) / (z0 * sh + za * ch);
  return {0.5 * (ge + go), 0.5 * (ge - go)};
}

Complex broadsidePlateAmplitude(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double z, const Vec3& e,
                                double freq_hz) {
  // The PO facet formula itself, so the phase convention is the one of a PO structural solver.
  const Vec3 a(lo.x(), lo.y(), z), b(hi.x(), lo.y(), z), c(hi.x(), hi.y(), z), d(lo.x(), hi.y(), z);
  const Vec3 n = Vec3::UnitZ(), kInc = -Vec3::UnitZ();
  const double k = wavenumber(freq_hz);
  return poFacetAmplitude(a, b, c, n, k, kInc, e, n, e) + poFacetAmplitude(a, c, d, n, k, kInc, e, n, e);
}

Complex absorptionPhase(Complex plate_part, Complex gamma_sc) { return (plate_part / std::abs(plate_part)) / gamma_sc; }

Direction tagDirection(const Eigen::Matrix3d& rot, const Direction& world) {
  const Vec3 rt = rot.transpose() * directionVector(world);
  Direction dt{std::acos(std::max(-1.0, std::min(1.0, rt.z()))), std::atan2(rt.y(), rt.x())};
  if (std::hypot(rt.x(), rt.y()) < 1e-12) dt.phi = 0.0;
  return dt;
}

std::array<double, 2> worldPatternVector(const Eigen::Matrix3d& rot, const Direction& world, const Direction& tagDir,
                                         const std::array<double, 2>& p) {
  const Vec3 pw = rot * (p[0] * thetaHat(tagDir) + p[1] * phiHat(tagDir));
  return {pw.dot(thetaHat(world)), pw.dot(phiHat(world))};
}

Amplitudes projectPattern(Complex c, const std::array<double, 2>& tx, const std::array<double, 2>& rx) {
  Amplitudes a;
  a[Pol::VV] = c * tx[0] * rx[0];
  a[Pol::HH] = c * tx[1] * rx[1];
  a[Pol::VH] = c * tx[0] * rx[1];
  a[Pol::HV] = c * tx[1] * rx[0];
  return a;
}

std::vector<Amplitudes> VaaModeSolver::antennaMode(const Direction& radar, const std::optional<Direction>& observer,
                                                   const std::vector<double>& freqs_hz) const {
  return terms(radar, observer, freqs_hz, true, false);
}

std::vector<Amplitudes> VaaModeSolver::shortToMatched(const Direction& radar, const std::optional<Direction>& observer,
                                                      const std::vector<double>& freqs_hz) const {
  return terms(radar, observer, freqs_hz, false, true);
}

std::vector<Amplitudes> VaaModeSolver::solve(const Direction& radar, const std::optional<Direction>& observer,
                                             const std::vector<double>& freqs_hz, SolveStats* stats) const {
  auto out = terms(radar, observer, freqs_hz, true, structural_ && structuralShorted_);
  if (stats) stats->rays += raysPerFrequency_ * freqs_hz.size();
  if (structural_) {
    const auto st = structural_->solve(radar, observer, freqs_hz, stats);
    for (size_t i = 0; i < out.size(); ++i) out[i] += st[i];
  }
  return out;
}

std::vector<Amplitudes> ModulatedVaaSolver::solve(const Direction& radar, const std::optional<Direction>& observer,
                                                  const std::vector<double>& freqs_hz, SolveStats* stats) const {
  auto out = s0_.antennaMode(radar, observer, freqs_hz);
  const auto b = s1_.antennaMode(radar, observer, freqs_hz);
  for (size_t i = 0; i < out.size(); ++i)
    for (Pol p : kAllPols) out[i][p] = 0.5 * (out[i][p] - b[i][p]);
  if (stats) stats->rays += (s0_.raysPerFrequency() + s1_.raysPerFrequency()) * freqs_hz.size();
  return out;
}

}  // namespace tagforge::em

