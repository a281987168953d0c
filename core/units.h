#pragma once
// Unit strings of CONVENTIONS.md: "23 mm", "79 GHz", "110 us", "45 deg", "12 dBm", "10 dBi",
// "-20 dBsm". Everything is converted to SI here, once, where the value is read.
// A bare number is SI (m, Hz, s, W, m^2, linear gain), except angles: a bare angle is degrees.
#include <string>
#include <string_view>
#include <vector>

namespace tagforge {

enum class Quantity { Length, Frequency, Time, Angle, Power, Gain, Rcs, Density, Dimensionless };

const char* quantityName(Quantity q);
// The SI unit symbol a value of this quantity is stored in ("m", "Hz", "rad", ...).
const char* siUnit(Quantity q);
// Unit words accepted for a quantity, for error messages ("m, cm, mm, um, in").
std::string acceptedUnits(Quantity q);

// Parses "23 mm" / "23mm" / "0.023". Throws std::invalid_argument with a message that says
// what is wrong and what is allowed (no file/pointer: the caller adds them).
double parseQuantity(std::string_view text, Quantity q);
// Human-readable value for messages: lengths in mm, frequencies in GHz, angles in deg.
std::string formatQuantity(double si, Quantity q);
// A bare JSON number for quantity q, in SI (degrees -> radians for angles).
double bareToSi(double value, Quantity q);

// A CLI list or grid of values (CONVENTIONS, Command line): "45" (one value), "77GHz,79GHz"
// (a list) or "30:65:5" / "76GHz:81GHz:0.5GHz" (start:stop:step, stop included when it lies on
// the grid within 1e-9 of a step). Values are converted like parseQuantity (bare angles are
// degrees). Throws std::invalid_argument with a message saying what is wrong.
std::vector<double> parseValueList(std::string_view text, Quantity q);

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kSpeedOfLight = 299792458.0;  // m/s
inline constexpr double degToRad(double deg) { return deg * kPi / 180.0; }
inline constexpr double radToDeg(double rad) { return rad * 180.0 / kPi; }

}  // namespace tagforge
