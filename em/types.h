#pragma once
// Shared EM types and the conventions of CONVENTIONS.md (Frames, Fields and signals):
//  * look direction r_hat(theta, phi) = (sin t cos p, sin t sin p, cos t); the radar sits there,
//    the monostatic incident wave propagates along k_i = -r_hat.
//  * polarization basis at r_hat: theta_hat = (cos t cos p, cos t sin p, -sin t),
//    phi_hat = (-sin p, cos p, 0); V = theta_hat, H = phi_hat. At theta = 0 the limit for phi.
//  * time-harmonic e^{+j w t}: a path of length d contributes e^{-j k d}.
//  * complex scattering amplitude s, sigma = |s|^2 (m^2):
//    s = lim_{R->inf} 2 sqrt(pi) R e^{jkR} E_s / E_i (per polarization pair, p = receive, q = transmit).
#include <array>
#include <complex>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tagforge::em {

using Vec3 = Eigen::Vector3d;
using Complex = std::complex<double>;
using CVec3 = Eigen::Vector3cd;

enum class Pol { VV = 0, HH = 1, VH = 2, HV = 3 };  // receive, transmit
inline constexpr std::array<Pol, 4> kAllPols = {Pol::VV, Pol::HH, Pol::VH, Pol::HV};
const char* polName(Pol p);
// Parses "VV", "HH", "VH", "HV" (case-insensitive); throws std::invalid_argument.
Pol parsePol(const std::string& s);

struct Direction {
  double theta = 0.0;  // rad, from +z
  double phi = 0.0;    // rad, from +x
};

inline Vec3 directionVector(const Direction& d) {
  return {std::sin(d.theta) * std::cos(d.phi), std::sin(d.theta) * std::sin(d.phi), std::cos(d.theta)};
}
inline Vec3 thetaHat(const Direction& d) {
  return {std::cos(d.theta) * std::cos(d.phi), std::cos(d.theta) * std::sin(d.phi), -std::sin(d.theta)};
}
inline Vec3 phiHat(const Direction& d) { return {-std::sin(d.phi), std::cos(d.phi), 0.0}; }

// Complex scattering amplitudes of the four polarization pairs, sigma_pq = |s_pq|^2.
struct Amplitudes {
  std::array<Complex, 4> s{};  // indexed by Pol
  Complex& operator[](Pol p) { return s[static_cast<int>(p)]; }
  const Complex& operator[](Pol p) const { return s[static_cast<int>(p)]; }
  Amplitudes& operator+=(const Amplitudes& o) {
    for (int i = 0; i < 4; ++i) s[i] += o.s[i];
    return *this;
  }
};

inline double wavenumber(double freq_hz) { return 2.0 * 3.14159265358979323846 * freq_hz / 299792458.0; }

}  // namespace tagforge::em
