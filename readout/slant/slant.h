#pragma once
// The slant-range readout (MilliSign Sec. 6-7): IF cube -> spectral points (Root-MUSIC or the
// range-FFT baseline) -> 3-D point cloud with power -> DBSCAN -> tag clusters -> bits -> metrics.
//
// | key (JSON "processing") | field             | unit | default      | valid range                  |
// |-------------------------|-------------------|------|--------------|------------------------------|
// | engine                  | engine            | -    | "rootmusic"  | "rootmusic" | "fft"          |
// | rootmusic.*             | music             | -    | rootmusic.h  | see rootmusic.h              |
// | fft.*                   | fft               | -    | range_fft.h  | see range_fft.h              |
// | eps_power               | eps_power_db      | dB   | 6 dB         | (0, 60]                      |
// | eps_position            | eps_position_m    | m    | 0.75 m       | (0, 10]: must exceed the largest gap between a tag's consecutive "1" bits ((N-1) d_x at worst) plus the position error |
// | min_samples             | min_samples       | -    | 2            | 1 .. 100                     |
// | min_range               | min_range_m       | m    | 0.5 m        | [0, max_range)               |
// | max_range               | max_range_m       | m    | unaliased    | (min_range, unaliased]       |
// | slot_tolerance          | slot_tolerance    | -    | 0.3          | (0, 0.5): |offset| in bit slots |
// | position_tolerance      | position_tolerance_m | m | 0.5 m        | (0, 10]: bit 0 within this of the truth |
// | motion_compensation     | motion_compensation | - | true         | bool: undo the ego-motion along the boresight (below) |
//
// Angles: for every pair of virtual channels lambda/2 apart along h (same e), the phase of
// sum c_j conj(c_i) is pi (f_0 / f_c) u_h (the amplitudes refer to sample 0, at the chirp's start
// frequency f_0); likewise along e (u = unit vector to the scatterer in the radar frame), summed
// over the chirps used; azimuth atan2(u_h, u_b), elevation asin(u_e).
// Motion compensation (pose.velocity, known on a UAV from its IMU/GNSS): over a frame (32 loops x
// 3 TX x 200 us = 19.2 ms) a radar closing at 3.5 m/s moves 6.7 cm, more than R_res, so the
// tones migrate across chirps. processFrame first removes the boresight component of the motion
// from every chirp: x_k[n] *= exp(+j 2 pi (f_0 + S t_n) dd_k / c), dd_k = -2 (b.v) t_k. The
// residual per root, (u - b).v, is small near boresight and handled as follows. TDM transmitters fire one chirp
// interval apart, so a static scatterer in direction u shows a phase 2 k_0 (u.v) t_tx across the
// virtual array; its residual is removed per root (u from boresight, then refined twice), and the range is
// corrected for range-Doppler coupling, R = R_beat + f_0 (u.v) / S.
// Clustering: DBSCAN on (power dB / eps_power, x / eps_position, y / eps_position, z / eps_position).
// Decoding a cluster (the tag cluster is one whose roots are ordered in range and alike in
// power): sorted by range, its first and last roots are the framing bits 0 and N-1 (MilliSign's
// framing "1" + payload + "1"), the bit spacing is their range difference / (N - 1), every root
// must fall within slot_tolerance of a distinct slot; the bits are '1' at the occupied slots.
// Metrics (MilliSign 7.3.1), over all frames:
//   coding peaks: for every true '1' bit, the strongest root within R_res / 2 of its true range;
//   noise roots: the other roots within the tag's range span +- 2 bit spacings;
//   SNR = (mu1 - mu0)^2 / sigma^2, mu1 and sigma the mean and standard deviation of the coding-
//   peak amplitudes, mu0 the mean noise-root amplitude (amplitude = sqrt of the root's power);
//   BER = 0.5 erfc(sqrt(SNR / 8)); detection rate = frames with the tag decoded (cluster found
//   within position_tolerance, bits right) / frames.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "readout/slant/direct.h"
#include "readout/if_cube.h"
#include "readout/radar.h"
#include "readout/slant/range_fft.h"
#include "readout/slant/rootmusic.h"
#include "readout/slant/scene.h"

namespace tagforge::readout {

enum class Engine { RootMusic, Fft };

struct SlantProcessing {
  Engine engine = Engine::RootMusic;
  RootMusicParams music;
  RangeFftParams fft;
  double eps_power_db = 6.0;
  double eps_position_m = 0.75;
  int min_samples = 2;
  double min_range_m = 0.5;
  double max_range_m = 0.0;  // 0: the radar's unaliased range
  double slot_tolerance = 0.3;
  double position_tolerance_m = 0.5;
  bool motion_compensation = true;
};

SlantProcessing parseProcessing(ObjectReader& r, const RadarParams& radar);

struct CloudPoint {
  double freq = 0.0;       // cycles/sample
  double range_m = 0.0;
  double azimuth = 0.0;    // rad
  double elevation = 0.0;  // rad
  double power_w = 0.0;
  Vec3 position = Vec3::Zero();  // world
  int label = -1;                // DBSCAN cluster
};

// Spectral points -> cloud (range window applied), angles from the virtual array.
std::vector<CloudPoint> pointCloud(const std::vector<SpectralPoint>& pts, const RadarParams& radar,
                                   const RadarPose& pose, const SlantProcessing& proc);
// The engine's spectral points for a cube.
std::vector<SpectralPoint> spectralPoints(const IfCube& cube, const SlantProcessing& proc);
// DBSCAN over the cloud (sets label).
void clusterCloud(std::vector<CloudPoint>& cloud, const SlantProcessing& proc);

struct DecodedTag {
  std::string bits;
  int cluster = -1;
  std::vector<int> points;      // indices into the cloud, by slot order
  std::vector<int> slots;
  double spacing_m = 0.0;       // slant-range step between bits
  Vec3 position = Vec3::Zero(); // bit 0 (the first root)
  double range_m = 0.0;         // of bit 0
  double mean_power_db = 0.0;
};

// Every cluster that decodes as an nbits tag, strongest first.
std::vector<DecodedTag> decodeClusters(const std::vector<CloudPoint>& cloud, int nbits, const SlantProcessing& proc);

// The cube with the boresight component of the ego-motion removed (above).
IfCube motionCompensated(const IfCube& cube, const RadarParams& radar, const RadarPose& pose);

// One frame processed: cloud and decoded tags.
struct FrameResult {
  std::vector<CloudPoint> cloud;
  std::vector<DecodedTag> tags;
  int signal_size = 0;
};
FrameResult processFrame(const IfCube& cube, const RadarParams& radar, const RadarPose& pose, const SlantProcessing& proc,
                         int nbits);

// Readout of every tag of a scene at one radar position over K frames.
struct TagReadout {
  std::string name;
  std::string expected;
  std::string decoded;            // most frequent decoded string of the matched cluster ("" if never found)
  double detection_rate = 0.0;
  double snr_db = 0.0;            // -inf when no coding peak was found
  double ber = 0.5;
  double range_error_m = 0.0;     // mean over decoded frames, |range of bit 0 - truth| (NaN if never decoded)
  double azimuth_error_deg = 0.0; // mean |az error| over the decoded roots and frames (NaN if never decoded)
  double elevation_error_deg = 0.0;
  int frames_decoded = 0;
};
struct SlantReadout {
  std::vector<TagReadout> tags;
  int frames = 0;
  double r = 0, theta = 0, phi = 0;  // radar position (m, rad)
  FrameResult last;                  // the last frame's cloud and clusters (for reports)
};

struct SlantRun {
  int frames = 32;
  uint64_t seed = 1;
  double frame_period_s = 0.0;   // time between frame starts (0: frames repeat at the same pose)
  bool direct_sbr = false;       // tags from a direct SBR run of the whole tag (readout/slant/direct.h)
  DirectOptions direct;
  // Recorded IF (readout/capture/capture.h): frame f's cube comes from frame_source instead of the
  // synthesis; frame_sink sees every frame's cube before it is processed (tagforge simulate).
  std::function<IfCube(int frame)> frame_source;
  std::function<void(int frame, const IfCube&)> frame_sink;
};

SlantReadout readSlant(const RadarParams& radar, const Scene& scene, const SlantProcessing& proc, double r,
                       double theta, double phi, const SlantRun& run);

// Deterministic per-(seed, a, b, c) 64-bit mixing (SplitMix64), for frame and grid-point seeds.
uint64_t mixSeed(uint64_t seed, uint64_t a, uint64_t b = 0, uint64_t c = 0);

}  // namespace tagforge::readout
