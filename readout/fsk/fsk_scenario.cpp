// fsk scenarios: parsing and trials (fsk_scenario.h).
#include "readout/fsk/fsk_scenario.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "core/units.h"
#include "em/vaa_model.h"
#include "geometry/spec.h"
#include "readout/radar.h"
#include "readout/slant/slant.h"

namespace tagforge::readout {

namespace {

Eigen::Vector3d vec3(ObjectReader& r, const std::string& key, Quantity q) {
  const auto t = r.triple(key, q);
  return {t[0], t[1], t[2]};
}


std::string relativeTo(const std::string& file, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.is_absolute()) return path;
  const std::filesystem::path dir = std::filesystem::path(file).parent_path();
  return dir.empty() ? path : (dir / p).string();
}

const char* modeName(FskMode m) {
  switch (m) {
    case FskMode::Range: return "range";
    case FskMode::TwoD: return "2d";
    case FskMode::ThreeD: return "3d";
    case FskMode::RangeAngle: return "range_angle";
  }
  return "?";
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const size_t i = size_t(std::floor(pos));
  const double w = pos - double(i);
  return i + 1 < v.size() ? (1 - w) * v[i] + w * v[i + 1] : v[i];
}

}  // namespace

namespace {
// A Van Atta tag ("vaa": a vaa_tag spec, or the path of one relative to the scenario's folder, and
// an optional "transform") into st, for a listed tag and for every tag of a grid.
void readVaa(ObjectReader& t, FskScenarioTag& st) {
  const Json* v = t.rawOptional("vaa");
  st.vaa = true;
  const std::string& file = t.file();
  const std::string path = v->is_string() ? relativeTo(file, v->get<std::string>()) : std::string();
  geometry::Spec spec = v->is_string() ? geometry::loadSpec(path) : geometry::parseSpec(*v, file);
  if (!std::holds_alternative<geometry::VaaTagParams>(spec.shape)) t.fail("vaa", "expected a vaa_tag spec");
  st.vaa_spec_json = v->is_string() ? loadJsonFile(path).dump() : v->dump();
  st.vaa_file = v->is_string() ? path : file;
  if (auto xf = t.objectOptional("transform")) st.worldFromTag = geometry::parseTransform(*xf).linear();
}
}  // namespace

FskScenario parseFskScenario(const Json& j, const std::string& file) {
  ObjectReader r(j, file, "");
  FskScenario s;
  s.file = file;
  if (r.has("radar") && r.has("radars")) r.fail("radars", "give either \"radar\" or \"radars\"");
  if (auto one = r.objectOptional("radar")) {
    s.radars.push_back(parseFskRadar(*one));
  } else if (const Json* arr = r.rawOptional("radars")) {
    if (!arr->is_array() || arr->empty() || arr->size() > 16) r.fail("radars", "expected an array of 1..16 radar objects");
    for (size_t i = 0; i < arr->size(); ++i) {
      ObjectReader rr((*arr)[i], file, jsonPointerChild(r.pointer("radars"), i));
      s.radars.push_back(parseFskRadar(rr));
    }
  } else {
    s.radars.push_back(fskRadarPreset("tinyrad"));
  }
  const size_t nr = s.radars.size();
  const std::string mode = r.string("mode", nr == 1 ? "range" : nr == 2 ? "2d" : "3d");
  if (mode == "range") s.mode = FskMode::Range;
  else if (mode == "2d") s.mode = FskMode::TwoD;
  else if (mode == "3d") s.mode = FskMode::ThreeD;
  else if (mode == "range_angle") s.mode = FskMode::RangeAngle;
  else r.fail("mode", "expected \"range\", \"2d\", \"3d\" or \"range_angle\", got \"" + mode + "\"");
  if (s.mode == FskMode::TwoD && nr < 2) r.fail("mode", "\"2d\" multilateration needs >= 2 radars");
  if (s.mode == FskMode::ThreeD && nr < 3) r.fail("mode", "\"3d\" multilateration needs >= 3 radars");
  if (s.mode == FskMode::RangeAngle && s.radars[0].rx_count < 2)
    r.fail("mode", "\"range_angle\" needs a radar with rx_count >= 2");
  const double fsHalf = 0.5 * s.radars[0].sample_rate_hz;
  if (const Json* tags = r.rawOptional("tags")) {
    if (!tags->is_array()) r.fail("tags", "expected an array of tag objects");
    for (size_t i = 0; i < tags->size(); ++i) {
      ObjectReader t((*tags)[i], file, jsonPointerChild(r.pointer("tags"), i));
      FskScenarioTag st;
      st.tag.id = static_cast<int>(t.integer("id", static_cast<int64_t>(i), Bounds::closed(0, 1e9)));
      st.tag.fm_hz = t.quantity("fm", Quantity::Frequency, Bounds{0.0, fsHalf, true, true});
      st.tag.ppm = t.quantity("ppm", Quantity::Dimensionless, 0.0, Bounds::closed(-5000, 5000));
      st.tag.ppm_per_k = t.quantity("ppm_per_k", Quantity::Dimensionless, 0.0, Bounds::closed(-1000, 1000));
      st.tag.delta_t_k = t.quantity("delta_t", Quantity::Dimensionless, 0.0, Bounds::closed(-200, 200));
      st.tag.position = vec3(t, "position", Quantity::Length);
      if (auto tc = t.quantityOptional("temperature", Quantity::Dimensionless, Bounds::closed(-40, 85)))
        st.tag.ppm += tagOscillatorPpm(*tc);  // Fig. 20's control board (fsk_impairments.h)
      st.tag.delay_offset_m = t.quantity("delay_offset", Quantity::Length, 0.0, Bounds::closed(-10, 10));
      if (const Json* bl = t.rawOptional("blockers")) {
        if (!bl->is_array() || bl->size() > 8) t.fail("blockers", "expected an array of up to 8 sheets");
        const double fc = s.radars[0].centreFrequency();
        for (size_t b = 0; b < bl->size(); ++b) {
          ObjectReader sh((*bl)[b], file, jsonPointerChild(t.pointer("blockers"), b));
          // ITU-R P.2040-1 Table 3 (fsk_impairments.h): plywood; ceiling board as the cardboard proxy.
          const std::string mat = sh.string("material", "custom");
          double eps = 0.0, sigma = 0.0, thick = 0.0;
          if (mat == "plywood") {
            eps = 2.71, sigma = 0.33, thick = 5e-3;
          } else if (mat == "cardboard") {
            eps = 1.48, sigma = ituConductivity(0.0011, 1.075, fc), thick = 3.25e-3;
          } else if (mat != "custom") {
            sh.fail("material", "expected \"plywood\", \"cardboard\" or \"custom\"");
          }
          thick = sh.quantity("thickness", Quantity::Length, thick, Bounds::closed(1e-5, 0.5));
          eps = sh.quantity("permittivity", Quantity::Dimensionless, eps > 0 ? eps : 2.0, Bounds::closed(1.0, 100.0));
          sigma = sh.quantity("conductivity", Quantity::Dimensionless, sigma, Bounds::closed(0.0, 1e3));
          sh.finish();
          const SlabTransmission sl = slabTransmission(thick, eps, sigma, fc);
          st.tag.blockage *= sl.t * sl.t;
          st.tag.blockage_delay_s += 2.0 * sl.excess_delay_s;
        }
      }
      if (t.has("velocity")) {
        st.tag.velocity = vec3(t, "velocity", Quantity::Dimensionless);
        if (st.tag.velocity.norm() > 50.0) t.fail("velocity", "|v| must be <= 50 m/s");
      }
      if (t.has("vaa") && t.has("rcs")) t.fail("rcs", "give either \"rcs\" (ideal tag) or \"vaa\"");
      if (t.has("vaa")) {
        readVaa(t, st);
      } else {
        const double sigma = t.quantity("rcs", Quantity::Rcs, fromDb(-10.0), Bounds::closed(1e-12, 1e4));
        st.tag.s0 = 0.0;
        st.tag.s1 = std::sqrt(sigma);
      }
      t.finish();
      s.tags.push_back(st);
    }
  }
  if (auto g = r.objectOptional("tag_grid")) {
    const int nx = static_cast<int>(g->integer("nx", Bounds::closed(1, 100)));
    const int ny = static_cast<int>(g->integer("ny", Bounds::closed(1, 100)));
    const auto [x0, x1] = g->interval("x", Quantity::Length);
    const auto [y0, y1] = g->interval("y", Quantity::Length);
    const double z = g->quantity("z", Quantity::Length, 0.0);
    const auto [f0, f1] = g->interval("fm", Quantity::Frequency);
    if (!(f0 > 0.0) || f1 > fsHalf) g->fail("fm", "must lie in (0, f_s / 2]");
    if (g->has("vaa") && g->has("rcs")) g->fail("rcs", "give either \"rcs\" (ideal tags) or \"vaa\"");
    FskScenarioTag vaaTag;
    if (g->has("vaa")) readVaa(*g, vaaTag);
    const double sigma = vaaTag.vaa ? 0.0 : g->quantity("rcs", Quantity::Rcs, fromDb(-10.0), Bounds::closed(1e-12, 1e4));
    std::vector<double> fms;
    try {
      fms = chooseModulationFrequencies(s.radars[0], nx * ny, f0, f1, 3, 2);
    } catch (const std::exception& e) {
      g->fail("fm", e.what());
    }
    const int base = static_cast<int>(s.tags.size());
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix) {
        FskScenarioTag st = vaaTag;  // the grid's Van Atta tag (spec, orientation), if any
        const int k = iy * nx + ix;
        st.tag.id = base + k;
        // On the ID grid (multiples of 1 / (N T)): an off-grid f_m leaks into every offset.
        const double bin = s.radars[0].idSpacingHz();
        st.tag.fm_hz = std::round(fms[size_t(k)] / bin) * bin;
        st.tag.position = Eigen::Vector3d(nx > 1 ? x0 + (x1 - x0) * ix / (nx - 1) : x0,
                                          ny > 1 ? y0 + (y1 - y0) * iy / (ny - 1) : y0, z);
        st.tag.s0 = 0.0;
        st.tag.s1 = std::sqrt(sigma);  // replaced by the Van Atta states at run time when vaa
        s.tags.push_back(st);
      }
    g->finish();
  }
  if (s.tags.empty()) r.fail("tags", "the scenario has no tags (\"tags\" or \"tag_grid\")");
  if (const Json* cl = r.rawOptional("clutter")) {
    if (!cl->is_array()) r.fail("clutter", "expected an array of {\"position\", \"rcs\"}");
    for (size_t i = 0; i < cl->size(); ++i) {
      ObjectReader c((*cl)[i], file, jsonPointerChild(r.pointer("clutter"), i));
      FskClutter k;
      k.position = vec3(c, "position", Quantity::Length);
      k.rcs_m2 = c.quantity("rcs", Quantity::Rcs, Bounds::closed(1e-12, 1e6));
      c.finish();
      s.clutter.push_back(k);
    }
  }
  if (auto p = r.objectOptional("processing")) {
    const std::string est = p->string("estimator", "refined");
    if (est == "refined") s.processing.estimator = FrEstimator::Refined;
    else if (est == "paper") s.processing.estimator = FrEstimator::Paper;
    else p->fail("estimator", "expected \"paper\" or \"refined\"");
    s.processing.paper_pad = static_cast<int>(p->integer("paper_pad", s.processing.paper_pad, Bounds::closed(1, 4096)));
    s.processing.fm_elimination = p->boolean("fm_elimination", s.processing.fm_elimination);
    s.processing.fm_baseline = p->boolean("fm_baseline", s.processing.fm_baseline);
    s.processing.search_ppm = p->quantity("search_ppm", Quantity::Dimensionless, s.processing.search_ppm, Bounds::closed(0, 1e5));
    s.processing.detect_threshold_db =
        p->quantity("detect_threshold", Quantity::Dimensionless, s.processing.detect_threshold_db, Bounds::closed(0, 100));
    s.processing.update_periods = static_cast<int>(p->integer("update_periods", 0, Bounds::closed(0, 1e6)));
    s.calibration_distance_m = p->quantity("calibrate_offsets", Quantity::Length, 0.0, Bounds::closed(0.0, 1e4));
    s.calibration_trials = static_cast<int>(p->integer("calibration_trials", 4, Bounds::closed(1, 1000)));
    p->finish();
  }
  if (const Json* init = r.rawOptional("initial")) {
    const size_t d = s.mode == FskMode::ThreeD ? 3 : 2;
    if (!init->is_array() || init->size() != d) r.fail("initial", "expected " + std::to_string(d) + " coordinates");
    Eigen::VectorXd v(static_cast<Eigen::Index>(d));
    for (size_t i = 0; i < d; ++i)
      v[Eigen::Index(i)] = ObjectReader::quantityValue((*init)[i], Quantity::Length, file, jsonPointerChild(r.pointer("initial"), i));
    s.initial = v;
  }
  r.finish();
  return s;
}

FskScenario loadFskScenario(const std::string& path) { return parseFskScenario(loadJsonFile(path), path); }

double calibrateRangeOffset(const FskRadar& radar, FskTag tag, double known_distance_m, int trials, uint64_t seed,
                            const FskProcessParams& params) {
  tag.position = radar.position + radar.boresight.normalized() * known_distance_m;
  tag.velocity.setZero();
  double sum = 0.0;
  int n = 0;
  for (int k = 0; k < trials; ++k) {
    FskSynthOptions so;
    so.seed = mixSeed(seed, uint64_t(k), 7);
    const auto iq = synthesizeInterrogation(radar, {tag}, {}, so);
    const FskTagEstimate e = processInterrogation(radar, iq, {tag.fm_hz}, params)[0];
    if (!e.detected) continue;
    sum += e.range_m - known_distance_m;
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

FskRunResult runFskScenario(const FskScenario& s, int trials, uint64_t seed, const FskRunIo& io) {
  using clock = std::chrono::steady_clock;
  FskRunResult out;
  out.trials = trials;
  out.mode = modeName(s.mode);
  out.interrogation_samples = s.radars[0].chirps * s.radars[0].samplesPerChirp();
  const size_t nr = s.radars.size(), nt = s.tags.size();
  // Per radar, the tags' state amplitudes (VAA tags: antenna mode at the look direction).
  std::vector<std::vector<FskTag>> tagsFor(nr);
  for (size_t ri = 0; ri < nr; ++ri) {
    for (const auto& st : s.tags) {
      FskTag t = st.tag;
      if (st.vaa) {
        const geometry::Spec spec = geometry::parseSpec(Json::parse(st.vaa_spec_json), st.vaa_file);
        const auto& vp = std::get<geometry::VaaTagParams>(spec.shape);
        Eigen::Affine3d xf = Eigen::Affine3d::Identity();
        xf.linear() = st.worldFromTag;
        const Eigen::Vector3d d = (s.radars[ri].position - t.position).normalized();
        em::Direction dir{std::acos(std::clamp(d.z(), -1.0, 1.0)), std::atan2(d.y(), d.x())};
        // The radar's antenna is assumed aligned with the tag's polarization: the co-polar
        // channel (VV or HH) with the larger modulation depth |s1 - s0|.
        std::array<em::Amplitudes, 2> st2;
        for (int state = 0; state < 2; ++state) {
          em::VaaOptions vo;
          vo.modulator_state = state;
          const em::VaaSolver solver(vp, vo, nullptr, xf);
          st2[size_t(state)] = solver.antennaMode(dir, std::nullopt, {s.radars[ri].centreFrequency()})[0];
        }
        const em::Pol pol = std::abs(st2[1][em::Pol::VV] - st2[0][em::Pol::VV]) >= std::abs(st2[1][em::Pol::HH] - st2[0][em::Pol::HH])
                                ? em::Pol::VV
                                : em::Pol::HH;
        t.s0 = st2[0][pol];
        t.s1 = st2[1][pol];
      }
      tagsFor[ri].push_back(t);
    }
  }
  std::vector<double> nominal;
  for (const auto& st : s.tags) nominal.push_back(st.tag.fm_hz);
  // Per-board offsets, measured as the paper does: each tag alone at a known distance on the
  // radar's boresight (Hawkeye Sec. 5), subtracted from every range that radar reads of it.
  std::vector<std::vector<double>> offsets(nr, std::vector<double>(nt, 0.0));
  if (s.calibration_distance_m > 0.0 && !io.source)
    for (size_t ri = 0; ri < nr; ++ri)
      for (size_t ti = 0; ti < nt; ++ti)
        offsets[ri][ti] = calibrateRangeOffset(s.radars[ri], tagsFor[ri][ti], s.calibration_distance_m,
                                               s.calibration_trials, mixSeed(seed, 0xCA11B, ri * 100003 + ti), s.processing);
  const int dim = s.mode == FskMode::ThreeD ? 3 : s.mode == FskMode::Range ? 1 : 2;
  out.tags.resize(nt);
  std::vector<std::vector<Eigen::VectorXd>> estimates(nt);
  std::vector<int> detectedAll(nt, 0);
  std::vector<double> fftErr2(nt, 0.0);
  for (size_t ti = 0; ti < nt; ++ti) {
    FskTagResult& tr = out.tags[ti];
    tr.id = s.tags[ti].tag.id;
    tr.fm_nominal_hz = s.tags[ti].tag.fm_hz;
    // A moving tag's truth is its position at the middle of the interrogation.
    const Eigen::Vector3d p = s.tags[ti].tag.position + s.tags[ti].tag.velocity * (0.5 * s.radars[0].interrogationS());
    if (dim == 1) {
      tr.truth = Eigen::VectorXd::Constant(1, (p - s.radars[0].position).norm());
    } else if (s.mode == FskMode::RangeAngle) {
      const Eigen::Vector3d d = p - s.radars[0].position;
      tr.truth = Eigen::Vector2d(d.dot(s.radars[0].array_axis), d.dot(s.radars[0].boresight));
    } else {
      tr.truth = p.head(dim);
    }
  }
  for (int trial = 0; trial < trials; ++trial) {
    std::vector<std::vector<FskTagEstimate>> est(nr);
    for (size_t ri = 0; ri < nr; ++ri) {
      FskSynthOptions so;
      so.seed = mixSeed(seed, uint64_t(trial), ri);
      const auto t0 = clock::now();
      const auto iq = io.source ? io.source(trial, ri) : synthesizeInterrogation(s.radars[ri], tagsFor[ri], s.clutter, so);
      if (io.sink) io.sink(trial, ri, iq);
      const auto t1 = clock::now();
      est[ri] = processInterrogation(s.radars[ri], iq, nominal, s.processing);
      for (size_t ti = 0; ti < nt; ++ti) est[ri][ti].range_m -= offsets[ri][ti];
      out.seconds += std::chrono::duration<double>(clock::now() - t1).count();
      out.synth_seconds += std::chrono::duration<double>(t1 - t0).count();
    }
    const auto t2 = clock::now();
    for (size_t ti = 0; ti < nt; ++ti) {
      FskTagResult& tr = out.tags[ti];
      bool ok = true;
      for (size_t ri = 0; ri < nr && (dim != 1 || ri == 0); ++ri) ok = ok && est[ri][ti].detected;
      const FskTagEstimate& e0 = est[0][ti];
      tr.fm_hz = e0.fm_hz;
      tr.crb_m = e0.crb_range_m;
      tr.mobile = e0.mobile;
      tr.track = e0.track;
      const double truth0 = (s.tags[ti].tag.position - s.radars[0].position).norm();
      // Track error: every update against the tag's range at that time.
      if (!e0.track.empty()) {
        double e2 = 0.0;
        for (const auto& tp : e0.track) {
          const double rt = (s.tags[ti].tag.position + s.tags[ti].tag.velocity * tp.t_s - s.radars[0].position).norm();
          e2 += (tp.range_m - rt) * (tp.range_m - rt);
        }
        tr.track_rms_error_m = std::sqrt(e2 / double(e0.track.size()));
      }
      fftErr2[ti] += (e0.range_fft_m - truth0) * (e0.range_fft_m - truth0);
      if (!ok) continue;
      Eigen::VectorXd x;
      if (dim == 1) {
        x = Eigen::VectorXd::Constant(1, e0.range_m);
      } else if (s.mode == FskMode::RangeAngle) {
        // This engine's IF has positive frequency for positive range (e^{+j 2 pi f tau}), so a
        // target toward +array_axis shows the phase step -pi sin(theta): the conjugate of
        // angleOfArrival's convention.
        const double th = -angleOfArrival(e0.rx_phasor);
        const LocalizeResult lr = rangeAngle2d(e0.range_m, th, std::max(e0.crb_range_m, 1e-3), 1e-2);
        x = lr.position;  // in the radar's (array_axis, boresight) plane, from the radar
      } else {
        std::vector<Eigen::VectorXd> anchors;
        std::vector<double> ranges, sigmas;
        Eigen::VectorXd centroid = Eigen::VectorXd::Zero(dim), bore = Eigen::VectorXd::Zero(dim);
        double meanRange = 0.0;
        for (size_t ri = 0; ri < nr; ++ri) {
          anchors.push_back(s.radars[ri].position.head(dim));
          ranges.push_back(est[ri][ti].range_m);
          sigmas.push_back(std::max(est[ri][ti].crb_range_m, 1e-4));
          centroid += anchors.back() / double(nr);
          bore += s.radars[ri].boresight.head(dim) / double(nr);
          meanRange += ranges.back() / double(nr);
        }
        Eigen::VectorXd init = s.initial ? *s.initial : Eigen::VectorXd(centroid + (bore.norm() > 1e-9 ? bore.normalized() : bore) * meanRange);
        const LocalizeResult lr = multilaterate(anchors, ranges, sigmas, init);
        if (!lr.converged) continue;
        x = lr.position;
      }
      detectedAll[ti]++;
      estimates[ti].push_back(x);
      tr.errors.push_back((x - tr.truth).norm());
    }
    out.seconds += std::chrono::duration<double>(clock::now() - t2).count();
  }
  std::vector<double> all;
  for (size_t ti = 0; ti < nt; ++ti) {
    FskTagResult& tr = out.tags[ti];
    tr.detected = detectedAll[ti] == trials;
    tr.range_fft_error_m = std::sqrt(fftErr2[ti] / trials);
    if (!estimates[ti].empty()) {
      Eigen::VectorXd mean = Eigen::VectorXd::Zero(estimates[ti][0].size());
      for (const auto& e : estimates[ti]) mean += e / double(estimates[ti].size());
      tr.estimate = mean;
      double e2 = 0.0;
      for (double e : tr.errors) e2 += e * e;
      tr.error_m = std::sqrt(e2 / double(tr.errors.size()));
    } else {
      tr.error_m = std::numeric_limits<double>::quiet_NaN();
    }
    out.detected += tr.detected ? 1 : 0;
    all.insert(all.end(), tr.errors.begin(), tr.errors.end());
  }
  out.total = static_cast<int>(nt);
  out.median_error_m = quantile(all, 0.5);
  out.p90_error_m = quantile(all, 0.9);
  return out;
}

}  // namespace tagforge::readout
