#pragma once
// Root-MUSIC over an FMCW frame (MilliSign Sec. 6, Eq. 13-15).
//
// | key (JSON)        | field            | unit | default | valid range                      |
// |-------------------|------------------|------|---------|----------------------------------|
// | order             | order            | -    | 100     | 2 .. samples - 1 (M)             |
// | forward_backward  | forward_backward | -    | true    | bool                             |
// | subspace          | subspace         | -    | "mdl"   | "mdl" | "aic" | "fixed"          |
// | signal_size       | signal_size      | -    | 0       | 1 .. order - 1 (with "fixed")    |
// | max_signal_size   | max_signal_size  | -    | order/2 | 1 .. order - 1 (caps MDL/AIC)    |
// | min_radius        | min_radius       | -    | 0.9     | (0, 1]: roots kept have |z| >= it|
// | rooting           | rooting          | -    | "near_circle" | "near_circle" | "companion" |
// | chirps_used       | chirps_used      | -    | 1       | 1 .. chirps (amplitude LS columns) |
// | keep_noise_roots  | keep_noise_roots | -    | false   | bool: return every root with |z| >= min_radius, not only the p closest |
//
// R = (1/S) sum over sequences s (every channel and chirp) of the M x M sample autocorrelation of
// the sliding windows of s (Eq. 15), optionally forward-backward averaged; its noise subspace E_n
// (M - p eigenvectors, p from MDL/AIC or fixed) gives Q(z) = p^H(1/z) E_n E_n^H p(z) (Eq. 13), a
// polynomial of degree 2(M-1) whose roots come in pairs (z, 1/z*). The roots inside the unit
// circle with |z| >= min_radius are returned, closest to the circle first. "companion" roots the
// whole polynomial (eigenvalues of its companion matrix, the reference); "near_circle" finds only
// the roots near the unit circle (see rootmusic.cpp) and must agree with it there.
#include <complex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "readout/if_cube.h"
#include "readout/spectral.h"

namespace tagforge::readout {

enum class SubspaceRule { Mdl, Aic, Fixed };
enum class Rooting { NearCircle, Companion };

struct RootMusicParams {
  int order = 100;
  bool forward_backward = true;
  SubspaceRule subspace = SubspaceRule::Mdl;
  int signal_size = 0;       // with Fixed
  int max_signal_size = 0;   // 0: order / 2
  double min_radius = 0.9;
  Rooting rooting = Rooting::NearCircle;
  int chirps_used = 1;
  bool keep_noise_roots = false;  // also return the noise-subspace roots with |z| >= min_radius
};

// Eq. 15: the averaged M x M autocorrelation over every (channel, chirp) sequence of the cube,
// R(i, j) = (1/(S K)) sum_s sum_{k=0}^{K-1} x_s[k + i] conj(x_s[k + j]), K = samples - M + 1,
// then (R + J conj(R) J) / 2 if forward_backward.
Eigen::MatrixXcd autocorrelation(const IfCube& cube, int order, bool forward_backward);

// Signal-subspace size from the eigenvalues (descending) by MDL or AIC (Wax & Kailath 1985) for
// `snapshots` snapshots, capped at max_size.
int subspaceSize(const Eigen::VectorXd& eigenvalues_desc, int snapshots, SubspaceRule rule, int max_size);

struct RootMusicResult {
  // Inside the unit circle, |z| >= min_radius, closest first: the (at most) p roots of Q closest
  // to the unit circle (Root-MUSIC's estimate; the other roots with |z| >= min_radius are dropped).
  std::vector<std::complex<double>> roots;
  int signal_size = 0;                      // p
  Eigen::VectorXd eigenvalues;              // of R, descending
};

// Roots of Q(z) for a given autocorrelation matrix.
RootMusicResult rootMusic(const Eigen::MatrixXcd& R, int snapshots, const RootMusicParams& params);

// Joint least-squares complex amplitudes: for each column c (chirp k < chirps_used, channel l),
// x_c[n] ~ sum_m a_m[c] w_m^n with w_m = z_m / |z_m| (the roots projected onto the unit circle),
// one Vandermonde factorisation shared by every column.
std::vector<SpectralPoint> fitAmplitudes(const IfCube& cube, const std::vector<std::complex<double>>& roots,
                                         int chirps_used);

// The whole engine: autocorrelation, roots, amplitudes.
std::vector<SpectralPoint> rootMusicPoints(const IfCube& cube, const RootMusicParams& params,
                                           RootMusicResult* detail = nullptr);

// --- Stages, exposed for tests and benchmarks ---------------------------------------------------

// Reference for autocorrelation(): the stacked Hankel matrix X (M x S K) and R = X X^H / (S K) by
// a self-adjoint rank update (O(M^2 S K); autocorrelation() is O(M K S + M^2 S)).
Eigen::MatrixXcd autocorrelationDirect(const IfCube& cube, int order, bool forward_backward);

// Coefficients a[0 .. 2(M-1)] of P(z) = z^(M-1) Q(z) (a[k] multiplies z^k) from the eigenvectors of
// R in ascending eigenvalue order (columns: all M, or only the p signal ones when p <= M / 2) and
// the signal-subspace size p: a[M-1+d] = q_d, the sum
// of the d-th diagonal of E_n E_n^H, a[M-1-d] = conj(q_d).
std::vector<std::complex<double>> noisePolynomial(const Eigen::MatrixXcd& eigenvectors_asc, int signal_size);

// Roots of P with min_radius <= |z| <= 1, closest to the circle first: all roots from the
// companion matrix (reference) ...
std::vector<std::complex<double>> companionRoots(const std::vector<std::complex<double>>& a, double min_radius);
// ... or only those near the circle (see rootmusic.cpp); *fell_back is set when the
// argument-principle count check failed and the companion result was returned instead.
std::vector<std::complex<double>> nearCircleRoots(const std::vector<std::complex<double>>& a, double min_radius,
                                                  bool* fell_back = nullptr);

}  // namespace tagforge::readout
