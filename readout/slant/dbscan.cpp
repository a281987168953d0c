#include "readout/slant/dbscan.h"

#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <nanoflann.hpp>

namespace tagforge::readout {
namespace {

// Points after per-axis scaling (x / eps[d]), row-major, as a nanoflann dataset adaptor.
struct ScaledCloud {
    std::vector<double> xs;
    std::size_t n = 0;
    std::size_t dim = 0;

    const double* point(std::size_t i) const { return xs.data() + i * dim; }

    std::size_t kdtree_get_point_count() const { return n; }
    double kdtree_get_pt(std::size_t i, std::size_t d) const { return xs[i * dim + d]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox& /*bb*/) const {
        return false;
    }
};

using Metric = nanoflann::L2_Simple_Adaptor<double, ScaledCloud, double, std::size_t>;
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<Metric, ScaledCloud, -1, std::size_t>;

// The kd-tree is searched with a slightly larger squared radius than 1 (nanoflann keeps only
// dist < radius, sums in its own order and prunes with incrementally updated box distances);
// every candidate is then re-tested with the exact rule below, so the pad only has to exceed
// the accumulated rounding of those computations (a few ulp of 1 for the boxes that matter).
constexpr double kSearchRadiusSq = 1.0 + 1e-6;

// The inclusive neighbourhood rule, evaluated exactly as scikit-learn's kd-tree does for the
// euclidean metric: the squared distance summed over the axes in order, compared <= 1.
// Contraction into fused multiply-adds would change the rounding, so it is disabled here.
#if defined(__clang__)
bool withinUnitBall(const double* a, const double* b, std::size_t dim) {
#pragma clang fp contract(off)
#elif defined(__GNUC__)
__attribute__((optimize("fp-contract=off"))) bool withinUnitBall(const double* a, const double* b,
                                                                   std::size_t dim) {
#else
bool withinUnitBall(const double* a, const double* b, std::size_t dim) {
#endif
    double sum = 0.0;
    for (std::size_t d = 0; d < dim; ++d) {
        const double diff = a[d] - b[d];
        const double sq = diff * diff;
        sum = sum + sq;
    }
    return sum <= 1.0;
}

// nanoflann result-set callback that keeps only the candidates passing the exact test.
class ExactUnitBall {
public:
    ExactUnitBall(const ScaledCloud& cloud, const double* query, std::vector<int>& out)
        : cloud_(cloud), query_(query), out_(out) {}

    double worstDist() const { return kSearchRadiusSq; }
    bool full() const { return true; }
    std::size_t size() const { return out_.size(); }
    bool addPoint(double /*dist*/, std::size_t index) {
        if (withinUnitBall(query_, cloud_.point(index), cloud_.dim)) out_.push_back(static_cast<int>(index));
        return true;  // keep searching
    }

private:
    const ScaledCloud& cloud_;
    const double* query_;
    std::vector<int>& out_;
};

void validate(const Eigen::MatrixXd& points, const Eigen::VectorXd& eps) {
    if (points.cols() < 1) throw std::invalid_argument("dbscan: points must have at least one column (axis)");
    if (eps.size() != points.cols())
        throw std::invalid_argument("dbscan: eps has " + std::to_string(eps.size()) + " entries but points have " +
                                    std::to_string(points.cols()) + " columns");
    for (Eigen::Index d = 0; d < eps.size(); ++d)
        if (!std::isfinite(eps[d]) || !(eps[d] > 0.0))
            throw std::invalid_argument("dbscan: eps[" + std::to_string(d) + "] must be finite and > 0");
    if (points.rows() > static_cast<Eigen::Index>(std::numeric_limits<int>::max()))
        throw std::invalid_argument("dbscan: too many points for int labels");
    for (Eigen::Index i = 0; i < points.rows(); ++i)
        for (Eigen::Index d = 0; d < points.cols(); ++d)
            if (!std::isfinite(points(i, d)))
                throw std::invalid_argument("dbscan: point " + std::to_string(i) + " axis " + std::to_string(d) +
                                            " is not finite (NaN or infinite)");
}

}  // namespace

std::vector<int> dbscan(const Eigen::MatrixXd& points, const Eigen::VectorXd& eps, int min_samples) {
    if (min_samples < 1) throw std::invalid_argument("dbscan: min_samples must be >= 1");
    if (points.rows() == 0) return {};
    validate(points, eps);

    ScaledCloud cloud;
    cloud.n = static_cast<std::size_t>(points.rows());
    cloud.dim = static_cast<std::size_t>(points.cols());
    cloud.xs.resize(cloud.n * cloud.dim);
    for (std::size_t i = 0; i < cloud.n; ++i)
        for (std::size_t d = 0; d < cloud.dim; ++d)
            cloud.xs[i * cloud.dim + d] =
                points(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(d)) / eps[static_cast<Eigen::Index>(d)];

    const KdTree tree(static_cast<KdTree::Dimension>(cloud.dim), cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));

    // Neighbourhoods (each point included in its own) in compressed rows: the neighbours of
    // point i are flat[offsets[i] .. offsets[i + 1]).
    std::vector<std::size_t> offsets(cloud.n + 1, 0);
    std::vector<int> flat;
    flat.reserve(cloud.n * 4);
    const nanoflann::SearchParams params(32, 0.0F, false);
    for (std::size_t i = 0; i < cloud.n; ++i) {
        ExactUnitBall result(cloud, cloud.point(i), flat);
        tree.findNeighbors(result, cloud.point(i), params);
        offsets[i + 1] = flat.size();
    }

    const auto minCount = static_cast<std::size_t>(min_samples);
    std::vector<char> core(cloud.n, 0);
    for (std::size_t i = 0; i < cloud.n; ++i) core[i] = (offsets[i + 1] - offsets[i] >= minCount) ? 1 : 0;

    // Seed clusters from unlabelled core points in index order; grow each one depth-first from
    // a stack. Only core points expand; a point keeps the first label it receives, so a border
    // point reachable from several clusters belongs to the one seeded first.
    std::vector<int> labels(cloud.n, -1);
    std::vector<int> stack;
    int next_label = 0;
    for (std::size_t seed = 0; seed < cloud.n; ++seed) {
        if (labels[seed] != -1 || !core[seed]) continue;
        std::size_t p = seed;
        for (;;) {
            if (labels[p] == -1) {
                labels[p] = next_label;
                if (core[p])
                    for (std::size_t k = offsets[p]; k < offsets[p + 1]; ++k)
                        if (labels[static_cast<std::size_t>(flat[k])] == -1) stack.push_back(flat[k]);
            }
            if (stack.empty()) break;
            p = static_cast<std::size_t>(stack.back());
            stack.pop_back();
        }
        ++next_label;
    }
    return labels;
}

}  // namespace tagforge::readout
