// Forward model: SNR through the link budget (radar.h), deterministic.
//
// For each '1' bit b of the tag, the CRs of its n_y rows add coherently in the bit's range bin:
//   A_b = sum_rows s_i g(u_i) 10^(-alpha d_i / 10) e^{-j 2 k d_i} / d_i^2          (k = 2 pi / lambda)
// (s_i the CR's complex amplitude at its own look direction, sigma = |s|^2; g the one-way pattern
// gain toward the CR, radar.h; alpha the scene's one-way atmospheric loss, dB/m; d_i the range),
//   SNR_b = P_t lambda^2 |A_b|^2 G_p / ((4 pi)^3 k T B_n F L)            (MilliSign Eq. 1 per bit)
// = readout::snr(radar, |A_b|^2, 1 m, 1, 1). The model's SNR is the mean of SNR_b over the '1'
// bits (linear), in dB. This is the link budget's P_r G_p / (N L) of one bit, not the readout's
// coding-peak SNR (mu1 - mu0)^2 / sigma^2 (snr_metric "readout", slant_mc.cpp): a table states
// which one it holds.
#include <cmath>

#include "geometry/spec.h"
#include "em/rcs_map.h"
#include "readout/calibrate/calibrate.h"

namespace tagforge::readout::calibrate {

RadarParams parseSlantProfile(const Json& profile) {
  ObjectReader r(profile, "radar profile", "");
  return parseRadar(r);
}

SlantTagContext makeSlantContext(const Dataset& d, const RadarParams& radar) {
  SlantTagContext c;
  const geometry::Spec spec = geometry::parseSpec(d.tag_spec, d.tag_file);
  const auto* cr = std::get_if<geometry::CrArrayParams>(&spec.shape);
  if (!cr) throw InputError(d.tag_file, "/type", "the slant engine's calibration needs a cr_array_tag spec, got \"" + spec.type + "\"");
  c.tag = *cr;
  if (!d.model.scene.empty()) c.scene = loadScene(d.model.scene);
  SceneTag first;
  first.name = "tag";
  first.cr = c.tag;
  c.scene.tags.insert(c.scene.tags.begin(), first);
  std::shared_ptr<CrAmplitudeModel> mapModel;
  if (!d.model.cr_map.empty()) mapModel = mapCrModel(std::make_shared<em::RcsMap>(em::readRcsMap(d.model.cr_map)), d.model.cr_map);
  for (auto& t : c.scene.tags) t.model = mapModel ? mapModel : sbrCrModel(t.cr, d.model.rays_per_lambda);
  c.proc.max_range_m = radar.maxUnaliasedRange();
  if (!d.model.processing.empty()) {
    const Json pj = loadJsonFile(d.model.processing);
    ObjectReader pr(pj, d.model.processing, "");
    c.proc = parseProcessing(pr, radar);
    c.proc_from_file = true;
  }
  if (d.model.has_engine) c.proc.engine = d.model.slant_engine;
  return c;
}

double linkBudgetSnrDb(const RadarParams& radar, const Scene& scene, const Pose& pose) {
  const RadarPose rp = radarPoseAt(pose.r_m, pose.theta, pose.phi, sceneLookAt(scene), pose.offset_e, pose.offset_h);
  const double k = 2.0 * kPi / radar.wavelength();
  const auto sc = sceneScatterers(scene, rp, radar.center_freq_hz);
  const int nbits = static_cast<int>(scene.tags.front().cr.bits.size());
  std::vector<cd> a(size_t(nbits), cd(0.0));
  for (const Scatterer& s : sc) {
    if (s.tag != 0 || s.row < 0) continue;
    const double d = (s.position - rp.position).norm();
    const double g = patternGainToward(radar, rp, s.position, rp.position);
    const double atm = std::pow(10.0, -scene.atmospheric_loss_db_per_m * d / 10.0);
    a[size_t(s.bit)] += s.s * g * atm * std::polar(1.0, -2.0 * k * d) / (d * d);
  }
  double sum = 0.0;
  int ones = 0;
  for (int b = 0; b < nbits; ++b) {
    if (scene.tags.front().cr.bits[size_t(b)] != '1') continue;
    sum += snr(radar, std::norm(a[size_t(b)]), 1.0, 1.0, 1.0);
    ++ones;
  }
  return toDb(sum / std::max(ones, 1));
}

}  // namespace tagforge::readout::calibrate
