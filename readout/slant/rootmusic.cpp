#include "readout/slant/rootmusic.h"
#include "readout/hardware/fftw_lock.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

// Near-circle rooting (Rooting::NearCircle)
// -----------------------------------------
// Q(z) z^(M-1) = P(z) = sum_k a_k z^k, degree 2(M-1), conjugate self-reciprocal, so its roots
// pair as (z, 1/conj z) and exactly M-1 of them lie inside the unit circle (a pair on the circle
// counts once). We need only those with min_radius <= |z| <= 1:
//  1. |P| is sampled on a polar grid z = exp(s + j w) with w = 2 pi l / L and s in steps of
//     2 pi / L from log(min_radius) - 6 ds to + 2 ds (conformal, square cells): one FFT per circle.
//  2. |P| of an analytic function has no local minima except its zeros, so every discrete local
//     minimum of the grid (8 neighbours) is a root candidate; each is polished by damped Newton in
//     the complex plane (Horner), mirrored inside (1/conj z) if it converged outside, deduplicated.
//  3. Consistency: the argument principle on a grid circle r_c (min_radius, or the nearest grid circle below it
//     whose sampled phase steps are all < 0.7 pi, i.e. no root sits within ~ a cell of it) gives the number
//     N(r_c) of roots with |z| < r_c, hence (M-1) - N(r_c) roots in [r_c, 1]. If the polished
//     roots with |z| >= r_c are not exactly that many (two roots closer than ~ a grid cell merged
//     into one minimum, Newton went to a root already found, or no winding count was reliable),
//     the result is recomputed by Companion (the documented fallback; RootMusicResult cannot say
//     which path ran, rootMusicNearCircle() reports it).
// Missing roots are therefore never returned silently: either the count matches the argument
// principle or the reference rooting runs.

namespace tagforge::readout {

std::mutex& fftwPlannerMutex() {
  static std::mutex m;
  return m;
}

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

void checkCube(const IfCube& cube) {
  if (cube.samples < 3 || cube.channels < 1 || cube.chirps < 1)
    throw std::invalid_argument("IfCube: need samples >= 3, channels >= 1, chirps >= 1 (got samples=" +
                                std::to_string(cube.samples) + ", channels=" + std::to_string(cube.channels) +
                                ", chirps=" + std::to_string(cube.chirps) + ")");
  if (cube.data.size() != std::size_t(cube.samples) * std::size_t(cube.channels) * std::size_t(cube.chirps))
    throw std::invalid_argument("IfCube: data size " + std::to_string(cube.data.size()) +
                                " != samples * channels * chirps");
}

void checkOrder(const IfCube& cube, int order) {
  if (order < 2 || order > cube.samples - 1)
    throw std::invalid_argument("rootmusic: order (M) must be in 2 .. samples - 1 = " +
                                std::to_string(cube.samples - 1) + ", got " + std::to_string(order));
}

// Complex multiply without the C99 Annex G inf/nan recovery (__muldc3) that GCC emits for
// std::complex operator* without -ffast-math; operands here are always finite.
inline cd cmul(cd a, cd b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}

// Horner evaluation of P and P' (coefficients a[0..n], a[k] multiplies z^k).
inline void horner(const std::vector<cd>& a, cd z, cd& p, cd& dp) {
  const std::size_t n = a.size() - 1;
  p = a[n];
  dp = cd(0.0, 0.0);
  for (std::size_t k = n; k-- > 0;) {
    dp = cmul(dp, z) + p;
    p = cmul(p, z) + a[k];
  }
}

// Damped Newton from z0; returns the polished root (or the last iterate).
cd newtonPolish(const std::vector<cd>& a, cd z, int max_iter, double max_step) {
  for (int it = 0; it < max_iter; ++it) {
    cd p, dp;
    horner(a, z, p, dp);
    if (p == cd(0.0, 0.0)) break;
    if (dp == cd(0.0, 0.0)) break;
    cd step = p / dp;
    const double s = std::abs(step);
    if (s > max_step) step *= max_step / s;
    z -= step;
    if (s <= 4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(z))) break;
  }
  return z;
}

double wrapFreq(double f) {
  // into [-0.5, 0.5)
  f -= std::floor(f + 0.5);
  if (f >= 0.5) f -= 1.0;
  if (f < -0.5) f += 1.0;
  return f;
}

void sortClosestFirst(std::vector<cd>& roots) {
  std::sort(roots.begin(), roots.end(), [](const cd& x, const cd& y) {
    const double dx = 1.0 - std::abs(x), dy = 1.0 - std::abs(y);
    if (dx != dy) return dx < dy;
    return std::arg(x) < std::arg(y);
  });
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Autocorrelation
// ------------------------------------------------------------------------------------------------

// (R + J conj(R) J) / 2 in place: entries (i, j) and (M-1-i, M-1-j) become f and conj(f).
static void forwardBackward(Eigen::MatrixXcd& R) {
  const Eigen::Index M = R.rows();
  for (Eigen::Index j = 0; j < M; ++j)
    for (Eigen::Index i = 0; i < M; ++i) {
      const Eigen::Index i2 = M - 1 - i, j2 = M - 1 - j;
      const Eigen::Index lin = j * M + i, lin2 = j2 * M + i2;
      if (lin > lin2) continue;
      const cd f = 0.5 * (R(i, j) + std::conj(R(i2, j2)));
      R(i, j) = f;
      R(i2, j2) = std::conj(f);
    }
}

// Smallest n >= target of the form 2^a 3^b 5^c (sizes FFTW handles with its fast codelets).
static int fftSize(int target) {
  for (int n = std::max(target, 1);; ++n) {
    int m = n;
    for (int f : {2, 3, 5})
      while (m % f == 0) m /= f;
    if (m == 1) return n;
  }
}

// R(0, j), j < M (unnormalised sums over all sequences), see autocorrelation().
static void firstRowByFft(const IfCube& cube, int M, Eigen::MatrixXcd& R) {
  const int N = cube.samples;
  const int K = N - M + 1;
  const int S = cube.sequences();
  const int nfft = fftSize(N + M - 1);
  const std::size_t nf = std::size_t(nfft);
  fftw_complex* buf = fftw_alloc_complex(nf);
  if (!buf) throw std::bad_alloc();
  fftw_plan fwd, inv;
  {
    std::lock_guard<std::mutex> lock(fftwPlannerMutex());
    fwd = fftw_plan_dft_1d(nfft, buf, buf, FFTW_FORWARD, FFTW_ESTIMATE);
    inv = fftw_plan_dft_1d(nfft, buf, buf, FFTW_BACKWARD, FFTW_ESTIMATE);
  }
  cd* b = reinterpret_cast<cd*>(buf);
  std::vector<double> power(nf, 0.0);
  // Tail sums t(j) in real arithmetic (no __muldc3).
  std::vector<double> tail_re(std::size_t(M), 0.0), tail_im(std::size_t(M), 0.0);
  for (int s = 0; s < S; ++s) {
    const cd* x = cube.data.data() + std::size_t(s) * std::size_t(N);
    std::copy(x, x + N, b);
    std::fill(b + N, b + nfft, cd(0.0, 0.0));
    fftw_execute(fwd);
    for (std::size_t f = 0; f < nf; ++f) power[f] += b[f].real() * b[f].real() + b[f].imag() * b[f].imag();
    for (int j = 0; j + 1 < M; ++j) {
      double re = 0.0, im = 0.0;
      for (int k = K; k + j < N; ++k) {
        // x[k] conj(x[k + j])
        const cd u = x[k], v = x[k + j];
        re += u.real() * v.real() + u.imag() * v.imag();
        im += u.imag() * v.real() - u.real() * v.imag();
      }
      tail_re[std::size_t(j)] += re;
      tail_im[std::size_t(j)] += im;
    }
  }
  for (std::size_t f = 0; f < nf; ++f) b[f] = cd(power[f], 0.0);
  fftw_execute(inv);  // b[j] = nfft sum_s sum_k x_s[k + j] conj(x_s[k]) = nfft conj(c(j))
  {
    std::lock_guard<std::mutex> lock(fftwPlannerMutex());
    fftw_destroy_plan(fwd);
    fftw_destroy_plan(inv);
  }
  const double scale = 1.0 / double(nfft);
  for (int j = 0; j < M; ++j)
    R(0, j) = cd(b[j].real() * scale - tail_re[std::size_t(j)], -b[j].imag() * scale - tail_im[std::size_t(j)]);
  fftw_free(buf);
}

Eigen::MatrixXcd autocorrelation(const IfCube& cube, int order, bool forward_backward) {
  checkCube(cube);
  checkOrder(cube, order);
  const int M = order;
  const int N = cube.samples;
  const int K = N - M + 1;
  const int S = cube.sequences();
  using Eigen::Index;

  // First row R(0, j) = sum_s sum_{k<K} x_s[k] conj(x_s[k + j]) = c(j) - t(j): the full lag-j
  // autocorrelation c(j) = sum_s sum_{k <= N-1-j} x_s[k] conj(x_s[k + j]) from the power spectrum
  // summed over the sequences (one FFT per sequence, one inverse FFT, no circular wrap for
  // nfft >= N + M - 1), minus the tail t(j) = sum_s sum_{k=K}^{N-1-j} x_s[k] conj(x_s[k + j])
  // (M - 1 - j terms per sequence). O(S (nfft log nfft + M^2)) instead of O(S M K) directly.
  Eigen::MatrixXcd R = Eigen::MatrixXcd::Zero(M, M);
  firstRowByFft(cube, M, R);
  // Correction D = T T^H - H H^H with H(i, s) = x_s[i], T(i, s) = x_s[i + K], i < M - 1, so that
  // R(i + 1, j + 1) = R(i, j) + D(i, j) (one window slide along each diagonal).
  // Stored transposed (S x (M-1)) so that the S values of one row index are contiguous.
  Eigen::MatrixXcd Ht(S, M - 1), Tt(S, M - 1);
  for (int s = 0; s < S; ++s) {
    const cd* x = cube.data.data() + std::size_t(s) * std::size_t(N);
    Ht.row(s) = Eigen::Map<const Eigen::RowVectorXcd>(x, M - 1);
    Tt.row(s) = Eigen::Map<const Eigen::RowVectorXcd>(x + K, M - 1);
  }
  // Only the upper triangle of D is needed; explicit real arithmetic (tiny inner dimension S, and
  // no OpenMP-parallel GEMM inside this engine).
  for (Index j = 1; j < M; ++j) {
    const cd* tj = Tt.data() + (j - 1) * S;
    const cd* hj = Ht.data() + (j - 1) * S;
    for (Index i = 1; i <= j; ++i) {
      const cd* ti = Tt.data() + (i - 1) * S;
      const cd* hi = Ht.data() + (i - 1) * S;
      double re = 0.0, im = 0.0;
      for (int s = 0; s < S; ++s) {
        // ti * conj(tj) - hi * conj(hj)
        re += ti[s].real() * tj[s].real() + ti[s].imag() * tj[s].imag() - hi[s].real() * hj[s].real() -
              hi[s].imag() * hj[s].imag();
        im += ti[s].imag() * tj[s].real() - ti[s].real() * tj[s].imag() - hi[s].imag() * hj[s].real() +
              hi[s].real() * hj[s].imag();
      }
      R(i, j) = R(i - 1, j - 1) + cd(re, im);
    }
  }
  for (Index j = 0; j < M; ++j) {
    R(j, j) = cd(R(j, j).real(), 0.0);
    for (Index i = j + 1; i < M; ++i) R(i, j) = std::conj(R(j, i));
  }
  R /= double(S) * double(K);
  if (forward_backward) forwardBackward(R);
  return R;
}

Eigen::MatrixXcd autocorrelationDirect(const IfCube& cube, int order, bool forward_backward) {
  checkCube(cube);
  checkOrder(cube, order);
  const int M = order;
  const int N = cube.samples;
  const int K = N - M + 1;
  const int S = cube.sequences();
  // Stacked Hankel matrix X (M x S K): column (s, k) is the window x_s[k .. k + M - 1].
  Eigen::MatrixXcd X(M, Eigen::Index(S) * K);
  for (int s = 0; s < S; ++s) {
    const cd* x = cube.data.data() + std::size_t(s) * std::size_t(N);
    for (int k = 0; k < K; ++k) X.col(Eigen::Index(s) * K + k) = Eigen::Map<const Eigen::VectorXcd>(x + k, M);
  }
  Eigen::MatrixXcd R = Eigen::MatrixXcd::Zero(M, M);
  R.selfadjointView<Eigen::Lower>().rankUpdate(X, 1.0 / (double(S) * double(K)));
  R.triangularView<Eigen::StrictlyUpper>() = R.adjoint();
  if (forward_backward) forwardBackward(R);
  return R;
}

// ------------------------------------------------------------------------------------------------
// Subspace size
// ------------------------------------------------------------------------------------------------

int subspaceSize(const Eigen::VectorXd& eigenvalues_desc, int snapshots, SubspaceRule rule, int max_size) {
  const int M = int(eigenvalues_desc.size());
  if (M < 2) throw std::invalid_argument("subspaceSize: need at least 2 eigenvalues, got " + std::to_string(M));
  if (snapshots < 1) throw std::invalid_argument("subspaceSize: snapshots must be >= 1, got " + std::to_string(snapshots));
  if (rule == SubspaceRule::Fixed)
    throw std::invalid_argument("subspaceSize: rule must be Mdl or Aic (Fixed has no criterion)");
  if (max_size < 0 || max_size > M - 1)
    throw std::invalid_argument("subspaceSize: max_size must be in 0 .. " + std::to_string(M - 1) + ", got " +
                                std::to_string(max_size));
  const double lmax = std::max(eigenvalues_desc(0), 0.0);
  const double floor_v = std::max(lmax * 1e-300, std::numeric_limits<double>::min());
  const std::size_t Mz = static_cast<std::size_t>(M);
  std::vector<double> lam(Mz), loglam(Mz);
  for (int i = 0; i < M; ++i) {
    lam[std::size_t(i)] = std::max(eigenvalues_desc(i), floor_v);
    loglam[std::size_t(i)] = std::log(lam[std::size_t(i)]);
  }
  // Suffix sums for O(M) evaluation.
  std::vector<double> sum(Mz + 1, 0.0), sumlog(Mz + 1, 0.0);
  for (int i = M - 1; i >= 0; --i) {
    sum[std::size_t(i)] = sum[std::size_t(i) + 1] + lam[std::size_t(i)];
    sumlog[std::size_t(i)] = sumlog[std::size_t(i) + 1] + loglam[std::size_t(i)];
  }
  const double Ns = double(snapshots);
  int best = 0;
  double best_v = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= max_size; ++k) {
    const double m = double(M - k);
    const double log_arith = std::log(sum[std::size_t(k)] / m);
    const double log_geo = sumlog[std::size_t(k)] / m;
    const double L = Ns * m * std::max(log_arith - log_geo, 0.0);
    const double free_params = double(k) * (2.0 * M - k);
    const double v = rule == SubspaceRule::Mdl ? L + 0.5 * free_params * std::log(Ns) : 2.0 * L + 2.0 * free_params;
    if (v < best_v) {
      best_v = v;
      best = k;
    }
  }
  return best;
}

// ------------------------------------------------------------------------------------------------
// Polynomial and rooting
// ------------------------------------------------------------------------------------------------

std::vector<cd> noisePolynomial(const Eigen::MatrixXcd& eigenvectors_asc, int signal_size) {
  const Eigen::Index M = eigenvectors_asc.rows();
  const Eigen::Index p = signal_size;
  // q_d = sum_{j - i = d} C(i, j), C = E_n E_n^H = I - E_s E_s^H.
  std::vector<cd> q(std::size_t(M), cd(0.0, 0.0));
  if (p <= M - p) {
    const auto Es = eigenvectors_asc.rightCols(p);
    for (Eigen::Index d = 0; d < M; ++d) {
      cd acc(0.0, 0.0);
      for (Eigen::Index m = 0; m < p; ++m)
        acc += Es.col(m).segment(d, M - d).dot(Es.col(m).head(M - d));  // sum_i e[i] conj(e[i+d])
      q[std::size_t(d)] = -acc;
    }
    q[0] += cd(double(M), 0.0);
  } else {
    const auto En = eigenvectors_asc.leftCols(M - p);
    for (Eigen::Index d = 0; d < M; ++d) {
      cd acc(0.0, 0.0);
      for (Eigen::Index m = 0; m < M - p; ++m) acc += En.col(m).segment(d, M - d).dot(En.col(m).head(M - d));
      q[std::size_t(d)] = acc;
    }
  }
  q[0] = cd(q[0].real(), 0.0);
  // a_{M-1+d} = q_d, a_{M-1-d} = conj(q_d).
  std::vector<cd> a(std::size_t(2 * M - 1));
  for (Eigen::Index d = 0; d < M; ++d) {
    a[std::size_t(M - 1 + d)] = q[std::size_t(d)];
    a[std::size_t(M - 1 - d)] = std::conj(q[std::size_t(d)]);
  }
  return a;
}

std::vector<cd> companionRoots(const std::vector<cd>& a_in, double min_radius) {
  std::vector<cd> a = a_in;
  double amax = 0.0;
  for (const cd& c : a) amax = std::max(amax, std::abs(c));
  while (a.size() > 1 && std::abs(a.back()) <= 1e-300 + 1e-15 * amax) a.pop_back();
  const Eigen::Index n = Eigen::Index(a.size()) - 1;
  std::vector<cd> out;
  if (n < 1) return out;
  Eigen::MatrixXcd Cm = Eigen::MatrixXcd::Zero(n, n);
  for (Eigen::Index k = 0; k < n; ++k) Cm(0, k) = -a[std::size_t(n - 1 - k)] / a[std::size_t(n)];
  for (Eigen::Index k = 1; k < n; ++k) Cm(k, k - 1) = 1.0;
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(Cm, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("rootmusic: companion eigen-solver failed");
  for (Eigen::Index k = 0; k < n; ++k) {
    const cd z = es.eigenvalues()(k);
    const double r = std::abs(z);
    if (r <= 1.0 && r >= min_radius) out.push_back(z);
  }
  sortClosestFirst(out);
  return out;
}

std::vector<cd> nearCircleRoots(const std::vector<cd>& a, double min_radius, bool* fell_back) {
  if (fell_back) *fell_back = false;
  const int deg = int(a.size()) - 1;
  const int inside_total = deg / 2;  // M - 1
  int L = 256;
  while (L < 8 * deg) L *= 2;
  const double ds = kTwoPi / double(L);
  const double s_min = std::log(min_radius);
  // Rows: s_i = s_min + (i - 3) ds, i = 0 .. rows - 1, up to s >= 2 ds.
  const int below = 6;
  const int above = int(std::ceil(-s_min / ds)) + 2;
  const int rows = below + above + 1;
  const int row_min = below;  // s == s_min

  fftw_complex* buf = fftw_alloc_complex(std::size_t(rows) * std::size_t(L));
  if (!buf) throw std::bad_alloc();
  fftw_plan plan;
  {
    std::lock_guard<std::mutex> lock(fftwPlannerMutex());
    int n[1] = {L};
    plan = fftw_plan_many_dft(1, n, rows, buf, nullptr, 1, L, buf, nullptr, 1, L, FFTW_BACKWARD, FFTW_ESTIMATE);
  }
  cd* B = reinterpret_cast<cd*>(buf);
  for (int i = 0; i < rows; ++i) {
    const double r = std::exp(s_min + double(i - below) * ds);
    cd* row = B + std::size_t(i) * std::size_t(L);
    std::fill(row, row + L, cd(0.0, 0.0));
    double rk = 1.0;
    for (int k = 0; k <= deg; ++k) {
      row[k % L] += a[std::size_t(k)] * rk;
      rk *= r;
    }
  }
  fftw_execute(plan);
  {
    std::lock_guard<std::mutex> lock(fftwPlannerMutex());
    fftw_destroy_plan(plan);
  }

  // Winding numbers (argument principle) on rows row_min and row_min - 1.
  auto winding = [&](int i, bool& reliable) {
    const cd* row = B + std::size_t(i) * std::size_t(L);
    double total = 0.0, maxd = 0.0;
    reliable = true;
    for (int l = 0; l < L; ++l) {
      const cd u = row[l], v = row[(l + 1) % L];
      if (u == cd(0.0, 0.0) || v == cd(0.0, 0.0)) {
        reliable = false;
        return 0;
      }
      const double d = std::arg(cmul(v, std::conj(u)));
      total += d;
      maxd = std::max(maxd, std::abs(d));
    }
    if (maxd > 0.7 * std::numbers::pi) reliable = false;
    return int(std::lround(total / kTwoPi));
  };

  std::vector<double> mag(std::size_t(rows) * std::size_t(L));
  for (std::size_t i = 0; i < mag.size(); ++i) mag[i] = std::norm(B[i]);
  std::vector<cd> candidates;
  for (int i = 1; i + 1 < rows; ++i) {
    for (int l = 0; l < L; ++l) {
      const double v = mag[std::size_t(i) * std::size_t(L) + std::size_t(l)];
      bool is_min = true;
      for (int di = -1; di <= 1 && is_min; ++di)
        for (int dl = -1; dl <= 1; ++dl) {
          if (di == 0 && dl == 0) continue;
          const int ll = (l + dl + L) % L;
          const double w = mag[std::size_t(i + di) * std::size_t(L) + std::size_t(ll)];
          // Strict on one side, non-strict on the other, so a plateau yields one candidate.
          const bool later = di > 0 || (di == 0 && dl > 0);
          if (later ? w < v : w <= v) {
            is_min = false;
            break;
          }
        }
      if (is_min)
        candidates.push_back(std::polar(std::exp(s_min + double(i - below) * ds), kTwoPi * double(l) / double(L)));
    }
  }

  // Counting circle: min_radius, else the nearest row below it with an unambiguous winding count
  // (rows >= 2, so that every root above it has its grid minimum on a searched row).
  int count_row = -1, inside_count = 0;
  for (int i = row_min; i >= 2 && count_row < 0; --i) {
    bool rel = false;
    const int n = winding(i, rel);
    if (rel) {
      count_row = i;
      inside_count = n;
    }
  }
  fftw_free(buf);

  std::vector<cd> found;
  found.reserve(candidates.size());
  for (const cd& c : candidates) {
    cd z = newtonPolish(a, c, 80, 4.0 * ds);
    if (!std::isfinite(z.real()) || !std::isfinite(z.imag())) continue;
    if (std::abs(z) > 1.0) z = newtonPolish(a, 1.0 / std::conj(z), 20, 4.0 * ds);
    if (std::abs(z) > 1.0) z /= std::abs(z) * std::abs(z);  // on-circle pair: keep it on the inside
    found.push_back(z);
  }
  // Deduplicate.
  std::sort(found.begin(), found.end(), [](const cd& x, const cd& y) { return std::arg(x) < std::arg(y); });
  std::vector<cd> uniq;
  for (const cd& z : found) {
    bool dup = false;
    for (auto it = uniq.rbegin(); it != uniq.rend(); ++it) {
      if (std::abs(std::arg(z) - std::arg(*it)) > 1e-3) break;
      if (std::abs(z - *it) < 1e-6) {
        dup = true;
        break;
      }
    }
    if (!dup && !uniq.empty() && std::abs(z - uniq.front()) < 1e-6) dup = true;  // arg wrap at -pi
    if (!dup) uniq.push_back(z);
  }

  bool consistent = false;
  if (count_row >= 0) {
    const double rc = count_row == row_min ? min_radius : std::exp(s_min + double(count_row - below) * ds);
    const int expected = inside_total - inside_count;
    int have = 0;
    for (const cd& z : uniq)
      if (std::abs(z) >= rc) ++have;
    consistent = have == expected;
  }
  if (!consistent) {
    if (fell_back) *fell_back = true;
    return companionRoots(a, min_radius);
  }
  std::vector<cd> out;
  for (const cd& z : uniq)
    if (std::abs(z) >= min_radius) out.push_back(z);
  sortClosestFirst(out);
  return out;
}

// Tridiagonal LU with partial pivoting (as LAPACK dgttrf/dgtts2) of T - sigma I, solved in place.
namespace {
struct TridiagLu {
  std::vector<double> d, du, du2, dl;
  std::vector<char> swapped;
  TridiagLu(const Eigen::VectorXd& diag, const Eigen::VectorXd& sub, double sigma, double tiny) {
    const std::size_t n = std::size_t(diag.size());
    d.resize(n);
    du.assign(n, 0.0);
    du2.assign(n, 0.0);
    dl.assign(n, 0.0);
    swapped.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) d[i] = diag(Eigen::Index(i)) - sigma;
    for (std::size_t i = 0; i + 1 < n; ++i) du[i] = dl[i] = sub(Eigen::Index(i));
    for (std::size_t i = 0; i + 1 < n; ++i) {
      if (std::abs(d[i]) >= std::abs(dl[i])) {
        if (d[i] == 0.0) d[i] = tiny;
        const double f = dl[i] / d[i];
        dl[i] = f;
        d[i + 1] -= f * du[i];
      } else {
        const double f = d[i] / dl[i];
        d[i] = dl[i];
        dl[i] = f;
        const double t = du[i];
        du[i] = d[i + 1];
        d[i + 1] = t - f * d[i + 1];
        if (i + 2 < n) {
          du2[i] = du[i + 1];
          du[i + 1] = -f * du[i + 1];
        }
        swapped[i] = 1;
      }
    }
    if (d[n - 1] == 0.0) d[n - 1] = tiny;
    for (double& v : d)
      if (std::abs(v) < tiny) v = v < 0.0 ? -tiny : tiny;
  }
  void solve(Eigen::VectorXd& x) const {
    const std::size_t n = d.size();
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const Eigen::Index k = Eigen::Index(i);
      if (!swapped[i]) {
        x(k + 1) -= dl[i] * x(k);
      } else {
        const double t = x(k);
        x(k) = x(k + 1);
        x(k + 1) = t - dl[i] * x(k);
      }
    }
    for (std::size_t i = n; i-- > 0;) {
      const Eigen::Index k = Eigen::Index(i);
      double v = x(k);
      if (i + 1 < n) v -= du[i] * x(k + 1);
      if (i + 2 < n) v -= du2[i] * x(k + 2);
      x(k) = v / d[i];
    }
  }
};
}  // namespace

// Eigenvectors of R for the p largest eigenvalues as an M x p matrix in ascending order, or all M
// eigenvectors (ascending) from the full solver (both are layouts noisePolynomial() accepts). When p <= M / 4: inverse
// iteration on T (3 sweeps, each vector orthogonalised against the ones already found, which keeps
// clustered signal eigenvalues correct), back-transformed by Q; the residual ||T y - lambda y|| is
// checked and the full Hermitian eigen-solver is used if it is not at rounding level (and always
// when p > M / 4).
static Eigen::MatrixXcd subspaceBasis(const Eigen::Tridiagonalization<Eigen::MatrixXcd>& tri, const Eigen::VectorXd& diag,
                               const Eigen::VectorXd& sub, const Eigen::VectorXd& eig_desc, const Eigen::MatrixXcd& R,
                               int p) {
  const Eigen::Index M = diag.size();
  if (4 * p <= M) {
    const double tnorm = std::max(std::abs(eig_desc(0)), std::abs(eig_desc(M - 1)));
    const double eps = std::numeric_limits<double>::epsilon();
    const double tiny = std::max(eps * tnorm, std::numeric_limits<double>::min());
    Eigen::MatrixXd Y(M, p);
    bool ok = tnorm > 0.0;
    for (int j = 0; j < p && ok; ++j) {
      const double lam = eig_desc(j);
      const TridiagLu lu(diag, sub, lam, tiny);
      Eigen::VectorXd y(M);
      for (Eigen::Index i = 0; i < M; ++i) y(i) = 1.0 + 0.5 * std::sin(0.7 * double(i + 1) * double(j + 1) + 0.3);
      for (int sweep = 0; sweep < 3; ++sweep) {
        lu.solve(y);
        for (int q = 0; q < j; ++q) y -= Y.col(q).dot(y) * Y.col(q);
        const double nrm = y.norm();
        if (!(nrm > 0.0) || !std::isfinite(nrm)) {
          ok = false;
          break;
        }
        y /= nrm;
      }
      if (!ok) break;
      // Residual of T y - lam y.
      double res2 = 0.0;
      for (Eigen::Index i = 0; i < M; ++i) {
        double v = (diag(i) - lam) * y(i);
        if (i > 0) v += sub(i - 1) * y(i - 1);
        if (i + 1 < M) v += sub(i) * y(i + 1);
        res2 += v * v;
      }
      if (std::sqrt(res2) > 1e3 * double(M) * eps * tnorm) ok = false;
      Y.col(j) = y;
    }
    if (ok) {
      // Ascending order: column p-1-j holds eigenvalue j (descending).
      Eigen::MatrixXcd Yc(M, p);
      for (int j = 0; j < p; ++j) Yc.col(p - 1 - j) = Y.col(j).cast<cd>();
      tri.matrixQ().applyThisOnTheLeft(Yc);
      return Yc;
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(R, Eigen::ComputeEigenvectors);
  if (es.info() != Eigen::Success) throw std::runtime_error("rootMusic: eigen-decomposition failed");
  return es.eigenvectors();
}

static void validateParams(const RootMusicParams& params, int M) {
  if (params.subspace == SubspaceRule::Fixed && (params.signal_size < 1 || params.signal_size > M - 1))
    throw std::invalid_argument("rootmusic: signal_size must be in 1 .. order - 1 = " + std::to_string(M - 1) +
                                " with subspace \"fixed\", got " + std::to_string(params.signal_size));
  if (params.max_signal_size < 0 || params.max_signal_size > M - 1)
    throw std::invalid_argument("rootmusic: max_signal_size must be 0 (order/2) or in 1 .. order - 1 = " +
                                std::to_string(M - 1) + ", got " + std::to_string(params.max_signal_size));
  if (!(params.min_radius > 0.0 && params.min_radius <= 1.0))
    throw std::invalid_argument("rootmusic: min_radius must be in (0, 1], got " + std::to_string(params.min_radius));
}

RootMusicResult rootMusic(const Eigen::MatrixXcd& R, int snapshots, const RootMusicParams& params) {
  const int M = int(R.rows());
  if (R.cols() != R.rows() || M < 2)
    throw std::invalid_argument("rootMusic: R must be square with order >= 2, got " + std::to_string(R.rows()) +
                                " x " + std::to_string(R.cols()));
  if (params.order != M)
    throw std::invalid_argument("rootMusic: order must equal the size of R (" + std::to_string(M) + "), got " +
                                std::to_string(params.order));
  validateParams(params, M);
  if (snapshots < 1) throw std::invalid_argument("rootMusic: snapshots must be >= 1, got " + std::to_string(snapshots));

  // Eigenvalues: Householder tridiagonalisation R = Q T Q^H (T real) and implicit QR on T.
  const Eigen::Tridiagonalization<Eigen::MatrixXcd> tri(R);
  const Eigen::VectorXd diag = tri.diagonal();
  const Eigen::VectorXd sub = tri.subDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> tes;
  tes.computeFromTridiagonal(diag, sub, Eigen::EigenvaluesOnly);
  if (tes.info() != Eigen::Success) throw std::runtime_error("rootMusic: tridiagonal QR failed");
  RootMusicResult res;
  res.eigenvalues = tes.eigenvalues().reverse();
  const int cap = params.max_signal_size > 0 ? params.max_signal_size : std::max(1, M / 2);
  res.signal_size = params.subspace == SubspaceRule::Fixed
                        ? params.signal_size
                        : subspaceSize(res.eigenvalues, snapshots, params.subspace, std::min(cap, M - 1));
  if (res.signal_size == 0) return res;
  const std::vector<cd> a = noisePolynomial(subspaceBasis(tri, diag, sub, res.eigenvalues, R, res.signal_size),
                                            res.signal_size);
  res.roots = params.rooting == Rooting::Companion ? companionRoots(a, params.min_radius)
                                                    : nearCircleRoots(a, params.min_radius, nullptr);
  // Root-MUSIC keeps the p roots closest to the unit circle (the rest belong to the noise subspace).
  // With keep_noise_roots the others stay too (MilliSign's point cloud, whose noise roots give mu0).
  if (!params.keep_noise_roots && res.roots.size() > std::size_t(res.signal_size))
    res.roots.resize(std::size_t(res.signal_size));
  return res;
}

// ------------------------------------------------------------------------------------------------
// Amplitudes
// ------------------------------------------------------------------------------------------------

std::vector<SpectralPoint> fitAmplitudes(const IfCube& cube, const std::vector<cd>& roots, int chirps_used) {
  checkCube(cube);
  if (chirps_used < 1 || chirps_used > cube.chirps)
    throw std::invalid_argument("fitAmplitudes: chirps_used must be in 1 .. chirps = " + std::to_string(cube.chirps) +
                                ", got " + std::to_string(chirps_used));
  const Eigen::Index N = cube.samples;
  const Eigen::Index p = Eigen::Index(roots.size());
  if (p > N)
    throw std::invalid_argument("fitAmplitudes: more roots (" + std::to_string(p) + ") than samples (" +
                                std::to_string(N) + ")");
  std::vector<SpectralPoint> out;
  if (p == 0) return out;
  Eigen::MatrixXcd V(N, p);
  for (Eigen::Index m = 0; m < p; ++m) {
    const double th = std::arg(roots[std::size_t(m)]);
    for (Eigen::Index n = 0; n < N; ++n) V(n, m) = std::polar(1.0, th * double(n));
  }
  const Eigen::Index cols = Eigen::Index(chirps_used) * cube.channels;
  Eigen::Map<const Eigen::MatrixXcd> X(cube.data.data(), N, cols);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXcd> qr(V);
  const Eigen::MatrixXcd A = qr.solve(X);  // p x cols
  out.resize(std::size_t(p));
  for (Eigen::Index m = 0; m < p; ++m) {
    SpectralPoint& sp = out[std::size_t(m)];
    const cd z = roots[std::size_t(m)];
    sp.freq = wrapFreq(std::arg(z) / kTwoPi);
    sp.radius = std::abs(z);
    sp.amplitude = A.row(m).transpose();
  }
  return out;
}

std::vector<SpectralPoint> rootMusicPoints(const IfCube& cube, const RootMusicParams& params, RootMusicResult* detail) {
  checkCube(cube);
  checkOrder(cube, params.order);
  validateParams(params, params.order);
  if (params.chirps_used < 1 || params.chirps_used > cube.chirps)
    throw std::invalid_argument("rootmusic: chirps_used must be in 1 .. chirps = " + std::to_string(cube.chirps) +
                                ", got " + std::to_string(params.chirps_used));
  const Eigen::MatrixXcd R = autocorrelation(cube, params.order, params.forward_backward);
  const int snapshots = cube.sequences() * (cube.samples - params.order + 1);
  RootMusicResult res = rootMusic(R, snapshots, params);
  std::vector<SpectralPoint> pts = fitAmplitudes(cube, res.roots, params.chirps_used);
  if (detail) *detail = std::move(res);
  return pts;
}

}  // namespace tagforge::readout
