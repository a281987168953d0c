#pragma once
// Recorded IF data in and out (docs/readout-capture.md): TI mmWave DCA1000 raw ADC captures with
// their CLI .cfg (capture_ti.cpp), Analog Devices EVAL-TINYRAD MAT-files (capture_tinyrad.cpp) and
// tagforge's neutral .npy cube + JSON sidecar (capture_neutral.cpp).
//
// Every reader returns a CaptureCube: [frames x chirps x channels x samples], complex, in the
// file's own units (ADC counts for TI and TinyRad) and with the file's IF sign; `scale` turns a
// value into sqrt(W) (the synthesis' unit) and `if_sign` says where a target at range R > 0 sits:
// +1 at positive IF frequency (TI, TinyRad, the fsk engine), -1 at negative (the slant engine,
// readout/radar.h). Real-sampled data are stored with zero imaginary parts and `real_sampled`.
// slantFrame() / fskInterrogation() convert one frame to what the engines take: the analytic
// signal of real data (negative frequencies removed), the engine's IF sign and sqrt(W).
//
// For the slant engine a "chirp" is a chirp loop (one chirp per transmitter) and the channels are
// the TDM virtual channels, t-major (RadarParams::virtualArray()). For the fsk engine a frame is
// one interrogation, the chirps are its periods and the channels its receive channels.
//
// Readers throw InputError(file, location, message) for anything wrong with the files; a size
// mismatch names both the size the configuration implies and the file's size.
#include <complex>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "readout/fsk/fsk.h"
#include "readout/if_cube.h"
#include "readout/radar.h"

namespace tagforge::readout {

using cf = std::complex<float>;

struct CaptureCube {
  int frames = 0, chirps = 0, channels = 0, samples = 0;
  std::vector<cf> data;  // C order [frame][chirp][channel][sample]
  double scale = 1.0;    // sqrt(W) per unit of data
  int if_sign = -1;      // +1: a target's tone at positive IF frequency; -1: negative
  bool real_sampled = false;

  CaptureCube() = default;
  CaptureCube(int f, int k, int l, int n)
      : frames(f), chirps(k), channels(l), samples(n), data(std::size_t(f) * k * l * n) {}
  std::size_t index(int f, int k, int l, int n) const {
    return ((std::size_t(f) * chirps + k) * channels + l) * samples + n;
  }
  cf& at(int f, int k, int l, int n) { return data[index(f, k, l, n)]; }
  const cf& at(int f, int k, int l, int n) const { return data[index(f, k, l, n)]; }
};

// ---- conversions (capture.cpp)
// Appends one slant frame (scaled by 1 / scale, conjugated when if_sign is +1, complex64).
void appendSlantFrame(CaptureCube& cube, const IfCube& frame);
// One frame for the slant engine (IF sign -1, sqrt(W)); real data -> analytic signal per chirp.
IfCube slantFrame(const CaptureCube& cube, int frame);
// Appends one fsk interrogation ([rx][N Ns]) split into `chirps` periods.
void appendFskInterrogation(CaptureCube& cube, const std::vector<std::vector<cd>>& iq, int chirps);
// One interrogation for the fsk engine (IF sign +1, sqrt(W)); real data -> analytic signal over the
// whole interrogation per channel.
std::vector<std::vector<cd>> fskInterrogation(const CaptureCube& cube, int frame);
// The analytic signal of a real sequence (DFT, negative frequencies zeroed, positive doubled;
// DC and Nyquist kept): x + j H{x}.
void analyticSignal(std::vector<cd>& x);

// ---- TI mmWave (capture_ti.cpp)
enum class TiLayout {
  Xwr16xx,  // xWR16xx / IWR6843 (and the xWR18xx / xWR68xx with mmWave Studio + DCA1000): per chirp,
            // RX by RX, each RX's samples contiguous; complex samples in pairs I(n) I(n+1) Q(n) Q(n+1)
  Xwr14xx,  // xWR12xx / xWR14xx: four LVDS lanes, sample-interleaved: per sample, lanes 0..3
            // (I of every lane, then Q of every lane); unused lanes zero
};
std::string tiLayoutName(TiLayout l);
TiLayout parseTiLayout(const std::string& name, const std::string& where);

struct TiChirp {
  int tx = 0;  // the transmitter (bit of txEnable) this chirp uses
};

struct TiConfig {
  // channelCfg
  unsigned rx_mask = 0, tx_mask = 0;
  // adcCfg
  int adc_bits = 16;
  bool complex = true;  // adcOutputFmt 1 (complex 1x) or 2 (complex 2x); false: real
  // profileCfg
  double start_freq_hz = 0, idle_time_s = 0, adc_start_time_s = 0, ramp_end_time_s = 0;
  double slope_hz_per_s = 0, sample_rate_hz = 0;
  int adc_samples = 0;
  // chirpCfg, in frame order (chirpStartIdx .. chirpEndIdx of frameCfg)
  std::vector<TiChirp> chirps;
  // frameCfg
  int loops = 0, frames = 0;
  double frame_period_s = 0;
  // tagforge's own comment lines ("% tagforge: adc_scale S", "% tagforge: layout NAME")
  std::optional<double> adc_scale;
  std::optional<TiLayout> layout;

  std::vector<int> rxList() const;  // enabled RX in order
  int virtualChannels() const { return int(chirps.size() * rxList().size()); }
  std::size_t int16PerFrame(TiLayout lay) const;
};

// Parses a TI mmWave CLI configuration (text). Commands other than channelCfg, adcCfg,
// profileCfg, chirpCfg and frameCfg are ignored. Errors: InputError(file, "line N", ...).
TiConfig parseTiConfig(const std::string& text, const std::string& file);
TiConfig loadTiConfig(const std::string& path);
// The radar the configuration describes: chirp parameters from the cfg, everything else
// (power, antenna, noise, the TX/RX phase centres, indexed by TX/RX number) from `base`.
RadarParams tiRadar(const TiConfig& cfg, const RadarParams& base, const std::string& file);
// A configuration for a tagforge radar (TX t = mimo.tx[t], RX r = mimo.rx[r]) and frame count.
TiConfig tiConfigFor(const RadarParams& radar, int frames, double frame_period_s);
std::string tiConfigText(const TiConfig& cfg);

// The int16 values of a DCA1000 file <-> the cube (counts, if_sign +1). decode checks the size.
CaptureCube decodeTiSamples(const std::vector<int16_t>& raw, const TiConfig& cfg, TiLayout layout,
                            const std::string& file);
std::vector<int16_t> encodeTiSamples(const CaptureCube& counts, const TiConfig& cfg, TiLayout layout);
CaptureCube readTiCapture(const std::string& bin_path, const TiConfig& cfg, TiLayout layout);
// Quantizes a cube (any scale / sign) to 16-bit counts: the scale is the power of two that puts the
// largest |re| or |im| at or below 2^14 counts (exact dequantization, 6 dB headroom); returns the
// counts cube (if_sign +1, scale set).
CaptureCube quantizeTi(const CaptureCube& cube, bool real);
// Writes the int16 little-endian file (atomically) and the .cfg (with the tagforge comment lines).
void writeTiCapture(const std::string& bin_path, const std::string& cfg_path, const CaptureCube& counts,
                    TiConfig cfg, TiLayout layout);

// ---- EVAL-TINYRAD (capture_tinyrad.cpp)
// MAT-file variable "Data": 2 header rows (1: time in s at the end of the chirp, so the last
// entry is the total time; 2: RX channel, 1-based), then the samples of one chirp per column,
// 4 columns (RX1..RX4) per chirp, chirps in time order; double, real (the board's ADC: what
// `tagforge simulate` writes by default) or complex. Optional scalars written by tagforge and checked on reading:
// fStrt, fStop, TRampUp (s), fs (Hz), N (samples per chirp), NrChn.
inline constexpr int kTinyradChannels = 4;
// Reads a capture for `radar` (the scenario's): rows must be samplesPerChirp() + 2, columns a
// multiple of 4 * chirps; channels beyond radar.rx_count are dropped.
CaptureCube readTinyradCapture(const std::string& path, const FskRadar& radar);
void writeTinyradCapture(const std::string& path, const CaptureCube& cube, const FskRadar& radar, bool real);

// ---- neutral .npy + JSON sidecar (capture_neutral.cpp)
// NPY v1.0, '<c8', C order, shape (frames, chirps, channels, samples).
void writeNpy(const std::string& path, const CaptureCube& cube);
CaptureCube readNpy(const std::string& path);
std::string sidecarPathFor(const std::string& npy_path);  // NAME.npy -> NAME.json

struct NeutralSidecar {
  std::string engine;  // "slant" or "fsk"
  std::optional<RadarParams> radar;
  std::optional<FskRadar> fsk_radar;
  double frame_period_s = 0.0;
};
Json sidecarJson(const CaptureCube& cube, const std::string& npy_name, const NeutralSidecar& s);
// Reads the sidecar of `cube` (checks its shape against the radar; sets if_sign, scale, real_sampled).
NeutralSidecar parseSidecar(const Json& j, const std::string& file, CaptureCube& cube);
void writeNeutralCapture(const std::string& npy_path, const std::string& sidecar_path, const CaptureCube& cube,
                         const NeutralSidecar& s);
struct NeutralCapture {
  CaptureCube cube;
  NeutralSidecar sidecar;
};
NeutralCapture readNeutralCapture(const std::string& npy_path, const std::string& sidecar_path);

// The parseRadar()/parseFskRadar() JSON of a radar (exact SI numbers).
Json radarInputJson(const RadarParams& p);
Json fskRadarInputJson(const FskRadar& p);

}  // namespace tagforge::readout
