// Linear Van Atta array antenna mode. Formulas: em/vaa_linear.h and docs/em-vaa.md.
#include "em/vaa_linear.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tagforge::em {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kC0 = 299792458.0;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("LinearVaaParams: " + what);
}
}  // namespace

LinearVaaSolver::LinearVaaSolver(const LinearVaaParams& params) : p_(params) {
  require(p_.frequency > 0, "frequency must be > 0");
  require(p_.n >= 2 && p_.n % 2 == 0, "n (columns) must be even and >= 2");
  require(p_.k >= 1, "k (patches per column) must be >= 1");
  const double half = 0.5 * kC0 / p_.frequency;
  if (p_.pitch_x == 0) p_.pitch_x = half;
  if (p_.pitch_y == 0) p_.pitch_y = half;
  require(p_.pitch_x > 0 && p_.pitch_y > 0, "pitch_x and pitch_y must be > 0 (0: lambda0 / 2)");
  require(p_.cos_q >= 0 && p_.cos_q <= 8, "cos_q must be in [0, 8]");
  require(p_.element_gain >= 0, "element_gain must be >= 0 (0: directivity 2 (q + 1))");
  require(p_.efficiency > 0 && p_.efficiency <= 1, "efficiency must be in (0, 1]");
  require(p_.line_loss_db >= 0, "line_loss_db must be >= 0");
}

double LinearVaaSolver::elementBroadsideGain(double freq_hz) const {
  double g = p_.efficiency * (p_.element_gain > 0 ? p_.element_gain : 2.0 * (p_.cos_q + 1.0));
  if (p_.cap_cell_aperture) {
    const double lambda = kC0 / freq_hz;
    g = std::min(g, 4 * kPi * cellArea() / (lambda * lambda));
  }
  return g;
}

std::array<double, 2> LinearVaaSolver::elementPattern(const Direction& d, double freq_hz) const {
  const double ct = std::cos(d.theta);
  if (ct < 0) return {0.0, 0.0};
  const double amp = std::sqrt(elementBroadsideGain(freq_hz) * std::pow(std::max(ct, 0.0), p_.cos_q));
  const double sp = std::sin(d.phi), cp = std::cos(d.phi);
  // Polarization axis projected on (theta_hat, phi_hat): x -> (ct cp, -sp), y -> (ct sp, cp).
  const double a = p_.polarization == LinearVaaPolarization::X ? ct * cp : ct * sp;
  const double b = p_.polarization == LinearVaaPolarization::X ? -sp : cp;
  const double nrm = std::hypot(a, b);
  if (nrm < 1e-15) return {0.0, 0.0};
  return {amp * a / nrm, amp * b / nrm};
}

Complex LinearVaaSolver::columnArrayFactor(const Direction& d, double freq_hz) const {
  const double uy = std::sin(d.theta) * std::sin(d.phi);
  const double k0 = wavenumber(freq_hz);
  Complex af(0.0, 0.0);
  for (int j = 0; j < p_.k; ++j) {
    const double y = (j - 0.5 * (p_.k - 1)) * p_.pitch_y;
    af += std::polar(1.0, k0 * uy * y);
  }
  return af;
}

double LinearVaaSolver::twoWayColumnFactor(int k, double psi) {
  const double s = std::sin(0.5 * psi);
  const double a = std::abs(s) < 1e-15 ? 1.0 : std::sin(0.5 * k * psi) / (k * s);
  return a * a * a * a;
}

double LinearVaaSolver::twoWayBeamwidth(int k, double pitch_y, double freq_hz) {
  if (k <= 1) return kPi;  // no column factor: only the element pattern narrows the beam
  // First null of the column factor at psi = 2 pi / k; the half-power point lies before it.
  double lo = 0.0, hi = 2 * kPi / k;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (twoWayColumnFactor(k, mid) > 0.5 ? lo : hi) = mid;
  }
  const double sinT = 0.5 * (lo + hi) / (wavenumber(freq_hz) * pitch_y);
  return sinT >= 1 ? kPi : 2 * std::asin(sinT);
}

std::vector<Amplitudes> LinearVaaSolver::solve(const Direction& radar, const std::optional<Direction>& observer,
                                               const std::vector<double>& freqs_hz, SolveStats* stats) const {
  const Direction obs = observer.value_or(radar);
  const Vec3 rr = directionVector(radar), ro = directionVector(obs);
  const double t = std::pow(10.0, -p_.line_loss_db / 20.0);
  std::vector<Amplitudes> out(freqs_hz.size());
  for (size_t fi = 0; fi < freqs_hz.size(); ++fi) {
    const double f = freqs_hz[fi];
    const double k0 = wavenumber(f), lambda = kC0 / f;
    const auto er = elementPattern(radar, f);
    const auto eo = elementPattern(obs, f);
    if ((er[0] == 0 && er[1] == 0) || (eo[0] == 0 && eo[1] == 0)) continue;
    // Column i at x_i is joined to column n-1-i at -x_i.
    Complex sum(0.0, 0.0);
    for (int i = 0; i < p_.n; ++i) {
      const double x = (i - 0.5 * (p_.n - 1)) * p_.pitch_x;
      sum += std::polar(1.0, k0 * (rr.x() * x - ro.x() * x));
    }
    const Complex c = lambda / std::sqrt(4 * kPi) * t * sum * columnArrayFactor(radar, f) *
                      columnArrayFactor(obs, f) / static_cast<double>(p_.k);
    Amplitudes& a = out[fi];
    a[Pol::VV] = c * eo[0] * er[0];
    a[Pol::HH] = c * eo[1] * er[1];
    a[Pol::VH] = c * eo[0] * er[1];
    a[Pol::HV] = c * eo[1] * er[0];
  }
  if (stats) stats->rays += static_cast<size_t>(p_.n * p_.k) * freqs_hz.size();
  return out;
}

}  // namespace tagforge::em
