// HD-FMCW comb analysis of one interrogation (Hawkeye Sec. 4.1-4.3; formulas in docs/readout-fsk.md).
//
//  1. One FFT of each receive channel's whole interrogation (L = N N_s points, bins f_s / L = 1/(N T)).
//     Comb offset of bin b: o = b mod N; the clutter comb is o = 0 and is nulled.
//  2. Folded power P(o) = sum_q sum_k |X_q[k N + o]|^2 (one pass over the spectrum, for all tags).
//  3. Per tag: f_m elimination: the peak of P around the nominal offset (+- search_ppm, kept clear of
//     the other tags' nominal lines), then the fractional bin delta from the neighbouring lines
//     (exact relation of a rectangular-window tone, X[b+1] / X[b] = -delta / (1 - delta), solved in
//     least squares over all comb lines and both neighbours).
//  4. The tag's N_s lines X[b_m + k N] -> N_s-point IDFT = one period of the tag's IF with f_m (and
//     Doppler) removed; the residual delta shifts its tone by delta f_s / L, subtracted at the end.
//  5. f_r: Paper = peak of the zero-padded (paper_pad N_s) spectrum (evaluated on that grid around the
//     coarse peak); Refined = Newton iterations on sum_q |DTFT_q(f)|^2 (the single-tone ML estimate).
//  6. Windows of periods (from the band of +-J bins around every comb line, weighted by the window's
//     Dirichlet factors) give f_r(t): the dispersion (f_r excursion over the interrogation) and the
//     track of mobile tags.
#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

#include "readout/fsk/fsk.h"

namespace tagforge::readout {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("fsk processing: " + what); }

// fftw_malloc'ed complex buffer (plans are made on such buffers, so any of them may be executed).
struct FftBuf {
  fftw_complex* p = nullptr;
  size_t n = 0;
  FftBuf() = default;
  explicit FftBuf(size_t size) : p(fftw_alloc_complex(size)), n(size) {
    if (!p) throw std::bad_alloc();
  }
  FftBuf(const FftBuf&) = delete;
  FftBuf& operator=(const FftBuf&) = delete;
  FftBuf(FftBuf&& o) noexcept : p(o.p), n(o.n) { o.p = nullptr; o.n = 0; }
  FftBuf& operator=(FftBuf&& o) noexcept {
    std::swap(p, o.p);
    std::swap(n, o.n);
    return *this;
  }
  ~FftBuf() {
    if (p) fftw_free(p);
  }
  cd* data() { return reinterpret_cast<cd*>(p); }
  cd& operator[](size_t i) { return data()[i]; }
};

// In-place plans, cached per (size, sign); FFTW planning is not thread-safe, execution is.
fftw_plan inplacePlan(int n, int sign) {
  static std::mutex mutex;
  // Destroyed at exit (LeakSanitizer reports plans the process drops without fftw_destroy_plan).
  static struct Cache : std::map<std::pair<int, int>, fftw_plan> {
    ~Cache() {
      for (auto& kv : *this) fftw_destroy_plan(kv.second);
    }
  } plans;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = plans.find({n, sign});
  if (it != plans.end()) return it->second;
  FftBuf tmp{static_cast<size_t>(n)};
  fftw_plan p = fftw_plan_dft_1d(n, tmp.p, tmp.p, sign, FFTW_ESTIMATE);
  if (!p) throw std::runtime_error("fsk processing: FFTW could not plan a transform of size " + std::to_string(n));
  plans.emplace(std::make_pair(n, sign), p);
  return p;
}

void fft(FftBuf& b, int n, int sign) { fftw_execute_dft(inplacePlan(n, sign), b.p, b.p); }

long long mod(long long a, long long m) {
  const long long r = a % m;
  return r < 0 ? r + m : r;
}

// Circular distance between offsets a and b on 0..N-1.
int circDist(long long a, long long b, int N) {
  const long long d = mod(a - b, N);
  return int(std::min(d, N - d));
}

// sum_q |Y_q(f)|^2 and its first two derivatives in f (Hz), Y_q(f) = sum_n y_q[n] e^{-j 2 pi f (n - c) / fs}.
struct PowerDerivs {
  double F = 0, dF = 0, d2F = 0;
};
PowerDerivs powerDerivs(const std::vector<std::vector<cd>>& y, double f, double fs) {
  PowerDerivs r;
  const int ns = int(y[0].size());
  const double c = 0.5 * (ns - 1), w = kTwoPi / fs;
  const cd step = std::polar(1.0, -w * f);
  for (const auto& yq : y) {
    cd e = std::polar(1.0, w * f * c);
    double y0r = 0, y0i = 0, y1r = 0, y1i = 0, y2r = 0, y2i = 0;
    const double sr = step.real(), si = step.imag();
    for (int n = 0; n < ns; ++n) {
      const double m = n - c;
      const cd v = yq[static_cast<size_t>(n)];
      const double tr = v.real() * e.real() - v.imag() * e.imag(), ti = v.real() * e.imag() + v.imag() * e.real();
      y0r += tr;
      y0i += ti;
      y1r += m * tr;
      y1i += m * ti;
      y2r += m * m * tr;
      y2i += m * m * ti;
      const double er = e.real() * sr - e.imag() * si, ei = e.real() * si + e.imag() * sr;
      e = cd(er, ei);
    }
    // Y = y0; Y' = -j w y1; Y'' = -w^2 y2.
    const cd Y(y0r, y0i), Y1 = cd(0, -w) * cd(y1r, y1i), Y2 = -w * w * cd(y2r, y2i);
    r.F += std::norm(Y);
    r.dF += 2.0 * std::real(std::conj(Y) * Y1);
    r.d2F += 2.0 * (std::norm(Y1) + std::real(std::conj(Y) * Y2));
  }
  return r;
}

cd dtft(const std::vector<cd>& y, double f, double fs) {
  const int ns = int(y.size());
  const double c = 0.5 * (ns - 1), w = kTwoPi / fs;
  cd e = std::polar(1.0, w * f * c);
  const cd step = std::polar(1.0, -w * f);
  cd s(0, 0);
  for (int n = 0; n < ns; ++n) {
    s += y[static_cast<size_t>(n)] * e;
    e *= step;
  }
  return s;
}

struct Work {
  FftBuf pad;   // 4 N_s
  FftBuf line;  // N_s
};

// sum_q |FFT_{4 N_s}(y_q zero-padded)|^2: the coarse search grid (a quarter bin).
std::vector<double> paddedPower(const std::vector<std::vector<cd>>& y, Work& w) {
  const int ns = int(y[0].size()), M = 4 * ns;
  std::vector<double> pw(static_cast<size_t>(M), 0.0);
  for (const auto& yq : y) {
    for (int i = 0; i < M; ++i) w.pad[static_cast<size_t>(i)] = i < ns ? yq[static_cast<size_t>(i)] : cd(0, 0);
    fft(w.pad, M, FFTW_FORWARD);
    for (int i = 0; i < M; ++i) pw[static_cast<size_t>(i)] += std::norm(w.pad[static_cast<size_t>(i)]);
  }
  return pw;
}

// Frequency (Hz, in [-1.5 f_s / N_s, f_s - 1.5 f_s / N_s)) of the tone in the one-period signals y (one per channel).
double estimateTone(const std::vector<std::vector<cd>>& y, double fs, const FskProcessParams& params, Work& w) {
  const int ns = int(y[0].size());
  const int M = 4 * ns;
  const std::vector<double> pw = paddedPower(y, w);
  const int i0 = int(std::max_element(pw.begin(), pw.end()) - pw.begin());
  double f = i0 * fs / M;
  if (f >= fs - 1.5 * fs / ns) f -= fs;  // beats in [-1.5 bins, f_s - 1.5 bins)
  const double bin = fs / ns;
  if (params.estimator == FrEstimator::Paper) {
    // The peak of the (paper_pad N_s)-point zero-padded spectrum: its grid around the coarse peak.
    const int P = params.paper_pad;
    const double g = fs / (double(P) * ns);
    const long long centre = std::llround(f / g);
    const int half = std::max(1, P / 4 + 1);
    double best = -1.0, bestF = f;
    for (long long i = centre - half; i <= centre + half; ++i) {
      double p = 0;
      for (const auto& yq : y) p += std::norm(dtft(yq, double(i) * g, fs));
      if (p > best) {
        best = p;
        bestF = double(i) * g;
      }
    }
    return bestF;
  }
  // Refined: Newton on F(f) = sum_q |Y_q(f)|^2 (concave around the main-lobe peak).
  const double f0 = f;
  for (int it = 0; it < 12; ++it) {
    const PowerDerivs d = powerDerivs(y, f, fs);
    double step;
    if (d.d2F < 0.0) {
      step = -d.dF / d.d2F;
    } else {
      step = (d.dF > 0 ? 0.05 : -0.05) * bin;
    }
    step = std::clamp(step, -0.2 * bin, 0.2 * bin);
    f += step;
    if (std::abs(f - f0) > bin) {  // left the main lobe: keep the coarse estimate
      f = f0;
      break;
    }
    if (std::abs(step) < 1e-10 * bin) break;
  }
  return f;
}

// Real IF: the one period holds a e^{+j 2 pi f t} + b e^{-j 2 pi f t} (f = f_r; a, b free). The
// least-squares fit of both tones for a given f leaves the concentrated power
//   F(f) = sum_q [n (|Y+|^2 + |Y-|^2) - 2 d Re(conj(Y+) Y-)] / (n^2 - d^2),
// Y+- = DTFT(y_q, +-f) (centred), d = sin(n w) / sin(w), w = 2 pi f / f_s (the Gram term of the two
// centred tones); its maximum over f in [f_lo, f_hi] is the joint ML estimate. Coarse: the 4x
// zero-padded power at +f plus -f; Paper: the (paper_pad N_s) grid of that sum; Refined: golden
// section on F within one coarse step. Returns f and, per channel, the fitted (a, b).
struct TwoTone {
  double f = 0.0;
  std::vector<cd> a, b;
  double fitted_energy = 0.0;  // sum_q of the fit's energy v^H G^-1 v
};
TwoTone twoToneFit(const std::vector<std::vector<cd>>& y, double f, double fs) {
  const int ns = int(y[0].size());
  const double w = kTwoPi * f / fs, n = ns;
  const double sw = std::sin(w);
  const double d = std::abs(sw) < 1e-300 ? n : std::sin(n * w) / sw;
  const double det = std::max(n * n - d * d, 1e-12 * n * n);
  TwoTone t;
  t.f = f;
  for (const auto& yq : y) {
    const cd yp = dtft(yq, f, fs), ym = dtft(yq, -f, fs);
    t.fitted_energy += (n * (std::norm(yp) + std::norm(ym)) - 2.0 * d * std::real(std::conj(yp) * ym)) / det;
    t.a.push_back((n * yp - d * ym) / det);
    t.b.push_back((n * ym - d * yp) / det);
  }
  return t;
}

TwoTone estimateToneReal(const std::vector<std::vector<cd>>& y, double fs, double fLo, double fHi,
                         const FskProcessParams& params, Work& w) {
  const int ns = int(y[0].size());
  const int M = 4 * ns;
  const std::vector<double> pw = paddedPower(y, w);
  const double g = fs / M;
  const int i0 = std::max(1, int(std::ceil(fLo / g))), i1 = std::min(M / 2, int(std::floor(fHi / g)));
  int best = i0;
  double bestP = -1.0;
  for (int i = i0; i <= i1; ++i) {
    const double p = pw[static_cast<size_t>(i)] + pw[static_cast<size_t>(M - i)];
    if (p > bestP) {
      bestP = p;
      best = i;
    }
  }
  double lo = std::max(fLo, (best - 1) * g), hi = std::min(fHi, (best + 1) * g);
  if (!(hi > lo)) return twoToneFit(y, std::clamp(best * g, fLo, fHi), fs);
  if (params.estimator == FrEstimator::Paper) {
    // The zero-padded spectrum's grid: the paper reads the two peaks +-f_r off it.
    const double gp = fs / (double(params.paper_pad) * ns);
    double bf = best * g, bp = -1.0;
    for (long long i = (long long)std::ceil(lo / gp); double(i) * gp <= hi; ++i) {
      double p = 0.0;
      for (const auto& yq : y) p += std::norm(dtft(yq, double(i) * gp, fs)) + std::norm(dtft(yq, -double(i) * gp, fs));
      if (p > bp) {
        bp = p;
        bf = double(i) * gp;
      }
    }
    return twoToneFit(y, bf, fs);
  }
  constexpr double kPhi = 0.6180339887498949;
  double x1 = hi - kPhi * (hi - lo), x2 = lo + kPhi * (hi - lo);
  double f1 = twoToneFit(y, x1, fs).fitted_energy, f2 = twoToneFit(y, x2, fs).fitted_energy;
  for (int it = 0; it < 60 && hi - lo > 1e-9 * g; ++it) {
    if (f1 < f2) {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + kPhi * (hi - lo);
      f2 = twoToneFit(y, x2, fs).fitted_energy;
    } else {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - kPhi * (hi - lo);
      f1 = twoToneFit(y, x1, fs).fitted_energy;
    }
  }
  return twoToneFit(y, 0.5 * (lo + hi), fs);
}

}  // namespace

double toneFrequencyCrb(double snr_per_sample, int n, double fs) {
  if (!(std::isfinite(snr_per_sample) && snr_per_sample > 0.0)) bad("toneFrequencyCrb: snr_per_sample must be > 0");
  if (n < 2) bad("toneFrequencyCrb: n must be >= 2, got " + std::to_string(n));
  if (!(std::isfinite(fs) && fs > 0.0)) bad("toneFrequencyCrb: fs must be > 0");
  const double dn = n;
  const double var = 6.0 * fs * fs / (kTwoPi * kTwoPi * snr_per_sample * dn * (dn * dn - 1.0));
  return std::sqrt(var);
}

std::vector<double> chooseModulationFrequencies(const FskRadar& radar, int n, double lo_hz, double hi_hz,
                                                int harmonics, int guard_bins) {
  if (n < 1) bad("chooseModulationFrequencies: n must be >= 1, got " + std::to_string(n));
  if (!(std::isfinite(lo_hz) && lo_hz > 0.0)) bad("chooseModulationFrequencies: lo_hz must be > 0");
  if (!(std::isfinite(hi_hz) && hi_hz > lo_hz)) bad("chooseModulationFrequencies: hi_hz must be > lo_hz");
  if (harmonics < 1) bad("chooseModulationFrequencies: harmonics must be >= 1");
  if (guard_bins < 1) bad("chooseModulationFrequencies: guard_bins must be >= 1");
  if (radar.chirps < 2 || radar.samplesPerChirp() < 1 || !(radar.sample_rate_hz > 0))
    bad("chooseModulationFrequencies: invalid radar (chirps, period_s, sample_rate_hz)");
  const int N = radar.chirps;
  const double L = double(N) * radar.samplesPerChirp(), fs = radar.sample_rate_hz;
  if (2 * guard_bins >= N) bad("chooseModulationFrequencies: guard_bins too large for " + std::to_string(N) + " chirps");
  // blocked[o]: offset o is closer than guard_bins to the clutter comb or to an accepted line.
  std::vector<char> blocked(static_cast<size_t>(N), 0);
  auto block = [&](long long o) {
    for (int d = -(guard_bins - 1); d <= guard_bins - 1; ++d) blocked[static_cast<size_t>(mod(o + d, N))] = 1;
  };
  block(0);
  std::vector<double> out;
  const long long b0 = (long long)std::ceil(lo_hz * L / fs - 1e-9), b1 = (long long)std::floor(hi_hz * L / fs + 1e-9);
  std::vector<long long> offs;
  for (long long b = b0; b <= b1 && int(out.size()) < n; ++b) {
    offs.clear();
    for (int h = 1; h <= harmonics; h += 2) {
      offs.push_back(mod(h * b, N));
      offs.push_back(mod(-h * b, N));
    }
    bool ok = true;
    for (size_t i = 0; i < offs.size() && ok; ++i) {
      if (blocked[static_cast<size_t>(offs[i])]) ok = false;
      for (size_t j = 0; j < i && ok; ++j)
        if (circDist(offs[i], offs[j], N) < guard_bins) ok = false;
    }
    if (!ok) continue;
    for (long long o : offs) block(o);
    out.push_back(double(b) * fs / L);
  }
  if (int(out.size()) < n)
    bad("chooseModulationFrequencies: n = " + std::to_string(n) + " tags do not fit in [" + std::to_string(lo_hz) +
        ", " + std::to_string(hi_hz) + "] Hz with harmonics " + std::to_string(harmonics) + " and guard_bins " +
        std::to_string(guard_bins) + " (only " + std::to_string(out.size()) + " fit)");
  return out;
}

std::vector<FskTagEstimate> processInterrogation(const FskRadar& radar, const std::vector<std::vector<cd>>& if_rx,
                                                 const std::vector<double>& nominal_fm_hz,
                                                 const FskProcessParams& params) {
  // ---- validation
  if (!(radar.sample_rate_hz > 0 && std::isfinite(radar.sample_rate_hz))) bad("radar sample_rate_hz must be > 0");
  if (!(radar.period_s > 0 && std::isfinite(radar.period_s))) bad("radar period_s must be > 0");
  if (!(radar.bandwidth_hz > 0 && std::isfinite(radar.bandwidth_hz))) bad("radar bandwidth_hz must be > 0");
  if (radar.chirps < 2) bad("radar chirps must be >= 2");
  const int ns = radar.samplesPerChirp(), N = radar.chirps;
  if (ns < 4) bad("radar samples per chirp must be >= 4");
  const size_t L = static_cast<size_t>(N) * static_cast<size_t>(ns);
  if (if_rx.empty()) bad("if_rx must hold at least one receive channel");
  for (size_t q = 0; q < if_rx.size(); ++q)
    if (if_rx[q].size() != L)
      bad("if_rx[" + std::to_string(q) + "] has " + std::to_string(if_rx[q].size()) + " samples, expected chirps x N_s = " +
          std::to_string(L));
  if (params.paper_pad < 1 || params.paper_pad > 4096) bad("paper_pad must be in 1..4096");
  if (!(std::isfinite(params.search_ppm) && params.search_ppm >= 0.0)) bad("search_ppm must be >= 0");
  if (!std::isfinite(params.detect_threshold_db)) bad("detect_threshold_db must be finite");
  if (!(std::isfinite(params.mobile_dispersion_hz) && params.mobile_dispersion_hz >= 0.0))
    bad("mobile_dispersion_hz must be >= 0");
  if (params.update_periods < 0 || params.update_periods > N)
    bad("update_periods must be in 0..chirps, got " + std::to_string(params.update_periods));
  for (size_t i = 0; i < nominal_fm_hz.size(); ++i)
    if (!(std::isfinite(nominal_fm_hz[i]) && nominal_fm_hz[i] > 0.0))
      bad("nominal_fm_hz[" + std::to_string(i) + "] must be > 0");

  const int Q = int(if_rx.size());
  const double fs = radar.sample_rate_hz, T = radar.period_s;
  const double binHz = fs / double(L);
  const long long LL = (long long)L;

  // ---- 1. one FFT per channel
  std::vector<FftBuf> X;
  X.reserve(static_cast<size_t>(Q));
  for (int q = 0; q < Q; ++q) {
    X.emplace_back(L);
    std::copy(if_rx[static_cast<size_t>(q)].begin(), if_rx[static_cast<size_t>(q)].end(), X.back().data());
    fft(X.back(), int(L), FFTW_FORWARD);
  }
  // ---- 2. per offset: folded power P(o) = sum_k |X[kN+o]|^2 and the strongest adjacent line pair
  // M(o) = max_k (|X[kN+o]|^2 + |X[(k+1)N+o]|^2) (the detection / search statistic: a tag's tone
  // sits in one or two lines under its sinc envelope, while the sum collects the noise of all N_s).
  std::vector<double> P(static_cast<size_t>(N), 0.0), M(static_cast<size_t>(N), 0.0);
  {
    std::vector<double> first(static_cast<size_t>(N), 0.0), prev(static_cast<size_t>(N), 0.0),
        cur(static_cast<size_t>(N), 0.0);
    for (int k = 0; k < ns; ++k) {
      std::fill(cur.begin(), cur.end(), 0.0);
      for (int q = 0; q < Q; ++q) {
        const cd* row = X[static_cast<size_t>(q)].data() + static_cast<size_t>(k) * static_cast<size_t>(N);
        for (int o = 0; o < N; ++o) cur[static_cast<size_t>(o)] += std::norm(row[o]);
      }
      for (int o = 0; o < N; ++o) {
        const size_t so = static_cast<size_t>(o);
        P[so] += cur[so];
        if (k > 0) M[so] = std::max(M[so], prev[so] + cur[so]);
      }
      if (k == 0) first = cur;
      std::swap(prev, cur);
    }
    for (size_t o = 0; o < static_cast<size_t>(N); ++o) M[o] = std::max(M[o], prev[o] + first[o]);
  }
  // Noise level: the median of M over the offsets clear (+-1 bin) of every tag's nominal lines up
  // to the 7th odd harmonic and of the clutter comb (with 100 tags x 8 lines most offsets hold a
  // line, and a median over all of them would measure the tags' harmonics, not the noise);
  // with fewer than 16 clear offsets, the 10th percentile of all.
  double noiseM;
  {
    std::vector<char> busy(static_cast<size_t>(N), 0);
    busy[0] = 1;
    if (N > 1) busy[1] = busy[static_cast<size_t>(N - 1)] = 1;
    for (double fm : nominal_fm_hz) {
      const long long b0 = std::llround(fm / binHz);
      for (long long h : {1LL, -1LL, 3LL, -3LL, 5LL, -5LL, 7LL, -7LL})
        for (long long d = -1; d <= 1; ++d) busy[static_cast<size_t>(mod(h * b0 + d, N))] = 1;
    }
    std::vector<double> tmp;
    for (int o = 0; o < N; ++o)
      if (!busy[static_cast<size_t>(o)]) tmp.push_back(M[static_cast<size_t>(o)]);
    if (tmp.size() >= 16) {
      std::nth_element(tmp.begin(), tmp.begin() + long(tmp.size() / 2), tmp.end());
      noiseM = std::max(tmp[tmp.size() / 2], 1e-300);
    } else {
      tmp.assign(M.begin() + 1, M.end());
      std::nth_element(tmp.begin(), tmp.begin() + long(tmp.size() / 10), tmp.end());
      noiseM = std::max(tmp[tmp.size() / 10], 1e-300);
    }
  }

  // The plain-FMCW baseline: FFT of channel 0's first chirp.
  std::vector<double> chirpPow(static_cast<size_t>(ns));
  {
    FftBuf c{static_cast<size_t>(ns)};
    std::copy(if_rx[0].begin(), if_rx[0].begin() + ns, c.data());
    fft(c, ns, FFTW_FORWARD);
    for (int i = 0; i < ns; ++i) chirpPow[static_cast<size_t>(i)] = std::norm(c[static_cast<size_t>(i)]);
  }

  // The nominal lines of all tags (+-f_m, +-3 f_m offsets) to keep searches and bands clear of them.
  const size_t nt = nominal_fm_hz.size();
  std::vector<long long> nomBin(nt);
  for (size_t i = 0; i < nt; ++i) nomBin[i] = std::llround(nominal_fm_hz[i] / binHz);
  constexpr long long kHarm[4] = {1, -1, 3, -3};
  std::vector<int> lineCount(static_cast<size_t>(N), 0);
  for (size_t i = 0; i < nt; ++i)
    for (long long h : kHarm) ++lineCount[static_cast<size_t>(mod(h * nomBin[i], N))];
  // Distance from offset o to the nearest nominal line of another tag (withOwn: or to this tag's
  // own -f_m, +-3 f_m lines).
  auto nearestOther = [&](size_t i, long long o, int maxD, bool withOwn) {
    for (int d = 0; d <= maxD; ++d) {
      for (int s : {-1, 1}) {
        const long long oo = mod(o + s * d, N);
        int own = 0, ownExtra = 0;
        for (size_t h = 0; h < 4; ++h)
          if (mod(kHarm[h] * nomBin[i], N) == oo) {
            ++own;
            if (h > 0) ++ownExtra;
          }
        if (lineCount[static_cast<size_t>(oo)] - own > 0) return d;
        if (withOwn && d > 0 && ownExtra > 0) return d;
      }
    }
    return maxD + 1;
  };

  std::vector<FskTagEstimate> out(nt);
  Work work{FftBuf(static_cast<size_t>(4 * ns)), FftBuf(static_cast<size_t>(ns))};
  constexpr int kMaxBand = 4;
  std::vector<std::vector<std::vector<cd>>> u(static_cast<size_t>(2 * kMaxBand + 1),
                                              std::vector<std::vector<cd>>(static_cast<size_t>(Q), std::vector<cd>(static_cast<size_t>(ns))));
  std::vector<std::vector<cd>> y(static_cast<size_t>(Q), std::vector<cd>(static_cast<size_t>(ns)));
  auto line = [&](int q, long long b) -> cd {
    const long long bb = mod(b, LL);
    if (bb % N == 0) return cd(0, 0);  // clutter comb: nulled
    return X[static_cast<size_t>(q)][static_cast<size_t>(bb)];
  };

  for (size_t i = 0; i < nt; ++i) {
    FskTagEstimate& e = out[i];
    e.id = int(i);
    e.fm_nominal_hz = nominal_fm_hz[i];
    const double betaNom = nominal_fm_hz[i] / binHz;
    long long bm = nomBin[i];
    double delta = betaNom - double(bm);
    if (params.fm_elimination || params.fm_baseline) {
      // (fm_baseline: the comb is located, but the nominal f_m is what gets removed, below.)
      // Search window: +-search_ppm, kept clear of other tags' nominal lines and within +-N/2; the
      // strongest line pair's offset, or among the local maxima of M within 3 dB of it the one
      // nearest the nominal (the -f_m mirror is as strong as +f_m and may drift into the window).
      const int clear = nearestOther(i, mod(bm, N), N / 2, false);
      int half = int(std::floor(params.search_ppm * 1e-6 * betaNom));
      // Half the distance to another tag's line; with none within N/2 the whole comb period
      // (1/T: outdoors +-61 Hz, which Fig. 20's +36 Hz needs) is open.
      half = std::min({half, clear > N / 2 ? N / 2 - 1 : (clear - 1) / 2, N / 2 - 1});
      half = std::max(half, 0);
      auto Mat = [&](long long b) { return mod(b, N) == 0 ? 0.0 : M[static_cast<size_t>(mod(b, N))]; };
      double best = -1.0;
      for (long long b = bm - half; b <= bm + half; ++b) best = std::max(best, Mat(b));
      long long bestB = bm;
      double bestDist = 1e300;
      for (long long b = bm - half; b <= bm + half; ++b) {
        const double v = Mat(b);
        if (v < 0.5 * best || v < Mat(b - 1) || v < Mat(b + 1)) continue;
        const double dist = std::abs(double(b) - betaNom);
        if (dist < bestDist) {
          bestDist = dist;
          bestB = b;
        }
      }
      bm = bestB;
      // Fractional bin from the neighbours of every comb line: delta (X0 - X1) = -X1, delta (X0 - X-1) = X-1.
      double num = 0.0, den = 0.0;
      for (int q = 0; q < Q; ++q)
        for (int k = 0; k < ns; ++k) {
          const long long b = bm + (long long)k * N;
          const cd x0 = line(q, b), xp = line(q, b + 1), xm = line(q, b - 1);
          const cd ap = x0 - xp, am = x0 - xm;
          num += std::real(std::conj(ap) * (-xp)) + std::real(std::conj(am) * xm);
          den += std::norm(ap) + std::norm(am);
        }
      delta = den > 0 ? std::clamp(num / den, -1.0, 1.0) : 0.0;
    }
    e.fm_hz = (double(bm) + delta) * binHz;
    const long long o = mod(bm, N);
    e.detected = o != 0 && 10.0 * std::log10(std::max(M[static_cast<size_t>(o)], 1e-300) / noiseM) >= params.detect_threshold_db;
    if (o == 0) continue;

    // ---- one period: u_j = N_s-point IDFT of the lines X[b_m + k N + j]
    const int J = std::clamp(nearestOther(i, o, kMaxBand + 1, true) - 1, 0, kMaxBand);
    for (int j = -J; j <= J; ++j)
      for (int q = 0; q < Q; ++q) {
        for (int k = 0; k < ns; ++k) work.line[static_cast<size_t>(k)] = line(q, bm + (long long)k * N + j);
        fft(work.line, ns, FFTW_BACKWARD);
        std::copy(work.line.data(), work.line.data() + ns, u[static_cast<size_t>(j + kMaxBand)][static_cast<size_t>(q)].begin());
      }
    for (int q = 0; q < Q; ++q)
      for (int n = 0; n < ns; ++n) y[static_cast<size_t>(q)][static_cast<size_t>(n)] = u[static_cast<size_t>(kMaxBand)][static_cast<size_t>(q)][static_cast<size_t>(n)] / double(L);
    e.rx_phasor.resize(static_cast<size_t>(Q));
    double sig = 0.0, res = 0.0;
    // The beats this IF can hold unambiguously: complex [0, f_s); real (+-f_r around f_m, both
    // inside the analytic half band) (0, min(f_m, f_s/2 - f_m)).
    const double fmDet = e.fm_hz > 0.0 ? e.fm_hz : nominal_fm_hz[i];
    const double realHi = std::min(fmDet, 0.5 * fs - fmDet);
    if (params.real_if) {
      // Both tones sit at delta bins + -f_r: shift by -delta first so that they are symmetric.
      const cd rot = std::polar(1.0, -kTwoPi * delta * binHz / fs);
      for (int q = 0; q < Q; ++q) {
        cd z(1.0, 0.0);
        for (int n = 0; n < ns; ++n) {
          y[static_cast<size_t>(q)][static_cast<size_t>(n)] *= z;
          z *= rot;
        }
      }
      const double binR = fs / ns;
      if (!(realHi > 0.5 * binR)) {
        e.detected = false;
        e.out_of_range = true;
        continue;
      }
      const TwoTone tt = estimateToneReal(y, fs, 0.25 * binR, realHi, params, work);
      e.fr_hz = tt.f;
      e.range_m = radar.rangeOfBeat(e.fr_hz);
      for (int q = 0; q < Q; ++q) {
        const size_t sq = static_cast<size_t>(q);
        e.rx_phasor[sq] = tt.a[sq];
        sig += (std::norm(tt.a[sq]) + std::norm(tt.b[sq])) / Q;
        for (const cd& v : y[sq]) res += std::norm(v);
      }
      res = std::max(res - tt.fitted_energy, 0.0);
      // A peak at the edge of the window is a beat outside it (aliased or beyond the maximum range).
      if (tt.f >= realHi - 0.5 * binR) e.out_of_range = true;
    } else {
      const double fPeak = estimateTone(y, fs, params, work);
      e.fr_hz = fPeak - delta * binHz;
      e.range_m = radar.rangeOfBeat(e.fr_hz);
      // Per-sample SNR of the one period: the fitted tone's |A_q|^2 over the residual variance
      // (sum |y|^2 - N_s |A|^2 is the residual energy of the least-squares tone at f), all channels.
      for (int q = 0; q < Q; ++q) {
        const cd A = dtft(y[static_cast<size_t>(q)], fPeak, fs) / double(ns);
        e.rx_phasor[static_cast<size_t>(q)] = A;
        double ey = 0.0;
        for (const cd& v : y[static_cast<size_t>(q)]) ey += std::norm(v);
        sig += std::norm(A) / Q;
        res += std::max(ey - ns * std::norm(A), 0.0);
      }
      // The band is [-1.5, N_s - 1.5) bins: beats within half a bin below 0 are a tag at the radar
      // seen through noise; further below is the top of the band wrapped (no range).
      if (e.range_m < -0.5 * radar.rangeOfBeat(fs / ns)) e.out_of_range = true;
    }
    if (params.fm_baseline) {
      // Hawkeye Fig. 20's baseline: the tag's tone f_m + f_r minus the nominal f_m.
      e.fr_hz += e.fm_hz - nominal_fm_hz[i];
      e.range_m = radar.rangeOfBeat(e.fr_hz);
    }
    if (e.out_of_range) e.detected = false;
    const double sigma2 = std::max(res / (double(Q) * (ns - (params.real_if ? 4 : 2))), 1e-300);
    double snrPs = sig > 0.0 ? sig / sigma2 : 1e-30;  // per sample and channel
    if (!(std::isfinite(snrPs) && snrPs > 1e-30)) snrPs = sig > 0.0 ? 1e30 : 1e-30;
    const double snrLin = Q * ns * snrPs;                // the tone's integrated SNR, all channels
    e.snr_db = std::clamp(10.0 * std::log10(snrLin), -300.0, 300.0);
    e.crb_range_m = std::abs(radar.rangeOfBeat(toneFrequencyCrb(Q * snrPs, ns, fs)));
    {
      // Plain FMCW: the largest bin of one chirp's spectrum within +-2 bins of this tag's beat.
      const long long c = std::llround(e.fr_hz / (fs / ns));
      long long bestI = c;
      double bestP = -1;
      for (long long b = c - 2; b <= c + 2; ++b) {
        const double p = chirpPow[static_cast<size_t>(mod(b, ns))];
        if (p > bestP) {
          bestP = p;
          bestI = b;
        }
      }
      e.range_fft_m = radar.rangeOfBeat(double(bestI) * fs / ns);
    }

    // ---- windows of periods: f_r(t)
    auto windows = [&](int len) {
      std::vector<std::pair<int, int>> w;
      for (int p0 = 0; p0 + len <= N; p0 += len) w.push_back({p0, len});
      return w;
    };
    std::vector<std::pair<int, int>> trackW = params.update_periods > 0 ? windows(params.update_periods)
                                                                        : std::vector<std::pair<int, int>>{};
    std::vector<std::pair<int, int>> dispW = trackW.size() >= 3 ? trackW : windows(std::max(1, N / 8));
    auto windowTones = [&](const std::vector<std::pair<int, int>>& ws) {
      std::vector<double> f(ws.size());
      std::vector<std::vector<cd>> yw(static_cast<size_t>(Q), std::vector<cd>(static_cast<size_t>(ns)));
      std::vector<cd> Wj(static_cast<size_t>(2 * J + 1)), ramp(static_cast<size_t>(2 * J + 1));
      for (size_t w = 0; w < ws.size(); ++w) {
        const auto [p0, len] = ws[w];
        for (int j = -J; j <= J; ++j) {
          cd s(0, 0);
          const cd st = std::polar(1.0, kTwoPi * double(j) / N);
          cd z = std::polar(1.0, kTwoPi * double(j) * p0 / N);
          for (int p = 0; p < len; ++p) {
            s += z;
            z *= st;
          }
          Wj[static_cast<size_t>(j + J)] = s / (double(len) * double(L));
        }
        for (int q = 0; q < Q; ++q) {
          std::fill(yw[static_cast<size_t>(q)].begin(), yw[static_cast<size_t>(q)].end(), cd(0, 0));
          for (int j = -J; j <= J; ++j) {
            const std::vector<cd>& uj = u[static_cast<size_t>(j + kMaxBand)][static_cast<size_t>(q)];
            cd r = Wj[static_cast<size_t>(j + J)];
            const cd st = std::polar(1.0, kTwoPi * double(j) / double(L));
            for (int n = 0; n < ns; ++n) {
              yw[static_cast<size_t>(q)][static_cast<size_t>(n)] += r * uj[static_cast<size_t>(n)];
              r *= st;
            }
          }
        }
        if (params.real_if) {
          const cd rot = std::polar(1.0, -kTwoPi * delta * binHz / fs);
          for (auto& yq : yw) {
            cd z(1.0, 0.0);
            for (cd& v : yq) {
              v *= z;
              z *= rot;
            }
          }
          f[w] = estimateToneReal(yw, fs, 0.25 * fs / ns, realHi, params, work).f;
        } else {
          f[w] = estimateTone(yw, fs, params, work) - delta * binHz;
        }
      }
      return f;
    };
    if (dispW.size() >= 3) {
      const std::vector<double> fw = windowTones(dispW);
      double tm = 0, fmn = 0;
      const double nw = double(dispW.size());
      std::vector<double> t(dispW.size());
      for (size_t w = 0; w < dispW.size(); ++w) {
        t[w] = (dispW[w].first + 0.5 * dispW[w].second) * T;
        tm += t[w] / nw;
        fmn += fw[w] / nw;
      }
      double sxx = 0, sxy = 0;
      for (size_t w = 0; w < dispW.size(); ++w) {
        sxx += (t[w] - tm) * (t[w] - tm);
        sxy += (t[w] - tm) * (fw[w] - fmn);
      }
      const double slope = sxy / sxx;
      const double winSnrPs = Q * snrPs * double(dispW[0].second) / double(N);
      const double sigmaW = toneFrequencyCrb(std::max(winSnrPs, 1e-300), ns, fs);
      const double dur = double(N) * T;
      e.dispersion_hz = std::max(0.0, (std::abs(slope) - 4.0 * sigmaW / std::sqrt(sxx)) * dur);
      e.mobile = e.dispersion_hz >= params.mobile_dispersion_hz && e.dispersion_hz > 0.0;
      if (params.update_periods == 0 && e.mobile) trackW = dispW;
    }
    if (!trackW.empty()) {
      const std::vector<double> fw = windowTones(trackW);
      for (size_t w = 0; w < trackW.size(); ++w)
        e.track.push_back({(trackW[w].first + 0.5 * trackW[w].second) * T, radar.rangeOfBeat(fw[w])});
    }
  }
  return out;
}

}  // namespace tagforge::readout
