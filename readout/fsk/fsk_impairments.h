#pragma once
// Physical impairments of the Hawkeye / EVAL-TINYRAD chain (docs/readout-fsk.md, "Impairments").
// Radar block key "impairments": "none" (the ideal chain, the default of every preset),
// "hawkeye" (the calibrated set below) or an object {"preset": "none"|"hawkeye", any key below}.
//
// | key (radar "impairments") | field                 | unit | "hawkeye" value | valid range | source |
// |---------------------------|-----------------------|------|-----------------|-------------|--------|
// | system_loss               | system_loss           | dB   | 13 dB           | [0, 80] dB  | fit: the one link loss (tag modulation / conversion loss of the FSK Van Atta, cable, implementation) that puts Fig. 17's detection at 96 % (160 m) and 54 % (180 m); see docs |
// | multipath_suppression     | multipath_suppression | dB   | 20 dB           | [0, 80] dB  | Hawkeye Fig. 8: NLOS (off-retro) paths >= 20 dB below LOS |
// | reflectors[i].point, .normal | -                  | m, - | none            | a plane     | the room: walls, floor, ceiling as infinite planes (image sources) |
// | reflectors[i].permittivity | eps_r                | -    | 5.24            | [1, 100]    | ITU-R P.2040-1 Table 3, concrete (1-100 GHz): eps' = 5.24 |
// | reflectors[i].conductivity | sigma                | S/m  | 0.0462 f_GHz^0.7822 | [0, 1e3] | ITU-R P.2040-1 Table 3, concrete |
// | tag blockers (scenario)   | see fsk_scenario.h   |       |                 |             | ITU-R P.2040-1 Table 3: plywood eps' 2.71, sigma 0.33 S/m; ceiling board (the cardboard proxy) eps' 1.48, sigma 0.0011 f_GHz^1.075 |
//
// Models (all static geometry; moving tags see LOS only):
//  - Link: every echo's power over system_loss.
//  - Multipath (image sources): for a plane with Fresnel coefficient Gamma(theta) (TE, lossy
//    dielectric half space), the radar's image across the plane gives three extra tag paths:
//    radar -> tag -> plane -> radar and its reverse (the tag scatters away from the direction it was
//    lit from: the Van Atta's retro-directivity suppresses it, amplitude Gamma / sqrt(suppression)),
//    and radar -> plane -> tag -> plane -> radar (retro-reflected back along the image, amplitude
//    Gamma^2 / sqrt(suppression): Fig. 8 measures every NLOS tap >= 20 dB below LOS, antenna
//    patterns included). Amplitudes carry the paths' spreading (1 / (r_a r_b)).
//  - Blockage: a thin sheet (thickness d, complex permittivity eps = eps' - j sigma / (w eps0))
//    between radar and tag, normal incidence: the slab's transmission
//    T = (1 - r^2) e^{-j k1 d} / (1 - r^2 e^{-2 j k1 d}), r = (1 - n) / (1 + n), k1 = n k0,
//    referred to free space (times e^{+j k0 d}); the echo passes twice: T^2 in amplitude and the
//    excess delay 2 (Re n - 1) d / c (the group delay of a thin, weakly dispersive sheet).
//  - Tag oscillator (scenario key tags[i].temperature): the Arduino-class control board of Fig. 20,
//    f_m(T) = f_m (1 + 1e-6 (c1 (T - T0) + c2 (T - T0)^2)), T0 = 23.7 C,
//    c1 = 10.80 ppm/K, c2 = 0.3663 ppm/K^2: the quadratic through Fig. 20's three temperatures
//    (9.54, 23.7, 38.43 C: 150.901 ... 150.949 kHz, split by the two no-elimination errors; docs).
//  - Per-board delay offset (tags[i].delay_offset, m): the echo's range + offset (PCB / soldering,
//    Hawkeye Sec. 5); calibrated with a tag at a known distance (calibrateRangeOffset, fsk_scenario.h).
#include <complex>
#include <vector>

#include <Eigen/Core>

namespace tagforge {
class ObjectReader;
}

namespace tagforge::readout {

struct FskReflector {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  // unit
  double permittivity = 5.24;
  double conductivity = -1.0;  // S/m; < 0: ITU-R P.2040 concrete at the radar's centre frequency
};

struct FskImpairments {
  bool enabled = false;
  double system_loss = 1.0;             // linear power
  double multipath_suppression = 100.0; // linear power (20 dB)
  std::vector<FskReflector> reflectors;
};

FskImpairments fskImpairmentsPreset(const std::string& name);  // "none" | "hawkeye"
FskImpairments parseFskImpairments(ObjectReader& radar_reader);  // reads the radar's "impairments" key

// One extra (or the LOS) echo path of a tag: amplitude factor relative to a unit scatterer at 1 m x 1 m
// (i.e. already divided by r_a r_b) and its total length (m).
struct FskPath {
  std::complex<double> amplitude;
  double length_m = 0.0;
};

// The LOS path and the image paths of the reflectors for a tag at `tag` seen from tx and rx.
std::vector<FskPath> fskTagPaths(const FskImpairments& imp, const Eigen::Vector3d& tx, const Eigen::Vector3d& rx,
                                 const Eigen::Vector3d& tag, double freq_hz);

// Fresnel TE reflection of a lossy dielectric half space at incidence cos(theta).
std::complex<double> fresnelTe(std::complex<double> eps, double cos_theta);

// Normal-incidence slab: one-way transmission (referred to free space) and excess delay (s).
struct SlabTransmission {
  std::complex<double> t;
  double excess_delay_s = 0.0;
};
SlabTransmission slabTransmission(double thickness_m, double permittivity, double conductivity_s_per_m, double freq_hz);

// ITU-R P.2040-1 Table 3 conductivity sigma = c f_GHz^d (S/m).
double ituConductivity(double c, double d, double freq_hz);

// Fig. 20's oscillator: the f_m offset in ppm at temperature t_c (C).
double tagOscillatorPpm(double t_c);

}  // namespace tagforge::readout
