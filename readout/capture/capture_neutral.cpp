// tagforge's neutral capture format (docs/readout-capture.md): NAME.npy, a NumPy v1.0 array
// '<c8' (complex64, little endian), C order, shape (frames, chirps, channels, samples), beside
// NAME.json:
// | key            | meaning                                                                  |
// |----------------|--------------------------------------------------------------------------|
// | format, version| "tagforge-capture", 1                                                    |
// | engine         | "slant" (FMCW TDM-MIMO, readout/radar.h) or "fsk" (HD-FMCW, readout/fsk/fsk.h) |
// | cube           | the .npy's file name; shape, dtype "complex64", axes (checked)           |
// | if_sign        | -1: a target at range R has its IF tone at negative frequency; +1: positive |
// | scale          | sqrt(W) per unit of the cube's values                                    |
// | real_sampled   | true: real IF (imaginary parts 0), turned into the analytic signal on reading |
// | frame_period_s | time between frame starts (informational)                                |
// | radar          | the radar as parseRadar / parseFskRadar JSON (SI numbers; angles in deg) |
// | virtual_array  | slant: per channel {channel, tx, rx, h_m, e_m}, checked against the radar |
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/units.h"
#include "readout/capture/capture.h"

namespace tagforge::readout {

static_assert(std::endian::native == std::endian::little, "the .npy reader and writer assume a little-endian host");

namespace {

const char kMagic[] = "\x93NUMPY";

std::string npyHeader(const CaptureCube& c) {
  std::string h = "{'descr': '<c8', 'fortran_order': False, 'shape': (" + std::to_string(c.frames) + ", " +
                  std::to_string(c.chirps) + ", " + std::to_string(c.channels) + ", " + std::to_string(c.samples) + "), }";
  // Magic (6) + version (2) + length (2) + header, a multiple of 64 bytes ending in '\n'.
  const std::size_t total = 10 + h.size() + 1;
  h.append((64 - total % 64) % 64, ' ');
  h += '\n';
  return h;
}

std::string slurp(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the " + what);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

void writeNpy(const std::string& path, const CaptureCube& c) {
  TF_CHECK_EQ(c.data.size(), std::size_t(c.frames) * c.chirps * c.channels * c.samples);
  const std::string h = npyHeader(c);
  AtomicFile f(path);
  {
    std::ofstream o(f.tempPath(), std::ios::binary);
    o.write(kMagic, 6);
    const char ver[2] = {1, 0};
    o.write(ver, 2);
    const char len[2] = {static_cast<char>(h.size() & 0xff), static_cast<char>(h.size() >> 8)};
    o.write(len, 2);
    o << h;
    o.write(reinterpret_cast<const char*>(c.data.data()), static_cast<std::streamsize>(c.data.size() * sizeof(cf)));
    if (!o.flush()) throw InputError(path, "", "cannot write the capture");
  }
  f.commit();
}

CaptureCube readNpy(const std::string& path) {
  const std::string b = slurp(path, "capture");
  if (b.size() < 10 || std::memcmp(b.data(), kMagic, 6) != 0) throw InputError(path, "", "not a NumPy .npy file (no \\x93NUMPY magic)");
  const int major = static_cast<unsigned char>(b[6]);
  std::size_t hlen = 0, off = 0;
  if (major == 1) {
    hlen = static_cast<unsigned char>(b[8]) | (std::size_t(static_cast<unsigned char>(b[9])) << 8);
    off = 10;
  } else if (major == 2 || major == 3) {
    if (b.size() < 12) throw InputError(path, "", "truncated .npy header");
    for (int i = 0; i < 4; ++i) hlen |= std::size_t(static_cast<unsigned char>(b[8 + size_t(i)])) << (8 * i);
    off = 12;
  } else {
    throw InputError(path, "", ".npy version " + std::to_string(major) + " is not supported (1, 2 or 3)");
  }
  if (b.size() < off + hlen) throw InputError(path, "", "truncated .npy header");
  const std::string h = b.substr(off, hlen);
  auto valueOf = [&](const std::string& key) -> std::string {
    const std::size_t k = h.find("'" + key + "'");
    if (k == std::string::npos) throw InputError(path, "", ".npy header has no '" + key + "': " + h);
    std::size_t v = h.find(':', k);
    if (v == std::string::npos) throw InputError(path, "", "malformed .npy header: " + h);
    ++v;
    while (v < h.size() && h[v] == ' ') ++v;
    std::size_t e = v;
    if (h[v] == '(') e = h.find(')', v) + 1;
    else if (h[v] == '\'') e = h.find('\'', v + 1) + 1;
    else e = h.find_first_of(",}", v);
    if (e == std::string::npos || e == 0) throw InputError(path, "", "malformed .npy header: " + h);
    return h.substr(v, e - v);
  };
  const std::string descr = valueOf("descr");
  if (descr != "'<c8'")
    throw InputError(path, "", "dtype " + descr + " is not supported; expected '<c8' (complex64, little endian)");
  if (valueOf("fortran_order") != "False") throw InputError(path, "", "fortran_order arrays are not supported; write C order");
  const std::string shape = valueOf("shape");
  std::vector<long> dims;
  {
    std::string s = shape.substr(1, shape.size() - 2);
    std::size_t p = 0;
    while (p < s.size()) {
      while (p < s.size() && (s[p] == ' ' || s[p] == ',')) ++p;
      if (p >= s.size()) break;
      std::size_t q = p;
      while (q < s.size() && std::isdigit(static_cast<unsigned char>(s[q]))) ++q;
      if (q == p) throw InputError(path, "", "malformed .npy shape " + shape);
      dims.push_back(std::stol(s.substr(p, q - p)));
      p = q;
    }
  }
  if (dims.size() != 4)
    throw InputError(path, "", "shape " + shape + " has " + std::to_string(dims.size()) +
                                   " axes; expected 4: (frames, chirps, channels, samples)");
  for (long d : dims)
    if (d < 1 || d > (1L << 30)) throw InputError(path, "", "shape " + shape + ": every axis must be >= 1");
  CaptureCube c(static_cast<int>(dims[0]), static_cast<int>(dims[1]), static_cast<int>(dims[2]), static_cast<int>(dims[3]));
  const std::size_t want = c.data.size() * sizeof(cf), have = b.size() - off - hlen;
  if (have != want)
    throw InputError(path, "", "size " + std::to_string(b.size()) + " bytes does not match the header: shape " + shape +
                                   " x 8 bytes = " + std::to_string(want) + " data bytes + " + std::to_string(off + hlen) +
                                   " header bytes = " + std::to_string(want + off + hlen) + " bytes");
  std::memcpy(c.data.data(), b.data() + off + hlen, want);
  return c;
}

std::string sidecarPathFor(const std::string& npy) {
  std::filesystem::path p(npy);
  p.replace_extension(".json");
  return p.string();
}

Json radarInputJson(const RadarParams& p) {
  Json j = {{"center_frequency", p.center_freq_hz},
            {"bandwidth", p.bandwidth_hz},
            {"chirp_duration", p.chirp_duration_s},
            {"samples", p.samples},
            {"sample_rate", p.sample_rate_hz},
            {"chirps", p.chirps},
            {"chirps_integrated", p.chirps_integrated},
            {"tx_power", p.tx_power_w},
            {"antenna",
             {{"peak_gain", p.antenna.peak_gain},
              {"beamwidth_e", radToDeg(p.antenna.beamwidth_e)},
              {"beamwidth_h", radToDeg(p.antenna.beamwidth_h)}}},
            {"noise_figure", p.noise_figure},
            {"noise_bandwidth", p.noise_bandwidth_hz},
            {"temperature", p.temperature_k},
            {"losses", p.losses},
            {"chirp_interval", p.chirp_interval_s},
            {"mimo", {{"tx", p.mimo.tx}, {"rx", p.mimo.rx}}}};
  if (p.min_detectable_power_w) j["min_detectable_power"] = *p.min_detectable_power_w;
  return j;
}

Json fskRadarInputJson(const FskRadar& p) {
  auto v3 = [](const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); };
  return {{"start_frequency", p.f_start_hz}, {"bandwidth", p.bandwidth_hz}, {"chirp_period", p.period_s},
          {"sample_rate", p.sample_rate_hz}, {"chirps", p.chirps},         {"tx_power", p.tx_power_w},
          {"gain_tx", p.gain_tx},            {"gain_rx", p.gain_rx},       {"noise_figure", p.noise_figure},
          {"rx_count", p.rx_count},          {"position", v3(p.position)}, {"boresight", v3(p.boresight)},
          {"array_axis", v3(p.array_axis)}};
}

Json sidecarJson(const CaptureCube& c, const std::string& npy_name, const NeutralSidecar& s) {
  Json j = {{"format", "tagforge-capture"},
            {"version", 1},
            {"engine", s.engine},
            {"cube", npy_name},
            {"shape", {c.frames, c.chirps, c.channels, c.samples}},
            {"dtype", "complex64"},
            {"axes", {"frame", "chirp", "channel", "sample"}},
            {"if_sign", c.if_sign},
            {"scale", c.scale},
            {"real_sampled", c.real_sampled},
            {"frame_period_s", s.frame_period_s}};
  if (s.engine == "slant") {
    TF_CHECK(s.radar.has_value());
    j["radar"] = radarInputJson(*s.radar);
    Json va = Json::array();
    int i = 0;
    for (const VirtualElement& e : s.radar->virtualArray())
      va.push_back({{"channel", i++}, {"tx", e.tx}, {"rx", e.rx}, {"h_m", e.h}, {"e_m", e.e}});
    j["virtual_array"] = va;
  } else {
    TF_CHECK(s.fsk_radar.has_value());
    j["radar"] = fskRadarInputJson(*s.fsk_radar);
  }
  return j;
}

NeutralSidecar parseSidecar(const Json& j, const std::string& file, CaptureCube& cube) {
  ObjectReader r(j, file, "");
  if (r.string("format") != "tagforge-capture") r.fail("format", "expected \"tagforge-capture\"");
  if (r.integer("version", Bounds::closed(1, 1)) != 1) r.fail("version", "expected 1");
  NeutralSidecar s;
  s.engine = r.string("engine");
  if (s.engine != "slant" && s.engine != "fsk") r.fail("engine", "expected \"slant\" or \"fsk\", got \"" + s.engine + "\"");
  r.string("cube");
  {
    const Json& sh = r.raw("shape");
    const Json want = {cube.frames, cube.chirps, cube.channels, cube.samples};
    if (sh != want) r.fail("shape", "the sidecar says " + sh.dump() + " but the .npy holds " + want.dump());
  }
  if (r.string("dtype") != "complex64") r.fail("dtype", "expected \"complex64\"");
  r.consume("axes");
  const int64_t sign = r.integer("if_sign", Bounds::closed(-1, 1));
  if (sign == 0) r.fail("if_sign", "expected -1 or +1");
  cube.if_sign = static_cast<int>(sign);
  cube.scale = r.quantity("scale", Quantity::Dimensionless, 1.0, Bounds::positive());
  cube.real_sampled = r.boolean("real_sampled", false);
  s.frame_period_s = r.quantity("frame_period_s", Quantity::Time, 0.0, Bounds::closed(0.0, 1e6));
  auto ro = r.object("radar");
  auto sizeFail = [&](const std::string& what, long want, long have) {
    r.fail("shape", "the cube has " + std::to_string(have) + " " + what + " but the radar needs " + std::to_string(want));
  };
  if (s.engine == "slant") {
    s.radar = parseRadar(ro);
    const RadarParams& p = *s.radar;
    if (cube.chirps != p.chirps) sizeFail("chirps", p.chirps, cube.chirps);
    if (cube.channels != p.txCount() * p.rxCount()) sizeFail("channels", p.txCount() * p.rxCount(), cube.channels);
    if (cube.samples != p.samples) sizeFail("samples", p.samples, cube.samples);
    const Json& va = r.raw("virtual_array");
    const auto want = p.virtualArray();
    if (!va.is_array() || va.size() != want.size())
      r.fail("virtual_array", "expected " + std::to_string(want.size()) + " channels (the radar's TX x RX)");
    const double tol = 1e-9;
    for (size_t i = 0; i < want.size(); ++i) {
      ObjectReader e(va[i], file, jsonPointerChild(r.pointer("virtual_array"), i));
      const int64_t ch = e.integer("channel"), tx = e.integer("tx"), rx = e.integer("rx");
      const double h = e.quantity("h_m", Quantity::Length), el = e.quantity("e_m", Quantity::Length);
      e.finish();
      if (ch != int64_t(i) || tx != want[i].tx || rx != want[i].rx || std::abs(h - want[i].h) > tol || std::abs(el - want[i].e) > tol)
        throw InputError(file, jsonPointerChild(r.pointer("virtual_array"), i),
                         "does not match the radar's virtual channel " + std::to_string(i) + " (tx " + std::to_string(want[i].tx) +
                             ", rx " + std::to_string(want[i].rx) + ", h " + std::to_string(want[i].h) + " m, e " +
                             std::to_string(want[i].e) + " m)");
    }
  } else {
    s.fsk_radar = parseFskRadar(ro);
    const FskRadar& p = *s.fsk_radar;
    if (cube.chirps != p.chirps) sizeFail("chirps", p.chirps, cube.chirps);
    if (cube.channels != p.rx_count) sizeFail("channels", p.rx_count, cube.channels);
    if (cube.samples != p.samplesPerChirp()) sizeFail("samples", p.samplesPerChirp(), cube.samples);
  }
  r.finish();
  return s;
}

void writeNeutralCapture(const std::string& npy, const std::string& side, const CaptureCube& c, const NeutralSidecar& s) {
  const Json j = sidecarJson(c, std::filesystem::path(npy).filename().string(), s);
  // Both files appear together: the sidecar goes to a temporary file first, then both are renamed.
  AtomicFile sf(side);
  {
    std::ofstream o(sf.tempPath(), std::ios::binary);
    o << j.dump(2) << "\n";
    if (!o.flush()) throw InputError(side, "", "cannot write the sidecar");
  }
  writeNpy(npy, c);
  sf.commit();
}

NeutralCapture readNeutralCapture(const std::string& npy, const std::string& side) {
  NeutralCapture out;
  out.cube = readNpy(npy);
  if (!std::filesystem::exists(side)) throw InputError(side, "", "the capture's JSON sidecar does not exist (expected beside " + npy + ")");
  out.sidecar = parseSidecar(loadJsonFile(side), side, out.cube);
  return out;
}

}  // namespace tagforge::readout
