// Slant-range readout pipeline (formulas and parameter table in slant.h).
#include "readout/slant/slant.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/error.h"
#include "readout/slant/dbscan.h"
#include "readout/slant/synth.h"

namespace tagforge::readout {

namespace {

constexpr double kC = 299792458.0;

double db(double w) { return 10.0 * std::log10(std::max(w, 1e-300)); }

}  // namespace

uint64_t mixSeed(uint64_t seed, uint64_t a, uint64_t b, uint64_t c) {
  auto mix = [](uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  return mix(mix(mix(mix(seed) ^ a) ^ b) ^ c);
}

SlantProcessing parseProcessing(ObjectReader& r, const RadarParams& radar) {
  SlantProcessing p;
  const std::string engine = r.string("engine", "rootmusic");
  if (engine == "rootmusic") p.engine = Engine::RootMusic;
  else if (engine == "fft") p.engine = Engine::Fft;
  else r.fail("engine", "expected \"rootmusic\" or \"fft\", got \"" + engine + "\"");
  if (auto m = r.objectOptional("rootmusic")) {
    p.music.order = int(m->integer("order", p.music.order, Bounds::closed(2, radar.samples - 1)));
    p.music.forward_backward = m->boolean("forward_backward", p.music.forward_backward);
    const std::string sub = m->string("subspace", "mdl");
    if (sub == "mdl") p.music.subspace = SubspaceRule::Mdl;
    else if (sub == "aic") p.music.subspace = SubspaceRule::Aic;
    else if (sub == "fixed") p.music.subspace = SubspaceRule::Fixed;
    else m->fail("subspace", "expected \"mdl\", \"aic\" or \"fixed\"");
    p.music.signal_size = int(m->integer("signal_size", 0, Bounds::closed(0, p.music.order - 1)));
    if (p.music.subspace == SubspaceRule::Fixed && p.music.signal_size < 1)
      m->fail("signal_size", "required (1 .. order-1) with \"subspace\": \"fixed\"");
    p.music.max_signal_size = int(m->integer("max_signal_size", 0, Bounds::closed(0, p.music.order - 1)));
    p.music.min_radius = m->quantity("min_radius", Quantity::Dimensionless, p.music.min_radius, Bounds{0.0, 1.0, true, true});
    const std::string rooting = m->string("rooting", "near_circle");
    if (rooting == "near_circle") p.music.rooting = Rooting::NearCircle;
    else if (rooting == "companion") p.music.rooting = Rooting::Companion;
    else m->fail("rooting", "expected \"near_circle\" or \"companion\"");
    p.music.chirps_used = int(m->integer("chirps_used", p.music.chirps_used, Bounds::closed(1, radar.chirps)));
    p.music.keep_noise_roots = m->boolean("keep_noise_roots", p.music.keep_noise_roots);
    m->finish();
  }
  if (auto f = r.objectOptional("fft")) {
    const std::string w = f->string("window", "hann");
    if (w == "rect") p.fft.window = Window::Rect;
    else if (w == "hann") p.fft.window = Window::Hann;
    else if (w == "hamming") p.fft.window = Window::Hamming;
    else if (w == "blackman") p.fft.window = Window::Blackman;
    else f->fail("window", "expected \"rect\", \"hann\", \"hamming\" or \"blackman\"");
    p.fft.zero_pad = int(f->integer("zero_pad", p.fft.zero_pad, Bounds::closed(1, 64)));
    p.fft.threshold_db = f->quantity("threshold", Quantity::Dimensionless, p.fft.threshold_db, Bounds::closed(0.0, 100.0));
    p.fft.chirps_used = int(f->integer("chirps_used", p.fft.chirps_used, Bounds::closed(1, radar.chirps)));
    f->finish();
  }
  p.eps_power_db = r.quantity("eps_power", Quantity::Dimensionless, p.eps_power_db, Bounds{0.0, 60.0, true, true});
  p.eps_position_m = r.quantity("eps_position", Quantity::Length, p.eps_position_m, Bounds{0.0, 10.0, true, true});
  p.min_samples = int(r.integer("min_samples", p.min_samples, Bounds::closed(1, 100)));
  const double rmax = radar.maxUnaliasedRange();
  p.max_range_m = r.quantity("max_range", Quantity::Length, rmax, Bounds{0.0, rmax, true, true});
  p.min_range_m = r.quantity("min_range", Quantity::Length, p.min_range_m, Bounds{0.0, p.max_range_m, false, true});
  p.slot_tolerance = r.quantity("slot_tolerance", Quantity::Dimensionless, p.slot_tolerance, Bounds{0.0, 0.5, true, true});
  p.motion_compensation = r.boolean("motion_compensation", p.motion_compensation);
  p.position_tolerance_m =
      r.quantity("position_tolerance", Quantity::Length, p.position_tolerance_m, Bounds{0.0, 10.0, true, true});
  r.finish();
  return p;
}

std::vector<SpectralPoint> spectralPoints(const IfCube& cube, const SlantProcessing& proc) {
  if (proc.engine == Engine::Fft) return fftPoints(cube, proc.fft);
  return rootMusicPoints(cube, proc.music);
}

std::vector<CloudPoint> pointCloud(const std::vector<SpectralPoint>& pts, const RadarParams& radar,
                                   const RadarPose& pose, const SlantProcessing& proc) {
  const auto va = radar.virtualArray();
  const int L = static_cast<int>(va.size());
  const double half = 0.5 * radar.wavelength();
  // Channel pairs lambda/2 apart along h (same e) and along e (same h).
  std::vector<std::pair<int, int>> pairsH, pairsE;
  for (int i = 0; i < L; ++i)
    for (int j = 0; j < L; ++j) {
      if (std::abs(va[j].e - va[i].e) < 1e-9 * half && std::abs(va[j].h - va[i].h - half) < 1e-6 * half) pairsH.push_back({i, j});
      if (std::abs(va[j].h - va[i].h) < 1e-9 * half && std::abs(va[j].e - va[i].e - half) < 1e-6 * half) pairsE.push_back({i, j});
    }
  const double rmax = proc.max_range_m > 0 ? proc.max_range_m : radar.maxUnaliasedRange();
  const double f0 = radar.center_freq_hz - 0.5 * radar.bandwidth_hz;
  const double phaseScale = f0 / radar.center_freq_hz;
  const double k0 = 2 * M_PI * f0 / kC;
  std::vector<CloudPoint> cloud;
  for (const SpectralPoint& sp : pts) {
    CloudPoint c;
    c.freq = sp.freq;
    c.range_m = radar.rangeOfFreq(sp.freq);
    if (c.range_m < proc.min_range_m || c.range_m > rmax) continue;
    c.power_w = sp.power();
    const int cols = static_cast<int>(sp.amplitude.size());
    const int loops = cols / L;
    // Ego-motion: TX t fires t chirp intervals after TX 0 (and loop k, k n_tx intervals later), so
    // a static scatterer in direction u gains 2 k_0 (u.v) dt of phase; undone with the radar's
    // known velocity, the direction refined twice (boresight first).
    const bool moving = pose.velocity.squaredNorm() > 0.0;
    const double vrMoco = proc.motion_compensation ? pose.b().dot(pose.velocity) : 0.0;  // already removed
    Vec3 u = pose.b();
    double uh = 0.0, ue = 0.0, ub = 1.0;
    for (int iter = 0; iter < (moving ? 3 : 1); ++iter) {
      const double vr = u.dot(pose.velocity) - vrMoco;
      cd sh = 0.0, se = 0.0;
      auto amp = [&](int k, int l) {
        const cd a = sp.amplitude[k * L + l];
        if (!moving) return a;
        const double tl = double(k * radar.txCount() + va[size_t(l)].tx) * radar.chirp_interval_s;
        return a * std::polar(1.0, -2.0 * k0 * vr * tl);
      };
      for (int k = 0; k < loops; ++k) {
        for (auto [i, j] : pairsH) sh += amp(k, j) * std::conj(amp(k, i));
        for (auto [i, j] : pairsE) se += amp(k, j) * std::conj(amp(k, i));
      }
      // The amplitudes are referenced to sample 0, i.e. the chirp's start frequency f_0: the phase
      // step over lambda_c / 2 is pi (f_0 / f_c) u.
      uh = pairsH.empty() ? 0.0 : std::clamp(std::arg(sh) / (M_PI * phaseScale), -1.0, 1.0);
      ue = pairsE.empty() ? 0.0 : std::clamp(std::arg(se) / (M_PI * phaseScale), -1.0, 1.0);
      if (uh * uh + ue * ue > 1.0) ue = std::copysign(std::sqrt(std::max(0.0, 1.0 - uh * uh)), ue);
      ub = std::sqrt(std::max(0.0, 1.0 - uh * uh - ue * ue));
      u = uh * pose.h() + ue * pose.e() + ub * pose.b();
    }
    // Range-Doppler coupling: the beat is shifted by f_0 d'/c with d' = -2 u.v.
    if (moving) c.range_m += f0 * u.dot(pose.velocity) / radar.chirpSlope();
    c.azimuth = std::atan2(uh, ub);
    c.elevation = std::asin(ue);
    c.position = pose.position + c.range_m * u;
    cloud.push_back(c);
  }
  return cloud;
}

void clusterCloud(std::vector<CloudPoint>& cloud, const SlantProcessing& proc) {
  if (cloud.empty()) return;
  Eigen::MatrixXd X(static_cast<Eigen::Index>(cloud.size()), 4);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    X(ii, 0) = db(cloud[i].power_w);
    X.block<1, 3>(ii, 1) = cloud[i].position.transpose();
  }
  Eigen::VectorXd eps(4);
  eps << proc.eps_power_db, proc.eps_position_m, proc.eps_position_m, proc.eps_position_m;
  const auto labels = dbscan(X, eps, proc.min_samples);
  for (size_t i = 0; i < cloud.size(); ++i) cloud[i].label = labels[i];
}

std::vector<DecodedTag> decodeClusters(const std::vector<CloudPoint>& cloud, int nbits, const SlantProcessing& proc) {
  std::map<int, std::vector<int>> members;
  for (size_t i = 0; i < cloud.size(); ++i)
    if (cloud[i].label >= 0) members[cloud[i].label].push_back(static_cast<int>(i));
  std::vector<DecodedTag> out;
  if (nbits < 2) return out;
  for (auto& [label, idx] : members) {
    if (idx.size() < 2 || static_cast<int>(idx.size()) > nbits) continue;
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return cloud[size_t(a)].range_m < cloud[size_t(b)].range_m; });
    const double r0 = cloud[size_t(idx.front())].range_m, r1 = cloud[size_t(idx.back())].range_m;
    const double spacing = (r1 - r0) / (nbits - 1);
    if (!(spacing > 0)) continue;
    DecodedTag t;
    t.bits.assign(size_t(nbits), '0');
    bool ok = true;
    double pw = 0.0;
    int lastSlot = -1;
    for (int i : idx) {
      const double u = (cloud[size_t(i)].range_m - r0) / spacing;
      const int slot = static_cast<int>(std::lround(u));
      if (std::abs(u - slot) > proc.slot_tolerance || slot == lastSlot || slot < 0 || slot >= nbits) {
        ok = false;
        break;
      }
      lastSlot = slot;
      t.bits[size_t(slot)] = '1';
      t.points.push_back(i);
      t.slots.push_back(slot);
      pw += db(cloud[size_t(i)].power_w);
    }
    if (!ok) continue;
    t.cluster = label;
    t.spacing_m = spacing;
    t.position = cloud[size_t(idx.front())].position;
    t.range_m = r0;
    t.mean_power_db = pw / double(idx.size());
    out.push_back(std::move(t));
  }
  std::sort(out.begin(), out.end(), [](const DecodedTag& a, const DecodedTag& b) { return a.mean_power_db > b.mean_power_db; });
  return out;
}

IfCube motionCompensated(const IfCube& cube, const RadarParams& radar, const RadarPose& pose) {
  IfCube out = cube;
  const double vb = pose.b().dot(pose.velocity);
  if (vb == 0.0) return out;
  const double f0 = radar.center_freq_hz - 0.5 * radar.bandwidth_hz;
  const double dfn = radar.chirpSlope() / radar.sample_rate_hz;  // Hz per sample
  const int ntx = radar.txCount(), nrx = radar.rxCount();
  for (int k = 0; k < cube.chirps; ++k)
    for (int t = 0; t < ntx; ++t) {
      const double tc = double(k * ntx + t) * radar.chirp_interval_s;
      const double dd = -2.0 * vb * tc;  // two-way path change along the boresight since chirp 0
      const cd step = std::polar(1.0, 2 * M_PI * dfn * dd / kC);
      for (int r = 0; r < nrx; ++r) {
        cd* x = out.seq(t * nrx + r, k);
        cd ph = std::polar(1.0, 2 * M_PI * f0 * dd / kC);
        for (int n = 0; n < cube.samples; ++n) {
          x[n] *= ph;
          ph *= step;
        }
      }
    }
  return out;
}

FrameResult processFrame(const IfCube& cubeIn, const RadarParams& radar, const RadarPose& pose, const SlantProcessing& proc,
                         int nbits) {
  FrameResult fr;
  const bool moco = proc.motion_compensation && pose.velocity.squaredNorm() > 0.0;
  const IfCube mc = moco ? motionCompensated(cubeIn, radar, pose) : IfCube{};
  const IfCube& cube = moco ? mc : cubeIn;
  std::vector<SpectralPoint> pts;
  if (proc.engine == Engine::RootMusic) {
    RootMusicResult detail;
    pts = rootMusicPoints(cube, proc.music, &detail);
    fr.signal_size = detail.signal_size;
  } else {
    pts = fftPoints(cube, proc.fft);
    fr.signal_size = static_cast<int>(pts.size());
  }
  fr.cloud = pointCloud(pts, radar, pose, proc);
  clusterCloud(fr.cloud, proc);
  fr.tags = decodeClusters(fr.cloud, nbits, proc);
  return fr;
}

namespace {

struct TagTruth {
  std::string bits;
  std::vector<Vec3> bitCentre;   // per bit slot (mean of its CR corners, or the slot origin)
  std::vector<double> bitRange;
};

TagTruth tagTruth(const SceneTag& t, const RadarPose& pose) {
  TagTruth tr;
  tr.bits = t.cr.bits;
  for (int b = 0; b < static_cast<int>(t.cr.bits.size()); ++b) {
    Vec3 c = Vec3::Zero();
    if (t.cr.bits[size_t(b)] == '1') {
      for (int row = 0; row < t.cr.n_y; ++row) c += geometry::tagFromCr(t.cr, b, row).translation();
      c /= double(t.cr.n_y);
    } else {
      c = Vec3(-b * t.cr.d_x, 0.0, 0.0);
    }
    const Vec3 w = t.worldFromTag * c;
    tr.bitCentre.push_back(w);
    tr.bitRange.push_back((w - pose.position).norm());
  }
  return tr;
}

double angleDiffDeg(double a, double b) { return std::abs(std::remainder(a - b, 2 * M_PI)) * 180.0 / M_PI; }

}  // namespace

SlantReadout readSlant(const RadarParams& radar, const Scene& scene, const SlantProcessing& proc, double r,
                       double theta, double phi, const SlantRun& run) {
  TF_CHECK(!scene.tags.empty());
  const RadarPose pose0 = [&] {
    RadarPose p = radarPoseAt(r, theta, phi, sceneLookAt(scene), scene.boresight_offset_e, scene.boresight_offset_h);
    p.velocity = scene.velocity;
    return p;
  }();
  std::vector<Scatterer> scat =
      sceneScatterers(scene, pose0, radar.center_freq_hz, radar.impairments.any() ? &radar.impairments : nullptr);
  std::vector<TagResponse> direct;
  if (run.direct_sbr) {
    // The tags come from SBR of their whole meshes instead of one point per CR.
    scat.erase(std::remove_if(scat.begin(), scat.end(), [](const Scatterer& s) { return s.tag >= 0; }), scat.end());
    for (const auto& t : scene.tags) direct.push_back(directTagResponse(t, radar, pose0, scene.pol, run.direct));
  }
  const int ntags = static_cast<int>(scene.tags.size());
  std::vector<TagTruth> truth;
  for (const auto& t : scene.tags) truth.push_back(tagTruth(t, pose0));

  SlantReadout out;
  out.frames = run.frames;
  out.r = r;
  out.theta = theta;
  out.phi = phi;
  struct Acc {
    std::vector<double> peakAmp, noiseAmp;
    std::map<std::string, int> decodedCount;
    int ok = 0, decodedFrames = 0;
    double rangeErr = 0, azErr = 0, elErr = 0;
    int angleN = 0;
  };
  std::vector<Acc> acc(static_cast<size_t>(ntags));
  const double rres = radar.rangeResolution();
  for (int f = 0; f < run.frames; ++f) {
    SynthOptions so;
    so.t0 = f * run.frame_period_s;
    so.noise = scene.noise;
    so.atmospheric_loss_db_per_m = scene.atmospheric_loss_db_per_m;
    so.seed = mixSeed(run.seed, uint64_t(f));
    IfCube cube;
    if (run.frame_source) {
      cube = run.frame_source(f);
    } else {
      cube = synthesize(radar, scat, pose0, so);
      for (const auto& d : direct) addTagResponse(cube, radar, pose0, d, scene.atmospheric_loss_db_per_m, so.t0);
    }
    if (run.frame_sink) run.frame_sink(f, cube);
    const int nbitsMax = static_cast<int>(scene.tags[0].cr.bits.size());
    FrameResult fr = processFrame(cube, radar, pose0, proc, nbitsMax);
    for (int ti = 0; ti < ntags; ++ti) {
      const TagTruth& tr = truth[size_t(ti)];
      const int nb = static_cast<int>(tr.bits.size());
      std::vector<DecodedTag> decoded = nb == nbitsMax ? fr.tags : decodeClusters(fr.cloud, nb, proc);
      Acc& a = acc[size_t(ti)];
      // Coding peaks and noise roots (truth-aided, slant.h).
      const double spacing = nb > 1 ? std::abs(tr.bitRange.back() - tr.bitRange.front()) / (nb - 1) : rres;
      const double lo = std::min(tr.bitRange.front(), tr.bitRange.back()) - 2 * spacing;
      const double hi = std::max(tr.bitRange.front(), tr.bitRange.back()) + 2 * spacing;
      std::vector<char> used(fr.cloud.size(), 0);
      for (int b = 0; b < nb; ++b) {
        if (tr.bits[size_t(b)] != '1') continue;
        int best = -1;
        for (size_t i = 0; i < fr.cloud.size(); ++i)
          if (std::abs(fr.cloud[i].range_m - tr.bitRange[size_t(b)]) <= 0.5 * rres &&
              (best < 0 || fr.cloud[i].power_w > fr.cloud[size_t(best)].power_w))
            best = static_cast<int>(i);
        if (best >= 0) {
          a.peakAmp.push_back(std::sqrt(fr.cloud[size_t(best)].power_w));
          used[size_t(best)] = 1;
        }
      }
      for (size_t i = 0; i < fr.cloud.size(); ++i)
        if (!used[i] && fr.cloud[i].range_m >= lo && fr.cloud[i].range_m <= hi) a.noiseAmp.push_back(std::sqrt(fr.cloud[i].power_w));
      // The decoded cluster nearest the tag's bit 0 (or its last bit, read from the other side).
      const DecodedTag* match = nullptr;
      double bestD = proc.position_tolerance_m;
      for (const auto& d : decoded) {
        const double dist = std::min((d.position - tr.bitCentre.front()).norm(), (d.position - tr.bitCentre.back()).norm());
        if (dist <= bestD) {
          bestD = dist;
          match = &d;
        }
      }
      if (!match) continue;
      a.decodedCount[match->bits]++;
      if (match->bits != tr.bits) continue;
      a.ok++;
      a.decodedFrames++;
      a.rangeErr += std::abs(match->range_m - tr.bitRange.front());
      for (size_t m = 0; m < match->points.size(); ++m) {
        const CloudPoint& cp = fr.cloud[size_t(match->points[m])];
        double az, el;
        azimuthElevation(pose0, tr.bitCentre[size_t(match->slots[m])], &az, &el);
        a.azErr += angleDiffDeg(cp.azimuth, az);
        a.elErr += angleDiffDeg(cp.elevation, el);
        a.angleN++;
      }
    }
    if (f == run.frames - 1) out.last = std::move(fr);
  }
  for (int ti = 0; ti < ntags; ++ti) {
    const Acc& a = acc[size_t(ti)];
    TagReadout t;
    t.name = scene.tags[size_t(ti)].name;
    t.expected = truth[size_t(ti)].bits;
    int best = 0;
    for (const auto& [bits, n] : a.decodedCount)
      if (n > best) {
        best = n;
        t.decoded = bits;
      }
    t.detection_rate = run.frames > 0 ? double(a.ok) / run.frames : 0.0;
    t.frames_decoded = a.decodedFrames;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    t.range_error_m = a.decodedFrames ? a.rangeErr / a.decodedFrames : nan;
    t.azimuth_error_deg = a.angleN ? a.azErr / a.angleN : nan;
    t.elevation_error_deg = a.angleN ? a.elErr / a.angleN : nan;
    if (a.peakAmp.size() < 2) {
      // One coding peak has no spread to measure: no SNR (not the 300 dB cap of sigma = 0).
      t.snr_db = -std::numeric_limits<double>::infinity();
      t.ber = 0.5;
    } else {
      double mu1 = 0, mu0 = 0, var = 0;
      for (double v : a.peakAmp) mu1 += v;
      mu1 /= double(a.peakAmp.size());
      for (double v : a.peakAmp) var += (v - mu1) * (v - mu1);
      var = a.peakAmp.size() > 1 ? var / double(a.peakAmp.size() - 1) : 0.0;
      for (double v : a.noiseAmp) mu0 += v;
      mu0 = a.noiseAmp.empty() ? std::sqrt(kBoltzmann * radar.temperature_k * radar.noise_bandwidth_hz * radar.noise_figure /
                                           radar.samples)
                               : mu0 / double(a.noiseAmp.size());
      const double snr = (mu1 - mu0) * (mu1 - mu0) / std::max(var, 1e-300);
      t.snr_db = std::min(db(snr), 300.0);
      t.ber = 0.5 * std::erfc(std::sqrt(snr / 8.0));
    }
    out.tags.push_back(t);
  }
  (void)kC;
  return out;
}

}  // namespace tagforge::readout
