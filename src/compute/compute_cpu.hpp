// What the CPU reference (compute_cpu.cpp) and its SIMD fast path (compute_cpu_fast.cpp) share:
// the Lloyd loop with its fixed chunking and the split of gradient descent into column blocks,
// so that the two differ only in their inner loops. Internal to compute/ (docs/COMPUTE.md).
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "compute/compute.hpp"

namespace anyrig::cpu {

/// Points per task of a k-means pass. Fixed (not derived from the thread count) so that the
/// per-chunk partial sums, added in chunk order, give the same centroids on any thread count.
constexpr std::int64_t kKMeansChunk = 8192;

/// The data of one assignment pass: n points and k centroids of dimension d, row-major.
struct KMeansPass {
  const double* points = nullptr;
  std::int64_t n = 0;
  int d = 0;
  int k = 0;
  const double* centroids = nullptr;
};

/// Writes the nearest centroid of each point in [lo, hi) to labels[0 .. hi-lo): squared
/// Euclidean distance summed over the dimensions in order, ties to the lowest index, a point
/// whose distances are all NaN to 0.
using NearestFn = void (*)(const KMeansPass& pass, std::int64_t lo, std::int64_t hi, int* labels);

/// Lloyd's k-means as documented in compute.hpp, the assignment done by `nearest`: chunks of
/// kKMeansChunk points, each chunk's sums taken in point order, the chunks' sums added in
/// chunk order; an empty cluster keeps its centroid.
KMeansResult lloyd(const RowMatrix& points, const RowMatrix& init, int max_iterations, NearestFn nearest);

/// Computes `cols` columns of one problem's theta, from column `col` on, into theta (which
/// holds zeros there).
using GdBlockFn = std::function<void(const GramProblem& problem, Eigen::Index col,
                                     Eigen::Index cols, RowMatrix& theta)>;

/// Batched gradient descent as documented in compute.hpp: every problem's targets cut into
/// blocks of `block_cols` columns (the last one shorter), the blocks spread over the threads.
/// The columns of theta evolve independently, so the blocking changes no result.
std::vector<RowMatrix> gd_blocks(const std::vector<GramProblem>& problems, const GdParams& params,
                                 Eigen::Index block_cols, const GdBlockFn& block);

/// Worker threads for a job of about `work` multiply-adds: one below `serial_below` (the
/// threads' start would cost more than they save), else thread_count().
int workers_for(double work, double serial_below);

}  // namespace anyrig::cpu
