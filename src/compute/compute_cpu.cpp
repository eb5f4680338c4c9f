// The CPU reference backend of anyrig::Compute (`--backend cpu`): k-means, batched gradient
// descent and batched DTW as plain scalar loops in double precision, in the order that
// compute.hpp documents. CMakeLists.txt compiles this file with -ffp-contract=off, so that no
// a*b+c becomes a fused multiply-add, and nothing here reassociates a sum: the results are
// the same bits on every x86 instruction set, with or without -march=native. The loops that
// the compiler vectorises run over independent elements, which changes no rounding. Also here:
// the drivers that the SIMD fast path (compute_cpu_fast.cpp) shares. docs/COMPUTE.md.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "compute/compute.hpp"
#include "compute/compute_cpu.hpp"
#include "compute/dtw_reference.hpp"
#include "core/parallel.hpp"

namespace anyrig {

double dtw_reference(const double* a, int la, const double* b, int lb, int channels) {
  if (la < 1 || lb < 1 || channels < 1)
    throw std::invalid_argument("dtw_reference: lengths and channels must be at least 1 (got " +
                                std::to_string(la) + ", " + std::to_string(lb) + " and " +
                                std::to_string(channels) + ")");
  const double inf = std::numeric_limits<double>::infinity();
  // prev[j] = D(i-1, j), cur[j] = D(i, j).
  std::vector<double> prev(static_cast<size_t>(lb) + 1, inf), cur(prev.size(), inf);
  prev[0] = 0.0;
  for (int i = 1; i <= la; ++i) {
    const double* ai = a + static_cast<size_t>(i - 1) * channels;
    cur[0] = inf;
    for (int j = 1; j <= lb; ++j) {
      const double* bj = b + static_cast<size_t>(j - 1) * channels;
      double s = 0.0;
      for (int c = 0; c < channels; ++c) {
        const double t = ai[c] - bj[c];
        s += t * t;
      }
      cur[j] = std::sqrt(s) + std::min(std::min(prev[j], prev[j - 1]), cur[j - 1]);
    }
    std::swap(prev, cur);
  }
  return prev[static_cast<size_t>(lb)];
}

namespace cpu {

int workers_for(double work, double serial_below) { return work < serial_below ? 1 : thread_count(); }

namespace {

/// Assigns every point (labels overwritten; returns whether any changed) and, when
/// `accumulate`, fills the per-chunk sums (chunks x k x d) and counts (chunks x k).
bool assign_pass(const KMeansPass& ps, NearestFn nearest, std::vector<int>& labels, bool accumulate,
                 std::vector<double>& sums, std::vector<std::int64_t>& counts) {
  const std::int64_t chunks = (ps.n + kKMeansChunk - 1) / kKMeansChunk;
  const size_t kd = static_cast<size_t>(ps.k) * ps.d;
  std::atomic<bool> changed{false};
  parallel_for(chunks, workers_for(static_cast<double>(ps.n) * ps.k * ps.d, 2e5),
               [&](std::int64_t chunk, int) {
                 const std::int64_t lo = chunk * kKMeansChunk, hi = std::min(ps.n, lo + kKMeansChunk);
                 std::vector<int> nearest_of(static_cast<size_t>(hi - lo));
                 nearest(ps, lo, hi, nearest_of.data());
                 bool ch = false;
                 for (std::int64_t i = lo; i < hi; ++i)
                   if (labels[i] != nearest_of[i - lo]) {
                     ch = true;
                     labels[i] = nearest_of[i - lo];
                   }
                 if (ch) changed.store(true, std::memory_order_relaxed);
                 if (!accumulate) return;
                 double* s = sums.data() + chunk * kd;
                 std::int64_t* cnt = counts.data() + chunk * ps.k;
                 std::fill(s, s + kd, 0.0);
                 std::fill(cnt, cnt + ps.k, std::int64_t{0});
                 for (std::int64_t i = lo; i < hi; ++i) {
                   const double* p = ps.points + i * ps.d;
                   double* sl = s + static_cast<size_t>(labels[i]) * ps.d;
                   for (int c = 0; c < ps.d; ++c) sl[c] += p[c];
                   ++cnt[labels[i]];
                 }
               });
  return changed.load();
}

}  // namespace

KMeansResult lloyd(const RowMatrix& points, const RowMatrix& init, int max_iterations, NearestFn nearest) {
  check_kmeans_arguments(points, init, max_iterations);
  KMeansPass ps;
  ps.points = points.data();
  ps.n = points.rows();
  ps.d = static_cast<int>(points.cols());
  ps.k = static_cast<int>(init.rows());

  KMeansResult r;
  r.centroids = init;
  r.labels.assign(static_cast<size_t>(ps.n), -1);
  ps.centroids = r.centroids.data();

  const std::int64_t chunks = (ps.n + kKMeansChunk - 1) / kKMeansChunk;
  std::vector<double> sums(static_cast<size_t>(chunks) * ps.k * ps.d);
  std::vector<std::int64_t> counts(static_cast<size_t>(chunks) * ps.k);

  // Initial assignment, accumulating the sums for the first update.
  assign_pass(ps, nearest, r.labels, max_iterations > 0, sums, counts);
  for (int it = 1; it <= max_iterations; ++it) {
    // Update: each cluster's mean, partial sums added in chunk order; empty clusters stay.
    for (int j = 0; j < ps.k; ++j) {
      std::int64_t count = 0;
      for (std::int64_t ch = 0; ch < chunks; ++ch) count += counts[ch * ps.k + j];
      if (count == 0) continue;
      for (int c = 0; c < ps.d; ++c) {
        double s = 0.0;
        for (std::int64_t ch = 0; ch < chunks; ++ch) s += sums[(ch * ps.k + j) * ps.d + c];
        r.centroids(j, c) = s / static_cast<double>(count);
      }
    }
    r.iterations = it;
    // Assignment against the updated centroids (with the sums for the next update if any).
    if (!assign_pass(ps, nearest, r.labels, it < max_iterations, sums, counts)) {
      r.converged = true;
      break;
    }
  }
  return r;
}

std::vector<RowMatrix> gd_blocks(const std::vector<GramProblem>& problems, const GdParams& params,
                                 Eigen::Index block_cols, const GdBlockFn& block) {
  check_gd_arguments(problems, params);
  std::vector<RowMatrix> out(problems.size());
  if (problems.empty()) return out;
  const Eigen::Index n = problems[0].G.rows();
  for (size_t p = 0; p < problems.size(); ++p) out[p].setZero(n, problems[p].B.cols());
  if (n == 0) return out;
  struct Task {
    size_t problem;
    Eigen::Index col;
  };
  std::vector<Task> tasks;
  for (size_t p = 0; p < problems.size(); ++p)
    for (Eigen::Index c = 0; c < problems[p].B.cols(); c += block_cols) tasks.push_back({p, c});
  const double work = static_cast<double>(tasks.size()) * block_cols * n * n * params.iterations;
  parallel_for(static_cast<std::int64_t>(tasks.size()), workers_for(work, 2e6), [&](std::int64_t t, int) {
    const Task task = tasks[t];
    const GramProblem& pr = problems[task.problem];
    block(pr, task.col, std::min(block_cols, pr.B.cols() - task.col), out[task.problem]);
  });
  return out;
}

}  // namespace cpu

namespace {

using cpu::KMeansPass;

/// cpu::NearestFn of the reference: each point's squared distances to all centroids, summed
/// over the dimensions in order (the loop over the centroids inside, over a transposed copy,
/// so that it vectorises without changing any sum), then the first strict minimum.
void nearest_reference(const KMeansPass& ps, std::int64_t lo, std::int64_t hi, int* labels) {
  const int k = ps.k, d = ps.d;
  std::vector<double> ct(static_cast<size_t>(k) * d), s(static_cast<size_t>(k));  // ct[c*k + j]
  for (int j = 0; j < k; ++j)
    for (int c = 0; c < d; ++c) ct[static_cast<size_t>(c) * k + j] = ps.centroids[static_cast<size_t>(j) * d + c];
  for (std::int64_t i = lo; i < hi; ++i) {
    const double* p = ps.points + i * d;
    std::fill(s.begin(), s.end(), 0.0);
    for (int c = 0; c < d; ++c) {
      const double pc = p[c];
      const double* row = ct.data() + static_cast<size_t>(c) * k;
      for (int j = 0; j < k; ++j) {
        const double t = pc - row[j];
        s[j] += t * t;
      }
    }
    double best = std::numeric_limits<double>::infinity();
    int label = 0;
    for (int j = 0; j < k; ++j)
      if (s[j] < best) {
        best = s[j];
        label = j;
      }
    labels[i - lo] = label;
  }
}

/// Targets a gradient-descent task (a block of the work spread over the threads).
constexpr Eigen::Index kGdBlock = 64;
/// Targets run together through all iterations: a row of the residual stays in registers.
constexpr int kGdStrip = 8;

/// `iterations` steps of theta <- theta - alpha * r, r = G theta - B (each entry of G theta
/// summed over j in order from 0.0, then B subtracted; theta updated after the whole r), on
/// columns [col, col + w) of one problem, kGdStrip columns at a time (the last strip padded
/// with zero columns, which stay zero). The loops over a strip's columns are independent
/// lanes: vectorising them changes no rounding.
void gd_block_reference(const GramProblem& pr, Eigen::Index col, Eigen::Index w, RowMatrix& theta,
                        const GdParams& params) {
  const Eigen::Index n = pr.G.rows();
  const double* G = pr.G.data();  // row-major n x n
  const double alpha = params.alpha;
  std::vector<double> th(static_cast<size_t>(n) * kGdStrip), r(th.size()), b(th.size());
  for (Eigen::Index c0 = 0; c0 < w; c0 += kGdStrip) {
    const int cols = static_cast<int>(std::min<Eigen::Index>(kGdStrip, w - c0));
    std::fill(th.begin(), th.end(), 0.0);
    std::fill(b.begin(), b.end(), 0.0);
    for (Eigen::Index i = 0; i < n; ++i)
      for (int t = 0; t < cols; ++t) b[i * kGdStrip + t] = pr.B(i, col + c0 + t);
    for (int it = 0; it < params.iterations; ++it) {
      for (Eigen::Index i = 0; i < n; ++i) {
        double acc[kGdStrip] = {};
        for (Eigen::Index j = 0; j < n; ++j) {
          const double g = G[i * n + j];
          // Not unrolled first, so that GCC vectorises this loop over t (one vector op a j)
          // rather than the loop over j with shuffles, which runs several times slower.
#pragma GCC unroll 1
          for (int t = 0; t < kGdStrip; ++t) acc[t] += g * th[j * kGdStrip + t];
        }
        for (int t = 0; t < kGdStrip; ++t) r[i * kGdStrip + t] = acc[t] - b[i * kGdStrip + t];
      }
      for (size_t e = 0; e < th.size(); ++e) th[e] -= alpha * r[e];
    }
    for (Eigen::Index i = 0; i < n; ++i)
      for (int t = 0; t < cols; ++t) theta(i, col + c0 + t) = th[i * kGdStrip + t];
  }
}

/// Pairs a DTW task.
constexpr int kDtwPairsPerTask = 8;

std::vector<double> dtw_batch_reference(const DtwBatch& b) {
  check_dtw_arguments(b);
  std::vector<double> result(static_cast<size_t>(b.pairs), 0.0);
  const int tasks = (b.pairs + kDtwPairsPerTask - 1) / kDtwPairsPerTask;
  const double cells = static_cast<double>(b.pairs) * b.length_a * b.length_b * b.channels;
  const size_t na = static_cast<size_t>(b.length_a) * b.channels, nb = static_cast<size_t>(b.length_b) * b.channels;
  parallel_for(tasks, cpu::workers_for(cells, 2e5), [&](std::int64_t task, int) {
    const int first = static_cast<int>(task) * kDtwPairsPerTask;
    for (int p = first; p < std::min(b.pairs, first + kDtwPairsPerTask); ++p)
      result[p] = dtw_reference(b.a.data() + p * na, b.length_a, b.b.data() + p * nb, b.length_b, b.channels);
  });
  return result;
}

class CpuReference final : public Compute {
 public:
  std::string name() const override {
    return "cpu: reference, " + std::to_string(thread_count()) + " threads";
  }
  KMeansResult kmeans(const RowMatrix& points, const RowMatrix& init, int max_iterations) override {
    return cpu::lloyd(points, init, max_iterations, nearest_reference);
  }
  std::vector<RowMatrix> gradient_descent(const std::vector<GramProblem>& problems,
                                          const GdParams& params) override {
    return cpu::gd_blocks(problems, params, kGdBlock,
                          [&](const GramProblem& pr, Eigen::Index col, Eigen::Index w, RowMatrix& theta) {
                            gd_block_reference(pr, col, w, theta, params);
                          });
  }
  std::vector<double> dtw(const DtwBatch& batch) override { return dtw_batch_reference(batch); }
};

}  // namespace

std::unique_ptr<Compute> make_cpu_compute() { return std::make_unique<CpuReference>(); }

}  // namespace anyrig
