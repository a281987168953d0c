#pragma once
// Closed forms (physical optics / geometrical optics, high-frequency limit) used by tests and by
// design sanity checks. sigma in m^2; lengths in m. References: Knott, Shaeffer & Tuley,
// "Radar Cross Section", 2nd ed., Table 5.1 / ch. 6; Ruck et al., "Radar Cross Section Handbook".
#include <cmath>

namespace tagforge::em::analytic {

inline constexpr double kPi = 3.14159265358979323846;

inline double sinc(double x) { return std::abs(x) < 1e-12 ? 1.0 : std::sin(x) / x; }

// Flat plate of area A at normal incidence: 4 pi A^2 / lambda^2.
inline double plateNormal(double area, double lambda) { return 4 * kPi * area * area / (lambda * lambda); }
// Square plate, side a, monostatic in a principal plane at theta from the normal (PO):
// (4 pi A^2 / lambda^2) cos^2(theta) sinc^2(k a sin(theta)), both polarizations.
inline double squarePlatePattern(double a, double lambda, double theta) {
  const double k = 2 * kPi / lambda;
  const double s = sinc(k * a * std::sin(theta));
  return plateNormal(a * a, lambda) * std::cos(theta) * std::cos(theta) * s * s;
}
// 90-degree dihedral, faces a x b, double-bounce peak (45 deg in the plane normal to the fold).
inline double dihedralPeak(double a, double b, double lambda) { return 8 * kPi * a * a * b * b / (lambda * lambda); }
// Triangular trihedral, edge a, on its symmetric axis.
inline double triangularTrihedralPeak(double a, double lambda) { return 4 * kPi * std::pow(a, 4) / (3 * lambda * lambda); }
// Square trihedral, edge a, on its symmetric axis.
inline double squareTrihedralPeak(double a, double lambda) { return 12 * kPi * std::pow(a, 4) / (lambda * lambda); }
// Sphere of radius r >> lambda (optical region).
inline double sphere(double r) { return kPi * r * r; }

}  // namespace tagforge::em::analytic
