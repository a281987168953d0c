#pragma once
// Direct SBR readout of a whole tag (the `--direct-sbr` flag): instead of one point scatterer per
// CR, the IF is the tag's own stepped-frequency response. FMCW under stop-and-go is a frequency
// sweep: sample n sees the tag's monostatic amplitude s(f_n) at f_n = f_0 + S n / f_s, so
//   x[n] += A s(f_n) exp(-j 2 pi f_n (d + d' t_n) / c),  A as in synth.h with s moved out,
// d the two-way path from the TX and RX phase centres to the tag's reference point (its frame
// origin, bit 0's corner) and s(f) phase-referenced to that point (em/ convention). s(f) comes
// from SBR of the whole tag mesh (CRs, base plate, '0' cells; couplings and edges included) at
// `frequencies` points across the sweep, interpolated linearly in frequency after removing the
// phase ramp of the tag's centre (so the residual varies slowly). One direction per tag: the
// tag's reference point to the radar (the tag is in the far field of each virtual element pair
// but not of the whole baseline; the per-channel geometry is kept exactly through d).
//
// | parameter        | unit | default | valid range |
// |------------------|------|---------|-------------|
// | frequencies      | -    | 129     | 2 .. 4096   |
// | rays_per_lambda  | -    | 6       | [1, 100]    |
#include <vector>

#include "readout/if_cube.h"
#include "readout/radar.h"
#include "readout/slant/scene.h"

namespace tagforge::readout {

struct DirectOptions {
  int frequencies = 129;
  double rays_per_lambda = 6.0;
};

struct TagResponse {
  Vec3 reference = Vec3::Zero();  // world position of the phase reference (the tag's origin)
  std::vector<cd> s;              // per IF sample n: s(f_n) for the radar's polarization
};

TagResponse directTagResponse(const SceneTag& tag, const RadarParams& radar, const RadarPose& pose, em::Pol pol,
                              const DirectOptions& opt);

// Adds the tag's IF to every channel and chirp of the cube (t0: frame start time).
void addTagResponse(IfCube& cube, const RadarParams& radar, const RadarPose& pose, const TagResponse& r,
                    double atm_db_per_m, double t0);

}  // namespace tagforge::readout
