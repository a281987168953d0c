// FMCW IF synthesis (formulas in synth.h).
#include "readout/slant/synth.h"

#include "readout/phasor.h"
#include "readout/hardware/channels.h"
#include "readout/hardware/phase_noise.h"
#include "readout/hardware/receiver.h"

#include <cmath>
#include <memory>
#include <random>

#include "core/error.h"
#include "readout/slant/slant.h"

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
  const double g = patternGainToward(radar, pose, s.position, pose.position);
  const double r = (s.position - pose.position).norm();
  return receivedPower(radar, std::norm(s.s), r, g, g) * std::pow(10.0, -atm * 2 * r / 10.0);
}

namespace {

// Complex Gaussian noise, E|w|^2 = n0 per sample, from seed.
void addThermalNoise(IfCube& cube, double n0, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, std::sqrt(0.5 * n0));
  for (cd& v : cube.data) {
    const double re = gauss(rng);
    const double im = gauss(rng);
    v += cd(re, im);
  }
}

// The impaired chain (synth.h, "Impairments"): same geometry as the ideal loop, plus the
// hardware models of readout/hardware/.
IfCube synthesizeImpaired(const RadarParams& radar, const std::vector<Scatterer>& scatterers, const RadarPose& pose,
                          const SynthOptions& o) {
  const auto& imp = radar.impairments;
  const int ntx = radar.txCount(), nrx = radar.rxCount();
  TF_CHECK(ntx >= 1 && nrx >= 1);
  IfCube cube(radar.samples, ntx * nrx, radar.chirps);
  const int N = radar.samples;
  const double lambda = radar.wavelength(), half = 0.5 * lambda;
  const double f0 = radar.center_freq_hz - 0.5 * radar.bandwidth_hz;
  const double S = radar.chirpSlope() * (imp.chirp.enabled ? 1.0 + imp.chirp.slope_error : 1.0);
  const double dt = 1.0 / radar.sample_rate_hz;
  const double lossAmp = imp.losses.enabled ? 1.0 / std::sqrt(imp.losses.radome * imp.losses.implementation) : 1.0;
  const double k4 = std::sqrt(radar.tx_power_w * lambda * lambda / std::pow(4.0 * M_PI, 3)) * lossAmp;
  const Eigen::Matrix3d& R = pose.worldFromRadar;
  const hardware::AntennaModel ant = antennaModel(radar);
  const hardware::ChannelResiduals res = hardware::drawChannelResiduals(imp.channels, ntx, nrx);
  const hardware::IfFilter filt = imp.receiver.enabled ? imp.receiver.filter : hardware::IfFilter{};
  auto gainToward = [&](const Vec3& x, const Vec3& from) {
    const Vec3 u = (x - from).normalized();
    return ant.gain(u.dot(pose.h()), u.dot(pose.e()), u.dot(pose.b()));
  };
  std::mt19937_64 pnRng(mixSeed(o.seed, 0x9e3779b97f4a7c15ull));
  std::unique_ptr<hardware::PhaseNoiseGenerator> pn;
  if (imp.phase_noise.enabled) pn = std::make_unique<hardware::PhaseNoiseGenerator>(imp.phase_noise.mask, N, dt);
  hardware::PhaseNoiseRealization real;
  // Quadratic slope non-linearity: f(t) = f_0 + S t + D ((2 t / T_c - 1)^2 - 1/3).
  std::vector<double> q(size_t(N), 0.0);
  if (imp.chirp.enabled && imp.chirp.quadratic_hz != 0.0)
    for (int n = 0; n < N; ++n) {
      const double u = 2.0 * n * dt / radar.chirp_duration_s - 1.0;
      q[size_t(n)] = imp.chirp.quadratic_hz * (u * u - 1.0 / 3.0);
    }
  const bool perSample = pn != nullptr || (imp.chirp.enabled && imp.chirp.quadratic_hz != 0.0);
  std::vector<cd> tone(static_cast<size_t>(N)), extra(static_cast<size_t>(N));
  for (int k = 0; k < radar.chirps; ++k) {
    for (int t = 0; t < ntx; ++t) {
      const double tc = o.t0 + double(k * ntx + t) * radar.chirp_interval_s;
      const Vec3 p = pose.position + pose.velocity * tc;
      const Vec3 ptx = p + R * Vec3(radar.mimo.tx[size_t(t)][0] * half + res.tx_offset[size_t(t)][0],
                                    radar.mimo.tx[size_t(t)][1] * half + res.tx_offset[size_t(t)][1], 0.0);
      if (pn) pn->draw(pnRng, real);  // one LO realization per chirp, common to all RX
      for (const Scatterer& sc : scatterers) {
        if (sc.s == cd(0.0)) continue;
        // The per-sample phase of this scatterer's echo in this chirp (same for the 4 RX: their
        // delays differ by < 10 ps).
        const double tau = 2.0 * (sc.position - p).norm() / kC;
        if (perSample)
          for (int n = 0; n < N; ++n) {
            double e = -2.0 * M_PI * q[size_t(n)] * tau;
            if (pn) e -= real.residual(n, tau);
            extra[size_t(n)] = std::polar(1.0, e);
          }
        for (int r = 0; r < nrx; ++r) {
          const Vec3 prx = p + R * Vec3(radar.mimo.rx[size_t(r)][0] * half + res.rx_offset[size_t(r)][0],
                                        radar.mimo.rx[size_t(r)][1] * half + res.rx_offset[size_t(r)][1], 0.0);
          cd* x = cube.seq(t * nrx + r, k);
          const Vec3 a = sc.position - ptx, b = sc.position - prx;
          const double da = a.norm(), db = b.norm();
          const double d = da + db;
          const double ddot = -(a / da + b / db).dot(pose.velocity);
          const double g = std::sqrt(gainToward(sc.position, ptx) * gainToward(sc.position, prx));
          const double atten = std::pow(10.0, -o.atmospheric_loss_db_per_m * d / 20.0);
          // The IF tone sits at -S d / c: the real filters act at |f| with the conjugate response.
          const cd h = filt.response(-S * d / kC);
          const cd amp = k4 * g * sc.s / (da * db) * atten * h * res.tx_gain[size_t(t)] * res.rx_gain[size_t(r)];
          const double A0 = -2 * M_PI / kC * f0 * d;
          const double A1 = -2 * M_PI / kC * (f0 * ddot + S * d) * dt;
          const double A2 = -2 * M_PI / kC * S * ddot * dt * dt;
          const cd ph = amp * std::polar(1.0, A0);
          const cd step = std::polar(1.0, A1 + A2);
          const cd step2 = std::polar(1.0, 2 * A2);
          if (!perSample) {
            addQuadraticPhasor(x, N, ph, step, step2);
            continue;
          }
          std::fill(tone.begin(), tone.end(), cd(0.0));
          addQuadraticPhasor(tone.data(), N, ph, step, step2);
          for (int n = 0; n < N; ++n) x[n] += tone[size_t(n)] * extra[size_t(n)];
        }
      }
      if (imp.leakage.enabled) {
        // TX-to-RX coupling: P_t / isolation at the one-way path `distance`, no phase noise
        // (tau ~ 0: fully range-correlated).
        const double d = imp.leakage.distance;
        const cd h = filt.response(-S * d / kC);
        const cd amp = std::sqrt(radar.tx_power_w / imp.leakage.isolation) * h * std::polar(1.0, -2 * M_PI / kC * f0 * d);
        const cd step = std::polar(1.0, -2 * M_PI / kC * S * d * dt);
        for (int r = 0; r < nrx; ++r)
          addQuadraticPhasor(cube.seq(t * nrx + r, k), N, amp * res.tx_gain[size_t(t)] * res.rx_gain[size_t(r)], step, cd(1.0));
      }
    }
  }
  const double nf = effectiveNoiseFigure(radar);
  const double n0 = kBoltzmann * radar.temperature_k * radar.noise_bandwidth_hz * nf;
  if (o.noise) addThermalNoise(cube, n0, o.seed);
  if (imp.receiver.enabled) {
    const auto& rx = imp.receiver;
    hardware::IqImbalance iq{rx.iq_gain, rx.iq_phase};
    iq.apply(cube.data.data(), int(cube.data.size()));
    const double railRms = std::sqrt(0.5 * n0);
    const cd dc = std::sqrt(rx.dc_offset) * railRms * cd(1.0, 1.0);
    for (cd& v : cube.data) v += dc;
    hardware::Adc adc{rx.adc_bits, std::sqrt(rx.adc_headroom) * railRms};
    adc.apply(cube.data.data(), int(cube.data.size()));
  }
  return cube;
}

}  // namespace

IfCube synthesize(const RadarParams& radar, const std::vector<Scatterer>& scatterers, const RadarPose& pose,
                  const SynthOptions& o) {
  if (radar.impairments.any()) return synthesizeImpaired(radar, scatterers, pose, o);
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
  if (o.noise) addThermalNoise(cube, kBoltzmann * radar.temperature_k * radar.noise_bandwidth_hz * radar.noise_figure, o.seed);
  return cube;
}

}  // namespace tagforge::readout
