// One slant-range frame (MilliSign Fig. 9b): the range-FFT profile (the baseline), the
// Root-MUSIC roots coloured by their DBSCAN cluster, the FFT peaks, and the true bit ranges.
// The frame is frame 0 of `readout slant --at R,THETA,PHI --seed S` (same pose and noise seed).
#include <algorithm>
#include <cmath>
#include <map>

#include "readout/slant/range_fft.h"
#include "readout/slant/synth.h"
#include "report/sections.h"
#include "report/svg_plot.h"

namespace tagforge::report {

namespace {
double dbm(double w) { return 10.0 * std::log10(std::max(w, 1e-300)) + 30.0; }
std::string engineText(const readout::SlantProcessing& p) {
  return "Root-MUSIC (order " + std::to_string(p.music.order) + ") and the range-FFT baseline (zero-pad " +
         std::to_string(p.fft.zero_pad) + ", threshold " + fmtNum(p.fft.threshold_db, 3) + " dB); DBSCAN eps_power " +
         fmtNum(p.eps_power_db, 3) + " dB, eps_position " + fmtNum(p.eps_position_m, 3) + " m, min_samples " +
         std::to_string(p.min_samples);
}
}  // namespace

Section slantProfileSection(const SlantProfileInput& in) {
  using namespace readout;
  Section s{"slant", "Slant-range readout: range-power profile", {}};
  RadarPose pose = radarPoseAt(in.r, in.theta, in.phi, sceneLookAt(in.scene), in.scene.boresight_offset_e,
                               in.scene.boresight_offset_h);
  pose.velocity = in.scene.velocity;
  const std::vector<Scatterer> scat = sceneScatterers(in.scene, pose, in.radar.center_freq_hz);
  SynthOptions so;
  so.noise = in.scene.noise;
  so.atmospheric_loss_db_per_m = in.scene.atmospheric_loss_db_per_m;
  so.seed = mixSeed(in.seed, 0);  // frame 0 of readSlant
  const IfCube cube = synthesize(in.radar, scat, pose, so);
  const IfCube comp = in.proc.motion_compensation ? motionCompensated(cube, in.radar, pose) : cube;
  const int nbits = static_cast<int>(in.scene.tags.front().cr.bits.size());

  SlantProcessing music = in.proc;
  music.engine = Engine::RootMusic;
  const FrameResult fm = processFrame(cube, in.radar, pose, music, nbits);
  SlantProcessing fft = in.proc;
  fft.engine = Engine::Fft;
  const FrameResult ff = processFrame(cube, in.radar, pose, fft, nbits);

  int nfft = 0;
  const std::vector<double> prof = rangeProfile(comp, in.proc.fft, &nfft);
  // Bins sorted by range inside the processing window.
  const double rmax = in.proc.max_range_m > 0 ? in.proc.max_range_m : in.radar.maxUnaliasedRange();
  std::vector<std::pair<double, double>> pr;
  for (int b = 0; b < nfft; ++b) {
    double f = double(b) / nfft;
    if (f >= 0.5) f -= 1.0;
    const double r = in.radar.rangeOfFreq(f);
    if (r >= in.proc.min_range_m && r <= rmax) pr.push_back({r, dbm(prof[size_t(b)])});
  }
  std::sort(pr.begin(), pr.end());
  // Zoom on the tag: its true bit ranges +- a margin.
  std::map<int, std::pair<double, int>> bitRange;  // bit -> (sum of ranges, count), tag 0
  for (const auto& sc : scat)
    if (sc.tag == 0 && sc.row >= 0) {
      auto& e = bitRange[sc.bit];
      e.first += (sc.position - pose.position).norm();
      e.second += 1;
    }
  double lo = 1e300, hi = -1e300;
  std::vector<double> truthR;
  for (const auto& [b, e] : bitRange) {
    truthR.push_back(e.first / e.second);
    lo = std::min(lo, truthR.back()), hi = std::max(hi, truthR.back());
  }
  if (truthR.empty()) lo = in.proc.min_range_m, hi = rmax;
  const double margin = std::max(0.3, 0.25 * (hi - lo));
  const double zlo = std::max(in.proc.min_range_m, lo - margin), zhi = std::min(rmax, hi + margin);

  std::vector<double> px, py;
  double ymin = 1e300, ymax = -1e300;
  for (const auto& [r, p] : pr)
    if (r >= zlo && r <= zhi) px.push_back(r), py.push_back(p), ymin = std::min(ymin, p), ymax = std::max(ymax, p);
  Plot p("slant range (m)", "power (dBm)", 900, 440);
  p.title("Range-power profile at (" + fmtNum(in.r, 4) + " m, " + fmtNum(in.theta * 180 / M_PI, 4) + " deg, " +
          fmtNum(in.phi * 180 / M_PI, 4) + " deg)");
  p.xRange(zlo, zhi);
  p.line(px, py, "range FFT (baseline)", {7, false, 1.2});
  // Roots by cluster: noise (-1) grey crosses, each cluster its own colour.
  std::map<int, std::pair<std::vector<double>, std::vector<double>>> byLabel;
  for (const auto& c : fm.cloud)
    if (c.range_m >= zlo && c.range_m <= zhi) {
      byLabel[c.label].first.push_back(c.range_m);
      byLabel[c.label].second.push_back(dbm(c.power_w));
      ymin = std::min(ymin, dbm(c.power_w)), ymax = std::max(ymax, dbm(c.power_w));
    }
  for (const auto& [label, v] : byLabel) {
    if (label < 0)
      p.scatter(v.first, v.second, "Root-MUSIC roots, DBSCAN noise", {5, MarkerShape::Cross, 4, true});
    else
      p.scatter(v.first, v.second, "Root-MUSIC roots, cluster " + std::to_string(label),
                {label % 5, MarkerShape::Circle, 4.5, true});
  }
  std::vector<double> fx, fy;
  for (const auto& c : ff.cloud)
    if (c.range_m >= zlo && c.range_m <= zhi) fx.push_back(c.range_m), fy.push_back(dbm(c.power_w));
  p.scatter(fx, fy, "FFT peaks", {6, MarkerShape::Triangle, 4, false});
  if (!(ymin < ymax)) ymin = -150, ymax = -50;
  p.yRange(ymin - 5, ymax + 8);
  for (size_t i = 0; i < truthR.size(); ++i)
    p.vline(truthR[i], i == 0 ? "true ranges of the '1' bits" : "", {2, true, 1.0});
  const std::string decoded = fm.tags.empty() ? "nothing" : "\"" + fm.tags.front().bits + "\"";
  const std::string decodedFft = ff.tags.empty() ? "nothing" : "\"" + ff.tags.front().bits + "\"";
  s.add(Figure{p.svg(),
               "One frame (frame 0, seed " + std::to_string(in.seed) + ") of the " + in.radar.name + " radar (" +
                   fmtNum(in.radar.center_freq_hz / 1e9, 4) + " GHz, B " + fmtNum(in.radar.bandwidth_hz / 1e9, 3) + " GHz, " +
                   std::to_string(in.radar.samples) + " samples, " + std::to_string(in.radar.chirps) +
                   " chirps) reading tag bits \"" + in.scene.tags.front().cr.bits + "\" from range " + fmtNum(in.r, 4) +
                   " m, theta " + fmtNum(in.theta * 180 / M_PI, 4) + " deg, phi " + fmtNum(in.phi * 180 / M_PI, 4) +
                   " deg: mean power spectrum of the range FFT, " + engineText(in.proc) + "; CR amplitudes " + in.cr_model +
                   ". Root-MUSIC + DBSCAN decoded " + decoded + ", the FFT baseline " + decodedFft + ". Input " + in.source + "."});
  Table t{{"engine", "points in window", "clusters", "decoded"}, {}, {}, "Frame 0 processed by both engines."};
  auto clusters = [](const FrameResult& r) {
    int m = -1;
    for (const auto& c : r.cloud) m = std::max(m, c.label);
    return m + 1;
  };
  t.rows.push_back({"Root-MUSIC", std::to_string(fm.cloud.size()), std::to_string(clusters(fm)), decoded});
  t.rows.push_back({"range FFT", std::to_string(ff.cloud.size()), std::to_string(clusters(ff)), decodedFft});
  s.add(t);
  return s;
}

Section slantJsonSection(const Json& j, const std::string& source) {
  Section s{"slant-metrics", "Slant-range readout metrics", {}};
  auto v = [&](const Json& o, const char* k) -> std::string {
    if (!o.contains(k) || o.at(k).is_null()) return "n/a";
    if (o.at(k).is_number()) return fmtNum(o.at(k).get<double>(), 5);
    if (o.at(k).is_string()) return o.at(k).get<std::string>();
    return o.at(k).dump();
  };
  std::string at = "?";
  if (j.contains("at") && j["at"].is_object())
    at = std::string("(") + v(j["at"], "range_m") + " m, " + v(j["at"], "theta_deg") + " deg, " + v(j["at"], "phi_deg") + " deg)";
  Table t{{"tag", "expected", "decoded", "detection rate", "SNR (dB)", "BER", "range error (m)", "az error (deg)", "el error (deg)", "frames"},
          {}, {}, "From " + source + " (tagforge readout slant --json): engine " + v(j, "engine") + ", seed " + v(j, "seed") +
                      ", radar at " + at + "."};
  const Json tags = j.contains("tags") && j["tags"].is_array() ? j["tags"] : Json::array({j});
  for (const auto& tg : tags) {
    t.rows.push_back({v(tg, "name"), v(tg, "expected"), v(tg, "decoded"), v(tg, "detection_rate"), v(tg, "snr_db"), v(tg, "ber"),
                      v(tg, "range_error_m"), v(tg, "azimuth_error_deg"), v(tg, "elevation_error_deg"), v(tg, "frames")});
    t.row_class.push_back(tg.contains("decoded") && tg.contains("expected") && tg["decoded"] == tg["expected"] ? "pass" : "fail");
  }
  s.add(t);
  return s;
}

}  // namespace tagforge::report
