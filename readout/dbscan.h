#pragma once
// DBSCAN (Ester et al. 1996) with scikit-learn's semantics (sklearn.cluster.DBSCAN, v1.2):
//  - axis d of every point is divided by eps[d]; neighbours are points at Euclidean distance
//    <= 1 in the scaled space (inclusive radius), found with a nanoflann kd-tree;
//  - a point counts itself: it is a core point when it has >= min_samples neighbours including itself;
//  - clusters are seeded from core points in index order and grown depth-first; a border point
//    takes the label of the first cluster that reaches it; labels 0, 1, ... in seed order, -1 noise.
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
