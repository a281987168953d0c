#pragma once
// The radar's hardware impairments: the radar JSON key "impairments" ("none", or an object of
// per-model blocks; each block may be "none" or carry "enabled": false). Every parameter is a
// plain key, so a JSON pointer such as /impairments/losses/implementation names it (calibrate).
//
// Blocks and their parameter tables (defaults are the calibrated ti-iwr1443 preset):
//   antenna      readout/hardware/antenna.h
//   receiver     readout/hardware/receiver.h
//   phase_noise  readout/hardware/phase_noise.h
//   channels, leakage, losses   readout/hardware/channels.h
//   tag          readout/hardware/tag_as_built.h   (roughness, face-angle errors, self-occlusion, rcs_loss)
//   ground       readout/hardware/ground.h (surfaces) and the table below
//   chirp        the table below
//
// | key (JSON)             | unit | default (ti-iwr1443) | valid range     | source |
// |------------------------|------|----------------------|-----------------|--------|
// | chirp.slope_error_ppm  | ppm  | 100                  | [-1e4, 1e4]     | documented fit to MilliSign 7.2.1's 3.5 mm range error at 12.6 m (eps R = 1.26 mm); stands for every range-proportional bias (slope, sample-clock and range-bias calibration residuals) |
// | chirp.quadratic        | Hz   | 0.5 MHz              | [-1 GHz, 1 GHz] | assumed: peak deviation of a bowed ramp, 1.25e-4 of the 4 GHz sweep (fractional-N ramp generators stay within 1e-4..1e-3, Brooker, "Understanding millimetre wave FMCW radars", 2005) |
// | ground.multipath       | bool | true                 |                 | double ground bounce of each CR (scene.h) when the scene has a named ground |
// | ground.height          | m    | 0                    | [0, 100]        | ground plane at world z = -height |
// A default-constructed Impairments is "none": the ideal chain, bit-identical to the code before
// the impairments existed.
#include <cstdint>
#include <string>

#include "core/json_reader.h"
#include "readout/hardware/antenna.h"
#include "readout/hardware/phase_noise.h"
#include "readout/hardware/receiver.h"

namespace tagforge::readout::hardware {

struct AntennaBlock {
  bool enabled = false;
  AntennaModel::Kind kind = AntennaModel::Kind::PatchArray;
  int elements_e = 3;
  double spacing_e = 0.5;
  double front_to_back = 316.227766;  // 25 dB
};

struct ReceiverBlock {
  bool enabled = false;
  double noise_figure = 39.810717;  // 16 dB
  IfFilter filter{175e3, 1, 15e6, 4};
  int adc_bits = 12;
  double adc_headroom = 1e4;        // 40 dB (power ratio)
  double iq_gain = 1.011579;        // 0.1 dB (amplitude)
  double iq_phase = 0.017453293;    // 1 deg
  double dc_offset = 0.1;           // -10 dB (power ratio to noise per rail)
};

struct PhaseNoiseBlock {
  bool enabled = false;
  PhaseNoiseMask mask{{{1e4, -82.0}, {1e5, -86.0}, {1e6, -93.0}, {1e7, -118.0}}};
};

struct ChirpBlock {
  bool enabled = false;
  double slope_error = 0.0;      // fractional (ppm / 1e6): S_true = S (1 + slope_error)
  double quadratic_hz = 0.0;     // peak frequency deviation of the quadratic non-linearity
};

struct ChannelsBlock {
  bool enabled = false;
  double tx_phase_rms = 0.0, rx_phase_rms = 0.0;  // rad
  double gain_rms_db = 0.0;                        // dB, per TX and per RX
  double position_rms = 0.0;                       // m, per element, in the array plane
  uint64_t seed = 1;
};

struct LeakageBlock {
  bool enabled = false;
  double isolation = 1e4;   // TX-to-RX coupling, linear power ratio (40 dB)
  double distance = 0.02;   // m, coupling path length (one way)
};

struct LossesBlock {
  bool enabled = false;
  double radome = 1.0;          // two-way, linear power
  double implementation = 1.0;  // linear power
};

struct GroundBlock {
  bool enabled = false;
  bool multipath = true;  // specular ground-bounce paths (Fresnel); needs a scene "ground"
  double height = 0.0;    // m, ground plane z in the world (tag) frame below the tag's base
};

struct TagBlock {
  bool enabled = false;
  double face_angle_rms = 0.0;  // rad, per face, about its hinge edge
  double roughness_rms = 0.0;   // m
  int variants = 8;             // perturbed CRs solved by SBR (each CR uses one, by seed)
  uint64_t seed = 1;
  bool occlusion = true;        // self-occlusion (tag plane, grazing, neighbour blockage)
  double rcs_loss = 1.0;        // linear power: as-built return below the SBR model (documented fit)
};

struct Impairments {
  AntennaBlock antenna;
  ReceiverBlock receiver;
  PhaseNoiseBlock phase_noise;
  ChirpBlock chirp;
  ChannelsBlock channels;
  LeakageBlock leakage;
  LossesBlock losses;
  GroundBlock ground;
  TagBlock tag;
  bool any() const {
    return antenna.enabled || receiver.enabled || phase_noise.enabled || chirp.enabled || channels.enabled ||
           leakage.enabled || losses.enabled || ground.enabled || tag.enabled;
  }
  static Impairments none() { return {}; }
};

// Reads the "impairments" value at r's key (a string "none" or an object); `base` holds the
// defaults (the preset's); missing blocks keep them. Unknown keys, units and ranges are InputErrors.
Impairments parseImpairments(ObjectReader& r, const std::string& key, const Impairments& base);
Json impairmentsJson(const Impairments& imp);

}  // namespace tagforge::readout::hardware
