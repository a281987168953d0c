#include "readout/slant/dbscan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <deque>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using tagforge::readout::dbscan;

// ---------------------------------------------------------------------------------------------
// Brute-force reference: O(n^2) neighbourhoods with the same exact inclusive test, clusters
// grown breadth-first (labels must not depend on the traversal order: core-connected components
// are fixed and a border point goes to the first cluster seeded that reaches it).
std::vector<int> bruteDbscan(const Eigen::MatrixXd& points, const Eigen::VectorXd& eps, int min_samples) {
    const Eigen::Index n = points.rows();
    const Eigen::Index dim = points.cols();
    Eigen::MatrixXd xs(n, dim);
    for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index d = 0; d < dim; ++d) xs(i, d) = points(i, d) / eps[d];
    std::vector<std::vector<Eigen::Index>> nb(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < n; ++j) {
            double s = 0.0;
            for (Eigen::Index d = 0; d < dim; ++d) {
                const double t = xs(i, d) - xs(j, d);
                const double t2 = t * t;
                s = s + t2;
            }
            if (s <= 1.0) nb[static_cast<std::size_t>(i)].push_back(j);
        }
    auto isCore = [&](Eigen::Index i) {
        return nb[static_cast<std::size_t>(i)].size() >= static_cast<std::size_t>(min_samples);
    };
    std::vector<int> labels(static_cast<std::size_t>(n), -1);
    int next = 0;
    for (Eigen::Index s = 0; s < n; ++s) {
        if (labels[static_cast<std::size_t>(s)] != -1 || !isCore(s)) continue;
        std::deque<Eigen::Index> queue{s};
        labels[static_cast<std::size_t>(s)] = next;
        while (!queue.empty()) {
            const Eigen::Index p = queue.front();
            queue.pop_front();
            if (!isCore(p)) continue;
            for (Eigen::Index q : nb[static_cast<std::size_t>(p)])
                if (labels[static_cast<std::size_t>(q)] == -1) {
                    labels[static_cast<std::size_t>(q)] = next;
                    queue.push_back(q);
                }
        }
        ++next;
    }
    return labels;
}

// ---------------------------------------------------------------------------------------------
// Case files written by scripts/gen_dbscan_cases.py (labels from scikit-learn 1.2).
struct Case {
    std::string name;
    Eigen::MatrixXd points;
    Eigen::VectorXd eps;
    int min_samples = 0;
    std::vector<int> labels;
};

fs::path caseDir() { return fs::path(TAGFORGE_SOURCE_DIR) / "tests" / "data" / "dbscan"; }

std::vector<std::string> caseNames() {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(caseDir(), ec))
        if (entry.path().extension() == ".txt") names.push_back(entry.path().stem().string());
    std::sort(names.begin(), names.end());
    return names;
}

Case readCase(const std::string& name) {
    const fs::path path = caseDir() / (name + ".txt");
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path.string());
    Case c;
    c.name = name;
    long dims = -1;
    long n = -1;
    std::string line;
    std::string key;
    Eigen::Index row = 0;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream ls(line);
        if (n < 0) {
            ls >> key;
            if (key == "dims") {
                ls >> dims;
            } else if (key == "min_samples") {
                ls >> c.min_samples;
            } else if (key == "eps") {
                c.eps.resize(dims);
                for (long d = 0; d < dims; ++d) ls >> c.eps[d];
            } else if (key == "n") {
                ls >> n;
                c.points.resize(n, dims);
                c.labels.resize(static_cast<std::size_t>(n));
            } else {
                throw std::runtime_error(path.string() + ": unknown key " + key);
            }
        } else {
            if (row >= n) throw std::runtime_error(path.string() + ": too many rows");
            for (long d = 0; d < dims; ++d) ls >> c.points(row, d);
            ls >> c.labels[static_cast<std::size_t>(row)];
            ++row;
        }
        if (!ls && !ls.eof()) throw std::runtime_error(path.string() + ": parse error in line: " + line);
    }
    if (n < 0 || row != n) throw std::runtime_error(path.string() + ": wrong number of rows");
    return c;
}

void expectLabels(const std::string& what, const std::vector<int>& expected, const std::vector<int>& got) {
    ASSERT_EQ(expected.size(), got.size()) << what;
    int mismatches = 0;
    for (std::size_t i = 0; i < expected.size(); ++i)
        if (expected[i] != got[i] && ++mismatches <= 20)
            ADD_FAILURE() << what << ": point " << i << " expected label " << expected[i] << ", got " << got[i];
    EXPECT_EQ(mismatches, 0) << what << ": " << mismatches << " label mismatches";
}

TEST(DbscanCases, CaseFilesPresent) {
    const auto names = caseNames();
    EXPECT_GE(names.size(), 15U) << "case files missing in " << caseDir();
}

class DbscanSklearn : public ::testing::TestWithParam<std::string> {};

TEST_P(DbscanSklearn, LabelsEqualScikitLearn) {
    const Case c = readCase(GetParam());
    ASSERT_EQ(c.eps.size(), c.points.cols());
    expectLabels("case " + c.name + " (sklearn vs dbscan)", c.labels, dbscan(c.points, c.eps, c.min_samples));
    expectLabels("case " + c.name + " (sklearn vs brute force)", c.labels,
                 bruteDbscan(c.points, c.eps, c.min_samples));
}

INSTANTIATE_TEST_SUITE_P(DbscanCases, DbscanSklearn, ::testing::ValuesIn(caseNames()),
                         [](const ::testing::TestParamInfo<std::string>& case_info) { return case_info.param; });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(DbscanSklearn);

// ---------------------------------------------------------------------------------------------
// Hand-made unit tests.

Eigen::MatrixXd rows1d(const std::vector<double>& xs) {
    Eigen::MatrixXd m(static_cast<Eigen::Index>(xs.size()), 1);
    for (std::size_t i = 0; i < xs.size(); ++i) m(static_cast<Eigen::Index>(i), 0) = xs[i];
    return m;
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
    Eigen::VectorXd e(static_cast<Eigen::Index>(v.size()));
    Eigen::Index i = 0;
    for (double x : v) e[i++] = x;
    return e;
}

TEST(DbscanUnit, InclusiveRadius) {
    // Two points at distance exactly eps are neighbours; one ulp farther they are not.
    EXPECT_EQ(dbscan(rows1d({0.0, 1.0}), vec({1.0}), 2), (std::vector<int>{0, 0}));
    EXPECT_EQ(dbscan(rows1d({0.0, std::nextafter(1.0, 2.0)}), vec({1.0}), 2), (std::vector<int>{-1, -1}));
    // 3-4-5 triangle: distance exactly 5 with eps 5.
    Eigen::MatrixXd p(2, 2);
    p << 0.0, 0.0, 3.0, 4.0;
    EXPECT_EQ(dbscan(p, vec({5.0, 5.0}), 2), (std::vector<int>{0, 0}));
    // Lattice: a point with its 4 neighbours at distance 1 is core with min_samples 5.
    Eigen::MatrixXd plus(5, 2);
    plus << 0, 0, 1, 0, -1, 0, 0, 1, 0, -1;
    EXPECT_EQ(dbscan(plus, vec({1.0, 1.0}), 5), (std::vector<int>{0, 0, 0, 0, 0}));
    EXPECT_EQ(dbscan(plus, vec({1.0, 1.0}), 6), (std::vector<int>{-1, -1, -1, -1, -1}));
}

TEST(DbscanUnit, SquaredDistanceOneUlpAboveOneIsOutside) {
    // A pair whose squared scaled distance is exactly 1 + 2^-52: its square root rounds to 1.0,
    // but the rule is the squared test (sum of squares <= 1), so the points are not neighbours.
    // (sklearn 1.2's kd-tree is inconsistent here: its leaf test rejects the pair, its shortcut
    // for nodes entirely within the square-rooted upper bound accepts it.)
    Eigen::MatrixXd p(2, 2);
    p << 0.69599999999999995, 0.29299999999999998, 1.695956216816193, 0.30235758786476952;
    const double dx = p(0, 0) - p(1, 0);
    const double dy = p(0, 1) - p(1, 1);
    const double dx2 = dx * dx;
    const double dy2 = dy * dy;
    const double s = dx2 + dy2;
    ASSERT_EQ(s, std::nextafter(1.0, 2.0));
    ASSERT_EQ(std::sqrt(s), 1.0);
    EXPECT_EQ(dbscan(p, vec({1.0, 1.0}), 2), (std::vector<int>{-1, -1}));
    EXPECT_EQ(dbscan(p, vec({1.0, 1.0}), 1), (std::vector<int>{0, 1}));
}

TEST(DbscanUnit, PointCountsItself) {
    // An isolated pair at distance exactly 1: each has 2 neighbours including itself.
    const Eigen::MatrixXd p = rows1d({0.0, 1.0, 10.0});
    EXPECT_EQ(dbscan(p, vec({1.0}), 2), (std::vector<int>{0, 0, -1}));
    EXPECT_EQ(dbscan(p, vec({1.0}), 3), (std::vector<int>{-1, -1, -1}));
    // min_samples = 1: every point is core, an isolated point is its own cluster.
    EXPECT_EQ(dbscan(p, vec({1.0}), 1), (std::vector<int>{0, 0, 1}));
    // A single point.
    EXPECT_EQ(dbscan(rows1d({3.0}), vec({1.0}), 1), (std::vector<int>{0}));
    EXPECT_EQ(dbscan(rows1d({3.0}), vec({1.0}), 2), (std::vector<int>{-1}));
}

TEST(DbscanUnit, DuplicatePoints) {
    const Eigen::MatrixXd p = rows1d({2.0, 2.0, 2.0, 2.0, 2.0});
    EXPECT_EQ(dbscan(p, vec({0.1}), 5), (std::vector<int>{0, 0, 0, 0, 0}));
    EXPECT_EQ(dbscan(p, vec({0.1}), 6), (std::vector<int>{-1, -1, -1, -1, -1}));
}

TEST(DbscanUnit, BorderPointTakesFirstCluster) {
    // Cluster A at x in {-0.3, -0.2, -0.1, 0.1}, cluster B at {1.9, 2.1, 2.2, 2.3}; the bridge
    // at 1.0 reaches only 0.1 and 1.9 (3 neighbours with itself < 4): a border point of both.
    const std::vector<double> a{-0.3, -0.2, -0.1, 0.1};
    const std::vector<double> b{1.9, 2.1, 2.2, 2.3};
    auto build = [](const std::vector<std::vector<double>>& parts) {
        std::vector<double> xs;
        for (const auto& part : parts) xs.insert(xs.end(), part.begin(), part.end());
        return rows1d(xs);
    };
    const Eigen::VectorXd eps = vec({1.0});
    // A first, bridge last: A is cluster 0 and gets the bridge.
    EXPECT_EQ(dbscan(build({a, b, {1.0}}), eps, 4), (std::vector<int>{0, 0, 0, 0, 1, 1, 1, 1, 0}));
    // B first: B is cluster 0 and gets the bridge.
    EXPECT_EQ(dbscan(build({b, a, {1.0}}), eps, 4), (std::vector<int>{0, 0, 0, 0, 1, 1, 1, 1, 0}));
    // The bridge's own index does not matter (it is never a seed), only the seed order.
    EXPECT_EQ(dbscan(build({{1.0}, a, b}), eps, 4), (std::vector<int>{0, 0, 0, 0, 0, 1, 1, 1, 1}));
    // Seed order is decided by the lowest-index core point: B's 1.9 comes before all of A.
    EXPECT_EQ(dbscan(build({{1.9}, a, {2.1, 2.2, 2.3}, {1.0}}), eps, 4),
              (std::vector<int>{0, 1, 1, 1, 1, 0, 0, 0, 0}));
    // With min_samples 3 the bridge is core and merges everything into one cluster.
    EXPECT_EQ(dbscan(build({a, b, {1.0}}), eps, 3), (std::vector<int>(9, 0)));
}

TEST(DbscanUnit, PerAxisEpsIsScaling) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    Eigen::MatrixXd p(200, 3);
    for (Eigen::Index i = 0; i < p.rows(); ++i)
        for (Eigen::Index d = 0; d < p.cols(); ++d) p(i, d) = u(rng) * (d == 0 ? 10.0 : 1.0);
    const Eigen::VectorXd eps = vec({4.0, 0.7, 0.9});
    Eigen::MatrixXd scaled(p.rows(), p.cols());
    for (Eigen::Index i = 0; i < p.rows(); ++i)
        for (Eigen::Index d = 0; d < p.cols(); ++d) scaled(i, d) = p(i, d) / eps[d];
    const auto labels = dbscan(p, eps, 4);
    EXPECT_EQ(labels, dbscan(scaled, vec({1.0, 1.0, 1.0}), 4));
    // Multiplying points and eps by a power of two is exact and must not change anything.
    EXPECT_EQ(labels, dbscan(p * 8.0, eps * 8.0, 4));
    // Not everything is noise and not one cluster (the test would be vacuous otherwise).
    const int max_label = *std::max_element(labels.begin(), labels.end());
    EXPECT_GE(max_label, 1);
    EXPECT_GT(std::count(labels.begin(), labels.end(), -1), 0);
    // A large eps on one axis ignores it: labels equal the 2-D clustering of the other axes.
    Eigen::MatrixXd yz = p.rightCols(2);
    Eigen::MatrixXd flat = p;
    flat.col(0).setZero();
    EXPECT_EQ(dbscan(flat, eps, 4), dbscan(yz, vec({0.7, 0.9}), 4));
}

TEST(DbscanUnit, InvalidInputsThrow) {
    const Eigen::MatrixXd p = Eigen::MatrixXd::Zero(3, 2);
    EXPECT_THROW(dbscan(p, vec({1.0}), 2), std::invalid_argument);
    EXPECT_THROW(dbscan(p, vec({1.0, 1.0, 1.0}), 2), std::invalid_argument);
    EXPECT_THROW(dbscan(p, vec({1.0, 0.0}), 2), std::invalid_argument);
    EXPECT_THROW(dbscan(p, vec({-1.0, 1.0}), 2), std::invalid_argument);
    EXPECT_THROW(dbscan(p, vec({1.0, std::numeric_limits<double>::quiet_NaN()}), 2), std::invalid_argument);
    EXPECT_THROW(dbscan(p, vec({std::numeric_limits<double>::infinity(), 1.0}), 2), std::invalid_argument);
    EXPECT_THROW(dbscan(p, vec({1.0, 1.0}), 0), std::invalid_argument);
    EXPECT_THROW(dbscan(p, vec({1.0, 1.0}), -3), std::invalid_argument);
    Eigen::MatrixXd bad = p;
    bad(1, 1) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(dbscan(bad, vec({1.0, 1.0}), 2), std::invalid_argument);
    bad(1, 1) = -std::numeric_limits<double>::infinity();
    EXPECT_THROW(dbscan(bad, vec({1.0, 1.0}), 2), std::invalid_argument);
    EXPECT_THROW(dbscan(Eigen::MatrixXd(3, 0), Eigen::VectorXd(0), 2), std::invalid_argument);
    EXPECT_NO_THROW(dbscan(p, vec({1.0, 1.0}), 2));
}

TEST(DbscanUnit, EmptyInput) {
    EXPECT_TRUE(dbscan(Eigen::MatrixXd(0, 3), vec({1.0, 1.0, 1.0}), 5).empty());
    EXPECT_TRUE(dbscan(Eigen::MatrixXd(0, 0), Eigen::VectorXd(0), 1).empty());
    EXPECT_THROW(dbscan(Eigen::MatrixXd(0, 3), vec({1.0, 1.0, 1.0}), 0), std::invalid_argument);
}

TEST(DbscanUnit, MatchesBruteForceOnRandomClouds) {
    std::mt19937_64 rng(12345);
    for (int trial = 0; trial < 40; ++trial) {
        const auto dim = static_cast<Eigen::Index>(1 + trial % 5);
        const Eigen::Index n = 50 + 37 * (trial % 9);
        const bool snap = trial % 3 == 0;  // lattice-snapped coordinates: many exact ties
        std::uniform_real_distribution<double> u(0.0, 6.0);
        Eigen::MatrixXd p(n, dim);
        for (Eigen::Index i = 0; i < n; ++i)
            for (Eigen::Index d = 0; d < dim; ++d) p(i, d) = snap ? std::round(u(rng) * 2.0) * 0.5 : u(rng);
        Eigen::VectorXd eps(dim);
        std::uniform_real_distribution<double> ue(0.4, 1.2);
        for (Eigen::Index d = 0; d < dim; ++d) eps[d] = snap ? 0.5 * static_cast<double>(1 + d % 2) : ue(rng);
        const int min_samples = 1 + trial % 6;
        const std::string what = "random trial " + std::to_string(trial) + " (n=" + std::to_string(n) +
                                 ", dim=" + std::to_string(dim) + ", min_samples=" + std::to_string(min_samples) + ")";
        const auto labels = dbscan(p, eps, min_samples);
        expectLabels(what, bruteDbscan(p, eps, min_samples), labels);
        EXPECT_EQ(labels, dbscan(p, eps, min_samples)) << what << ": not deterministic";
    }
}

TEST(DbscanUnit, RadarTagCluster) {
    // power [dB], x, y, z [m]; eps = 3 dB, 0.3 m: a 5-point tag and scattered clutter.
    Eigen::MatrixXd p(8, 4);
    p << -20.0, 1.00, 4.00, 0.10,  //
        -60.0, -2.0, 7.00, 0.50,   //
        -21.0, 1.05, 4.02, 0.12,   //
        -19.5, 0.98, 3.97, 0.08,   //
        -35.0, 1.02, 4.01, 0.10,   // same place, far in power: noise
        -22.0, 1.10, 4.05, 0.15,   //
        -20.5, 0.95, 4.03, 0.09,   //
        -45.0, 3.00, 1.00, -0.8;
    EXPECT_EQ(dbscan(p, vec({3.0, 0.3, 0.3, 0.3}), 4), (std::vector<int>{0, -1, 0, 0, -1, 0, 0, -1}));
}

}  // namespace
