// Impairments of the Hawkeye / EVAL-TINYRAD chain: parameter table and models in fsk_impairments.h.
#include "readout/fsk/fsk_impairments.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/json_reader.h"
#include "core/units.h"

namespace tagforge::readout {

namespace {
constexpr double kC = 299792458.0;
constexpr double kEps0 = 8.8541878128e-12;
using cdd = std::complex<double>;

// ITU-R P.2040-1 Table 3, concrete: sigma = 0.0462 f_GHz^0.7822.
double concreteConductivity(double f_hz) { return ituConductivity(0.0462, 0.7822, f_hz); }

cdd complexPermittivity(double eps_r, double sigma, double f_hz) {
  return {eps_r, -sigma / (2.0 * std::numbers::pi * f_hz * kEps0)};
}

Eigen::Vector3d mirror(const Eigen::Vector3d& p, const FskReflector& r) {
  return p - 2.0 * (p - r.point).dot(r.normal) * r.normal;
}
}  // namespace

double ituConductivity(double c, double d, double freq_hz) { return c * std::pow(freq_hz * 1e-9, d); }

FskImpairments fskImpairmentsPreset(const std::string& name) {
  FskImpairments m;
  if (name == "none") return m;
  if (name == "hawkeye") {
    m.enabled = true;
    m.system_loss = std::pow(10.0, 13.0 / 10.0);
    m.multipath_suppression = 100.0;
    return m;
  }
  throw std::invalid_argument("unknown impairments \"" + name + "\"; known: \"none\", \"hawkeye\"");
}

FskImpairments parseFskImpairments(ObjectReader& r) {
  if (!r.has("impairments")) return {};
  const Json& j = r.raw("impairments");
  if (j.is_string()) {
    try {
      return fskImpairmentsPreset(j.get<std::string>());
    } catch (const std::invalid_argument& e) {
      r.fail("impairments", e.what());
    }
  }
  ObjectReader o(j, r.file(), r.pointer("impairments"));
  FskImpairments m;
  try {
    m = fskImpairmentsPreset(o.string("preset", "hawkeye"));
  } catch (const std::invalid_argument& e) {
    o.fail("preset", e.what());
  }
  m.enabled = true;
  m.system_loss = o.quantity("system_loss", Quantity::Gain, m.system_loss, Bounds::closed(1.0, 1e8));
  m.multipath_suppression =
      o.quantity("multipath_suppression", Quantity::Gain, m.multipath_suppression, Bounds::closed(1.0, 1e8));
  if (const Json* refl = o.rawOptional("reflectors")) {
    if (!refl->is_array() || refl->size() > 16) o.fail("reflectors", "expected an array of up to 16 planes");
    for (size_t i = 0; i < refl->size(); ++i) {
      ObjectReader p((*refl)[i], r.file(), jsonPointerChild(o.pointer("reflectors"), i));
      FskReflector f;
      const auto pt = p.triple("point", Quantity::Length);
      const auto nm = p.triple("normal", Quantity::Dimensionless, true);
      f.point = Eigen::Vector3d(pt[0], pt[1], pt[2]);
      f.normal = Eigen::Vector3d(nm[0], nm[1], nm[2]).normalized();
      f.permittivity = p.quantity("permittivity", Quantity::Dimensionless, f.permittivity, Bounds::closed(1.0, 100.0));
      f.conductivity = p.quantity("conductivity", Quantity::Dimensionless, -1.0, Bounds::closed(-1.0, 1e3));
      p.finish();
      m.reflectors.push_back(f);
    }
  }
  o.finish();
  return m;
}

cdd fresnelTe(cdd eps, double cos_theta) {
  const double s2 = 1.0 - cos_theta * cos_theta;
  const cdd root = std::sqrt(eps - s2);
  return (cos_theta - root) / (cos_theta + root);
}

SlabTransmission slabTransmission(double d, double eps_r, double sigma, double f_hz) {
  const cdd eps = complexPermittivity(eps_r, sigma, f_hz);
  cdd n = std::sqrt(eps);
  if (n.imag() > 0) n = std::conj(n);  // e^{+j w t}: a lossy medium has Im n < 0
  const double k0 = 2.0 * std::numbers::pi * f_hz / kC;
  const cdd r = (1.0 - n) / (1.0 + n);
  const cdd ph = std::exp(cdd(0.0, -1.0) * n * k0 * d);
  SlabTransmission s;
  s.t = (1.0 - r * r) * ph / (1.0 - r * r * ph * ph) * std::polar(1.0, k0 * d);
  s.excess_delay_s = (n.real() - 1.0) * d / kC;
  return s;
}

double tagOscillatorPpm(double t_c) {
  const double x = t_c - 23.7;
  return 10.79894 * x + 0.3662912 * x * x;
}

std::vector<FskPath> fskTagPaths(const FskImpairments& imp, const Eigen::Vector3d& tx, const Eigen::Vector3d& rx,
                                 const Eigen::Vector3d& tag, double freq_hz) {
  const double rtx = (tag - tx).norm(), rrx = (tag - rx).norm();
  std::vector<FskPath> out{{cdd(1.0 / (rtx * rrx), 0.0), rtx + rrx}};
  if (!imp.enabled) return out;
  const double offRetro = 1.0 / std::sqrt(imp.multipath_suppression);
  for (const FskReflector& f : imp.reflectors) {
    // Both radar and tag must lie in front of the plane.
    if ((tx - f.point).dot(f.normal) <= 0.0 || (tag - f.point).dot(f.normal) <= 0.0) continue;
    const double sigma = f.conductivity >= 0.0 ? f.conductivity : concreteConductivity(freq_hz);
    const cdd eps = complexPermittivity(f.permittivity, sigma, freq_hz);
    const Eigen::Vector3d txi = mirror(tx, f), rxi = mirror(rx, f);
    const double atx = (tag - txi).norm(), arx = (tag - rxi).norm();
    // Incidence at the plane: the image ray's angle to the normal.
    const cdd gtx = fresnelTe(eps, std::abs((tag - txi).normalized().dot(f.normal)));
    const cdd grx = fresnelTe(eps, std::abs((tag - rxi).normalized().dot(f.normal)));
    out.push_back({gtx * offRetro / (atx * rrx), atx + rrx});     // tx -> plane -> tag -> rx
    out.push_back({grx * offRetro / (rtx * arx), rtx + arx});     // tx -> tag -> plane -> rx
    // Via the plane both ways: retro-reflected, but seen by both antennas off boresight; Fig. 8
    // measures every NLOS tap >= 20 dB below LOS, so the suppression bounds this path too.
    out.push_back({gtx * grx * offRetro / (atx * arx), atx + arx});
  }
  return out;
}

}  // namespace tagforge::readout
