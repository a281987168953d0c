// FMCW IF synthesis (formulas in synth.h).
#include "readout/slant/synth.h"

#include "readout/phasor.h"

#include <cmath>
#include <random>

#include "core/error.h"

namespace tagforge::readout {

namespace {

constexpr double kC = 299792458.0;

double patternGain(const RadarParams& radar, const RadarPose& pose, const Vec3& x, const Vec3& from) {
  const Vec3 u = (x - from).normalized();
  const double ub = u.dot(pose.b());
  const double offE = std::atan2(u.dot(pose.e()), ub), offH = std::atan2(u.dot(pose.h()), ub);
  return radar.antenna.gain(offE, offH);
}

}  // namespace

double scattererPower(const RadarParams& radar, const Scatterer& s, const RadarPose& pose, double atm) {
  const double g = patternGain(radar, pose, s.position, pose.position);
  const double r = (s.position - pose.position).norm();
  return receivedPower(radar, std::norm(s.s), r, g, g) * std::pow(10.0, -atm * 2 * r / 10.0);
}

IfCube synthesize(const RadarParams& radar, const std::vector<Scatterer>& scatterers, const RadarPose& pose,
                  const SynthOptions& o) {
  const auto va = radar.virtualArray();
  const int ntx = radar.txCount(), nrx = radar.rxCount();
  TF_CHECK(ntx >= 1 && nrx >= 1);
  IfCube cube(radar.samples, ntx * nrx, radar.chirps);
  const double lambda = radar.wavelength(), half = 0.5 * lambda;
  const double f0 = radar.center_freq_hz - 0.5 * radar.bandwidth_hz;
  const double S = radar.chirpSlope();
  const double dt = 1.0 / radar.sample_rate_hz;
  const double k4 = std::sqrt(radar.tx_power_w * lambda * lambda / std::pow(4.0 * M_PI, 3));
  const Eigen::Matrix3d& R = pose.worldFromRadar;

  for (int k = 0; k < radar.chirps; ++k) {
    for (int t = 0; t < ntx; ++t) {
      const double tc = o.t0 + double(k * ntx + t) * radar.chirp_interval_s;
      const Vec3 p = pose.position + pose.velocity * tc;
      const Vec3 ptx = p + R * Vec3(radar.mimo.tx[size_t(t)][0] * half, radar.mimo.tx[size_t(t)][1] * half, 0.0);
      for (int r = 0; r < nrx; ++r) {
        const Vec3 prx = p + R * Vec3(radar.mimo.rx[size_t(r)][0] * half, radar.mimo.rx[size_t(r)][1] * half, 0.0);
        cd* x = cube.seq(t * nrx + r, k);
        for (const Scatterer& sc : scatterers) {
          if (sc.s == cd(0.0)) continue;
          const Vec3 a = sc.position - ptx, b = sc.position - prx;
          const double da = a.norm(), db = b.norm();
          const double d = da + db;
          const double ddot = -(a / da + b / db).dot(pose.velocity);
          const double g = std::sqrt(patternGain(radar, pose, sc.position, ptx) * patternGain(radar, pose, sc.position, prx));
          const double atten = std::pow(10.0, -o.atmospheric_loss_db_per_m * d / 20.0);
          const cd amp = k4 * g * sc.s / (da * db) * atten;
          // phi(n) = A0 + A1 n + A2 n^2 (see synth.h), evaluated by recurrence.
          const double A0 = -2 * M_PI / kC * f0 * d;
          const double A1 = -2 * M_PI / kC * (f0 * ddot + S * d) * dt;
          const double A2 = -2 * M_PI / kC * S * ddot * dt * dt;
          cd ph = amp * std::polar(1.0, A0);
          cd step = std::polar(1.0, A1 + A2);
          const cd step2 = std::polar(1.0, 2 * A2);
          addQuadraticPhasor(x, radar.samples, ph, step, step2);
        }
      }
    }
  }
  (void)va;
  if (o.noise) {
    const double n0 = kBoltzmann * radar.temperature_k * radar.noise_bandwidth_hz * radar.noise_figure;
    std::mt19937_64 rng(o.seed);
    std::normal_distribution<double> gauss(0.0, std::sqrt(0.5 * n0));
    for (cd& v : cube.data) {
      const double re = gauss(rng);
      const double im = gauss(rng);
      v += cd(re, im);
    }
  }
  return cube;
}

}  // namespace tagforge::readout
