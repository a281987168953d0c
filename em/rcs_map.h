#pragma once
// RCS maps: the CSV long format and JSON sidecar of CONVENTIONS.md (Files), and interpolation
// in angle and frequency for the design and readout layers.
//   header (monostatic): freq_hz,theta_deg,phi_deg,pol,rcs_m2,rcs_dbsm,s_re,s_im
//   header (bistatic):   freq_hz,theta_deg,phi_deg,theta_s_deg,phi_s_deg,pol,rcs_m2,rcs_dbsm,s_re,s_im
//   sidecar NAME.json beside NAME.csv: tool version, input and its SHA-256, method, rays per
//   wavelength at the highest frequency, max bounces, frequencies, grids, polarizations, wall time.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "em/types.h"

namespace tagforge::em {

struct RcsMapMeta {
  std::string tool_version;
  std::string input;          // spec or mesh path as given
  std::string input_sha256;   // hex of the input file's bytes
  std::string input_units;    // length unit an input mesh file was read in ("mm", "m", ...); "" for a spec
  std::string method;         // "sbr", "po", "vaa", ...
  double rays_per_lambda = 0; // at the highest frequency (0 when not ray-based)
  int max_bounces = 0;
  std::vector<double> frequencies_hz;
  std::vector<double> theta_deg, phi_deg;   // incidence (look) grid
  std::optional<double> theta_s_deg, phi_s_deg;  // bistatic observer (one direction), if any
  std::vector<Pol> pols;
  double wall_time_s = 0;
  Json extra = Json::object();  // method-specific facts (rays traced, mesh triangles, ...)
};

// A full tensor grid: frequencies x theta x phi x pols, s stored in that order (pol fastest).
class RcsMap {
 public:
  RcsMapMeta meta;
  std::vector<Complex> s;  // size nf * nt * np * npol

  bool bistatic() const { return meta.theta_s_deg.has_value(); }
  size_t index(size_t fi, size_t ti, size_t pi, size_t poli) const;
  Complex& at(size_t fi, size_t ti, size_t pi, size_t poli) { return s[index(fi, ti, pi, poli)]; }
  const Complex& at(size_t fi, size_t ti, size_t pi, size_t poli) const { return s[index(fi, ti, pi, poli)]; }
  // Allocates s for the grid in meta (zeros).
  void allocate();

  // Trilinear interpolation of the complex amplitude (freq in Hz, angles in rad) inside the
  // grid; outside the grid range an InputError names the axis and the range. Axes with a single
  // value must be matched exactly (to 1e-9 relative).
  Complex interpolateAmplitude(double freq_hz, double theta, double phi, Pol pol) const;
  // Trilinear interpolation of sigma in dB (smooth where |s| varies over decades), returned in m^2.
  double interpolateRcs(double freq_hz, double theta, double phi, Pol pol) const;
};

// Writes NAME.csv and NAME.json atomically (temporary files, then rename).
void writeRcsMap(const RcsMap& map, const std::string& csvPath);
// The same files from a sample source instead of an in-memory map (sweeps that stream their
// results): source(fi, dir, out) fills out[0 .. npol) for frequency fi and direction
// dir = ti * n_phi + pi; it is called once per (fi, dir) in row order (fi slowest).
using RcsSampleSource = std::function<void(size_t fi, size_t dir, Complex* out)>;
void writeRcsMapStreamed(const RcsMapMeta& meta, const RcsSampleSource& source, const std::string& csvPath);
// Reads and checks: exact header, sidecar present and consistent with the rows (grids,
// frequencies, pols, row count), every row parses; InputError naming the file (and the line or
// JSON pointer) otherwise.
RcsMap readRcsMap(const std::string& csvPath);
// The sidecar path for a CSV path (NAME.csv -> NAME.json).
std::string sidecarPath(const std::string& csvPath);

// A requested map axis (frequencies or angles) in any order: a strictly monotonic list is kept
// as given (a decreasing 90:0:-2 included); any other order is sorted ascending and repeated
// values are dropped, because a map's axes are monotonic. The caller says so to the user when
// `reordered`. Values must be finite (checked by the caller, which knows the field's name).
struct OrderedAxis {
  std::vector<double> values;
  bool reordered = false;
  size_t dropped = 0;  // repeated values removed
};
OrderedAxis orderAxis(std::vector<double> v);

}  // namespace tagforge::em
