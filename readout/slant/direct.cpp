// Direct SBR of a whole tag into the IF (direct.h).
#include "readout/slant/direct.h"

#include <cmath>

#include "core/error.h"
#include "em/sbr.h"

namespace tagforge::readout {

namespace {
constexpr double kC = 299792458.0;
}

TagResponse directTagResponse(const SceneTag& tag, const RadarParams& radar, const RadarPose& pose, em::Pol pol,
                              const DirectOptions& opt) {
  TF_CHECK(opt.frequencies >= 2);
  const geometry::Mesh mesh = geometry::makeCrArrayTag(tag.cr);
  em::SbrOptions so;
  so.rays_per_lambda = opt.rays_per_lambda;
  so.threads = 1;
  const em::SbrSolver solver(mesh, so);
  TagResponse out;
  out.reference = tag.worldFromTag.translation();
  const Eigen::Matrix3d tagFromWorld = tag.worldFromTag.linear().transpose();
  const Vec3 dt = tagFromWorld * (pose.position - out.reference).normalized();
  em::Direction look;
  look.theta = std::acos(std::clamp(dt.z(), -1.0, 1.0));
  look.phi = std::atan2(dt.y(), dt.x());
  const double f0 = radar.center_freq_hz - 0.5 * radar.bandwidth_hz;
  const double fEnd = f0 + radar.chirpSlope() * (radar.samples - 1) / radar.sample_rate_hz;
  std::vector<double> freqs(static_cast<size_t>(opt.frequencies));
  for (int i = 0; i < opt.frequencies; ++i) freqs[size_t(i)] = f0 + (fEnd - f0) * i / (opt.frequencies - 1);
  const std::vector<em::Amplitudes> amps = solver.solve(look, std::nullopt, freqs);
  // The tag centre's two-way path offset from the reference along the look direction: its phase
  // ramp exp(+j 2 k delta) is removed before interpolating and restored after.
  const auto box = geometry::crArrayFootprint(tag.cr);
  const double delta = Vec3(box.center().x(), box.center().y(), 0.0).dot(dt);
  const Vec3 polWorld = pol == em::Pol::VV ? pose.e() : pose.h();
  const Vec3 p = tagFromWorld * polWorld;
  const double cv = p.dot(em::thetaHat(look)), ch = p.dot(em::phiHat(look));
  std::vector<cd> flat(freqs.size());
  for (size_t i = 0; i < freqs.size(); ++i) {
    const em::Amplitudes& a = amps[i];
    const cd s = cv * cv * a[em::Pol::VV] + cv * ch * (a[em::Pol::VH] + a[em::Pol::HV]) + ch * ch * a[em::Pol::HH];
    flat[i] = s * std::polar(1.0, -4 * M_PI * freqs[i] * delta / kC);
  }
  out.s.resize(size_t(radar.samples));
  for (int n = 0; n < radar.samples; ++n) {
    const double f = f0 + radar.chirpSlope() * n / radar.sample_rate_hz;
    const double u = (f - f0) / (fEnd - f0) * (opt.frequencies - 1);
    const int i = std::clamp(static_cast<int>(std::floor(u)), 0, opt.frequencies - 2);
    const double w = u - i;
    const cd s = (1 - w) * flat[size_t(i)] + w * flat[size_t(i) + 1];
    out.s[size_t(n)] = s * std::polar(1.0, 4 * M_PI * f * delta / kC);
  }
  return out;
}

void addTagResponse(IfCube& cube, const RadarParams& radar, const RadarPose& pose, const TagResponse& r, double atm,
                    double t0) {
  const int ntx = radar.txCount(), nrx = radar.rxCount();
  const double lambda = radar.wavelength(), half = 0.5 * lambda;
  const double f0 = radar.center_freq_hz - 0.5 * radar.bandwidth_hz;
  const double S = radar.chirpSlope(), dt = 1.0 / radar.sample_rate_hz;
  const double k4 = std::sqrt(radar.tx_power_w * lambda * lambda / std::pow(4.0 * M_PI, 3));
  const Eigen::Matrix3d& R = pose.worldFromRadar;
  for (int k = 0; k < radar.chirps; ++k)
    for (int t = 0; t < ntx; ++t) {
      const double tc = t0 + double(k * ntx + t) * radar.chirp_interval_s;
      const Vec3 pc = pose.position + pose.velocity * tc;
      const Vec3 ptx = pc + R * Vec3(radar.mimo.tx[size_t(t)][0] * half, radar.mimo.tx[size_t(t)][1] * half, 0.0);
      for (int rx = 0; rx < nrx; ++rx) {
        const Vec3 prx = pc + R * Vec3(radar.mimo.rx[size_t(rx)][0] * half, radar.mimo.rx[size_t(rx)][1] * half, 0.0);
        const Vec3 a = r.reference - ptx, b = r.reference - prx;
        const double da = a.norm(), db = b.norm(), d = da + db;
        const double ddot = -(a / da + b / db).dot(pose.velocity);
        const double amp = k4 * std::sqrt(patternGainToward(radar, pose, r.reference, ptx) *
                                          patternGainToward(radar, pose, r.reference, prx)) / (da * db) * std::pow(10.0, -atm * d / 20.0);
        cd* x = cube.seq(t * nrx + rx, k);
        for (int n = 0; n < radar.samples; ++n) {
          const double tn = n * dt;
          const double phase = -2 * M_PI * (f0 + S * tn) * (d + ddot * tn) / kC;
          x[n] += amp * r.s[size_t(n)] * std::polar(1.0, phase);
        }
      }
    }
}

}  // namespace tagforge::readout
