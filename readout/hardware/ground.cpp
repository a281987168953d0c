// Ground surfaces and the specular bounce (ground.h).
#include "readout/hardware/ground.h"

#include <cmath>
#include <stdexcept>

#include "core/units.h"

namespace tagforge::readout::hardware {

Surface surface(const std::string& name) {
  if (name == "grass") return {name, -10.0, {5.0, -1.5}, false, 10e-3};
  if (name == "sand") return {name, -15.0, {2.5, -0.03}, false, 2e-3};
  if (name == "asphalt") return {name, -20.0, {3.2, -0.1}, false, 0.5e-3};
  if (name == "water") return {name, -30.0, {9.8, -17.0}, false, 0.3e-3};
  if (name == "metal") return {name, -40.0, {1.0, 0.0}, true, 0.0};
  throw std::invalid_argument("unknown ground surface \"" + name +
                              "\"; known: \"sand\", \"grass\", \"asphalt\", \"water\", \"metal\"");
}

std::complex<double> specularReflection(const Surface& s, double psi, bool vertical, double freq_hz) {
  const double k = 2.0 * kPi * freq_hz / kSpeedOfLight;
  const double sp = std::sin(psi), cp = std::cos(psi);
  const double rough = std::exp(-2.0 * std::pow(k * s.rms_height_m * sp, 2));
  if (s.pec) return (vertical ? 1.0 : -1.0) * rough;
  const std::complex<double> root = std::sqrt(s.eps - cp * cp);
  const std::complex<double> g = vertical ? (s.eps * sp - root) / (s.eps * sp + root) : (sp - root) / (sp + root);
  return g * rough;
}

}  // namespace tagforge::readout::hardware
