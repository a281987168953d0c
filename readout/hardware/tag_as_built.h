#pragma once
// The tag as built: surface roughness of the CR faces and self-occlusion (engine-neutral in the
// sense that any CR model's amplitude is scaled; the slant scene applies it per CR).
//
// "impairments.tag":
// | key            | unit | default (ti-iwr1443) | valid range  | source |
// |----------------|------|----------------------|--------------|--------|
// | roughness_rms  | m    | 3.2 um               | [0, 1 mm]    | MilliSign 8.2: CNC-machined aluminium; Ra 3.2 um, the usual as-machined finish (ISO 1302 N8) |
// | face_angle_rms | deg  | 0.25 deg             | [0, 5] deg   | ISO 2768-m general angular tolerance +-0 deg 30' for 10-50 mm legs (CNC part without a tighter callout); uniform over it: rms 0.29 deg |
// | variants, seed | -    | 8, 1                 |              | perturbed-CR draws (with face_angle_rms) |
// | occlusion      | bool | true                 |              | self-occlusion on/off |
// | rcs_loss       | dB   | 12 dB                | [0, 40] dB   | documented fit to MilliSign Fig. 17e: the SBR tag stands 34 / 29 dB over sand / grass (gamma -15 / -10 dB) where the paper measured ~20 dB; the same deficit is half of the Fig. 11e detection-limit gap (docs/readout.md, calibration). Not explained by the modelled fabrication errors (their SBR loss is < 0.5 dB) |
//
// Roughness (Ruze, "Antenna tolerance theory - a review", Proc. IEEE 54(4), 1966): a surface of
// rms height deviation eps reflecting at incidence cos(t_i) adds a phase 2 k eps cos(t_i); over a
// trihedral's three bounces the incidence cosines are the direction cosines of the look direction
// in the CR frame, whose squares sum to 1, so the coherent power falls by exactly
//   L_rough = exp(-(4 pi eps / lambda)^2)          (amplitude exp(-(4 pi eps / lambda)^2 / 2)).
// Self-occlusion: a CR contributes only where its triple bounce can happen in place on the tag:
//   - the radar must be above the tag plane (tag-frame z of the direction to the radar > 0): the
//     base plate blocks everything from behind or below;
//   - the direction to the radar must lie in the CR's open octant (all three canonical direction
//     cosines > 0): outside it there is no triple bounce, only the outer faces' single bounces,
//     which sit against the base and the neighbouring CRs;
//   - neighbour blockage: points on the CR's three faces are traced toward the radar through the
//     whole tag (the other CRs and the base plate; its own faces excluded, SBR of the CR alone
//     handles those); with f the clear fraction, the entry and exit apertures are each clear with
//     probability f, so the amplitude scales by f^2.
#include <map>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "geometry/generators.h"

namespace tagforge::readout::hardware {

double roughnessAmplitudeFactor(double rms_m, double lambda_m);

// The mounted CR (geometry::makeMountedCr) with each triangular face turned about one of its
// corner edges by N(0, rms) (a face-angle / orthogonality error of the part as machined); its RCS
// loss is what SBR of this mesh gives, not an assumed formula.
geometry::Mesh perturbedMountedCr(const geometry::CrArrayParams& p, double rms_rad, std::mt19937_64& rng);

// Occlusion of every CR of one tag (tag frame), built once per tag.
class TagOcclusion {
 public:
  explicit TagOcclusion(const geometry::CrArrayParams& p, int points_per_face = 6);
  ~TagOcclusion();
  // Amplitude factor in [0, 1] of the CR (bit, row) for a radar at `radar_tag` (tag frame).
  double factor(int bit, int row, const Eigen::Vector3d& radar_tag) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tagforge::readout::hardware
