// Seeded random inputs of the compute interface at the sizes the speed targets name, shared by
// bench/ and `anyrig bench` so that both measure the same work.
#pragma once
#include <cstdint>
#include <vector>

#include "compute/compute.hpp"

namespace anyrig {

/// 31 clusters x 720 targets (6 channels x 120 frames), n = 9 coefficients (8 features + bias),
/// G and B from normal X and Y of 60 rows: the gradient descent of one CMU-scale training run.
std::vector<GramProblem> gd_workload(std::uint64_t seed);

/// `pairs` pairs of 120-frame, 3-channel curves, uniform in [-1, 1].
DtwBatch dtw_workload(int pairs, std::uint64_t seed);

/// n points in d = 8 around 7 offsets, and k = 31 initial centroids picked from the points.
void kmeans_workload(int n, std::uint64_t seed, RowMatrix& points, RowMatrix& init);

}  // namespace anyrig
