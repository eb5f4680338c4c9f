// k-means over joints (paper IV-A): k = the largest joint count among the training skeletons,
// initial centroids = the joints of the skeleton with the most joints (ties: first in sorted
// path order), Lloyd iterations on the compute backend until no label changes.
#pragma once
#include <string>
#include <vector>

#include "compute/compute.hpp"

namespace anyrig {

struct KMeansOptions {
  int k = 0;                  ///< 0: the largest joint count (the paper's choice)
  int max_iterations = 100;   ///< Lloyd rounds at most
  void check() const;         ///< throws std::invalid_argument
};

struct Clustering {
  RowMatrix centroids;        ///< k x d
  std::vector<int> labels;    ///< one per point
  std::vector<int> sizes;     ///< points per cluster
  int iterations = 0;
  bool converged = false;
  int init_clip = -1;         ///< the clip whose joints seeded the centroids
};

/// `points` are the joints (rows) to cluster; `clip_of_row` says which clip each row is from
/// and `clip_names` the clips' paths (for the tie rule). Throws std::invalid_argument when k
/// exceeds the largest skeleton's joint count.
Clustering cluster_joints(const RowMatrix& points, const std::vector<int>& clip_of_row,
                          const std::vector<std::string>& clip_names, const KMeansOptions& options,
                          Compute& compute);

/// Index of the nearest centroid (squared distance over the first `dims` columns; -1: all),
/// ties to the lowest index; where `allowed` is given (one entry a centroid), among those it
/// marks non-zero only, -1 when it marks none.
int nearest_centroid(const RowMatrix& centroids, const double* point, int dims = -1,
                     const std::vector<char>* allowed = nullptr);

}  // namespace anyrig
