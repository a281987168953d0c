// Linear Van Atta array: antenna mode and structural convention. Formulas: em/vaa_linear.h and docs/em-vaa.md.
#include "em/vaa_linear.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "em/vaa_line.h"
#include "geometry/vaa_tag.h"

namespace tagforge::em {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kC0 = 299792458.0;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("LinearVaaParams: " + what);
}
}  // namespace

LinearVaaParams linearVaaParams(const geometry::VaaLinearTagParams& tag, int modulator_state) {
  const geometry::VaaLinearLayout lay = geometry::vaaLinearLayout(tag);
  const geometry::VaaLinearTagParams& g = lay.params;
  LinearVaaParams p;
  p.frequency = g.frequency;
  p.n = g.n;
  p.k = g.k;
  p.pitch_x = g.pitch_x;
  p.pitch_y = g.pitch_y;
  p.cos_q = g.cos_q;
  p.element_gain = g.element_gain;
  p.efficiency = g.element_efficiency;
  p.polarization = LinearVaaPolarization::Y;  // patches resonant along the column
  p.modulator_state = modulator_state;
  p.modulator_phase_deg = g.modulator_phase_deg;
  p.modulator_loss_db = g.modulator_loss_db;
  LinearVaaLines& l = p.lines;
  l.enabled = true;
  l.permittivity = g.permittivity;
  l.substrate_thickness = g.substrate_thickness;
  l.loss_tangent = g.loss_tangent;
  l.line_width = g.line_width;
  l.line_impedance = g.line_impedance;
  l.lambda_g = g.lambda_g;
  l.lengths = lay.line_length;
  l.patch_width = g.patch_width;
  l.patch_length = g.patch_length;
  return p;
}

LinearVaaSolver::LinearVaaSolver(const LinearVaaParams& params, const Solver* structural,
                                 const Eigen::Affine3d& worldFromTag)
    : VaaModeSolver(structural, params.structural_shorted, static_cast<size_t>(std::max(0, params.n * params.k))),
      p_(params) {
  rot_ = worldFromTag.linear();
  shift_ = worldFromTag.translation();
  if (!(rot_.transpose() * rot_).isApprox(Eigen::Matrix3d::Identity(), 1e-9) || rot_.determinant() < 0)
    throw std::invalid_argument("LinearVaaSolver: worldFromTag must be a rotation plus a translation");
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
  require(p_.modulator_state == 0 || p_.modulator_state == 1, "modulator_state must be 0 or 1");
  require(p_.modulator_loss_db[0] >= 0 && p_.modulator_loss_db[1] >= 0, "modulator_loss_db must be >= 0");
  LinearVaaLines& l = p_.lines;
  if (!l.enabled) return;
  require(l.permittivity > 1, "lines.permittivity must be > 1");
  require(l.substrate_thickness > 0, "lines.substrate_thickness must be > 0");
  require(l.loss_tangent >= 0, "lines.loss_tangent must be >= 0");
  require(l.line_impedance > 0 && l.conductivity > 0, "lines.line_impedance and lines.conductivity must be > 0");
  require(l.line_width >= 0 && l.lambda_g >= 0 && l.q_factor >= 0, "lines.line_width, lambda_g, q_factor must be >= 0");
  require(l.lengths.size() == static_cast<size_t>(p_.n / 2), "lines.lengths must hold n/2 pair lengths");
  for (double len : l.lengths) require(len >= 0, "lines.lengths must be >= 0");
  if (l.line_width == 0) l.line_width = geometry::microstripWidth(l.line_impedance, l.permittivity, l.substrate_thickness);
  if (l.lambda_g == 0)
    l.lambda_g = geometry::guidedWavelength(p_.frequency, l.line_width, l.permittivity, l.substrate_thickness);
  if (l.patch_width == 0 || l.patch_length == 0) {
    const auto d = geometry::patchTransmissionLine(p_.frequency, l.permittivity, l.substrate_thickness, l.patch_width);
    if (l.patch_width == 0) l.patch_width = d.width;
    if (l.patch_length == 0) l.patch_length = d.length;
  }
  const double sq = kC0 / (p_.frequency * l.lambda_g);
  epsEff0_ = sq * sq;
  q_ = l.q_factor > 0 ? l.q_factor
                      : jacksonPatchQ(l.permittivity, l.substrate_thickness, l.patch_width, l.patch_length, p_.frequency);
}

namespace {
MicrostripLine microstrip(const LinearVaaLines& l) {
  return {l.permittivity, l.substrate_thickness, l.loss_tangent, l.line_width, l.line_impedance, l.conductivity};
}
}  // namespace

double LinearVaaSolver::lineEpsEff(double freq_hz) const {
  const LinearVaaLines& l = p_.lines;
  if (!l.enabled) return 1.0;
  return em::lineEpsEff(microstrip(l), epsEff0_, p_.frequency, l.dispersion == VaaDispersion::KirschningJansen, freq_hz);
}

double LinearVaaSolver::lineAttenuation(double freq_hz) const {
  const LinearVaaLines& l = p_.lines;
  if (!l.enabled || !l.line_loss) return 0.0;
  const MicrostripLine m = microstrip(l);
  return dielectricAttenuation(m, lineEpsEff(freq_hz), freq_hz) + conductorAttenuation(m, freq_hz);
}

Complex LinearVaaSolver::elementReflection(double freq_hz) const {
  if (!p_.lines.enabled || !p_.lines.mismatch) return {0.0, 0.0};
  return rlcReflection(freq_hz, p_.frequency, q_, p_.lines.line_impedance);
}

double LinearVaaSolver::seriesFeedPhaseStep(double freq_hz) const {
  if (!p_.lines.enabled || !p_.lines.series_feed_squint) return 0.0;
  return lineBeta(freq_hz, lineEpsEff(freq_hz)) * p_.lines.lambda_g - 2 * kPi;
}

Complex LinearVaaSolver::elementImpedance(double freq_hz) const {
  return antennaImpedance(elementReflection(freq_hz), p_.lines.line_impedance);
}

std::array<Complex, 2> LinearVaaSolver::pairNetwork(size_t pair, double freq_hz) const {
  const LinearVaaLines& l = p_.lines;
  const double beta = l.enabled ? lineBeta(freq_hz, lineEpsEff(freq_hz)) : 0.0;
  const double len = l.enabled ? l.lengths.at(pair) : 0.0;
  const Complex theta = pairElectricalLength(lineAttenuation(freq_hz), beta, len, p_.modulator_state,
                                             p_.modulator_phase_deg, p_.modulator_loss_db) +
                        p_.line_loss_db * std::log(10.0) / 20.0;
  return em::pairNetwork(theta, l.line_impedance, elementImpedance(freq_hz));
}

Complex LinearVaaSolver::lineTransmission(size_t pair, double freq_hz) const { return pairNetwork(pair, freq_hz)[1]; }

Complex LinearVaaSolver::portReflection(size_t pair, double freq_hz) const { return pairNetwork(pair, freq_hz)[0]; }

Complex LinearVaaSolver::shortReflection(double freq_hz) const { return em::shortReflection(elementImpedance(freq_hz)); }

Complex LinearVaaSolver::platePartBroadside(double freq_hz) const {
  const Eigen::Vector2d hi(0.5 * boardWidth(), 0.5 * boardHeight());
  const Vec3 e = p_.polarization == LinearVaaPolarization::X ? Vec3::UnitX() : Vec3::UnitY();
  return broadsidePlateAmplitude(-hi, hi, -p_.lines.substrate_thickness, e, freq_hz);
}

Complex LinearVaaSolver::antennaPhase(double freq_hz) const {
  if (p_.antenna_phase_deg) return std::polar(1.0, *p_.antenna_phase_deg * kPi / 180.0);
  // The co-pol broadside pattern product of the self term, |P(0)|^2 = |AF(0)|^2 G0 / k with AF(0)
  // real, is > 0: A only has to turn -Gamma_sc against the plate part.
  return absorptionPhase(platePartBroadside(freq_hz), shortReflection(freq_hz));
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
  const double step = seriesFeedPhaseStep(freq_hz);
  Complex af(0.0, 0.0);
  for (int j = 0; j < p_.k; ++j) {
    const double jc = j - 0.5 * (p_.k - 1);
    af += std::polar(1.0, k0 * uy * jc * p_.pitch_y - jc * step);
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

std::vector<Amplitudes> LinearVaaSolver::terms(const Direction& radar, const std::optional<Direction>& observer,
                                               const std::vector<double>& freqs_hz, bool antenna, bool selfTerm) const {
  const Direction obs = observer.value_or(radar);
  const Direction radarT = tagDirection(rot_, radar), obsT = tagDirection(rot_, obs);
  const Vec3 rr = directionVector(radarT), ro = directionVector(obsT);  // tag frame
  // The translation adds the same path to every element: k0 (r_r + r_o) . shift (world frame).
  const double shiftPath = (directionVector(radar) + directionVector(obs)).dot(shift_);
  std::vector<Amplitudes> out(freqs_hz.size());
  for (size_t fi = 0; fi < freqs_hz.size(); ++fi) {
    const double f = freqs_hz[fi];
    const double k0 = wavenumber(f), lambda = kC0 / f;
    const auto er = worldPatternVector(rot_, radar, radarT, elementPattern(radarT, f));
    const auto eo = worldPatternVector(rot_, obs, obsT, elementPattern(obsT, f));
    if ((er[0] == 0 && er[1] == 0) || (eo[0] == 0 && eo[1] == 0)) continue;
    std::vector<std::array<Complex, 2>> net(static_cast<size_t>(p_.n / 2));
    if (antenna)
      for (size_t q = 0; q < net.size(); ++q) net[q] = pairNetwork(q, f);
    const Complex gsc = selfTerm ? shortReflection(f) : Complex(0.0, 0.0);
    // Column i at x_i is joined to column n-1-i at -x_i, through pair |i - (n-1)/2| - 1/2: the
    // through term (S21) and the part reflected back into its own port (S11); the short-to-matched
    // term -Gamma_sc times the plain self re-radiation.
    Complex sum(0.0, 0.0);
    for (int i = 0; i < p_.n; ++i) {
      const double x = (i - 0.5 * (p_.n - 1)) * p_.pitch_x;
      const size_t pair = static_cast<size_t>(i < p_.n / 2 ? p_.n / 2 - 1 - i : i - p_.n / 2);
      const Complex self = std::polar(1.0, k0 * (rr.x() + ro.x()) * x);
      if (antenna) sum += net[pair][1] * std::polar(1.0, k0 * (rr.x() - ro.x()) * x) + net[pair][0] * self;
      if (selfTerm) sum -= gsc * self;
    }
    sum *= std::polar(1.0, k0 * shiftPath);
    const Complex c = lambda / std::sqrt(4 * kPi) * antennaPhase(f) * sum * columnArrayFactor(radarT, f) *
                      columnArrayFactor(obsT, f) / static_cast<double>(p_.k);
    out[fi] = projectPattern(c, eo, er);
  }
  return out;
}

}  // namespace tagforge::em
