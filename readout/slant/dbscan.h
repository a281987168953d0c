#pragma once
// DBSCAN (Ester et al. 1996) with scikit-learn's semantics (sklearn.cluster.DBSCAN, v1.2):
//  - axis d of every point is divided by eps[d]; neighbours are points at Euclidean distance
//    <= 1 in the scaled space (inclusive radius), found with a nanoflann kd-tree;
//  - a point counts itself: it is a core point when it has >= min_samples neighbours including itself;
//  - clusters are seeded from core points in index order and grown depth-first; a border point
//    takes the label of the first cluster that reaches it; labels 0, 1, ... in seed order, -1 noise.
//  - the radius test is evaluated exactly as sklearn's kd-tree/ball-tree path does: scaled
//    s_d = x_d / eps[d], squared distance summed over the axes in order, compared <= 1.0 (the
//    kd-tree is only a candidate filter). Points on a lattice with spacing eps are therefore
//    neighbours exactly when their scaled coordinates round to distance <= 1 (e.g. x = 0.1 * i
//    with eps 0.1 is not a clean lattice after division). sklearn's algorithm="brute" (picked by
//    "auto" for <= 11 points) uses an inexact |a|^2 - 2ab + |b|^2 formula and can differ there;
//    sklearn's kd-tree also accepts a pair at squared distance exactly 1 + 2^-52 (sqrt rounds
//    to 1) when a whole tree node passes its square-rooted bound, which is rejected here.
//  - throws std::invalid_argument when min_samples < 1, and for a non-empty input when
//    points.cols() < 1, eps.size() != points.cols(), an eps[d] is not finite and > 0, or a
//    coordinate is NaN or infinite. An input with no rows returns empty labels.
//  - deterministic; O(n log n) for bounded neighbourhoods, memory O(sum of neighbourhood sizes).
//
// | parameter   | unit            | default | valid range        |
// |-------------|-----------------|---------|--------------------|
// | eps[d]      | unit of axis d  | -       | > 0, one per axis  |
// | min_samples | -               | 5       | >= 1               |
#include <vector>

#include <Eigen/Core>

namespace tagforge::readout {

// points: one row per point, one column per axis (any dimension >= 1). eps.size() == points.cols().
std::vector<int> dbscan(const Eigen::MatrixXd& points, const Eigen::VectorXd& eps, int min_samples);

}  // namespace tagforge::readout
