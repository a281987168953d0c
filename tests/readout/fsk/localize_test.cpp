#include "readout/fsk/fsk.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace {

using tagforge::readout::angleOfArrival;
using tagforge::readout::cd;
using tagforge::readout::LocalizeResult;
using tagforge::readout::multilaterate;
using tagforge::readout::rangeAngle2d;
using Vec = Eigen::VectorXd;

Vec v2(double x, double y) { return Eigen::Vector2d(x, y); }
Vec v3(double x, double y, double z) { return Eigen::Vector3d(x, y, z); }

std::string str(const Vec& v) {
  std::ostringstream os;
  os << "(" << v.transpose() << ")";
  return os.str();
}

std::string str(const std::vector<Vec>& vs) {
  std::string s = "{";
  for (const auto& v : vs) s += str(v) + " ";
  return s + "}";
}

std::vector<double> exactRanges(const std::vector<Vec>& anchors, const Vec& x) {
  std::vector<double> r;
  for (const auto& p : anchors) r.push_back((x - p).norm());
  return r;
}

// Reflection of x across the affine line (2-D) / plane (3-D) through the first d anchors.
Vec mirror(const std::vector<Vec>& anchors, const Vec& x) {
  Vec n;
  if (x.size() == 2) {
    const Vec t = (anchors[1] - anchors[0]).normalized();
    n = v2(-t(1), t(0));
  } else {
    const Eigen::Vector3d a = anchors[1] - anchors[0], b = anchors[2] - anchors[0];
    n = a.cross(b).normalized();
  }
  return x - 2.0 * n.dot(x - anchors[0]) * n;
}

void expectExact(const std::vector<Vec>& anchors, const Vec& truth, const Vec& initial, const std::string& what) {
  const std::vector<double> r = exactRanges(anchors, truth);
  const std::vector<double> sig(anchors.size(), 0.01);
  const LocalizeResult res = multilaterate(anchors, r, sig, initial);
  const std::string ctx = what + ": anchors " + str(anchors) + " truth " + str(truth) + " initial " + str(initial) +
                          " -> " + str(res.position) + " after " + std::to_string(res.iterations) + " iterations";
  EXPECT_TRUE(res.converged) << ctx;
  ASSERT_EQ(res.position.size(), truth.size()) << ctx;
  EXPECT_LT((res.position - truth).norm(), 1e-9) << ctx;
  EXPECT_LT(res.rms_residual_m, 1e-9) << ctx;
  EXPECT_TRUE(res.covariance.allFinite()) << ctx;
}

struct SampleStats {
  Vec mean;
  Eigen::MatrixXd cov;
};

SampleStats sampleStats(const std::vector<Vec>& xs) {
  SampleStats s;
  s.mean = Vec::Zero(xs[0].size());
  for (const auto& x : xs) s.mean += x;
  s.mean /= double(xs.size());
  s.cov = Eigen::MatrixXd::Zero(s.mean.size(), s.mean.size());
  for (const auto& x : xs) s.cov += (x - s.mean) * (x - s.mean).transpose();
  s.cov /= double(xs.size() - 1);
  return s;
}

// ---- exact ranges

TEST(LocalizeMultilaterate, Exact2dTwoAnchorsBothMirrors) {
  const std::vector<Vec> anchors = {v2(0.0, 0.0), v2(4.0, 1.0)};
  for (const Vec& tag : {v2(1.0, 3.0), v2(2.5, -2.0), v2(-3.0, 4.0), v2(6.0, 0.2)}) {
    const Vec mir = mirror(anchors, tag);
    // Initial guesses well away from the answer, on each side of the line.
    const Vec init_tag = tag + 0.5 * (tag - mir).normalized() + v2(0.7, -0.4);
    const Vec init_mir = mir + 0.5 * (mir - tag).normalized() + v2(-0.6, 0.3);
    expectExact(anchors, tag, init_tag, "2-D two anchors, tag side");
    expectExact(anchors, mir, init_mir, "2-D two anchors, mirror side");
    // The same ranges: the side of the guess decides.
    const std::vector<double> r = exactRanges(anchors, tag);
    const LocalizeResult a = multilaterate(anchors, r, {0.01, 0.01}, init_tag);
    const LocalizeResult b = multilaterate(anchors, r, {0.01, 0.01}, init_mir);
    EXPECT_LT((a.position - tag).norm(), 1e-9) << str(tag) << " from " << str(init_tag) << " -> " << str(a.position);
    EXPECT_LT((b.position - mir).norm(), 1e-9) << str(mir) << " from " << str(init_mir) << " -> " << str(b.position);
  }
}

TEST(LocalizeMultilaterate, Exact2dTwoAnchorsGuessNearLineStaysOnItsSide) {
  // A guess just off the line whose Gauss-Newton step would cross it: the iteration must stay on
  // the guess's side and still reach that side's solution.
  const std::vector<Vec> anchors = {v2(0.0, 0.0), v2(10.0, 0.0)};
  const Vec tag = v2(3.0, 4.0);
  for (double y0 : {1e-3, -1e-3, 0.05, -0.05}) {
    const Vec init = v2(8.0, y0);
    const Vec expect = y0 > 0.0 ? tag : mirror(anchors, tag);
    expectExact(anchors, expect, init, "2-D guess near the baseline");
  }
}

TEST(LocalizeMultilaterate, Exact2dFourAnchors) {
  const std::vector<Vec> anchors = {v2(0.0, 0.0), v2(10.0, 0.0), v2(10.0, 8.0), v2(-1.0, 7.0)};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(-5.0, 15.0), uy(-4.0, 12.0);
  for (int t = 0; t < 50; ++t) {
    const Vec tag = v2(ux(rng), uy(rng));
    expectExact(anchors, tag, v2(4.5, 3.5), "2-D four anchors, trial " + std::to_string(t));
  }
}

TEST(LocalizeMultilaterate, Exact3dThreeAnchorsBothMirrors) {
  const std::vector<Vec> anchors = {v3(3.0, 1.3, -3.0), v3(-3.0, 1.3, -3.0), v3(0.0, -1.2, -3.0)};
  for (const Vec& tag : {v3(0.5, 0.7, 0.0), v3(-1.8, -2.0, 0.0), v3(2.0, 2.0, 1.5), v3(0.1, 0.2, -2.5)}) {
    const Vec mir = mirror(anchors, tag);
    const Vec init_tag = tag + 0.4 * (tag - mir).normalized() + v3(0.5, -0.3, 0.0);
    const Vec init_mir = mir + 0.4 * (mir - tag).normalized() + v3(-0.4, 0.6, 0.0);
    expectExact(anchors, tag, init_tag, "3-D three anchors, tag side");
    expectExact(anchors, mir, init_mir, "3-D three anchors, mirror side");
  }
  // A common room-scale guess in front of the radars.
  expectExact(anchors, v3(1.2, -0.4, 0.0), v3(0.0, 0.0, 0.0), "3-D three anchors, guess at the origin");
  expectExact(anchors, v3(1.2, -0.4, -6.0), v3(0.0, 0.0, -5.0), "3-D three anchors, guess behind");
}

TEST(LocalizeMultilaterate, Exact3dFiveAnchors) {
  // Anchors spanning 3-D (a tetrahedron plus one), tags inside their box: a unique minimum near
  // the guess (nearly coplanar anchors would leave a local minimum near the mirror image).
  const std::vector<Vec> anchors = {v3(0.0, 0.0, 0.0), v3(6.0, 0.0, 4.0), v3(0.0, 5.0, 4.0), v3(6.0, 5.0, 0.0),
                                    v3(3.0, 2.0, 3.0)};
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> ux(0.0, 6.0), uy(0.0, 5.0), uz(0.0, 4.0);
  for (int t = 0; t < 50; ++t) {
    const Vec tag = v3(ux(rng), uy(rng), uz(rng));
    expectExact(anchors, tag, v3(3.0, 2.5, 2.0), "3-D five anchors, trial " + std::to_string(t));
  }
}

// ---- Monte Carlo: covariance

// Hawkeye's layout: three radars 3 m behind the tag plane, a 10 x 10 grid of tags.
TEST(LocalizeMultilaterate, HawkeyeLayoutCovarianceMatchesMonteCarlo) {
  const std::vector<Vec> anchors = {v3(3.0, 1.3, -3.0), v3(-3.0, 1.3, -3.0), v3(0.0, -1.2, -3.0)};
  const double sigma = 2.5e-3;
  const int trials = 2000;
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<double> all_err;
  double worst_ratio_dev = 0.0;
  std::string worst;
  double sum_pred_sd[3] = {0, 0, 0};
  for (int iy = 0; iy < 10; ++iy) {
    for (int ix = 0; ix < 10; ++ix) {
      const Vec tag = v3(-2.0 + 4.0 * ix / 9.0, -2.0 + 4.0 * iy / 9.0, 0.0);
      const std::vector<double> r0 = exactRanges(anchors, tag);
      const std::vector<double> sig(3, sigma);
      const Vec init = v3(0.0, 0.0, 0.0);
      const LocalizeResult exact = multilaterate(anchors, r0, sig, init);
      ASSERT_TRUE(exact.converged) << "tag " << str(tag);
      ASSERT_LT((exact.position - tag).norm(), 1e-9) << "tag " << str(tag) << " -> " << str(exact.position);
      std::vector<Vec> est;
      est.reserve(trials);
      for (int t = 0; t < trials; ++t) {
        std::vector<double> r = r0;
        for (double& ri : r) ri += noise(rng);
        const LocalizeResult res = multilaterate(anchors, r, sig, init);
        ASSERT_TRUE(res.converged) << "tag " << str(tag) << " trial " << t;
        est.push_back(res.position);
        all_err.push_back((res.position - tag).norm());
      }
      const SampleStats st = sampleStats(est);
      for (int k = 0; k < 3; ++k) {
        const double pred = exact.covariance(k, k);
        const double ratio = st.cov(k, k) / pred;
        sum_pred_sd[k] += std::sqrt(pred);
        EXPECT_NEAR(ratio, 1.0, 0.2) << "tag " << str(tag) << " axis " << k << ": Monte Carlo variance "
                                     << st.cov(k, k) << " m^2 vs returned " << pred << " m^2";
        if (std::abs(ratio - 1.0) > worst_ratio_dev) {
          worst_ratio_dev = std::abs(ratio - 1.0);
          worst = "tag " + str(tag) + " axis " + std::to_string(k);
        }
        // Bias well below the spread.
        EXPECT_LT(std::abs(st.mean(k) - tag(k)), 0.2 * std::sqrt(pred)) << "tag " << str(tag) << " axis " << k;
      }
    }
  }
  std::nth_element(all_err.begin(), all_err.begin() + std::ptrdiff_t(all_err.size() / 2), all_err.end());
  const double median = all_err[all_err.size() / 2];
  std::printf("[ Hawkeye ] sigma_r = %.1f mm, %d tags x %d trials: median 3-D error %.2f mm; mean predicted sd "
              "x %.2f y %.2f z %.2f mm; worst |MC var / returned var - 1| = %.3f (%s)\n",
              sigma * 1e3, 100, trials, median * 1e3, sum_pred_sd[0] * 10.0, sum_pred_sd[1] * 10.0,
              sum_pred_sd[2] * 10.0, worst_ratio_dev, worst.c_str());
  EXPECT_GT(median, 0.0);
  EXPECT_LT(median, 0.05);  // centimetre scale at 2.5 mm range noise
}

TEST(LocalizeMultilaterate, TwoRadars100mApartCovarianceMatchesMonteCarlo) {
  const std::vector<Vec> anchors = {v2(0.0, 0.0), v2(100.0, 0.0)};
  const double sigma = 0.05;
  const int trials = 2000;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, sigma);
  double worst_ratio_dev = 0.0;
  for (double dist : {50.0, 100.0, 150.0}) {
    for (double bearing_deg : {40.0, 70.0, 90.0, 120.0, 140.0}) {
      const double b = bearing_deg * std::numbers::pi / 180.0;
      const Vec tag = v2(50.0 + dist * std::cos(b), dist * std::sin(b));
      const std::vector<double> r0 = exactRanges(anchors, tag);
      const std::vector<double> sig = {sigma, sigma};
      const Vec init = v2(50.0, 20.0);
      const LocalizeResult exact = multilaterate(anchors, r0, sig, init);
      ASSERT_TRUE(exact.converged) << "tag " << str(tag);
      ASSERT_LT((exact.position - tag).norm(), 1e-9) << "tag " << str(tag) << " -> " << str(exact.position);
      // Mirror below the baseline from a guess below it.
      const LocalizeResult below = multilaterate(anchors, r0, sig, v2(50.0, -20.0));
      EXPECT_LT((below.position - v2(tag(0), -tag(1))).norm(), 1e-9) << "tag " << str(tag) << " -> "
                                                                      << str(below.position);
      std::vector<Vec> est;
      for (int t = 0; t < trials; ++t) {
        std::vector<double> r = r0;
        for (double& ri : r) ri += noise(rng);
        const LocalizeResult res = multilaterate(anchors, r, sig, init);
        ASSERT_TRUE(res.converged) << "tag " << str(tag) << " trial " << t;
        est.push_back(res.position);
      }
      const SampleStats st = sampleStats(est);
      for (int k = 0; k < 2; ++k) {
        const double ratio = st.cov(k, k) / exact.covariance(k, k);
        worst_ratio_dev = std::max(worst_ratio_dev, std::abs(ratio - 1.0));
        EXPECT_NEAR(ratio, 1.0, 0.2) << "tag " << str(tag) << " (" << dist << " m, " << bearing_deg << " deg) axis "
                                     << k << ": MC var " << st.cov(k, k) << " vs returned " << exact.covariance(k, k);
      }
    }
  }
  std::printf("[ 2-D 100 m ] sigma_r = %.0f mm: worst |MC var / returned var - 1| = %.3f\n", sigma * 1e3,
              worst_ratio_dev);
}

// ---- degenerate geometry

TEST(LocalizeMultilaterate, SolutionOnBaselineIsNotConverged) {
  // Ranges consistent only with a point on the anchors' line: J^T J is singular there.
  const std::vector<Vec> anchors = {v2(0.0, 0.0), v2(10.0, 0.0)};
  const LocalizeResult res = multilaterate(anchors, {4.0, 6.0}, {0.01, 0.01}, v2(5.0, 3.0));
  EXPECT_FALSE(res.converged) << "-> " << str(res.position) << " iterations " << res.iterations;
  EXPECT_GT(res.position(1), 0.0) << str(res.position);  // never crossed
  EXPECT_LT((res.position - v2(4.0, 0.0)).norm(), 1e-3) << str(res.position);
  EXPECT_FALSE(res.covariance.allFinite());
}

TEST(LocalizeMultilaterate, InvalidInputsThrow) {
  const std::vector<Vec> a2 = {v2(0.0, 0.0), v2(4.0, 0.0), v2(0.0, 3.0)};
  const std::vector<double> r3 = {2.0, 3.0, 2.5}, s3 = {0.1, 0.1, 0.1};
  EXPECT_NO_THROW(multilaterate(a2, r3, s3, v2(1.0, 1.0)));
  // dimension
  EXPECT_THROW(multilaterate(a2, r3, s3, Vec::Zero(4)), std::invalid_argument);
  EXPECT_THROW(multilaterate(a2, r3, s3, Vec::Zero(1)), std::invalid_argument);
  // anchor size mismatch
  EXPECT_THROW(multilaterate({v2(0, 0), v3(1, 0, 0), v2(0, 1)}, r3, s3, v2(1.0, 1.0)), std::invalid_argument);
  // length mismatch
  EXPECT_THROW(multilaterate(a2, {2.0, 3.0}, s3, v2(1.0, 1.0)), std::invalid_argument);
  EXPECT_THROW(multilaterate(a2, r3, {0.1, 0.1}, v2(1.0, 1.0)), std::invalid_argument);
  // too few anchors
  EXPECT_THROW(multilaterate({v2(0.0, 0.0)}, {1.0}, {0.1}, v2(1.0, 1.0)), std::invalid_argument);
  EXPECT_THROW(multilaterate({v3(0, 0, 0), v3(1, 0, 0)}, {1.0, 1.0}, {0.1, 0.1}, v3(0, 1, 1)), std::invalid_argument);
  // sigma <= 0, negative or non-finite range
  EXPECT_THROW(multilaterate(a2, r3, {0.1, 0.0, 0.1}, v2(1.0, 1.0)), std::invalid_argument);
  EXPECT_THROW(multilaterate(a2, r3, {0.1, -1.0, 0.1}, v2(1.0, 1.0)), std::invalid_argument);
  EXPECT_THROW(multilaterate(a2, {2.0, -3.0, 2.5}, s3, v2(1.0, 1.0)), std::invalid_argument);
  EXPECT_THROW(multilaterate(a2, {2.0, std::nan(""), 2.5}, s3, v2(1.0, 1.0)), std::invalid_argument);
  EXPECT_THROW(multilaterate(a2, r3, s3, v2(std::nan(""), 1.0)), std::invalid_argument);
  // coincident anchors in 2-D, collinear anchors in 3-D: a continuum of solutions
  EXPECT_THROW(multilaterate({v2(1, 1), v2(1, 1)}, {1.0, 1.0}, {0.1, 0.1}, v2(0.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(multilaterate({v3(0, 0, 0), v3(1, 0, 0), v3(2, 0, 0), v3(3, 0, 0)}, {1, 1, 1, 1}, {1, 1, 1, 1},
                             v3(1, 1, 1)),
               std::invalid_argument);
  // guess on the anchors' line / plane (mirror side undefined)
  EXPECT_THROW(multilaterate({v2(0, 0), v2(4, 0)}, {2.5, 2.5}, {0.1, 0.1}, v2(1.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(multilaterate({v3(0, 0, 0), v3(4, 0, 0), v3(0, 4, 0)}, {3, 3, 3}, {0.1, 0.1, 0.1}, v3(1, 1, 0)),
               std::invalid_argument);
  // guess at an anchor
  EXPECT_THROW(multilaterate(a2, r3, s3, v2(4.0, 0.0)), std::invalid_argument);
}

// ---- range + angle

TEST(LocalizeRangeAngle, PositionAndCovarianceMatchMonteCarlo) {
  std::mt19937_64 rng(99);
  for (double theta : {-0.9, -0.3, 0.0, 0.4, 1.1}) {
    const double r = 12.0, sr = 0.02, st = 0.003;
    const LocalizeResult res = rangeAngle2d(r, theta, sr, st);
    ASSERT_EQ(res.position.size(), 2);
    EXPECT_NEAR(res.position(0), r * std::sin(theta), 1e-12);
    EXPECT_NEAR(res.position(1), r * std::cos(theta), 1e-12);
    EXPECT_TRUE(res.converged);
    std::normal_distribution<double> nr(0.0, sr), nt(0.0, st);
    std::vector<Vec> xs;
    for (int t = 0; t < 40000; ++t) {
      const double rr = r + nr(rng), tt = theta + nt(rng);
      xs.push_back(v2(rr * std::sin(tt), rr * std::cos(tt)));
    }
    const SampleStats s = sampleStats(xs);
    for (int k = 0; k < 2; ++k)
      EXPECT_NEAR(s.cov(k, k) / res.covariance(k, k), 1.0, 0.05)
          << "theta " << theta << " axis " << k << ": MC " << s.cov(k, k) << " vs " << res.covariance(k, k);
    const double scale = std::sqrt(res.covariance(0, 0) * res.covariance(1, 1));
    EXPECT_NEAR(s.cov(0, 1) / scale, res.covariance(0, 1) / scale, 0.03)
        << "theta " << theta << ": MC cross " << s.cov(0, 1) << " vs " << res.covariance(0, 1);
  }
  // Boresight: x = r sin(theta) across, y along boresight.
  const LocalizeResult b = rangeAngle2d(5.0, 0.0, 0.01, 0.02);
  EXPECT_NEAR(b.covariance(0, 0), std::pow(5.0 * 0.02, 2), 1e-15);
  EXPECT_NEAR(b.covariance(1, 1), 1e-4, 1e-15);
  EXPECT_NEAR(b.covariance(0, 1), 0.0, 1e-15);
  EXPECT_THROW(rangeAngle2d(-1.0, 0.0, 0.01, 0.01), std::invalid_argument);
  EXPECT_THROW(rangeAngle2d(1.0, 0.0, -0.01, 0.01), std::invalid_argument);
  EXPECT_THROW(rangeAngle2d(1.0, 0.0, 0.01, -0.01), std::invalid_argument);
  EXPECT_THROW(rangeAngle2d(1.0, std::nan(""), 0.01, 0.01), std::invalid_argument);
}

// ---- angle of arrival

std::vector<cd> steering(int m, double theta, cd amplitude) {
  std::vector<cd> c;
  for (int q = 0; q < m; ++q) c.push_back(amplitude * std::polar(1.0, std::numbers::pi * q * std::sin(theta)));
  return c;
}

TEST(LocalizeAngleOfArrival, ExactForSyntheticPhasors) {
  for (int m : {2, 3, 4, 8}) {
    for (double deg : {-70.0, -45.0, -20.0, -5.0, 0.0, 3.0, 17.0, 30.0, 60.0, 80.0}) {
      const double theta = deg * std::numbers::pi / 180.0;
      const double est = angleOfArrival(steering(m, theta, std::polar(0.37, 2.1)));
      EXPECT_NEAR(est, theta, 1e-12) << m << " channels, theta " << deg << " deg -> " << est * 180.0 / std::numbers::pi;
    }
  }
  // Sign convention: channel q at +q lambda/2 along the axis leads by pi q sin(theta).
  EXPECT_GT(angleOfArrival({cd(1.0, 0.0), std::polar(1.0, 0.5)}), 0.0);
  // End-fire: a step of pi maps to +-90 deg (clamped).
  EXPECT_NEAR(std::abs(angleOfArrival({cd(1.0, 0.0), cd(-1.0, 0.0)})), std::numbers::pi / 2.0, 1e-12);
}

TEST(LocalizeAngleOfArrival, WithNoise) {
  std::mt19937_64 rng(5);
  const int m = 8;
  const double snr = 100.0;  // per channel, |a|^2 / noise power
  std::normal_distribution<double> n(0.0, std::sqrt(0.5 / snr));
  for (double deg : {-40.0, 0.0, 25.0}) {
    const double theta = deg * std::numbers::pi / 180.0;
    double se = 0.0, bias = 0.0;
    const int trials = 2000;
    for (int t = 0; t < trials; ++t) {
      std::vector<cd> c = steering(m, theta, std::polar(1.0, 0.8));
      for (cd& x : c) x += cd(n(rng), n(rng));
      const double e = angleOfArrival(c) - theta;
      se += e * e;
      bias += e;
    }
    const double rms = std::sqrt(se / trials);
    bias /= trials;
    // Phase-slope CRB: var(psi) = 6 / (SNR m (m^2 - 1)) for psi = pi sin(theta).
    const double crb = std::sqrt(6.0 / (snr * m * (m * m - 1.0))) / (std::numbers::pi * std::cos(theta));
    std::printf("[ AoA ] %d channels, SNR 20 dB, theta %.0f deg: rms %.4f deg (CRB %.4f deg), bias %.4f deg\n", m,
                deg, rms * 180.0 / std::numbers::pi, crb * 180.0 / std::numbers::pi, bias * 180.0 / std::numbers::pi);
    EXPECT_LT(rms, 2.0 * crb) << "theta " << deg;
    EXPECT_LT(std::abs(bias), 0.2 * rms) << "theta " << deg;
  }
}

TEST(LocalizeAngleOfArrival, InvalidInputsThrow) {
  EXPECT_THROW(angleOfArrival({}), std::invalid_argument);
  EXPECT_THROW(angleOfArrival({cd(1.0, 0.0)}), std::invalid_argument);
  EXPECT_THROW(angleOfArrival({cd(0.0, 0.0), cd(0.0, 0.0)}), std::invalid_argument);
}

}  // namespace
