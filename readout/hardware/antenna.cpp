// Antenna power patterns (parameter table and formulas in antenna.h).
#include "readout/hardware/antenna.h"

#include <algorithm>
#include <cmath>

#include "core/units.h"

namespace tagforge::readout::hardware {

namespace {

double arrayFactor2(int n, double d, double e) {
  const double psi = 2.0 * kPi * d * std::sin(e);
  const double den = double(n) * std::sin(0.5 * psi);
  if (std::abs(den) < 1e-12) return 1.0;
  const double af = std::sin(0.5 * double(n) * psi) / den;
  return af * af;
}

}  // namespace

void AntennaModel::prepare() {
  if (kind != Kind::PatchArray) return;
  const double ch = std::cos(0.5 * beamwidth_h);
  q_h = ch > 0.0 && ch < 1.0 ? std::log(0.5) / std::log(ch) : 0.0;
  // E plane: solve cos^q(e3) AF^2(e3) = 1/2 at e3 = bw_e / 2 (bisection; monotone in q).
  const double e3 = 0.5 * beamwidth_e;
  const double af = arrayFactor2(elements_e, spacing_e, e3);
  const double ce = std::cos(e3);
  if (af <= 0.5 || ce <= 0.0 || ce >= 1.0) {
    q_e = 0.0;
  } else {
    q_e = std::log(0.5 / af) / std::log(ce);
  }
}

double AntennaModel::gainAt(double off_e, double off_h) const {
  if (kind == Kind::Gaussian) {
    const double ue = off_e / beamwidth_e, uh = off_h / beamwidth_h;
    return peak_gain * std::pow(10.0, -1.2 * (ue * ue + uh * uh));
  }
  if (std::abs(off_e) >= 0.5 * kPi || std::abs(off_h) >= 0.5 * kPi) return peak_gain / front_to_back;
  const double g = std::pow(std::cos(off_h), q_h) * std::pow(std::cos(off_e), q_e) *
                   arrayFactor2(elements_e, spacing_e, off_e);
  return peak_gain * std::max(g, 1.0 / front_to_back);
}

double AntennaModel::gain(double u_h, double u_e, double u_b) const {
  if (kind == Kind::PatchArray && u_b <= 0.0) return peak_gain / front_to_back;
  return gainAt(std::atan2(u_e, u_b), std::atan2(u_h, u_b));
}

std::string AntennaModel::describe() const {
  if (kind == Kind::Gaussian) return "gaussian: G_dB = G0_dB - 12 ((e/bw_e)^2 + (h/bw_h)^2)";
  return "patch_array: G0 cos^q_h(h) cos^q_e(e) |AF_" + std::to_string(elements_e) +
         "(e)|^2, q_h = " + std::to_string(q_h) + ", q_e = " + std::to_string(q_e) + ", floor G0/front_to_back";
}

}  // namespace tagforge::readout::hardware
