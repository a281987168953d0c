// Localization from ranges (multilateration) and from range + angle of arrival.
//
// multilaterate(): Levenberg-Marquardt on the weighted residuals e_i = (|x - p_i| - r_i) / sigma_i,
// Jacobian rows J_i = (x - p_i)^T / (|x - p_i| sigma_i), Marquardt scaling (A + mu diag(A)) with
// Nielsen's damping update (mu *= max(1/3, 1 - (2 rho - 1)^3) on success, mu *= nu, nu *= 2 on
// failure). Stops on a small gradient (|g|_inf <= 1e-12 sqrt(max diag A) max(1, |e|)), a small step
// (|h| <= 1e-12 (|x| + 1e-12)), or after 100 iterations (not converged).
//
// Mirror ambiguity. When the anchors span only a (d-1)-dimensional affine subspace (always so for
// exactly d anchors: the line through 2 anchors in 2-D, the plane through 3 in 3-D; also e.g. several
// radars on one wall) the cost is symmetric under reflection across it and has a mirror minimum.
// The half-space of the initial guess is kept: a step that would reach or cross the subspace is
// shortened to land halfway between the current iterate and the subspace, so every iterate stays
// strictly on the initial side.
//
// Degenerate input (std::invalid_argument, before iterating): sizes inconsistent, d not 2 or 3,
// fewer than d anchors, non-finite values, sigma <= 0, range < 0, anchors spanning less than d-1
// dimensions (2-D: all coincident; 3-D: all collinear: a continuum of solutions), the initial
// guess at an anchor, or on the anchors' line/plane in the mirror case (side undefined).
// Degeneracy met while iterating gives converged = false instead: a step that would land on an
// anchor is rejected (damping grows); if the normal matrix J^T J at the final point is singular
// (smallest eigenvalue <= 1e-12 of the largest, e.g. a solution on the anchors' line/plane) the
// covariance is filled with +inf and converged = false.
#include "readout/fsk/fsk.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/Dense>

namespace tagforge::readout {

namespace {

constexpr int kMaxIterations = 100;
constexpr double kStepTol = 1e-12;
constexpr double kGradTol = 1e-12;
constexpr double kSingularRatio = 1e-12;

bool allFinite(const Eigen::VectorXd& v) { return v.allFinite(); }

struct Evaluation {
  Eigen::VectorXd e;  // weighted residuals
  Eigen::MatrixXd J;  // weighted Jacobian
  double cost = 0.0;  // 0.5 e^T e
  bool ok = true;     // false when x coincides with an anchor
};

Evaluation evaluate(const std::vector<Eigen::VectorXd>& anchors, const std::vector<double>& ranges,
                    const std::vector<double>& sigmas, const Eigen::VectorXd& x, double anchor_eps) {
  const Eigen::Index n = Eigen::Index(anchors.size());
  Evaluation ev;
  ev.e.resize(n);
  ev.J.resize(n, x.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::size_t k = std::size_t(i);
    const Eigen::VectorXd dx = x - anchors[k];
    const double dist = dx.norm();
    if (!(dist > anchor_eps)) {
      ev.ok = false;
      return ev;
    }
    ev.e(i) = (dist - ranges[k]) / sigmas[k];
    ev.J.row(i) = dx.transpose() / (dist * sigmas[k]);
  }
  ev.cost = 0.5 * ev.e.squaredNorm();
  return ev;
}

}  // namespace

LocalizeResult multilaterate(const std::vector<Eigen::VectorXd>& anchors, const std::vector<double>& ranges,
                             const std::vector<double>& sigmas, const Eigen::VectorXd& initial) {
  const Eigen::Index d = initial.size();
  if (d != 2 && d != 3)
    throw std::invalid_argument("multilaterate: dimension (initial.size()) must be 2 or 3, got " +
                                std::to_string(d));
  const std::size_t n = anchors.size();
  if (ranges.size() != n || sigmas.size() != n)
    throw std::invalid_argument("multilaterate: anchors (" + std::to_string(n) + "), ranges (" +
                                std::to_string(ranges.size()) + ") and sigmas (" + std::to_string(sigmas.size()) +
                                ") must have the same length");
  if (n < std::size_t(d))
    throw std::invalid_argument("multilaterate: need at least " + std::to_string(d) + " anchors in " +
                                std::to_string(d) + "-D, got " + std::to_string(n));
  if (!allFinite(initial)) throw std::invalid_argument("multilaterate: initial guess is not finite");
  double scale = initial.norm();
  for (std::size_t i = 0; i < n; ++i) {
    if (anchors[i].size() != d)
      throw std::invalid_argument("multilaterate: anchor " + std::to_string(i) + " has " +
                                  std::to_string(anchors[i].size()) + " components, expected " + std::to_string(d));
    if (!allFinite(anchors[i])) throw std::invalid_argument("multilaterate: anchor " + std::to_string(i) + " is not finite");
    if (!std::isfinite(ranges[i]) || ranges[i] < 0.0)
      throw std::invalid_argument("multilaterate: range " + std::to_string(i) + " must be finite and >= 0");
    if (!std::isfinite(sigmas[i]) || !(sigmas[i] > 0.0))
      throw std::invalid_argument("multilaterate: sigma " + std::to_string(i) + " must be finite and > 0");
    scale = std::max({scale, anchors[i].norm(), ranges[i]});
  }
  scale = std::max(scale, 1e-300);
  const double anchor_eps = 1e-12 * scale;

  // Affine span of the anchors: rank d (unique solution), d - 1 (mirror pair: keep the initial
  // side) or less (continuum of solutions: rejected).
  Eigen::MatrixXd centred(Eigen::Index(n), d);
  for (std::size_t i = 0; i < n; ++i) centred.row(Eigen::Index(i)) = (anchors[i] - anchors[0]).transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();  // min(n, d) values, descending
  const double rank_tol = 1e-9 * scale;
  Eigen::Index rank = 0;
  for (Eigen::Index k = 0; k < sv.size(); ++k)
    if (sv(k) > rank_tol) ++rank;
  if (rank < d - 1)
    throw std::invalid_argument(std::string("multilaterate: anchors are ") +
                                (d == 2 ? "coincident" : "collinear") + ": the position is not determined");
  const bool mirror = rank < d;
  Eigen::VectorXd normal;
  double side = 0.0;
  auto signedDistance = [&](const Eigen::VectorXd& x) { return normal.dot(x - anchors[0]); };
  if (mirror) {
    normal = svd.matrixV().col(d - 1);
    const double s0 = signedDistance(initial);
    if (!(std::abs(s0) > 1e-12 * scale))
      throw std::invalid_argument(std::string("multilaterate: the anchors span a ") + (d == 2 ? "line" : "plane") +
                                  " and the initial guess lies on it: the mirror side is undefined");
    side = s0 > 0.0 ? 1.0 : -1.0;
  }

  Eigen::VectorXd x = initial;
  Evaluation ev = evaluate(anchors, ranges, sigmas, x, anchor_eps);
  if (!ev.ok) throw std::invalid_argument("multilaterate: the initial guess coincides with an anchor");

  LocalizeResult res;
  Eigen::MatrixXd A = ev.J.transpose() * ev.J;
  Eigen::VectorXd g = ev.J.transpose() * ev.e;
  double mu = 1e-3;
  double nu = 2.0;
  bool converged = false;
  int it = 0;
  auto gradientSmall = [&]() {
    const double a = std::sqrt(std::max(A.diagonal().maxCoeff(), 0.0));
    return g.lpNorm<Eigen::Infinity>() <= kGradTol * a * std::max(1.0, ev.e.norm());
  };
  while (it < kMaxIterations) {
    if (gradientSmall()) {
      converged = true;
      break;
    }
    ++it;
    Eigen::VectorXd D = A.diagonal();
    const double dmax = std::max(D.maxCoeff(), std::numeric_limits<double>::min());
    D = D.cwiseMax(1e-12 * dmax);
    const Eigen::MatrixXd M = A + mu * Eigen::MatrixXd(D.asDiagonal());
    Eigen::VectorXd h = M.ldlt().solve(-g);
    if (!h.allFinite()) break;
    if (h.norm() <= kStepTol * (x.norm() + kStepTol)) {
      converged = true;
      break;
    }
    if (mirror) {
      // Keep strictly on the initial side: a step reaching or crossing the anchors' line/plane
      // is shortened to land halfway to it.
      const double s_old = side * signedDistance(x);
      const double s_new = side * signedDistance(x + h);
      if (s_new <= 0.0) h *= 0.5 * s_old / (s_old - s_new);
    }
    const Eigen::VectorXd x_new = x + h;
    Evaluation ev_new = evaluate(anchors, ranges, sigmas, x_new, anchor_eps);
    // Predicted reduction of the Gauss-Newton model for this (possibly shortened) step.
    const double predicted = -(g.dot(h) + 0.5 * h.dot(A * h));
    const double rho = ev_new.ok && predicted > 0.0 ? (ev.cost - ev_new.cost) / predicted : -1.0;
    if (rho > 0.0) {
      x = x_new;
      ev = std::move(ev_new);
      A = ev.J.transpose() * ev.J;
      g = ev.J.transpose() * ev.e;
      const double t = 2.0 * rho - 1.0;
      mu *= std::max(1.0 / 3.0, 1.0 - t * t * t);
      nu = 2.0;
    } else {
      mu *= nu;
      nu *= 2.0;
      if (!(mu < 1e30)) break;  // no descent possible: stagnated
    }
  }
  if (!converged && it >= kMaxIterations && gradientSmall()) converged = true;

  res.position = x;
  res.iterations = it;
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = (x - anchors[i]).norm() - ranges[i];
    ss += r * r;
  }
  res.rms_residual_m = std::sqrt(ss / double(n));

  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
  const Eigen::VectorXd lam = es.eigenvalues();  // ascending
  if (es.info() != Eigen::Success || !(lam(0) > kSingularRatio * lam(d - 1))) {
    res.covariance = Eigen::MatrixXd::Constant(d, d, std::numeric_limits<double>::infinity());
    converged = false;
  } else {
    res.covariance = es.eigenvectors() * lam.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  }
  res.converged = converged;
  return res;
}

LocalizeResult rangeAngle2d(double r, double theta, double sigma_r, double sigma_theta) {
  if (!std::isfinite(r) || r < 0.0) throw std::invalid_argument("rangeAngle2d: range must be finite and >= 0");
  if (!std::isfinite(theta)) throw std::invalid_argument("rangeAngle2d: angle must be finite");
  if (!std::isfinite(sigma_r) || sigma_r < 0.0 || !std::isfinite(sigma_theta) || sigma_theta < 0.0)
    throw std::invalid_argument("rangeAngle2d: sigma_r and sigma_theta must be finite and >= 0");
  const double s = std::sin(theta), c = std::cos(theta);
  LocalizeResult res;
  res.position = Eigen::Vector2d(r * s, r * c);
  Eigen::Matrix2d J;  // d(x, y) / d(r, theta)
  J << s, r * c, c, -r * s;
  const Eigen::Matrix2d S = Eigen::Vector2d(sigma_r * sigma_r, sigma_theta * sigma_theta).asDiagonal();
  res.covariance = J * S * J.transpose();
  res.iterations = 0;
  res.rms_residual_m = 0.0;
  res.converged = true;
  return res;
}

double angleOfArrival(const std::vector<cd>& rx_phasor) {
  if (rx_phasor.size() < 2)
    throw std::invalid_argument("angleOfArrival: need at least 2 channels, got " + std::to_string(rx_phasor.size()));
  cd acc = 0.0;
  for (std::size_t q = 0; q + 1 < rx_phasor.size(); ++q) acc += rx_phasor[q + 1] * std::conj(rx_phasor[q]);
  if (!std::isfinite(acc.real()) || !std::isfinite(acc.imag()))
    throw std::invalid_argument("angleOfArrival: phasors are not finite");
  if (acc == cd(0.0)) throw std::invalid_argument("angleOfArrival: zero phasors carry no phase");
  const double u = std::clamp(std::arg(acc) / std::numbers::pi, -1.0, 1.0);
  return std::asin(u);
}

}  // namespace tagforge::readout
