// TI mmWave captures: the DCA1000EVM raw ADC file (mmWave Studio / DCA1000 CLI) and the mmWave
// CLI .cfg that configured the radar. Layouts as TI documents them (SWRA581 "mmWave Radar Device
// ADC Raw Data Capture" and its MATLAB readers; docs/readout-capture.md):
//   * 16-bit two's complement, little endian; nothing but samples in the file (no headers).
//   * xWR16xx / IWR6843 (two LVDS lanes; also how mmWave Studio stores xWR18xx / xWR68xx captures
//     through the DCA1000): chirp after chirp; inside a chirp, RX after RX (enabled RX in order),
//     each RX's N samples contiguous. Complex: samples in pairs, I(n) I(n+1) Q(n) Q(n+1) (N even).
//     Real: N values per RX.
//   * xWR12xx / xWR14xx (four LVDS lanes, "the number of lanes is always 4, unused lanes are
//     populated with 0"): sample after sample; per sample, complex: I of lanes 0..3 then Q of lanes
//     0..3 (8 values); real: lanes 0..3 (4 values). Lane i carries RX i.
//   Chirps in time order: frame, chirp loop, then chirpCfg entries chirpStartIdx .. chirpEndIdx.
//
// .cfg commands read (others ignored; "%" starts a comment):
// | command     | arguments used                                              | units        |
// |-------------|-------------------------------------------------------------|--------------|
// | channelCfg  | rxChannelEn txChannelEn cascading                           | bit masks    |
// | adcCfg      | numADCBits (2 = 16 bit; 0/1 = 12/14 bit rejected) adcOutputFmt (0 real, 1 complex 1x, 2 complex 2x) | - |
// | profileCfg  | id startFreq idleTime adcStartTime rampEndTime txOutPower txPhaseShifter freqSlopeConst txStartTime numAdcSamples digOutSampleRate hpf1 hpf2 rxGain | GHz, us, us, us, -, -, MHz/us, us, -, ksps |
// | chirpCfg    | startIdx endIdx profileId startFreqVar freqSlopeVar idleTimeVar adcStartTimeVar txEnable | variations must be 0; one TX bit per chirp (TDM) |
// | frameCfg    | chirpStartIdx chirpEndIdx numLoops numFrames framePeriodicity triggerSelect frameTriggerDelay | -, -, -, - (0: from the file size), ms |
// tagforge's comment lines: "% tagforge: adc_scale S" (sqrt(W) per ADC count, written by
// `tagforge simulate`) and "% tagforge: layout xwr16xx|xwr14xx".
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "readout/capture/capture.h"

namespace tagforge::readout {

namespace {

std::string num(double v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::vector<std::string> tokens(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream is(line);
  std::string t;
  while (is >> t) out.push_back(t);
  return out;
}

struct LineCtx {
  const std::string& file;
  int line;
  std::string where() const { return "line " + std::to_string(line); }
  [[noreturn]] void fail(const std::string& msg) const { throw InputError(file, where(), msg); }
};

double number(const LineCtx& c, const std::string& cmd, const std::string& name, const std::string& tok) {
  double v = 0.0;
  const char* b = tok.data();
  const char* e = b + tok.size();
  auto res = std::from_chars(b, e, v);
  if (res.ec != std::errc() || res.ptr != e || !std::isfinite(v))
    c.fail(cmd + ": " + name + " must be a number, got \"" + tok + "\"");
  return v;
}

long integer(const LineCtx& c, const std::string& cmd, const std::string& name, const std::string& tok, long lo, long hi) {
  long v = 0;
  const char* b = tok.data();
  const char* e = b + tok.size();
  auto res = std::from_chars(b, e, v);
  if (res.ec != std::errc() || res.ptr != e) c.fail(cmd + ": " + name + " must be an integer, got \"" + tok + "\"");
  if (v < lo || v > hi)
    c.fail(cmd + ": " + name + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + tok);
  return v;
}

struct Profile {
  double startGhz, idleUs, adcStartUs, rampEndUs, slopeMhzUs, fsKsps;
  int samples;
  int line;
};
struct ChirpEntry {
  int profile;
  unsigned tx;
  int line;
};

int popcount(unsigned v) { return __builtin_popcount(v); }

}  // namespace

std::string tiLayoutName(TiLayout l) { return l == TiLayout::Xwr14xx ? "xwr14xx" : "xwr16xx"; }

TiLayout parseTiLayout(const std::string& name, const std::string& where) {
  if (name == "xwr16xx" || name == "xwr18xx" || name == "xwr68xx" || name == "iwr6843") return TiLayout::Xwr16xx;
  if (name == "xwr14xx" || name == "xwr12xx") return TiLayout::Xwr14xx;
  throw InputError(where, "", "unknown TI layout \"" + name + "\"; expected xwr16xx (also xwr18xx, xwr68xx) or xwr14xx (also xwr12xx)");
}

std::vector<int> TiConfig::rxList() const {
  std::vector<int> v;
  for (int r = 0; r < 4; ++r)
    if (rx_mask & (1u << r)) v.push_back(r);
  return v;
}

std::size_t TiConfig::int16PerFrame(TiLayout lay) const {
  const std::size_t c = complex ? 2 : 1;
  const std::size_t perChirp = lay == TiLayout::Xwr14xx ? std::size_t(adc_samples) * 4 * c
                                                           : std::size_t(adc_samples) * rxList().size() * c;
  return perChirp * chirps.size() * std::size_t(loops);
}

TiConfig parseTiConfig(const std::string& text, const std::string& file) {
  TiConfig cfg;
  std::map<int, Profile> profiles;
  std::map<int, ChirpEntry> chirpIdx;
  bool haveChannel = false, haveAdc = false, haveFrame = false;
  int frameStart = 0, frameEnd = 0, frameLine = 0;
  std::istringstream in(text);
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const LineCtx c{file, lineNo};
    auto t = tokens(line);
    if (t.empty()) continue;
    if (t[0][0] == '%') {
      // "% tagforge: key value"
      std::vector<std::string> w = t;
      if (w[0] == "%" && w.size() >= 2) w.erase(w.begin());
      else w[0] = w[0].substr(1);
      if (w.size() >= 1 && w[0] == "tagforge:") {
        if (w.size() == 3 && w[1] == "adc_scale") {
          const double s = number(c, "tagforge comment", "adc_scale", w[2]);
          if (!(s > 0)) c.fail("tagforge comment: adc_scale must be > 0");
          cfg.adc_scale = s;
        } else if (w.size() == 3 && w[1] == "layout") {
          cfg.layout = parseTiLayout(w[2], file);
        }
      }
      continue;
    }
    const std::string& cmd = t[0];
    auto need = [&](size_t n) {
      if (t.size() != n + 1)
        c.fail(cmd + ": expected " + std::to_string(n) + " values, got " + std::to_string(t.size() - 1));
    };
    if (cmd == "channelCfg") {
      need(3);
      cfg.rx_mask = unsigned(integer(c, cmd, "rxChannelEn", t[1], 1, 15));
      cfg.tx_mask = unsigned(integer(c, cmd, "txChannelEn", t[2], 1, 7));
      integer(c, cmd, "cascading", t[3], 0, 0);
      haveChannel = true;
    } else if (cmd == "adcCfg") {
      need(2);
      const long bits = integer(c, cmd, "numADCBits", t[1], 0, 2);
      if (bits != 2)
        c.fail("adcCfg: only 16-bit ADC data (numADCBits 2) is supported, got " + t[1] + " (" +
               (bits == 0 ? "12" : "14") + "-bit)");
      const long fmt = integer(c, cmd, "adcOutputFmt", t[2], 0, 2);
      cfg.complex = fmt != 0;
      haveAdc = true;
    } else if (cmd == "profileCfg") {
      need(14);
      Profile p;
      const int id = int(integer(c, cmd, "profileId", t[1], 0, 3));
      p.startGhz = number(c, cmd, "startFreq", t[2]);
      p.idleUs = number(c, cmd, "idleTime", t[3]);
      p.adcStartUs = number(c, cmd, "adcStartTime", t[4]);
      p.rampEndUs = number(c, cmd, "rampEndTime", t[5]);
      p.slopeMhzUs = number(c, cmd, "freqSlopeConst", t[8]);
      p.samples = int(integer(c, cmd, "numAdcSamples", t[10], 2, 65536));
      p.fsKsps = number(c, cmd, "digOutSampleRate", t[11]);
      for (int i : {6, 7, 9, 12, 13, 14}) number(c, cmd, "argument " + std::to_string(i), t[size_t(i)]);
      if (!(p.startGhz >= 1.0 && p.startGhz <= 1000.0)) c.fail("profileCfg: startFreq must be in [1, 1000] GHz, got " + t[2]);
      if (!(p.idleUs >= 0)) c.fail("profileCfg: idleTime must be >= 0 us, got " + t[3]);
      if (!(p.adcStartUs >= 0)) c.fail("profileCfg: adcStartTime must be >= 0 us, got " + t[4]);
      if (!(p.slopeMhzUs > 0)) c.fail("profileCfg: freqSlopeConst must be > 0 MHz/us (an up-chirp), got " + t[8]);
      if (!(p.fsKsps > 0)) c.fail("profileCfg: digOutSampleRate must be > 0 ksps, got " + t[11]);
      const double sampUs = p.samples / (p.fsKsps * 1e3) * 1e6;
      if (!(p.rampEndUs >= p.adcStartUs + sampUs * (1 - 1e-9)))
        c.fail("profileCfg: rampEndTime " + t[5] + " us ends before the ADC window (adcStartTime " + t[4] + " us + " +
               t[10] + " samples at " + t[11] + " ksps = " + num(p.adcStartUs + sampUs) + " us)");
      p.line = lineNo;
      profiles[id] = p;
    } else if (cmd == "chirpCfg") {
      need(8);
      const int a = int(integer(c, cmd, "startIdx", t[1], 0, 511));
      const int b = int(integer(c, cmd, "endIdx", t[2], a, 511));
      const int prof = int(integer(c, cmd, "profileId", t[3], 0, 3));
      for (int i = 4; i <= 7; ++i)
        if (number(c, cmd, "variation", t[size_t(i)]) != 0.0)
          c.fail("chirpCfg: per-chirp variations (startFreqVar, freqSlopeVar, idleTimeVar, adcStartTimeVar) must be 0, got " +
                 t[size_t(i)] + " in value " + std::to_string(i - 1));
      const unsigned tx = unsigned(integer(c, cmd, "txEnable", t[8], 1, 7));
      if (popcount(tx) != 1) c.fail("chirpCfg: txEnable must select exactly one transmitter (TDM MIMO), got " + t[8]);
      for (int i = a; i <= b; ++i) chirpIdx[i] = {prof, tx, lineNo};
    } else if (cmd == "frameCfg") {
      need(7);
      frameStart = int(integer(c, cmd, "chirpStartIdx", t[1], 0, 511));
      frameEnd = int(integer(c, cmd, "chirpEndIdx", t[2], frameStart, 511));
      cfg.loops = int(integer(c, cmd, "numLoops", t[3], 1, 255));
      cfg.frames = int(integer(c, cmd, "numFrames", t[4], 0, 65535));
      const double ms = number(c, cmd, "framePeriodicity", t[5]);
      if (!(ms > 0)) c.fail("frameCfg: framePeriodicity must be > 0 ms, got " + t[5]);
      cfg.frame_period_s = ms * 1e-3;
      number(c, cmd, "triggerSelect", t[6]);
      number(c, cmd, "frameTriggerDelay", t[7]);
      frameLine = lineNo;
      haveFrame = true;
    }
  }
  auto missing = [&](const std::string& what) {
    throw InputError(file, "", "missing " + what + " line (a capture needs channelCfg, adcCfg, profileCfg, chirpCfg and frameCfg)");
  };
  if (!haveChannel) missing("channelCfg");
  if (!haveAdc) missing("adcCfg");
  if (profiles.empty()) missing("profileCfg");
  if (chirpIdx.empty()) missing("chirpCfg");
  if (!haveFrame) missing("frameCfg");
  const LineCtx fc{file, frameLine};
  int profileId = -1;
  for (int i = frameStart; i <= frameEnd; ++i) {
    auto it = chirpIdx.find(i);
    if (it == chirpIdx.end()) fc.fail("frameCfg: chirp " + std::to_string(i) + " has no chirpCfg line");
    const LineCtx cc{file, it->second.line};
    if (!profiles.count(it->second.profile)) cc.fail("chirpCfg: profile " + std::to_string(it->second.profile) + " has no profileCfg line");
    if (profileId >= 0 && it->second.profile != profileId) cc.fail("chirpCfg: every chirp of the frame must use the same profile");
    profileId = it->second.profile;
    if ((it->second.tx & cfg.tx_mask) == 0)
      cc.fail("chirpCfg: txEnable " + std::to_string(it->second.tx) + " is not enabled in channelCfg (txChannelEn " +
              std::to_string(cfg.tx_mask) + ")");
    cfg.chirps.push_back({__builtin_ctz(it->second.tx)});
  }
  const Profile& p = profiles.at(profileId);
  cfg.start_freq_hz = p.startGhz * 1e9;
  cfg.idle_time_s = p.idleUs * 1e-6;
  cfg.adc_start_time_s = p.adcStartUs * 1e-6;
  cfg.ramp_end_time_s = p.rampEndUs * 1e-6;
  cfg.slope_hz_per_s = p.slopeMhzUs * 1e12;
  cfg.sample_rate_hz = p.fsKsps * 1e3;
  cfg.adc_samples = p.samples;
  return cfg;
}

TiConfig loadTiConfig(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the TI radar configuration");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseTiConfig(ss.str(), path);
}

RadarParams tiRadar(const TiConfig& cfg, const RadarParams& base, const std::string& file) {
  RadarParams p = base;
  p.name = "ti-cfg";
  const double n = cfg.adc_samples, fs = cfg.sample_rate_hz, S = cfg.slope_hz_per_s;
  // tagforge's chirp is the sampled part of the ramp: f(t_n) = f_0 + S n / f_s from the first ADC sample.
  p.samples = cfg.adc_samples;
  p.sample_rate_hz = fs;
  p.chirp_duration_s = n / fs;
  p.bandwidth_hz = S * n / fs;
  const double f0 = cfg.start_freq_hz + S * cfg.adc_start_time_s;
  p.center_freq_hz = f0 + 0.5 * p.bandwidth_hz;
  p.chirps = cfg.loops;
  p.chirps_integrated = std::min(p.chirps_integrated, cfg.loops);
  p.noise_bandwidth_hz = fs;
  p.chirp_interval_s = cfg.idle_time_s + cfg.ramp_end_time_s;
  p.mimo.tx.clear();
  p.mimo.rx.clear();
  for (const TiChirp& c : cfg.chirps) {
    if (c.tx >= base.txCount())
      throw InputError(file, "", "chirpCfg uses TX" + std::to_string(c.tx) + " but the radar has " + std::to_string(base.txCount()) +
                                     " TX phase centres (mimo.tx; give --radar with the board's layout)");
    p.mimo.tx.push_back(base.mimo.tx[size_t(c.tx)]);
  }
  for (int r : cfg.rxList()) {
    if (r >= base.rxCount())
      throw InputError(file, "", "channelCfg enables RX" + std::to_string(r) + " but the radar has " + std::to_string(base.rxCount()) +
                                     " RX phase centres (mimo.rx; give --radar with the board's layout)");
    p.mimo.rx.push_back(base.mimo.rx[size_t(r)]);
  }
  return p;
}

TiConfig tiConfigFor(const RadarParams& radar, int frames, double frame_period_s) {
  const int ntx = radar.txCount(), nrx = radar.rxCount();
  if (ntx > 3 || nrx > 4)
    throw InputError("--radar", "/mimo", "a TI configuration holds at most 3 TX and 4 RX, the radar has " + std::to_string(ntx) +
                                             " TX and " + std::to_string(nrx) + " RX");
  TiConfig c;
  c.rx_mask = (1u << nrx) - 1;
  c.tx_mask = (1u << ntx) - 1;
  c.complex = true;
  c.slope_hz_per_s = radar.chirpSlope();
  c.start_freq_hz = radar.center_freq_hz - 0.5 * radar.bandwidth_hz;
  c.adc_start_time_s = 0.0;
  c.ramp_end_time_s = std::max(radar.chirp_duration_s, radar.samples / radar.sample_rate_hz);
  c.idle_time_s = radar.chirp_interval_s - c.ramp_end_time_s;
  if (c.idle_time_s < 0)
    throw InputError("--radar", "/chirp_interval", "the chirp interval is shorter than the sampled ramp (samples / sample_rate)");
  c.sample_rate_hz = radar.sample_rate_hz;
  c.adc_samples = radar.samples;
  for (int t = 0; t < ntx; ++t) c.chirps.push_back({t});
  c.loops = radar.chirps;
  if (radar.chirps > 255) throw InputError("--radar", "/chirps", "TI frameCfg numLoops is at most 255");
  c.frames = frames;
  c.frame_period_s = frame_period_s;
  return c;
}

std::string tiConfigText(const TiConfig& c) {
  std::ostringstream o;
  const TiLayout layout = c.layout.value_or(TiLayout::Xwr16xx);
  o << "% TI mmWave CLI configuration written by tagforge simulate (docs/readout-capture.md)\n";
  o << "% tagforge: layout " << tiLayoutName(layout) << "\n";
  if (c.adc_scale) o << "% tagforge: adc_scale " << num(*c.adc_scale) << "\n";
  const double ksps = c.sample_rate_hz * 1e-3;
  if (std::abs(ksps - std::round(ksps)) > 1e-9 * ksps)
    o << "% note: digOutSampleRate " << num(ksps) << " ksps is not a whole number; the radar firmware takes integers\n";
  o << "sensorStop\nflushCfg\ndfeDataOutputMode 1\n";
  o << "channelCfg " << c.rx_mask << " " << c.tx_mask << " 0\n";
  o << "adcCfg 2 " << (c.complex ? 1 : 0) << "\n";
  if (layout == TiLayout::Xwr14xx) o << "adcbufCfg " << (c.complex ? 0 : 1) << " 0 1 1\n";
  else o << "adcbufCfg -1 " << (c.complex ? 0 : 1) << " 1 1 1\n";
  o << "profileCfg 0 " << num(c.start_freq_hz * 1e-9) << " " << num(c.idle_time_s * 1e6) << " " << num(c.adc_start_time_s * 1e6)
    << " " << num(c.ramp_end_time_s * 1e6) << " 0 0 " << num(c.slope_hz_per_s * 1e-12) << " 0 " << c.adc_samples << " "
    << num(ksps) << " 0 0 30\n";
  for (size_t i = 0; i < c.chirps.size(); ++i)
    o << "chirpCfg " << i << " " << i << " 0 0 0 0 0 " << (1u << c.chirps[i].tx) << "\n";
  o << "frameCfg 0 " << (c.chirps.size() - 1) << " " << c.loops << " " << c.frames << " " << num(c.frame_period_s * 1e3)
    << " 1 0\n";
  o << "lowPower 0 0\nsensorStart\n";
  return o.str();
}

CaptureCube decodeTiSamples(const std::vector<int16_t>& raw, const TiConfig& cfg, TiLayout layout, const std::string& file) {
  const std::vector<int> rx = cfg.rxList();
  const int nrx = static_cast<int>(rx.size()), nch = static_cast<int>(cfg.chirps.size()), N = cfg.adc_samples;
  if (layout == TiLayout::Xwr16xx && cfg.complex && N % 2 != 0)
    throw InputError(file, "", "the xwr16xx complex layout stores samples in pairs: numAdcSamples must be even, got " + std::to_string(N));
  const std::size_t perFrame = cfg.int16PerFrame(layout);
  const std::size_t have = raw.size() * 2;
  int frames = cfg.frames;
  const std::string dims = std::to_string(cfg.loops) + " loops x " + std::to_string(nch) + " chirps x " +
                           (layout == TiLayout::Xwr14xx ? std::string("4 lanes") : std::to_string(nrx) + " RX") + " x " +
                           std::to_string(N) + " samples x " + (cfg.complex ? "2 (I, Q)" : "1 (real)") + " x 2 bytes";
  if (frames == 0) {
    if (raw.empty() || raw.size() % perFrame != 0)
      throw InputError(file, "", "size " + std::to_string(have) + " bytes is not a whole number of frames of " +
                                     std::to_string(perFrame * 2) + " bytes (" + dims + ", " + tiLayoutName(layout) + " layout)");
    frames = static_cast<int>(raw.size() / perFrame);
  } else if (raw.size() != perFrame * std::size_t(frames)) {
    throw InputError(file, "", "size " + std::to_string(have) + " bytes does not match the configuration: " + std::to_string(frames) +
                                   " frames x " + dims + " = " + std::to_string(perFrame * 2 * std::size_t(frames)) + " bytes (" +
                                   tiLayoutName(layout) + " layout)");
  }
  CaptureCube c(frames, cfg.loops, nch * nrx, N);
  c.if_sign = +1;
  c.scale = cfg.adc_scale.value_or(1.0);
  c.real_sampled = !cfg.complex;
  std::size_t pos = 0;
  auto next = [&]() { return static_cast<float>(raw[pos++]); };
  for (int f = 0; f < frames; ++f)
    for (int k = 0; k < cfg.loops; ++k)
      for (int t = 0; t < nch; ++t) {
        if (layout == TiLayout::Xwr16xx) {
          for (int ri = 0; ri < nrx; ++ri) {
            const int l = t * nrx + ri;
            if (cfg.complex) {
              for (int n = 0; n < N; n += 2) {
                const float i0 = next(), i1 = next(), q0 = next(), q1 = next();
                c.at(f, k, l, n) = cf(i0, q0);
                c.at(f, k, l, n + 1) = cf(i1, q1);
              }
            } else {
              for (int n = 0; n < N; ++n) c.at(f, k, l, n) = cf(next(), 0.0f);
            }
          }
        } else {
          for (int n = 0; n < N; ++n) {
            std::array<float, 4> I{}, Q{};
            for (int lane = 0; lane < 4; ++lane) I[size_t(lane)] = next();
            if (cfg.complex)
              for (int lane = 0; lane < 4; ++lane) Q[size_t(lane)] = next();
            for (int ri = 0; ri < nrx; ++ri) c.at(f, k, t * nrx + ri, n) = cf(I[size_t(rx[size_t(ri)])], Q[size_t(rx[size_t(ri)])]);
          }
        }
      }
  TF_CHECK_EQ(pos, raw.size());
  return c;
}

std::vector<int16_t> encodeTiSamples(const CaptureCube& c, const TiConfig& cfg, TiLayout layout) {
  const std::vector<int> rx = cfg.rxList();
  const int nrx = static_cast<int>(rx.size()), nch = static_cast<int>(cfg.chirps.size()), N = cfg.adc_samples;
  TF_CHECK_EQ(c.chirps, cfg.loops);
  TF_CHECK_EQ(c.channels, nch * nrx);
  TF_CHECK_EQ(c.samples, N);
  TF_CHECK(!(layout == TiLayout::Xwr16xx && cfg.complex && N % 2 != 0));
  std::vector<int16_t> out;
  out.reserve(cfg.int16PerFrame(layout) * std::size_t(c.frames));
  auto put = [&](float v) {
    TF_CHECK(v == std::round(v) && v >= -32768.0f && v <= 32767.0f);
    out.push_back(static_cast<int16_t>(v));
  };
  for (int f = 0; f < c.frames; ++f)
    for (int k = 0; k < cfg.loops; ++k)
      for (int t = 0; t < nch; ++t) {
        if (layout == TiLayout::Xwr16xx) {
          for (int ri = 0; ri < nrx; ++ri) {
            const int l = t * nrx + ri;
            if (cfg.complex) {
              for (int n = 0; n < N; n += 2) {
                const cf a = c.at(f, k, l, n), b = c.at(f, k, l, n + 1);
                put(a.real());
                put(b.real());
                put(a.imag());
                put(b.imag());
              }
            } else {
              for (int n = 0; n < N; ++n) put(c.at(f, k, l, n).real());
            }
          }
        } else {
          for (int n = 0; n < N; ++n) {
            std::array<cf, 4> lane{};
            for (int ri = 0; ri < nrx; ++ri) lane[size_t(rx[size_t(ri)])] = c.at(f, k, t * nrx + ri, n);
            for (int i = 0; i < 4; ++i) put(lane[size_t(i)].real());
            if (cfg.complex)
              for (int i = 0; i < 4; ++i) put(lane[size_t(i)].imag());
          }
        }
      }
  return out;
}

CaptureCube readTiCapture(const std::string& path, const TiConfig& cfg, TiLayout layout) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the TI capture");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() % 2 != 0)
    throw InputError(path, "", "size " + std::to_string(bytes.size()) + " bytes is odd: a DCA1000 file holds 16-bit values");
  std::vector<int16_t> raw(bytes.size() / 2);
  for (size_t i = 0; i < raw.size(); ++i) {
    const auto lo = static_cast<uint8_t>(bytes[2 * i]), hi = static_cast<uint8_t>(bytes[2 * i + 1]);
    raw[i] = static_cast<int16_t>(static_cast<uint16_t>(lo | (hi << 8)));
  }
  return decodeTiSamples(raw, cfg, layout, path);
}

CaptureCube quantizeTi(const CaptureCube& in, bool real) {
  CaptureCube out(in.frames, in.chirps, in.channels, in.samples);
  out.if_sign = +1;
  out.real_sampled = real;
  double peak = 0.0;
  std::vector<cd> v(in.data.size());
  for (size_t i = 0; i < in.data.size(); ++i) {
    cd x = cd(in.data[i].real(), in.data[i].imag()) * in.scale;
    if (in.if_sign < 0) x = std::conj(x);
    if (real) x = cd(x.real(), 0.0);
    v[i] = x;
    peak = std::max({peak, std::abs(x.real()), std::abs(x.imag())});
  }
  // A power of two keeps counts * scale exact in float and double.
  out.scale = peak > 0 ? std::ldexp(1.0, static_cast<int>(std::ceil(std::log2(peak / 16384.0)))) : 1.0;
  for (size_t i = 0; i < v.size(); ++i)
    out.data[i] = cf(static_cast<float>(std::round(v[i].real() / out.scale)), static_cast<float>(std::round(v[i].imag() / out.scale)));
  return out;
}

void writeTiCapture(const std::string& bin_path, const std::string& cfg_path, const CaptureCube& counts, TiConfig cfg,
                    TiLayout layout) {
  cfg.adc_scale = counts.scale;
  cfg.layout = layout;
  cfg.frames = counts.frames;
  cfg.complex = !counts.real_sampled;
  const std::vector<int16_t> raw = encodeTiSamples(counts, cfg, layout);
  std::string bytes(raw.size() * 2, '\0');
  for (size_t i = 0; i < raw.size(); ++i) {
    const auto u = static_cast<uint16_t>(raw[i]);
    bytes[2 * i] = static_cast<char>(u & 0xff);
    bytes[2 * i + 1] = static_cast<char>(u >> 8);
  }
  AtomicFile bin(bin_path), cfgFile(cfg_path);
  {
    std::ofstream o(bin.tempPath(), std::ios::binary);
    o.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!o) throw InputError(bin_path, "", "cannot write the capture");
  }
  {
    std::ofstream o(cfgFile.tempPath(), std::ios::binary);
    o << tiConfigText(cfg);
    if (!o) throw InputError(cfg_path, "", "cannot write the configuration");
  }
  bin.commit();
  cfgFile.commit();
}

}  // namespace tagforge::readout
