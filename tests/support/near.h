#pragma once
// The one relative-tolerance helper of the test suite. On failure it prints what was compared,
// both numbers, their relative difference and the tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace tagforge::test {

inline ::testing::AssertionResult nearRel(const char* actualExpr, const char* expectedExpr,
                                          const char* /*tolExpr*/, double actual, double expected,
                                          double relTol) {
  const double scale = std::max(std::abs(expected), 1e-300);
  const double rel = std::abs(actual - expected) / scale;
  if (std::isfinite(actual) && rel <= relTol) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(15);
  os << actualExpr << " = " << actual << " vs " << expectedExpr << " = " << expected
     << ": relative difference " << rel << " > tolerance " << relTol;
  return ::testing::AssertionFailure() << os.str();
}

// Difference in dB between two powers, |10 log10(a/b)| <= tolDb.
inline ::testing::AssertionResult nearDb(const char* actualExpr, const char* expectedExpr,
                                         const char* /*tolExpr*/, double actual, double expected,
                                         double tolDb) {
  const double diff = 10.0 * std::log10(actual / expected);
  if (std::isfinite(diff) && std::abs(diff) <= tolDb) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(10);
  os << actualExpr << " = " << actual << " (" << 10 * std::log10(actual) << " dB) vs " << expectedExpr
     << " = " << expected << " (" << 10 * std::log10(expected) << " dB): differ by " << diff
     << " dB > " << tolDb << " dB";
  return ::testing::AssertionFailure() << os.str();
}

}  // namespace tagforge::test

#define EXPECT_NEAR_REL(actual, expected, tol) \
  EXPECT_PRED_FORMAT3(::tagforge::test::nearRel, actual, expected, tol)
#define ASSERT_NEAR_REL(actual, expected, tol) \
  ASSERT_PRED_FORMAT3(::tagforge::test::nearRel, actual, expected, tol)
#define EXPECT_NEAR_DB(actual, expected, tolDb) \
  EXPECT_PRED_FORMAT3(::tagforge::test::nearDb, actual, expected, tolDb)
