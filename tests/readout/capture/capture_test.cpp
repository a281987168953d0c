// Capture formats (readout/capture/capture.h): hand-built TI DCA1000 files checked sample by sample
// against the documented layouts, write -> read round trips of every format, the .cfg parser and
// its errors, and the real-to-analytic conversion.
#include <gtest/gtest.h>
#include <matio.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/error.h"
#include "readout/capture/capture.h"
#include "readout/fsk/fsk.h"
#include "readout/slant/scene.h"
#include "readout/slant/slant.h"
#include "readout/slant/millisign_tag.h"

namespace fs = std::filesystem;
using namespace tagforge;
using namespace tagforge::readout;

namespace {

class Capture : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("tagforge_capture_" + std::to_string(rd()) + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// Little-endian int16 bytes, written by hand (no use of the library's encoder).
void writeInt16(const std::string& p, const std::vector<int>& v) {
  std::string b;
  for (int x : v) {
    const auto u = static_cast<uint16_t>(static_cast<int16_t>(x));
    b.push_back(static_cast<char>(u & 0xff));
    b.push_back(static_cast<char>(u >> 8));
  }
  std::ofstream(p, std::ios::binary) << b;
}

// Two chirps (TX0 then TX2), one loop, one frame; RX0 and RX2 enabled; 4 samples; 16-bit.
std::string twoChirpCfg(bool complex) {
  return std::string("% two-chirp test capture\n"
                     "sensorStop\n"
                     "channelCfg 5 5 0\n"
                     "adcCfg 2 ") +
         (complex ? "1" : "0") +
         "\n"
         "profileCfg 0 77 100 6 60 0 0 29.982 0 4 10000 0 0 30\n"
         "chirpCfg 0 0 0 0 0 0 0 1\n"
         "chirpCfg 1 1 0 0 0 0 0 4\n"
         "frameCfg 0 1 1 1 40 1 0\n"
         "sensorStart\n";
}

// A distinct value per (chirp, rx, sample, component), with both signs.
int value(int chirp, int rx, int n, int q) { return (chirp ? -1 : 1) * (1000 * (chirp + 1) + 100 * rx + 10 * n + q); }

CaptureCube randomCounts(int f, int k, int l, int n, bool real, uint64_t seed) {
  CaptureCube c(f, k, l, n);
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> d(-32768, 32767);
  for (cf& v : c.data) v = cf(float(d(rng)), real ? 0.0f : float(d(rng)));
  c.if_sign = +1;
  c.real_sampled = real;
  return c;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_F(Capture, TiConfigParsesTheFiveCommandsAndMapsToTheRadar) {
  const TiConfig c = parseTiConfig(twoChirpCfg(true), "t.cfg");
  EXPECT_EQ(c.rx_mask, 5u);
  EXPECT_EQ(c.tx_mask, 5u);
  EXPECT_TRUE(c.complex);
  EXPECT_DOUBLE_EQ(c.start_freq_hz, 77e9);
  EXPECT_DOUBLE_EQ(c.slope_hz_per_s, 29.982e12);
  EXPECT_DOUBLE_EQ(c.sample_rate_hz, 10e6);
  EXPECT_EQ(c.adc_samples, 4);
  ASSERT_EQ(c.chirps.size(), 2u);
  EXPECT_EQ(c.chirps[0].tx, 0);
  EXPECT_EQ(c.chirps[1].tx, 2);
  EXPECT_EQ(c.loops, 1);
  EXPECT_EQ(c.frames, 1);
  EXPECT_DOUBLE_EQ(c.frame_period_s, 40e-3);
  const RadarParams r = tiRadar(c, radarPreset("ti-iwr1443"), "t.cfg");
  // f_0 at the first ADC sample: 77 GHz + slope x 6 us; B = slope x 4 samples / 10 Msps.
  EXPECT_NEAR(r.bandwidth_hz, 29.982e12 * 0.4e-6, 1.0);
  EXPECT_NEAR(r.center_freq_hz, 77e9 + 29.982e12 * 6e-6 + 0.5 * r.bandwidth_hz, 1.0);
  EXPECT_NEAR(r.chirpSlope(), 29.982e12, 1e3);
  EXPECT_NEAR(r.chirp_interval_s, 160e-6, 1e-15);
  ASSERT_EQ(r.txCount(), 2);
  ASSERT_EQ(r.rxCount(), 2);
  EXPECT_EQ(r.mimo.tx[1], (std::array<double, 2>{4, 0}));  // TX2 of the preset
  EXPECT_EQ(r.mimo.rx[1], (std::array<double, 2>{2, 0}));  // RX2 of the preset
}

// The xWR16xx layout by hand: chirp, then RX, then the samples in pairs I(n) I(n+1) Q(n) Q(n+1).
TEST_F(Capture, HandBuiltTwoChirpXwr16xxComplex) {
  std::vector<int> raw;
  for (int c = 0; c < 2; ++c)
    for (int r : {0, 2})
      for (int n = 0; n < 4; n += 2) {
        raw.push_back(value(c, r, n, 0));
        raw.push_back(value(c, r, n + 1, 0));
        raw.push_back(value(c, r, n, 1));
        raw.push_back(value(c, r, n + 1, 1));
      }
  writeInt16(path("a.bin"), raw);
  const TiConfig cfg = parseTiConfig(twoChirpCfg(true), "t.cfg");
  const CaptureCube cube = readTiCapture(path("a.bin"), cfg, TiLayout::Xwr16xx);
  ASSERT_EQ(cube.frames, 1);
  ASSERT_EQ(cube.chirps, 1);
  ASSERT_EQ(cube.channels, 4);
  ASSERT_EQ(cube.samples, 4);
  EXPECT_EQ(cube.if_sign, +1);
  for (int c = 0; c < 2; ++c)
    for (int ri = 0; ri < 2; ++ri)
      for (int n = 0; n < 4; ++n) {
        const int r = ri * 2;
        const cf v = cube.at(0, 0, c * 2 + ri, n);
        EXPECT_EQ(v, cf(float(value(c, r, n, 0)), float(value(c, r, n, 1)))) << "chirp " << c << " rx " << r << " sample " << n;
      }
}

TEST_F(Capture, HandBuiltTwoChirpXwr16xxReal) {
  std::vector<int> raw;
  for (int c = 0; c < 2; ++c)
    for (int r : {0, 2})
      for (int n = 0; n < 4; ++n) raw.push_back(value(c, r, n, 0));
  writeInt16(path("a.bin"), raw);
  const CaptureCube cube = readTiCapture(path("a.bin"), parseTiConfig(twoChirpCfg(false), "t.cfg"), TiLayout::Xwr16xx);
  EXPECT_TRUE(cube.real_sampled);
  for (int c = 0; c < 2; ++c)
    for (int ri = 0; ri < 2; ++ri)
      for (int n = 0; n < 4; ++n)
        EXPECT_EQ(cube.at(0, 0, c * 2 + ri, n), cf(float(value(c, ri * 2, n, 0)), 0.0f)) << "chirp " << c << " rx " << ri * 2 << " sample " << n;
}

// The xWR14xx layout by hand: chirp, then sample; per sample I of lanes 0..3, then Q of lanes
// 0..3; lane i is RX i, the disabled lanes (1, 3) are zero.
TEST_F(Capture, HandBuiltTwoChirpXwr14xxComplex) {
  std::vector<int> raw;
  for (int c = 0; c < 2; ++c)
    for (int n = 0; n < 4; ++n) {
      for (int lane = 0; lane < 4; ++lane) raw.push_back(lane % 2 == 0 ? value(c, lane, n, 0) : 0);
      for (int lane = 0; lane < 4; ++lane) raw.push_back(lane % 2 == 0 ? value(c, lane, n, 1) : 0);
    }
  writeInt16(path("a.bin"), raw);
  const CaptureCube cube = readTiCapture(path("a.bin"), parseTiConfig(twoChirpCfg(true), "t.cfg"), TiLayout::Xwr14xx);
  ASSERT_EQ(cube.channels, 4);
  for (int c = 0; c < 2; ++c)
    for (int ri = 0; ri < 2; ++ri)
      for (int n = 0; n < 4; ++n)
        EXPECT_EQ(cube.at(0, 0, c * 2 + ri, n), cf(float(value(c, ri * 2, n, 0)), float(value(c, ri * 2, n, 1))))
            << "chirp " << c << " rx " << ri * 2 << " sample " << n;
}

TEST_F(Capture, HandBuiltTwoChirpXwr14xxReal) {
  std::vector<int> raw;
  for (int c = 0; c < 2; ++c)
    for (int n = 0; n < 4; ++n)
      for (int lane = 0; lane < 4; ++lane) raw.push_back(lane % 2 == 0 ? value(c, lane, n, 0) : 0);
  writeInt16(path("a.bin"), raw);
  const CaptureCube cube = readTiCapture(path("a.bin"), parseTiConfig(twoChirpCfg(false), "t.cfg"), TiLayout::Xwr14xx);
  for (int c = 0; c < 2; ++c)
    for (int ri = 0; ri < 2; ++ri)
      for (int n = 0; n < 4; ++n)
        EXPECT_EQ(cube.at(0, 0, c * 2 + ri, n), cf(float(value(c, ri * 2, n, 0)), 0.0f)) << "chirp " << c << " rx " << ri * 2 << " sample " << n;
}

TEST_F(Capture, TiSizeMismatchNamesBothSizes) {
  // 2 chirps x 2 RX x 4 samples x 2 x 2 bytes = 64 bytes expected; give 62.
  std::vector<int> raw(31, 7);
  writeInt16(path("short.bin"), raw);
  const std::string msg = errorOf([&] { readTiCapture(path("short.bin"), parseTiConfig(twoChirpCfg(true), "t.cfg"), TiLayout::Xwr16xx); });
  EXPECT_NE(msg.find(path("short.bin")), std::string::npos) << msg;
  EXPECT_NE(msg.find("62 bytes"), std::string::npos) << msg;
  EXPECT_NE(msg.find("= 64 bytes"), std::string::npos) << msg;
  // The xWR14xx layout always carries 4 lanes: 2 chirps x 4 samples x 4 lanes x 2 x 2 = 128 bytes.
  const std::string msg14 = errorOf([&] { readTiCapture(path("short.bin"), parseTiConfig(twoChirpCfg(true), "t.cfg"), TiLayout::Xwr14xx); });
  EXPECT_NE(msg14.find("= 128 bytes"), std::string::npos) << msg14;
}

TEST_F(Capture, TiConfigErrorsNameTheLine) {
  std::string cfg = twoChirpCfg(true);
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = cfg;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  struct Case {
    std::string text, words;
  };
  const std::vector<Case> cases = {
      {replaced("profileCfg 0 77 100 6 60 0 0 29.982 0 4 10000 0 0 30", "profileCfg 0 77 100 6 60 0 0 29.982 0 4 10000 0 0"),
       "line 5: profileCfg: expected 14 values, got 13"},
      {replaced("29.982", "fast"), "line 5: profileCfg: freqSlopeConst must be a number, got \"fast\""},
      {replaced("adcCfg 2 1", "adcCfg 1 1"), "line 4: adcCfg: only 16-bit"},
      {replaced("chirpCfg 1 1 0 0 0 0 0 4", "chirpCfg 1 1 0 0 0 0 0 6"), "line 7: chirpCfg: txEnable must select exactly one"},
      {replaced("frameCfg 0 1 1 1 40 1 0\n", ""), "missing frameCfg line"},
      {replaced("channelCfg 5 5 0\n", ""), "missing channelCfg line"},
      {replaced("frameCfg 0 1", "frameCfg 0 2"), "line 8: frameCfg: chirp 2 has no chirpCfg line"},
      {replaced("100 6 60", "100 6 6"), "rampEndTime 6 us ends before the ADC window"},
  };
  for (const auto& c : cases) {
    const std::string msg = errorOf([&] { parseTiConfig(c.text, "bad.cfg"); });
    EXPECT_NE(msg.find("bad.cfg: "), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.words), std::string::npos) << "message: " << msg << "\nexpected: " << c.words;
  }
}

// Counts -> file -> counts, both layouts, complex and real: the int16 values are bit-identical.
TEST_F(Capture, TiRoundTripIsBitIdenticalOnTheCounts) {
  for (TiLayout layout : {TiLayout::Xwr16xx, TiLayout::Xwr14xx})
    for (bool real : {false, true}) {
      RadarParams radar = idealRadar(radarPreset("ti-iwr1443"));
      radar.samples = 16;
      radar.sample_rate_hz = 16 / radar.chirp_duration_s;
      radar.chirps = 3;
      TiConfig cfg = tiConfigFor(radar, 2, 5e-3);
      CaptureCube counts = randomCounts(2, 3, 12, 16, real, 7 + uint64_t(real));
      counts.scale = 0.125;
      writeTiCapture(path("r.bin"), path("r.cfg"), counts, cfg, layout);
      const TiConfig back = loadTiConfig(path("r.cfg"));
      ASSERT_TRUE(back.layout.has_value());
      EXPECT_EQ(*back.layout, layout);
      EXPECT_EQ(back.complex, !real);
      const CaptureCube read = readTiCapture(path("r.bin"), back, layout);
      EXPECT_EQ(read.scale, 0.125);
      EXPECT_EQ(read.real_sampled, real);
      ASSERT_EQ(read.data.size(), counts.data.size());
      EXPECT_EQ(0, std::memcmp(read.data.data(), counts.data.data(), counts.data.size() * sizeof(cf)))
          << tiLayoutName(layout) << (real ? " real" : " complex");
      // The cfg describes the same radar.
      const RadarParams r2 = tiRadar(back, radarPreset("ti-iwr1443"), "r.cfg");
      EXPECT_NEAR(r2.chirpSlope() / radar.chirpSlope(), 1.0, 1e-14);
      EXPECT_NEAR(r2.center_freq_hz / radar.center_freq_hz, 1.0, 1e-14);
      EXPECT_NEAR(r2.sample_rate_hz / radar.sample_rate_hz, 1.0, 1e-14);
      EXPECT_NEAR(r2.chirp_interval_s / radar.chirp_interval_s, 1.0, 1e-14);
      EXPECT_EQ(r2.mimo.tx, radar.mimo.tx);
      EXPECT_EQ(r2.mimo.rx, radar.mimo.rx);
    }
}

// Quantization: a power-of-two scale, the peak at or below 2^14 counts, every value within half a
// count of the input.
TEST_F(Capture, TiQuantizationScaleAndError) {
  CaptureCube c(1, 2, 3, 8);
  std::mt19937_64 rng(3);
  std::normal_distribution<float> g(0.0f, 1e-6f);
  for (cf& v : c.data) v = cf(g(rng), g(rng));
  c.if_sign = -1;
  const CaptureCube q = quantizeTi(c, false);
  int e = 0;
  EXPECT_EQ(std::frexp(q.scale, &e), 0.5) << q.scale;
  double peak = 0;
  for (size_t i = 0; i < c.data.size(); ++i) {
    const cf back = q.data[i] * float(q.scale);
    // The TI sign is +1: the slant cube (sign -1) is conjugated.
    EXPECT_LE(std::abs(double(back.real()) - c.data[i].real()), 0.5 * q.scale);
    EXPECT_LE(std::abs(double(back.imag()) + c.data[i].imag()), 0.5 * q.scale);
    peak = std::max({peak, double(std::abs(q.data[i].real())), double(std::abs(q.data[i].imag()))});
  }
  EXPECT_LE(peak, 16384.0);
  EXPECT_GT(peak, 8192.0);
}

TEST_F(Capture, NeutralRoundTripIsBitIdentical) {
  RadarParams radar = idealRadar(radarPreset("ti-iwr1443"));
  radar.samples = 8;
  radar.sample_rate_hz = 8 / radar.chirp_duration_s;
  radar.chirps = 2;
  CaptureCube c(3, 2, 12, 8);
  std::mt19937_64 rng(5);
  std::normal_distribution<float> g(0.0f, 1.0f);
  for (cf& v : c.data) v = cf(g(rng), g(rng));
  c.scale = 0.5;
  NeutralSidecar s;
  s.engine = "slant";
  s.radar = radar;
  s.frame_period_s = 0.02;
  writeNeutralCapture(path("n.npy"), path("n.json"), c, s);
  // The header is NumPy v1.0 with a 64-byte aligned header.
  std::ifstream in(path("n.npy"), std::ios::binary);
  std::string head(10, '\0');
  in.read(head.data(), 10);
  EXPECT_EQ(head.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const int hlen = static_cast<unsigned char>(head[8]) | (static_cast<unsigned char>(head[9]) << 8);
  EXPECT_EQ((10 + hlen) % 64, 0);
  EXPECT_EQ(fs::file_size(path("n.npy")), size_t(10 + hlen) + c.data.size() * 8);
  const NeutralCapture back = readNeutralCapture(path("n.npy"), path("n.json"));
  ASSERT_EQ(back.cube.data.size(), c.data.size());
  EXPECT_EQ(0, std::memcmp(back.cube.data.data(), c.data.data(), c.data.size() * sizeof(cf)));
  EXPECT_EQ(back.cube.scale, 0.5);
  EXPECT_EQ(back.cube.if_sign, -1);
  ASSERT_TRUE(back.sidecar.radar.has_value());
  EXPECT_EQ(back.sidecar.radar->center_freq_hz, radar.center_freq_hz);
  EXPECT_EQ(back.sidecar.radar->chirp_interval_s, radar.chirp_interval_s);
  EXPECT_EQ(back.sidecar.radar->mimo.tx, radar.mimo.tx);
  EXPECT_NEAR(back.sidecar.radar->antenna.beamwidth_e, radar.antenna.beamwidth_e, 1e-15);
  // A sidecar whose shape disagrees with the radar is refused with its pointer.
  radar.chirps = 3;
  s.radar = radar;
  writeNeutralCapture(path("m.npy"), path("m.json"), c, s);
  const std::string msg = errorOf([&] { readNeutralCapture(path("m.npy"), path("m.json")); });
  EXPECT_NE(msg.find("m.json: /shape: the cube has 2 chirps but the radar needs 3"), std::string::npos) << msg;
}

TEST_F(Capture, NpySizeMismatchNamesBothSizes) {
  CaptureCube c(1, 1, 1, 4);
  writeNpy(path("x.npy"), c);
  fs::resize_file(path("x.npy"), fs::file_size(path("x.npy")) - 8);
  const std::string msg = errorOf([&] { readNpy(path("x.npy")); });
  // 128 header bytes + 4 samples x 8 bytes = 160 bytes; the file has 152.
  EXPECT_NE(msg.find("size 152 bytes does not match the header"), std::string::npos) << msg;
  EXPECT_NE(msg.find("= 160 bytes"), std::string::npos) << msg;
}

TEST_F(Capture, TinyradRoundTripIsBitIdentical) {
  FskRadar radar = fskRadarPreset("tinyrad");
  radar.chirps = 5;
  radar.rx_count = 2;  // the file still holds 4 columns per chirp
  const int ns = radar.samplesPerChirp();
  for (bool real : {false, true}) {
    CaptureCube c(2, 5, 2, ns);
    std::mt19937_64 rng(11);
    std::normal_distribution<float> g(0.0f, 1e-5f);
    for (cf& v : c.data) v = cf(g(rng), real ? 0.0f : g(rng));
    c.if_sign = +1;
    writeTinyradCapture(path("t.mat"), c, radar, real);
    const CaptureCube back = readTinyradCapture(path("t.mat"), radar);
    ASSERT_EQ(back.frames, 2);
    ASSERT_EQ(back.channels, 2);
    ASSERT_EQ(back.samples, ns);
    EXPECT_EQ(back.real_sampled, real);
    int e = 0;
    EXPECT_EQ(std::frexp(back.scale, &e), 0.5);
    for (size_t i = 0; i < c.data.size(); ++i) {
      // The written values are the IF over a power of two: scaling back is exact.
      ASSERT_EQ(back.data[i] * float(back.scale), c.data[i]) << "element " << i << (real ? " real" : " complex");
    }
    // Another radar (a different N) is refused with both sizes.
    FskRadar other = radar;
    other.chirps = 4;
    const std::string msg = errorOf([&] { readTinyradCapture(path("t.mat"), other); });
    EXPECT_NE(msg.find("t.mat: "), std::string::npos) << msg;
    EXPECT_FALSE(msg.empty());
  }
}

TEST_F(Capture, AnalyticSignalOfACosine) {
  const int n = 64;
  std::vector<cd> x(n);
  for (int i = 0; i < n; ++i) x[size_t(i)] = 3.0 * std::cos(2 * M_PI * 5 * i / n + 0.3);
  analyticSignal(x);
  for (int i = 0; i < n; ++i) {
    const cd want = 3.0 * std::polar(1.0, 2 * M_PI * 5 * i / n + 0.3);
    EXPECT_NEAR(std::abs(x[size_t(i)] - want), 0.0, 1e-12) << "sample " << i;
  }
}

// A slant frame through the TI convention: the cube is conjugated on writing and again on reading.
TEST_F(Capture, SlantFrameUndoesTheTiSign) {
  IfCube f(4, 2, 1);
  for (size_t i = 0; i < f.data.size(); ++i) f.data[i] = cd(double(i), -2.0 * double(i));
  CaptureCube c;
  c.if_sign = +1;
  c.scale = 0.25;
  appendSlantFrame(c, f);
  EXPECT_EQ(c.at(0, 0, 1, 2), cf(24.0f, 48.0f));  // (6 - 12 j) conjugated, over 0.25
  const IfCube back = slantFrame(c, 0);
  for (size_t i = 0; i < f.data.size(); ++i) EXPECT_EQ(back.data[i], f.data[i]) << i;
}

// Real sampling end to end: the 11000101 tag at 8 m (inside the real IF's half band, 9.6 m for the
// ti-iwr1443 preset) written as a real xWR14xx capture, read back through the analytic signal.
TEST_F(Capture, RealSampledTiCaptureDecodesTheTag) {
  const geometry::CrArrayParams tag = tagforge::readout::test::millisignTag("11000101");
  Scene scene;
  SceneTag st;
  st.name = "tag";
  st.cr = tag;
  st.model = sbrCrModel(tag, 8.0);
  scene.tags.push_back(st);
  const RadarParams radar = idealRadar(radarPreset("ti-iwr1443"));
  SlantRun run;
  run.frames = 2;
  run.seed = 4;
  CaptureCube sim;
  sim.if_sign = +1;
  run.frame_sink = [&](int, const IfCube& c) { appendSlantFrame(sim, c); };
  const double deg = M_PI / 180.0;
  const SlantReadout direct = readSlant(radar, scene, SlantProcessing{}, 8.0, 45 * deg, 0.0, run);
  ASSERT_EQ(direct.tags[0].decoded, "11000101");
  const CaptureCube counts = quantizeTi(sim, /*real=*/true);
  writeTiCapture(path("real.bin"), path("real.cfg"), counts, tiConfigFor(radar, 2, 0.02), TiLayout::Xwr14xx);
  const TiConfig cfg = loadTiConfig(path("real.cfg"));
  EXPECT_FALSE(cfg.complex);
  // 2 frames x 32 loops x 3 chirps x 512 samples x 4 lanes x 2 bytes.
  EXPECT_EQ(fs::file_size(path("real.bin")), 2u * 32 * 3 * 512 * 4 * 2);
  const CaptureCube back = readTiCapture(path("real.bin"), cfg, TiLayout::Xwr14xx);
  SlantRun cap;
  cap.frames = back.frames;
  cap.frame_source = [&](int f) { return slantFrame(back, f); };
  const SlantReadout r = readSlant(tiRadar(cfg, radar, "real.cfg"), scene, SlantProcessing{}, 8.0, 45 * deg, 0.0, cap);
  EXPECT_EQ(r.tags[0].decoded, "11000101");
  EXPECT_EQ(r.tags[0].detection_rate, 1.0);
  EXPECT_LT(r.tags[0].range_error_m, 0.01) << "direct " << direct.tags[0].range_error_m;
  std::printf("real capture: SNR %.2f dB (direct complex %.2f dB), range error %.3g mm\n", r.tags[0].snr_db, direct.tags[0].snr_db,
              r.tags[0].range_error_m * 1e3);
}

// frameCfg numFrames 0 (run until stopped): the frame count comes from the file size, which must
// hold whole frames.
TEST_F(Capture, TiFrameCountFromTheFileSize) {
  std::string text = twoChirpCfg(false);
  text.replace(text.find("frameCfg 0 1 1 1"), 16, "frameCfg 0 1 1 0");
  const TiConfig cfg = parseTiConfig(text, "t.cfg");
  EXPECT_EQ(cfg.frames, 0);
  std::vector<int> raw;
  for (int f = 0; f < 3; ++f)
    for (int c = 0; c < 2; ++c)
      for (int r : {0, 2})
        for (int n = 0; n < 4; ++n) raw.push_back(value(c, r, n, 0) + f);
  writeInt16(path("f.bin"), raw);
  const CaptureCube cube = readTiCapture(path("f.bin"), cfg, TiLayout::Xwr16xx);
  ASSERT_EQ(cube.frames, 3);
  EXPECT_EQ(cube.at(2, 0, 3, 1), cf(float(value(1, 2, 1, 0) + 2), 0.0f));
  raw.pop_back();
  writeInt16(path("g.bin"), raw);
  const std::string msg = errorOf([&] { readTiCapture(path("g.bin"), cfg, TiLayout::Xwr16xx); });
  EXPECT_NE(msg.find("size 94 bytes is not a whole number of frames of 32 bytes"), std::string::npos) << msg;
}

// ---- FSK captures end to end (synthesis -> TinyRad MAT-file -> reader -> processing)
namespace {

// The paper's outdoor settings (Hawkeye Sec. 5: 8192 samples per chirp at 1 MHz) with fewer chirps:
// the mirror ambiguity and the two-tone fit depend on one period's N_s samples, not on N (which
// only sets the ID spacing and the integration gain).
FskRadar shortOutdoor(int chirps) {
  FskRadar r = fskRadarPreset("tinyrad-outdoor");
  r.chirps = chirps;
  return r;
}

struct CaptureRead {
  FskTagEstimate e;
  double truth = 0.0;
};

// One tag (-10 dBsm, on/off keying) at `range` with clutter, written as a real or complex TinyRad
// capture, read back and processed as the CLI does (real_if from the file).
CaptureRead readBack(const std::string& file, const FskRadar& radar, double range, double fm, uint64_t seed, bool real) {
  FskTag tag;
  tag.fm_hz = std::round(fm / radar.idSpacingHz()) * radar.idSpacingHz();
  tag.s1 = std::sqrt(0.1);
  tag.position = Eigen::Vector3d(0.0, 0.0, range);
  FskSynthOptions o;
  o.seed = seed;
  const auto iq = synthesizeInterrogation(radar, {tag}, {{Eigen::Vector3d(0.3, 0.0, 0.7 * range), 1.0}}, o);
  CaptureCube cube;
  cube.if_sign = +1;
  appendFskInterrogation(cube, iq, radar.chirps);
  writeTinyradCapture(file, cube, radar, real);
  const CaptureCube back = readTinyradCapture(file, radar);
  EXPECT_EQ(back.real_sampled, real);
  FskProcessParams p;
  p.real_if = back.real_sampled;
  CaptureRead out;
  out.e = processInterrogation(radar, fskInterrogation(back, 0), {tag.fm_hz}, p)[0];
  out.truth = range;
  return out;
}

}  // namespace

// Issue 19's failure: a real-IF capture holds +f_r and -f_r equally after f_m removal; a one-tone
// search over the whole band returned the mirror f_s - f_r (4.9 km for a tag at 5 m) for about half
// the seeds. 20 seeds: every one reads 5 m (within 5 CRB + 0.1 mm) and none exceeds the real IF's
// maximum range f_s c / (4 S).
TEST_F(Capture, RealTinyradCaptureNeverReadsTheMirrorRange) {
  const FskRadar radar = shortOutdoor(8);
  int mirrors = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const CaptureRead r = readBack(path("m.mat"), radar, 5.0, 150e3, seed, true);
    EXPECT_TRUE(r.e.detected) << "seed " << seed;
    EXPECT_LE(r.e.range_m, radar.maxRangeReal()) << "seed " << seed;
    if (r.e.range_m > 100.0) ++mirrors;
    EXPECT_LT(std::abs(r.e.range_m - r.truth), 5.0 * r.e.crb_range_m + 1e-4)
        << "seed " << seed << ": read " << r.e.range_m << " m, truth " << r.truth << " m, CRB " << r.e.crb_range_m << " m";
  }
  EXPECT_EQ(mirrors, 0);
}

// Real and complex captures at several ranges and seeds read the tag's range; the real IF's error
// stays within 5 CRB + 0.1 mm (the CRB of the two-tone fit's SNR), as does the complex IF's.
// 0.4 m puts +-f_r 1.3 bins apart (overlapping main lobes: the joint fit resolves them).
TEST_F(Capture, RealAndComplexTinyradCapturesReadTheRange) {
  const FskRadar radar = shortOutdoor(8);
  for (bool real : {true, false})
    for (double range : {0.4, 5.0, 37.0})
      for (uint64_t seed : {3u, 4u}) {
        const CaptureRead r = readBack(path("e.mat"), radar, range, 150e3, seed, real);
        EXPECT_TRUE(r.e.detected) << (real ? "real" : "complex") << " range " << range << " seed " << seed;
        EXPECT_LT(std::abs(r.e.range_m - r.truth), 5.0 * r.e.crb_range_m + 1e-4)
            << (real ? "real" : "complex") << " seed " << seed << ": read " << r.e.range_m << " m, truth " << r.truth
            << " m, CRB " << r.e.crb_range_m << " m";
      }
}

// A tag whose beat exceeds what a real IF can hold (f_r > f_s/2 - f_m: the indoor preset's 32-sample
// chirp at 52 kHz/m with f_m = 300 kHz holds 3.8 m) is "not detected", never a range.
TEST_F(Capture, RealCaptureBeyondItsMaximumRangeIsNotDetected) {
  FskRadar radar = fskRadarPreset("tinyrad");
  radar.chirps = 64;
  const CaptureRead in = readBack(path("i.mat"), radar, 2.0, 300e3, 1, true);
  EXPECT_TRUE(in.e.detected);
  EXPECT_LT(std::abs(in.e.range_m - 2.0), 5.0 * in.e.crb_range_m + 1e-4) << in.e.range_m;
  const CaptureRead out = readBack(path("o.mat"), radar, 6.0, 300e3, 1, true);
  EXPECT_FALSE(out.e.detected) << "read " << out.e.range_m << " m for a tag at 6 m";
  EXPECT_TRUE(!out.e.detected || out.e.range_m <= radar.maxRangeReal());
}

// The layout HawkeyeSuperResolution.m reads (docs/readout-capture.md), checked with libmatio
// directly (not through the reader): `Data` of N_s + 2 rows and 4 columns per chirp; row 1 the time
// at the end of each chirp, so Data(1,end) = chirps x T (the script's totalTime); row 2 the RX
// channel; real doubles by default.
TEST_F(Capture, TinyradFileHasTheLayoutTheAuthorsScriptReads) {
  FskRadar radar = fskRadarPreset("tinyrad-hawkeye");
  radar.chirps = 3;
  const int ns = radar.samplesPerChirp();
  ASSERT_EQ(ns, 8191);
  CaptureCube c(1, 3, 1, ns);
  for (size_t i = 0; i < c.data.size(); ++i) c.data[i] = cf(float(i % 7) - 3.0f, 1.0f);
  c.if_sign = +1;
  writeTinyradCapture(path("h.mat"), c, radar, /*real=*/true);
  mat_t* m = Mat_Open(path("h.mat").c_str(), MAT_ACC_RDONLY);
  ASSERT_NE(m, nullptr);
  matvar_t* v = Mat_VarRead(m, "Data");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(v->class_type, MAT_C_DOUBLE);
  EXPECT_EQ(v->isComplex, 0);
  ASSERT_EQ(v->dims[0], size_t(ns + 2));
  ASSERT_EQ(v->dims[1], size_t(4 * 3));
  const double* d = static_cast<const double*>(v->data);
  const size_t rows = v->dims[0];
  for (size_t col = 0; col < 12; ++col) {
    EXPECT_NEAR(d[col * rows], double(col / 4 + 1) * 8.191e-3, 1e-15) << "column " << col;
    EXPECT_EQ(d[col * rows + 1], double(col % 4 + 1)) << "column " << col;
  }
  EXPECT_NEAR(d[11 * rows], 3 * 8.191e-3, 1e-15) << "Data(1,end): the total time in s";
  // RX1 of chirp 2 holds that chirp's real IF (over the file's power-of-two scale); RX2..4 are zero.
  double scale = 0.0;
  {
    Mat_Rewind(m);
    matvar_t* s = Mat_VarRead(m, "tagforge_scale");
    ASSERT_NE(s, nullptr);
    scale = *static_cast<const double*>(s->data);
    Mat_VarFree(s);
  }
  for (int n = 0; n < ns; n += 997) {
    EXPECT_EQ(d[4 * rows + 2 + size_t(n)] * scale, double(c.at(0, 1, 0, n).real())) << "sample " << n;
    EXPECT_EQ(d[5 * rows + 2 + size_t(n)], 0.0);
  }
  Mat_VarFree(v);
  Mat_Close(m);
}
