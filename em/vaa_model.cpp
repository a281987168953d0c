// Van Atta array antenna-mode model. Formulas and their sources: docs/em-vaa.md.
#include "em/vaa_model.h"

#include <cmath>
#include <stdexcept>

#include "core/error.h"
#include "em/vaa_line.h"

namespace tagforge::em {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kC0 = 299792458.0;

double sinc(double x) { return std::abs(x) < 1e-12 ? 1.0 : std::sin(x) / x; }

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("VaaOptions: " + what);
}

MicrostripLine lineOf(const geometry::VaaTagParams& p, double conductivity) {
  return {p.permittivity, p.substrate_thickness, p.loss_tangent, p.line_width, p.line_impedance, conductivity};
}
}  // namespace

VaaSolver::VaaSolver(const geometry::VaaTagParams& params, VaaOptions options, const Solver* structural,
                     const Eigen::Affine3d& worldFromTag)
    : VaaModeSolver(structural, options.structural_shorted, 0), layout_(geometry::vaaLayout(params)), options_(options) {
  rot_ = worldFromTag.linear();
  if (!(rot_.transpose() * rot_).isApprox(Eigen::Matrix3d::Identity(), 1e-9) || rot_.determinant() < 0)
    throw std::invalid_argument("VaaSolver: worldFromTag must be a rotation plus a translation");
  const Vec3 shift = worldFromTag.translation();
  require(options_.ground_taper >= 0 && options_.ground_taper <= 4, "ground_taper must be in [0, 4]");
  require(options_.isotropic_gain > 0, "isotropic_gain must be > 0");
  require(options_.element_efficiency > 0 && options_.element_efficiency <= 1, "element_efficiency must be in (0, 1]");
  require(options_.conductivity > 0, "conductivity must be > 0");
  require(options_.q_factor >= 0, "q_factor must be >= 0");
  require(options_.modulator_state == 0 || options_.modulator_state == 1, "modulator_state must be 0 or 1");
  require(options_.modulator_loss_db[0] >= 0 && options_.modulator_loss_db[1] >= 0, "modulator_loss_db must be >= 0");

  const auto& p = layout_.params;
  const int n = p.n, m = p.m;
  pos_.resize(static_cast<size_t>(n * m));
  partner_.assign(static_cast<size_t>(n * m), -1);
  pairOf_.assign(static_cast<size_t>(n * m), 0);
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d c = layout_.elementCentre(i, j);
      pos_[static_cast<size_t>(i + n * j)] = rot_ * Vec3(c.x(), c.y(), 0.0) + shift;
    }
  for (size_t k = 0; k < layout_.pairs.size(); ++k) {
    const auto& pr = layout_.pairs[k];
    const int a = pr.i0 + n * pr.j0, b = pr.i1 + n * pr.j1;
    partner_[static_cast<size_t>(a)] = b;
    partner_[static_cast<size_t>(b)] = a;
    pairOf_[static_cast<size_t>(a)] = k;
    pairOf_[static_cast<size_t>(b)] = k;
  }
  for (int e : partner_)
    if (e < 0) throw std::logic_error("VaaSolver: element without partner in the pair table");

  // eps_eff at the design frequency from the (given or computed) guided wavelength, so that the
  // whole-lambda_g line steps of the table are exactly in phase at the design frequency.
  const double sq = kC0 / (p.frequency * p.lambda_g);
  epsEff0_ = sq * sq;

  slotSeparation_ =
      p.patch_length +
      2 * geometry::patchTransmissionLine(p.frequency, p.permittivity, p.substrate_thickness, p.patch_width).delta_l;
  if (options_.q_factor > 0) {
    q_ = options_.q_factor;
  } else {
    q_ = jacksonPatchQ(p.permittivity, p.substrate_thickness, p.patch_width, p.patch_length, p.frequency);
  }
}

// ---------------------------------------------------------------- element pattern

double VaaSolver::patternFactor(const Direction& d, double k) const {
  const double ct = std::cos(d.theta);
  if (ct <= 0) return 0.0;
  const auto& p = layout_.params;
  const double st = std::sin(d.theta);
  double f = std::pow(0.5 * (1 + ct), options_.ground_taper);
  if (options_.pattern == VaaPattern::Cavity) {
    const double le = slotSeparation_;
    f *= sinc(0.5 * k * p.patch_width * st * std::cos(d.phi)) * std::cos(0.5 * k * le * st * std::sin(d.phi));
  }
  return f;
}

namespace {
// Unit-free polarization vector (theta, phi components) of the element at d.
std::array<double, 2> polVector(VaaPattern pat, const Direction& d) {
  const double ct = std::cos(d.theta), sp = std::sin(d.phi), cp = std::cos(d.phi);
  if (pat == VaaPattern::Cavity) return {sp, ct * cp};  // x-directed slot pair over ground: r x x_hat
  // y_hat projected onto the transverse plane, normalised
  const double a = ct * sp, b = cp, nrm = std::hypot(a, b);
  return nrm > 0 ? std::array<double, 2>{a / nrm, b / nrm} : std::array<double, 2>{0.0, 1.0};
}
}  // namespace

double VaaSolver::elementDirectivity(double freq_hz) const {
  {
    std::lock_guard<std::mutex> lock(cacheMutex_);
    auto it = directivityCache_.find(freq_hz);
    if (it != directivityCache_.end()) return it->second;
  }
  // D0 = 4 pi |p(0)|^2 / int_{upper hemisphere} |p|^2 dOmega, midpoint rule (ground plane: no back lobe).
  const double k = wavenumber(freq_hz);
  const int nt = 120, np = 240;
  double integral = 0.0;
  for (int it = 0; it < nt; ++it) {
    const double th = (it + 0.5) * (kPi / 2) / nt;
    double ring = 0.0;
    for (int ip = 0; ip < np; ++ip) {
      const Direction d{th, (ip + 0.5) * 2 * kPi / np};
      const double f = patternFactor(d, k);
      const auto v = polVector(options_.pattern, d);
      ring += f * f * (v[0] * v[0] + v[1] * v[1]);
    }
    integral += ring * std::sin(th);
  }
  integral *= (kPi / 2 / nt) * (2 * kPi / np);
  const double f0 = patternFactor({0.0, 0.0}, k);
  const double d0 = 4 * kPi * f0 * f0 / integral;
  std::lock_guard<std::mutex> lock(cacheMutex_);
  directivityCache_[freq_hz] = d0;
  return d0;
}

double VaaSolver::elementBroadsideGain(double freq_hz) const {
  double g = options_.element_efficiency *
             (options_.pattern == VaaPattern::Isotropic ? options_.isotropic_gain : elementDirectivity(freq_hz));
  if (options_.cap_cell_aperture) {
    const double lambda = kC0 / freq_hz;
    g = std::min(g, 4 * kPi * cellArea() / (lambda * lambda));
  }
  return g;
}

std::array<double, 2> VaaSolver::elementPattern(const Direction& dTag, double freq_hz) const {
  // An x-polarised patch (feed_x) is the y-polarised one turned by -90 deg about z: its pattern at
  // (theta, phi) is the y-polarised pattern at (theta, phi + 90 deg), same (theta, phi) components.
  const Direction d = layout_.params.feed_x ? Direction{dTag.theta, dTag.phi + 0.5 * kPi} : dTag;
  const double k = wavenumber(freq_hz);
  const double f0 = patternFactor({0.0, 0.0}, k);
  const double amp = std::sqrt(elementBroadsideGain(freq_hz)) * patternFactor(d, k) / f0;
  const auto v = polVector(options_.pattern, d);
  return {amp * v[0], amp * v[1]};
}

double VaaSolver::elementGain(const Direction& d, double freq_hz) const {
  const auto p = elementPattern(d, freq_hz);
  return p[0] * p[0] + p[1] * p[1];
}

// ---------------------------------------------------------------- lines

double VaaSolver::lineEpsEff(double freq_hz) const {
  return em::lineEpsEff(lineOf(layout_.params, options_.conductivity), epsEff0_, layout_.params.frequency,
                        options_.dispersion == VaaDispersion::KirschningJansen, freq_hz);
}

double VaaSolver::lineBeta(double freq_hz) const { return em::lineBeta(freq_hz, lineEpsEff(freq_hz)); }

double VaaSolver::dielectricAttenuation(double freq_hz) const {
  return em::dielectricAttenuation(lineOf(layout_.params, options_.conductivity), lineEpsEff(freq_hz), freq_hz);
}

double VaaSolver::conductorAttenuation(double freq_hz) const {
  return em::conductorAttenuation(lineOf(layout_.params, options_.conductivity), freq_hz);
}

double VaaSolver::lineAttenuation(double freq_hz) const {
  return options_.line_loss ? dielectricAttenuation(freq_hz) + conductorAttenuation(freq_hz) : 0.0;
}

Complex VaaSolver::elementReflection(double freq_hz) const {
  if (!options_.mismatch) return {0.0, 0.0};
  return rlcReflection(freq_hz, layout_.params.frequency, q_, layout_.params.line_impedance);
}

std::array<Complex, 2> VaaSolver::pairNetwork(size_t pair, double freq_hz) const {
  // The pair's line with the modulator folded into its electrical length, as the exact symmetric
  // 2-port between the two element ports (em/vaa_line.h).
  const Complex theta = pairElectricalLength(lineAttenuation(freq_hz), lineBeta(freq_hz), layout_.pairs.at(pair).line_length,
                                             options_.modulator_state, options_.modulator_phase_deg,
                                             options_.modulator_loss_db);
  return em::pairNetwork(theta, layout_.params.line_impedance, elementImpedance(freq_hz));
}

Complex VaaSolver::lineTransmission(size_t pair, double freq_hz) const { return pairNetwork(pair, freq_hz)[1]; }

Complex VaaSolver::portReflection(size_t pair, double freq_hz) const { return pairNetwork(pair, freq_hz)[0]; }

// ---------------------------------------------------------------- solve

std::array<double, 2> VaaSolver::worldPattern(const Direction& world, double freq_hz) const {
  const Direction dt = tagDirection(rot_, world);
  return worldPatternVector(rot_, world, dt, elementPattern(dt, freq_hz));
}

Complex VaaSolver::elementImpedance(double freq_hz) const {
  const double z0 = layout_.params.line_impedance;
  if (!options_.mismatch) return {z0, 0.0};
  return antennaImpedance(elementReflection(freq_hz), z0);
}

Complex VaaSolver::shortReflection(double freq_hz) const { return em::shortReflection(elementImpedance(freq_hz)); }

Complex VaaSolver::platePartBroadside(double freq_hz) const {
  // The board rectangle at the ground, co-pol along the patches' polarization (y).
  // (x for patches fed on their +x edge: feed_x).
  return broadsidePlateAmplitude(layout_.board_lo, layout_.board_hi, -layout_.params.substrate_thickness,
                                 layout_.params.feed_x ? Vec3::UnitX() : Vec3::UnitY(), freq_hz);
}

Complex VaaSolver::antennaPhase(double freq_hz) const {
  if (options_.antenna_phase_deg) return std::polar(1.0, *options_.antenna_phase_deg * kPi / 180.0);
  // Broadside absorption: -Gamma_sc A q = -|q| s_plate / |s_plate|, q = (p(0) . y)^2 the co-pol
  // self-term pattern product at broadside (real, > 0; q = (p(0) . x)^2 for feed_x).
  const auto p0 = elementPattern({0.0, 0.0}, freq_hz);  // theta_hat = x, phi_hat = y at (0, 0)
  TF_CHECK(p0[layout_.params.feed_x ? 0 : 1] * p0[layout_.params.feed_x ? 0 : 1] > 0);
  const Complex sp = platePartBroadside(freq_hz);
  TF_CHECK(std::abs(sp) > 0);
  return absorptionPhase(sp, shortReflection(freq_hz));
}

bool VaaSolver::modeSums(const Vec3& rr, const Vec3& ro, const Direction& radar, const Direction& obs, double f,
                         ModeSums& m) const {
  m.rx = worldPattern(radar, f);  // (theta, phi) components at the radar, world basis
  m.tx = worldPattern(obs, f);    // at the observer
  if (m.rx[0] == 0 && m.rx[1] == 0) return false;
  if (m.tx[0] == 0 && m.tx[1] == 0) return false;
  const double k = wavenumber(f);
  std::vector<std::array<Complex, 2>> net(layout_.pairs.size());
  for (size_t kp = 0; kp < net.size(); ++kp) net[kp] = pairNetwork(kp, f);
  m.through = m.self = m.reflected = Complex(0.0, 0.0);
  for (size_t e = 0; e < pos_.size(); ++e) {
    const Vec3& xe = pos_[e];
    const Vec3& xp = pos_[static_cast<size_t>(partner_[e])];
    const auto& s = net[pairOf_[e]];
    m.through += s[1] * std::exp(Complex(0.0, k * (rr.dot(xe) + ro.dot(xp))));
    const Complex self = std::exp(Complex(0.0, k * (rr + ro).dot(xe)));
    m.self += self;
    m.reflected += s[0] * self;
  }
  return true;
}

std::vector<Amplitudes> VaaSolver::terms(const Direction& radar, const std::optional<Direction>& observer,
                                         const std::vector<double>& freqs_hz, bool antenna, bool selfTerm) const {
  const Direction obs = observer.value_or(radar);
  const Vec3 rr = directionVector(radar), ro = directionVector(obs);
  std::vector<Amplitudes> out(freqs_hz.size());
  for (size_t fi = 0; fi < freqs_hz.size(); ++fi) {
    const double f = freqs_hz[fi];
    ModeSums m;
    if (!modeSums(rr, ro, radar, obs, f, m)) continue;
    // Antenna mode: the through terms (S21 of the pair network) and the part the pair network
    // reflects back into the same port (S11), re-radiated by the same element. Short-to-matched
    // term: -Gamma_sc times the plain self re-radiation.
    Complex sum(0.0, 0.0);
    if (antenna) sum += m.through + m.reflected;
    if (selfTerm) sum -= shortReflection(f) * m.self;
    out[fi] = projectPattern(kC0 / f / std::sqrt(4 * kPi) * antennaPhase(f) * sum, m.tx, m.rx);
  }
  return out;
}

}  // namespace tagforge::em
