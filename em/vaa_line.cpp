// Microstrip line and element-port formulas of the Van Atta solvers. Sources: em/vaa_line.h.
#include "em/vaa_line.h"

#include <cmath>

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

Complex portLoadReflection(Complex gamma, double z0) {
  const Complex zin = z0 * (1.0 + gamma) / (1.0 - gamma);
  return (z0 - std::conj(zin)) / (z0 + zin);
}

Complex modulatorFactor(int state, double phase_deg, const std::array<double, 2>& loss_db) {
  const double amp = std::pow(10.0, -loss_db[static_cast<size_t>(state)] / 20.0);
  return amp * std::polar(1.0, -state * phase_deg * kPi / 180.0);
}

Complex lineThrough(double alpha, double beta, double len, Complex gamma, Complex modulator) {
  return std::exp(-Complex(alpha, beta) * len) * (1.0 - std::norm(gamma)) * modulator;
}

}  // namespace tagforge::em
