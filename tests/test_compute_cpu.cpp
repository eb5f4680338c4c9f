// The CPU backends of anyrig::Compute: the reference ("cpu", make_cpu_compute) against plain
// definitions written here and by hand, its independence of the instruction set (no fused
// multiply-add), and the SIMD fast path ("cpu-fast") against the reference on random inputs
// within the tolerances docs/COMPUTE.md states. The behaviour tests run on both backends.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "compute/compute.hpp"
#include "compute/dtw_reference.hpp"
#include "test_support.hpp"

namespace anyrig {
namespace {

// ---------------------------------------------------------------------------------------------
// Definitions to compare with

/// Plain Lloyd with the documented semantics (compute.hpp, docs/COMPUTE.md), without the
/// backends' chunking: assign; then per iteration: update, re-assign, stop when no label changed.
KMeansResult kmeans_reference(const RowMatrix& x, const RowMatrix& init, int max_iterations) {
  const auto n = x.rows(), k = init.rows(), d = x.cols();
  KMeansResult r;
  r.centroids = init;
  r.labels.assign(n, -1);
  auto assign = [&] {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      int best = 0;
      double bd = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < k; ++j) {
        double s = 0.0;
        for (Eigen::Index c = 0; c < d; ++c) {
          const double t = x(i, c) - r.centroids(j, c);
          s += t * t;
        }
        if (s < bd) {
          bd = s;
          best = static_cast<int>(j);
        }
      }
      if (r.labels[i] != best) changed = true;
      r.labels[i] = best;
    }
    return changed;
  };
  assign();
  for (int it = 1; it <= max_iterations; ++it) {
    RowMatrix sum = RowMatrix::Zero(k, d);
    std::vector<int> count(k, 0);
    for (Eigen::Index i = 0; i < n; ++i) {
      sum.row(r.labels[i]) += x.row(i);
      ++count[r.labels[i]];
    }
    for (Eigen::Index j = 0; j < k; ++j)
      if (count[j] > 0) r.centroids.row(j) = sum.row(j) / count[j];
    r.iterations = it;
    if (!assign()) {
      r.converged = true;
      break;
    }
  }
  return r;
}

/// Naive gradient descent, exactly the documented update.
RowMatrix gd_reference(const GramProblem& p, double alpha, int iterations) {
  RowMatrix theta = RowMatrix::Zero(p.B.rows(), p.B.cols());
  for (int it = 0; it < iterations; ++it) {
    RowMatrix grad = p.G * theta - p.B;
    theta = theta - alpha * grad;
  }
  return theta;
}

/// A random well-conditioned Gram problem: G = X^T X / m with m >> n, B = X^T Y / m.
GramProblem random_problem(int n, int targets, std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const int m = 4 * n + 20;
  RowMatrix X(m, n), Y(m, targets);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) X(i, j) = g(rng);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < targets; ++j) Y(i, j) = g(rng);
  GramProblem p;
  p.G = X.transpose() * X / m;
  p.B = X.transpose() * Y / m;
  return p;
}

double rel_err(const RowMatrix& a, const RowMatrix& b) {
  const double scale = std::max(b.norm(), 1e-300);
  return (a - b).norm() / scale;
}


/// DTW of pair p of a batch by the plain definition.
double reference_pair(const DtwBatch& b, int p) {
  return dtw_reference(b.a.data() + static_cast<size_t>(p) * b.length_a * b.channels, b.length_a,
                       b.b.data() + static_cast<size_t>(p) * b.length_b * b.channels, b.length_b, b.channels);
}

/// The behaviour tests run on both CPU backends; the name says which.
class CpuBackend : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Compute> cpu = make_compute(GetParam());
};
using CpuDtw = CpuBackend;
using CpuKMeans = CpuBackend;
using CpuGd = CpuBackend;

std::string backend_label(const ::testing::TestParamInfo<std::string>& info) {
  return info.param == "cpu" ? "reference" : "fast";
}

// ---------------------------------------------------------------------------------------------
// DTW

TEST(DtwReference, HandComputedWarp) {
  // a = (0, 2), b = (0, 1, 2), one channel: costs |a_i - b_j| = [0 1 2; 2 1 0], so
  // D = [0 1 3; 2 1 1] and the warp (1,1) (2,2) (2,3) costs 0 + 1 + 0 = 1.
  const double a[] = {0.0, 2.0}, b[] = {0.0, 1.0, 2.0};
  EXPECT_EQ(dtw_reference(a, 2, b, 3, 1), 1.0);
  EXPECT_EQ(dtw_reference(b, 3, a, 2, 1), 1.0);
  // Three channels: one frame each, the Euclidean distance (3, 4, 0) -> 5.
  const double p[] = {1.0, 2.0, 3.0}, q[] = {4.0, 6.0, 3.0};
  EXPECT_EQ(dtw_reference(p, 1, q, 1, 3), 5.0);
  // A repeated frame costs nothing more: (1, 1, 5) against (1, 5).
  const double r[] = {1.0, 1.0, 5.0}, t[] = {1.0, 5.0};
  EXPECT_EQ(dtw_reference(r, 3, t, 2, 1), 0.0);
}

TEST(DtwReference, RefusesEmptyCurves) {
  const double a[] = {1.0};
  EXPECT_THROW(dtw_reference(a, 0, a, 1, 1), std::invalid_argument);
  EXPECT_THROW(dtw_reference(a, 1, a, 0, 1), std::invalid_argument);
  EXPECT_THROW(dtw_reference(a, 1, a, 1, 0), std::invalid_argument);
}

TEST(CpuReference, DtwIsTheDefinitionPairByPair) {
  // Batching, slicing and threads change nothing: every pair is dtw_reference's bits.
  auto cpu = make_cpu_compute();
  struct Shape {
    int pairs, la, lb, ch;
  };
  const Shape shapes[] = {{21, 1, 1, 3}, {21, 1, 7, 3}, {21, 6, 1, 3}, {21, 9, 4, 3}, {21, 17, 17, 1},
                          {21, 8, 11, 2}, {21, 12, 10, 5}, {203, 60, 50, 3}};
  unsigned seed = 1;
  for (const auto& s : shapes) {
    const DtwBatch b = anyrig::testing::random_dtw_batch(s.pairs, s.la, s.lb, s.ch, seed++);
    const auto got = cpu->dtw(b);
    ASSERT_EQ(got.size(), static_cast<size_t>(s.pairs));
    for (int p = 0; p < s.pairs; ++p)
      EXPECT_EQ(got[p], reference_pair(b, p)) << "la=" << s.la << " lb=" << s.lb << " ch=" << s.ch << " pair " << p;
  }
}

TEST(CpuReference, FrameCostIsNotFused) {
  // One-frame pairs: the cost is sqrt(t0*t0 + t1*t1 + t2*t2) with every product and sum
  // rounded on its own. Fusing a*b+c (as -march=native with FMA does by default) changes the
  // result of many of these pairs; the reference must give the unfused bits on every build.
  auto cpu = make_cpu_compute();
  DtwBatch b = anyrig::testing::random_dtw_batch(4000, 1, 1, 3, 4242);
  const auto got = cpu->dtw(b);
  int fused_differs = 0;
  for (int p = 0; p < b.pairs; ++p) {
    volatile double s = 0.0;  // volatile: each step rounded, whatever this file's flags
    double fused = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double t = b.a[p * 3 + c] - b.b[p * 3 + c];
      volatile double sq = t * t;
      s = s + sq;
      fused = std::fma(t, t, fused);
    }
    const double want = std::sqrt(static_cast<double>(s));
    EXPECT_EQ(got[p], want) << "pair " << p;
    if (std::sqrt(fused) != want) ++fused_differs;
  }
  EXPECT_GT(fused_differs, 0) << "no input here tells fused from unfused: the test has no teeth";
}

TEST(CpuReference, GradientStepIsNotFused) {
  // n = 1: theta1 = alpha*b, r = g*theta1 - b, theta2 = theta1 - alpha*r, every operation
  // rounded alone. Pick (g, b) where fusing either multiply-add would change theta2.
  auto cpu = make_cpu_compute();
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(0.5, 2.0);
  const double alpha = 0.3;
  int found = 0;
  for (int tries = 0; tries < 1000 && found < 20; ++tries) {
    const double g = u(rng), bv = u(rng);
    volatile double th1 = 0.0 - alpha * (0.0 * g - bv);
    volatile double gth = g * th1;
    volatile double r = gth - bv;
    volatile double step = alpha * r;
    const double unfused = th1 - step;
    const double fused = std::fma(-alpha, std::fma(g, th1, -bv), th1);
    if (fused == unfused) continue;
    ++found;
    GramProblem pr;
    pr.G = RowMatrix::Constant(1, 1, g);
    pr.B = RowMatrix::Constant(1, 1, bv);
    GdParams params;
    params.alpha = alpha;
    params.iterations = 2;
    EXPECT_EQ(cpu->gradient_descent({pr}, params)[0](0, 0), unfused) << "g " << g << " b " << bv;
  }
  EXPECT_EQ(found, 20) << "too few inputs tell fused from unfused";
}

TEST_P(CpuDtw, LengthOneIsTheFrameDistance) {
  DtwBatch b;
  b.pairs = 1;
  b.length_a = 1;
  b.length_b = 1;
  b.channels = 3;
  b.a = {1.0, 2.0, 3.0};
  b.b = {4.0, 6.0, 3.0};
  EXPECT_DOUBLE_EQ(cpu->dtw(b)[0], 5.0);
}

TEST_P(CpuDtw, ZeroOnIdenticalCurves) {
  DtwBatch b = anyrig::testing::random_dtw_batch(19, 40, 40, 3, 7);
  b.b = b.a;
  for (double v : cpu->dtw(b)) EXPECT_EQ(v, 0.0);
}

TEST_P(CpuDtw, Symmetric) {
  DtwBatch ab = anyrig::testing::random_dtw_batch(37, 23, 31, 3, 11);
  DtwBatch ba = ab;
  std::swap(ba.a, ba.b);
  std::swap(ba.length_a, ba.length_b);
  const auto x = cpu->dtw(ab), y = cpu->dtw(ba);
  for (int p = 0; p < ab.pairs; ++p) EXPECT_NEAR(x[p], y[p], 1e-12 * x[p]);
}

TEST_P(CpuDtw, SmallForATimeShiftedPeriodicCurve) {
  const int T = 120, pairs = 2;
  DtwBatch b;
  b.pairs = pairs;
  b.length_a = T;
  b.length_b = T;
  b.channels = 3;
  b.a.resize(pairs * T * 3);
  b.b.resize(pairs * T * 3);
  const double w = 2.0 * M_PI / 40.0;  // period 40 frames
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < T; ++i)
    for (int c = 0; c < 3; ++c) {
      b.a[i * 3 + c] = std::sin(w * i + c);
      b.b[i * 3 + c] = std::sin(w * (i + 5) + c);  // pair 0: shifted by 5 frames
      b.a[(T + i) * 3 + c] = std::sin(w * i + c);
      b.b[(T + i) * 3 + c] = u(rng);  // pair 1: noise of a similar amplitude
    }
  const auto d = cpu->dtw(b);
  EXPECT_GT(d[1], 0.0);
  EXPECT_LT(d[0], 0.1 * d[1]) << "shifted " << d[0] << " random " << d[1];
}

TEST_P(CpuDtw, BatchedEqualsSinglePairs) {
  for (int pairs : {1, 7, 15, 17, 33, 100}) {
    DtwBatch b = anyrig::testing::random_dtw_batch(pairs, 26, 19, 3, 100 + pairs);
    const auto all = cpu->dtw(b);
    ASSERT_EQ(all.size(), static_cast<size_t>(pairs));
    for (int p = 0; p < pairs; ++p) {
      DtwBatch one;
      one.pairs = 1;
      one.length_a = b.length_a;
      one.length_b = b.length_b;
      one.channels = 3;
      one.a.assign(b.a.begin() + p * 26 * 3, b.a.begin() + (p + 1) * 26 * 3);
      one.b.assign(b.b.begin() + p * 19 * 3, b.b.begin() + (p + 1) * 19 * 3);
      EXPECT_EQ(cpu->dtw(one)[0], all[p]) << "pairs " << pairs << " pair " << p;
    }
  }
}

TEST_P(CpuDtw, ZeroPairsAndBadShapes) {
  DtwBatch empty;
  EXPECT_TRUE(cpu->dtw(empty).empty());
  DtwBatch b = anyrig::testing::random_dtw_batch(3, 5, 5, 3, 1);
  b.a.pop_back();
  EXPECT_THROW(cpu->dtw(b), std::invalid_argument);
  DtwBatch z = anyrig::testing::random_dtw_batch(3, 5, 5, 3, 1);
  z.length_a = 0;
  EXPECT_THROW(cpu->dtw(z), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Backends, CpuDtw, ::testing::Values("cpu", "cpu-fast"), backend_label);

// ---------------------------------------------------------------------------------------------
// k-means

RowMatrix rows(std::initializer_list<std::initializer_list<double>> v) {
  RowMatrix m(v.size(), v.begin()->size());
  int i = 0;
  for (const auto& r : v) {
    int j = 0;
    for (double x : r) m(i, j++) = x;
    ++i;
  }
  return m;
}

TEST_P(CpuKMeans, HandMadeTwoDimensionalCase) {
  // Two blobs around (0,0) and (10,10); initial centroids at (1,1) and (9,8).
  const RowMatrix pts = rows({{0, 0}, {1, 0}, {0, 1}, {10, 10}, {11, 10}, {10, 11}, {2, 2}});
  const RowMatrix init = rows({{1, 1}, {9, 8}});
  const auto r = cpu->kmeans(pts, init, 100);
  EXPECT_EQ(r.labels, (std::vector<int>{0, 0, 0, 1, 1, 1, 0}));
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 1);  // the first update already gives the final means
  EXPECT_NEAR(r.centroids(0, 0), 0.75, 1e-15);
  EXPECT_NEAR(r.centroids(0, 1), 0.75, 1e-15);
  EXPECT_NEAR(r.centroids(1, 0), 31.0 / 3.0, 1e-14);
  EXPECT_NEAR(r.centroids(1, 1), 31.0 / 3.0, 1e-14);
}

TEST_P(CpuKMeans, LabelsMoveUntilConverged) {
  // 1-D: labels change over three updates before they settle.
  const RowMatrix pts = rows({{0}, {1}, {5}, {6}, {7}});
  const RowMatrix init = rows({{0}, {12}});
  const auto first = cpu->kmeans(pts, init, 0);
  EXPECT_EQ(first.labels, (std::vector<int>{0, 0, 0, 0, 1}));  // 6 ties: lowest index
  const auto r = cpu->kmeans(pts, init, 50);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 3);  // means (3,7), (2,6.5), (0.5,6)
  EXPECT_EQ(r.labels, (std::vector<int>{0, 0, 1, 1, 1}));
  EXPECT_DOUBLE_EQ(r.centroids(0, 0), 0.5);
  EXPECT_DOUBLE_EQ(r.centroids(1, 0), 6.0);
  const auto two = cpu->kmeans(pts, init, 2);
  EXPECT_FALSE(two.converged);
  EXPECT_EQ(two.iterations, 2);
  EXPECT_DOUBLE_EQ(two.centroids(0, 0), 2.0);
  EXPECT_DOUBLE_EQ(two.centroids(1, 0), 6.5);
  // A second run from the result does exactly one iteration and changes nothing.
  const auto again = cpu->kmeans(pts, r.centroids, 50);
  EXPECT_TRUE(again.converged);
  EXPECT_EQ(again.iterations, 1);
  EXPECT_EQ(again.labels, r.labels);
  EXPECT_EQ(again.centroids, r.centroids);
}

TEST_P(CpuKMeans, TiesGoToTheLowestIndex) {
  // The point (0,0) is at distance 1 from all four centroids.
  const RowMatrix pts = rows({{0, 0}});
  const RowMatrix init = rows({{0, 1}, {1, 0}, {-1, 0}, {0, -1}});
  EXPECT_EQ(cpu->kmeans(pts, init, 0).labels[0], 0);
  const RowMatrix init2 = rows({{3, 3}, {1, 0}, {-1, 0}, {0, -1}});
  EXPECT_EQ(cpu->kmeans(pts, init2, 0).labels[0], 1);
  // Ties among many clusters (past the first lane vector): 20 copies of one centroid.
  RowMatrix many = RowMatrix::Constant(20, 2, 50.0);
  for (int j = 11; j < 20; ++j) many.row(j) << 0.0, 1.0;
  EXPECT_EQ(cpu->kmeans(pts, many, 0).labels[0], 11);
}

TEST_P(CpuKMeans, EmptyClusterKeepsItsCentroid) {
  const RowMatrix pts = rows({{0, 0}, {1, 0}, {10, 0}});
  const RowMatrix init = rows({{0, 0}, {100, 100}, {10, 0}});
  const auto r = cpu->kmeans(pts, init, 10);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.labels, (std::vector<int>{0, 0, 2}));
  EXPECT_EQ(r.centroids(1, 0), 100.0);
  EXPECT_EQ(r.centroids(1, 1), 100.0);
  EXPECT_EQ(r.centroids(0, 0), 0.5);
}

TEST_P(CpuKMeans, MaxIterationsStopsEarly) {
  const RowMatrix pts = rows({{0}, {1}, {4}, {6}, {7}});
  const auto r = cpu->kmeans(pts, rows({{0}, {7}}), 0);  // assignment only, no update
  EXPECT_EQ(r.iterations, 0);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.centroids(1, 0), 7.0);
}

TEST_P(CpuKMeans, RandomCasesAgreeWithPlainLloyd) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  struct Case {
    int n, d, k, iters;
  };
  // Includes k not a multiple of 8, k > 8, d = 1, and n large enough to use both threads.
  const Case cases[] = {{50, 2, 3, 100}, {500, 8, 31, 100}, {1000, 1, 5, 100},
                        {3000, 11, 9, 100}, {40000, 8, 31, 3}, {20000, 3, 40, 100}};
  for (const auto& c : cases) {
    RowMatrix x(c.n, c.d);
    for (int i = 0; i < c.n; ++i)
      for (int j = 0; j < c.d; ++j) x(i, j) = g(rng) + 4.0 * (i % 4);
    RowMatrix init(c.k, c.d);
    for (int j = 0; j < c.k; ++j) init.row(j) = x.row((j * 7919) % c.n);
    const auto want = kmeans_reference(x, init, c.iters);
    const auto got = cpu->kmeans(x, init, c.iters);
    EXPECT_EQ(got.iterations, want.iterations) << "n=" << c.n << " k=" << c.k;
    EXPECT_EQ(got.converged, want.converged) << "n=" << c.n << " k=" << c.k;
    EXPECT_EQ(got.labels, want.labels) << "n=" << c.n << " k=" << c.k;
    EXPECT_LT((got.centroids - want.centroids).cwiseAbs().maxCoeff(), 1e-12) << "n=" << c.n;
  }
}

TEST_P(CpuKMeans, ShapeMismatchThrows) {
  const RowMatrix pts = RowMatrix::Zero(5, 3);
  EXPECT_THROW(cpu->kmeans(pts, RowMatrix::Zero(2, 2), 5), std::invalid_argument);
  EXPECT_THROW(cpu->kmeans(pts, RowMatrix::Zero(0, 3), 5), std::invalid_argument);
  EXPECT_THROW(cpu->kmeans(pts, RowMatrix::Zero(2, 3), -1), std::invalid_argument);
  EXPECT_NO_THROW(cpu->kmeans(RowMatrix::Zero(0, 3), RowMatrix::Zero(2, 3), 5));
}

INSTANTIATE_TEST_SUITE_P(Backends, CpuKMeans, ::testing::Values("cpu", "cpu-fast"), backend_label);

// ---------------------------------------------------------------------------------------------
// Gradient descent

TEST_P(CpuGd, ConvergesToTheExactSolve) {
  std::mt19937 rng(17);
  for (int n : {5, 9, 20}) {
    std::vector<GramProblem> ps;
    for (int t : {1, 8, 13, 70}) ps.push_back(random_problem(n, t, rng));
    // alpha = 1 / lambda_max over all problems: every problem contracts.
    double lmax = 0.0;
    for (const auto& p : ps) {
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Eigen::MatrixXd(p.G));
      lmax = std::max(lmax, es.eigenvalues().maxCoeff());
    }
    GdParams params;
    params.alpha = 1.0 / lmax;
    params.iterations = 3000;
    const auto theta = cpu->gradient_descent(ps, params);
    ASSERT_EQ(theta.size(), ps.size());
    for (size_t i = 0; i < ps.size(); ++i) {
      const RowMatrix exact = Eigen::MatrixXd(ps[i].G).ldlt().solve(Eigen::MatrixXd(ps[i].B));
      EXPECT_LT(rel_err(theta[i], exact), 1e-4) << "n=" << n << " problem " << i;
    }
  }
}

TEST_P(CpuGd, EqualsNaiveLoopAfterKIterations) {
  std::mt19937 rng(23);
  for (int n : {1, 5, 9, 12, 13, 20}) {
    std::vector<GramProblem> ps;
    for (int t : {1, 7, 8, 9, 33, 100}) ps.push_back(random_problem(n, t, rng));
    for (int k : {0, 1, 2, 17, 250}) {
      GdParams params;
      params.alpha = 0.01;
      params.iterations = k;
      const auto theta = cpu->gradient_descent(ps, params);
      for (size_t i = 0; i < ps.size(); ++i) {
        const RowMatrix want = gd_reference(ps[i], params.alpha, k);
        ASSERT_EQ(theta[i].rows(), n);
        ASSERT_EQ(theta[i].cols(), ps[i].B.cols());
        if (k == 0) {
          EXPECT_EQ(theta[i].norm(), 0.0);
        } else {
          EXPECT_LT(rel_err(theta[i], want), 1e-12) << "n=" << n << " k=" << k << " problem " << i;
        }
      }
    }
  }
}

TEST_P(CpuGd, CmuShapeUsesThreadsAndMatches) {
  std::mt19937 rng(29);
  std::vector<GramProblem> ps;
  for (int i = 0; i < 31; ++i) ps.push_back(random_problem(9, 720, rng));
  GdParams params;  // paper defaults: alpha 0.01, 1000 iterations
  const auto theta = cpu->gradient_descent(ps, params);
  for (int i = 0; i < 31; i += 10)
    EXPECT_LT(rel_err(theta[i], gd_reference(ps[i], params.alpha, params.iterations)), 1e-12);
}

TEST_P(CpuGd, EarlyStoppingIsNotTheClosedForm) {
  // Ten iterations of alpha = 0.01 must stay far from the solution: GD is iterative.
  std::mt19937 rng(31);
  std::vector<GramProblem> ps{random_problem(9, 16, rng)};
  GdParams params;
  params.iterations = 10;
  const auto theta = cpu->gradient_descent(ps, params);
  const RowMatrix exact = Eigen::MatrixXd(ps[0].G).ldlt().solve(Eigen::MatrixXd(ps[0].B));
  EXPECT_GT(rel_err(theta[0], exact), 0.5);
}

TEST_P(CpuGd, ZeroProblemsAndZeroTargets) {
  EXPECT_TRUE(cpu->gradient_descent({}, GdParams{}).empty());
  std::mt19937 rng(37);
  std::vector<GramProblem> ps{random_problem(9, 0, rng), random_problem(9, 3, rng),
                              random_problem(9, 0, rng)};
  const auto theta = cpu->gradient_descent(ps, GdParams{});
  ASSERT_EQ(theta.size(), 3u);
  EXPECT_EQ(theta[0].rows(), 9);
  EXPECT_EQ(theta[0].cols(), 0);
  EXPECT_EQ(theta[2].cols(), 0);
  EXPECT_LT(rel_err(theta[1], gd_reference(ps[1], 0.01, 1000)), 1e-12);
}

TEST_P(CpuGd, ShapeMismatchThrows) {
  std::mt19937 rng(41);
  std::vector<GramProblem> ps{random_problem(9, 4, rng), random_problem(5, 4, rng)};
  EXPECT_THROW(cpu->gradient_descent(ps, GdParams{}), std::invalid_argument);
  std::vector<GramProblem> bad{random_problem(4, 4, rng)};
  bad[0].B = RowMatrix::Zero(3, 4);
  EXPECT_THROW(cpu->gradient_descent(bad, GdParams{}), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Backends, CpuGd, ::testing::Values("cpu", "cpu-fast"), backend_label);

// ---------------------------------------------------------------------------------------------
// The fast path against the reference, on inputs drawn here (seeds unlike the tests above).
// Tolerances (docs/COMPUTE.md): DTW 1e-13 relative a pair; gradient descent 1e-12 relative
// (Frobenius) a problem; k-means the same labels and iteration count, centroids equal.

TEST(CpuFast, DtwWithin1e13OfTheReference) {
  // Every specialised channel count, odd and unequal lengths, the benchmark's 120 x 120, and
  // scales far from 1: the fast square root (a refined estimate under AVX-512) must hold.
  auto ref = make_cpu_compute();
  auto fast = make_cpu_fast_compute();
  struct Shape {
    int pairs, la, lb, ch;
    double scale;
  };
  const Shape shapes[] = {{21, 1, 1, 3, 1.0},      {21, 1, 7, 3, 1.0},     {21, 6, 1, 1, 1.0},
                          {21, 5, 5, 3, 1.0},      {21, 4, 13, 2, 1.0},    {21, 12, 10, 5, 1.0},
                          {11, 120, 120, 3, 1.0},  {11, 119, 121, 3, 1e-3}, {11, 77, 120, 3, 1e5},
                          {11, 120, 33, 3, 1e-120}, {11, 31, 64, 3, 1e120}, {203, 60, 50, 3, 1.0}};
  unsigned seed = 9001;
  for (const auto& s : shapes) {
    DtwBatch b = anyrig::testing::random_dtw_batch(s.pairs, s.la, s.lb, s.ch, seed++);
    for (auto& v : b.a) v *= s.scale;
    for (auto& v : b.b) v *= s.scale;
    const auto want = ref->dtw(b), got = fast->dtw(b);
    ASSERT_EQ(got.size(), want.size());
    for (int p = 0; p < b.pairs; ++p)
      EXPECT_NEAR(got[p], want[p], 1e-13 * want[p])
          << "la=" << s.la << " lb=" << s.lb << " ch=" << s.ch << " scale " << s.scale << " pair " << p;
  }
}

TEST(CpuFast, FrameDistanceWithin4UlpsOfTheReference) {
  // One-frame pairs: the result is the local cost alone, over 950 binary orders of magnitude,
  // squares kept normal (and exact zeros, which must stay exactly 0).
  auto ref = make_cpu_compute();
  auto fast = make_cpu_fast_compute();
  std::mt19937 rng(7777);
  std::uniform_real_distribution<double> mant(-1.0, 1.0);
  std::uniform_int_distribution<int> expo(-450, 500);
  DtwBatch b;
  b.pairs = 2000;
  b.length_a = b.length_b = 1;
  b.channels = 3;
  b.a.resize(3 * b.pairs);
  b.b.resize(3 * b.pairs);
  for (int p = 0; p < b.pairs; ++p) {
    const double scale = std::ldexp(1.0, expo(rng));
    for (int c = 0; c < 3; ++c) {
      b.a[p * 3 + c] = mant(rng) * scale;
      b.b[p * 3 + c] = p % 10 == 0 ? b.a[p * 3 + c] : mant(rng) * scale;  // every 10th: zero
    }
  }
  const auto want = ref->dtw(b), got = fast->dtw(b);
  for (int p = 0; p < b.pairs; ++p) {
    if (p % 10 == 0) {
      EXPECT_EQ(got[p], 0.0) << "pair " << p;
      EXPECT_EQ(want[p], 0.0) << "pair " << p;
    } else {
      EXPECT_NEAR(got[p], want[p], 4 * std::numeric_limits<double>::epsilon() * want[p])
          << "pair " << p << " want " << want[p];
    }
  }
}

TEST(CpuFast, GradientDescentWithin1e12OfTheReference) {
  // Fixed-n strips (n <= 12) and the generic path (n = 13, 20), partial strips, the paper's
  // 1000 iterations.
  auto ref = make_cpu_compute();
  auto fast = make_cpu_fast_compute();
  std::mt19937 rng(8080);
  for (int n : {1, 3, 9, 12, 13, 20}) {
    std::vector<GramProblem> ps;
    for (int t : {1, 5, 8, 31, 64, 100}) ps.push_back(random_problem(n, t, rng));
    for (int k : {1, 3, 1000}) {
      GdParams params;
      params.iterations = k;
      const auto want = ref->gradient_descent(ps, params), got = fast->gradient_descent(ps, params);
      for (size_t i = 0; i < ps.size(); ++i)
        EXPECT_LT(rel_err(got[i], want[i]), 1e-12) << "n=" << n << " k=" << k << " problem " << i;
    }
  }
}

TEST(CpuFast, KMeansGivesTheReferenceLabelsAndCentroids) {
  // Continuous random points, so no two distances tie to the last bits: the labels agree, and
  // with the same labels the chunked sums are the same additions in the same order.
  auto ref = make_cpu_compute();
  auto fast = make_cpu_fast_compute();
  std::mt19937 rng(6060);
  std::normal_distribution<double> g(0.0, 1.0);
  struct Case {
    int n, d, k, iters;
  };
  const Case cases[] = {{300, 2, 5, 100}, {5000, 3, 17, 100}, {20000, 8, 31, 50}, {3000, 6, 9, 100}};
  for (const auto& c : cases) {
    RowMatrix x(c.n, c.d);
    for (int i = 0; i < c.n; ++i)
      for (int j = 0; j < c.d; ++j) x(i, j) = g(rng) + 3.0 * (i % 5);
    RowMatrix init(c.k, c.d);
    for (int j = 0; j < c.k; ++j) init.row(j) = x.row((j * 104729) % c.n);
    const auto want = ref->kmeans(x, init, c.iters), got = fast->kmeans(x, init, c.iters);
    EXPECT_EQ(got.iterations, want.iterations) << "n=" << c.n << " d=" << c.d;
    EXPECT_EQ(got.converged, want.converged) << "n=" << c.n << " d=" << c.d;
    EXPECT_EQ(got.labels, want.labels) << "n=" << c.n << " d=" << c.d;
    EXPECT_EQ(got.centroids, want.centroids) << "n=" << c.n << " d=" << c.d;
  }
}

TEST(CpuCompute, NamesSayWhichBackend) {
  EXPECT_EQ(make_cpu_compute()->name().rfind("cpu: reference", 0), 0u);
  EXPECT_EQ(make_cpu_fast_compute()->name().rfind("cpu-fast", 0), 0u);
  EXPECT_EQ(make_compute("cpu")->name(), make_cpu_compute()->name());
  EXPECT_EQ(make_compute("cpu-fast")->name(), make_cpu_fast_compute()->name());
}

}  // namespace
}  // namespace anyrig
