// Parity tests of the Vulkan backend against the Eigen reference (make_cpu_compute()) and a
// tiny brute-force reference kept here, under the validation layer (CTest sets
// ANYRIG_VALIDATION=1; run directly, this file sets it too): any validation message makes the
// operation throw, which fails the test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "compute/compute.hpp"
#include "core/error.hpp"
#include "vulkan_compute.hpp"

namespace {

using anyrig::RowMatrix;

// Before any Vulkan instance exists: validation on unless the caller said otherwise.
const bool kValidationSet = [] {
  setenv("ANYRIG_VALIDATION", "1", 0);
  return true;
}();

bool validation_wanted() {
  const char* v = std::getenv("ANYRIG_VALIDATION");
  return v && std::string(v) == "1";
}

std::unique_ptr<anyrig::VulkanCompute> make_gpu(const anyrig::VulkanOptions& o = {}) {
  return anyrig::make_vulkan_compute(-1, o);
}

#define REQUIRE_VULKAN()                                                                  \
  do {                                                                                    \
    if (anyrig::list_vulkan_devices().empty()) GTEST_SKIP() << "no Vulkan device present"; \
  } while (0)

// ---------------------------------------------------------------------------------------------
// Brute-force references (double precision, straight from the definitions).

double dtw_brute(const double* a, const double* b, int la, int lb, int ch) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> D(static_cast<size_t>(la + 1) * (lb + 1), inf);
  auto at = [&](int i, int j) -> double& { return D[static_cast<size_t>(i) * (lb + 1) + j]; };
  at(0, 0) = 0.0;
  for (int i = 1; i <= la; ++i)
    for (int j = 1; j <= lb; ++j) {
      double s = 0.0;
      for (int c = 0; c < ch; ++c) {
        const double t = a[(i - 1) * ch + c] - b[(j - 1) * ch + c];
        s += t * t;
      }
      at(i, j) = std::sqrt(s) + std::min({at(i - 1, j), at(i, j - 1), at(i - 1, j - 1)});
    }
  return at(la, lb);
}

RowMatrix gd_brute(const RowMatrix& G, const RowMatrix& B, double alpha, int iterations) {
  RowMatrix th = RowMatrix::Zero(B.rows(), B.cols());
  for (int it = 0; it < iterations; ++it) th -= alpha * (G * th - B);
  return th;
}

// ---------------------------------------------------------------------------------------------
// Inputs

/// Well-conditioned problems as standardised features give: G = X^T X / m with X normal,
/// m = 4n + 24 rows (eigenvalues roughly in [0.2, 2.5]), B = X^T Y / m.
std::vector<anyrig::GramProblem> gd_problems(int count, int n, const std::vector<int>& targets, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<anyrig::GramProblem> ps(count);
  for (int p = 0; p < count; ++p) {
    const int m = 4 * n + 24, t = targets[p % targets.size()];
    RowMatrix X(m, n), Y(m, t);
    for (Eigen::Index e = 0; e < X.size(); ++e) X.data()[e] = g(rng);
    for (Eigen::Index e = 0; e < Y.size(); ++e) Y.data()[e] = g(rng);
    ps[p].G = X.transpose() * X / m;
    ps[p].B = X.transpose() * Y / m;
  }
  return ps;
}

/// Gaussian blobs, well apart (no near-ties), plus the init: the first point of k blobs.
struct KMeansInput {
  RowMatrix points, init;
};
KMeansInput kmeans_input(int n, int d, int k, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  const int blobs = std::max(1, k);
  RowMatrix centers(blobs, d);
  for (Eigen::Index e = 0; e < centers.size(); ++e) centers.data()[e] = 12.0 * g(rng);
  KMeansInput in;
  in.points.resize(n, d);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < d; ++c) in.points(i, c) = centers(i % blobs, c) + 0.7 * g(rng);
  in.init.resize(k, d);
  for (int j = 0; j < k; ++j)
    in.init.row(j) = n > 0 ? in.points.row((static_cast<int64_t>(j) * 7919) % n) : centers.row(j);
  return in;
}

// ---------------------------------------------------------------------------------------------
// Comparisons

void expect_gd_close(const std::vector<RowMatrix>& got, const std::vector<RowMatrix>& want, double rel) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t p = 0; p < want.size(); ++p) {
    ASSERT_EQ(got[p].rows(), want[p].rows());
    ASSERT_EQ(got[p].cols(), want[p].cols());
    for (Eigen::Index t = 0; t < want[p].cols(); ++t) {
      const double scale = std::max(want[p].col(t).cwiseAbs().maxCoeff(), 1e-12);
      const double err = (got[p].col(t) - want[p].col(t)).cwiseAbs().maxCoeff();
      ASSERT_LE(err, rel * scale) << "problem " << p << " target " << t;
    }
  }
}

void expect_dtw_close(const std::vector<double>& got, const std::vector<double>& want, double rel) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t p = 0; p < want.size(); ++p)
    ASSERT_LE(std::abs(got[p] - want[p]), rel * std::max(std::abs(want[p]), 1e-12))
        << "pair " << p << ": " << got[p] << " vs " << want[p];
}

void expect_kmeans_same(const anyrig::KMeansResult& got, const anyrig::KMeansResult& want) {
  EXPECT_EQ(got.iterations, want.iterations);
  EXPECT_EQ(got.converged, want.converged);
  ASSERT_EQ(got.labels.size(), want.labels.size());
  size_t differ = 0;
  for (size_t i = 0; i < want.labels.size(); ++i) differ += got.labels[i] != want.labels[i];
  EXPECT_EQ(differ, 0u) << "labels differ";
  ASSERT_EQ(got.centroids.rows(), want.centroids.rows());
  ASSERT_EQ(got.centroids.cols(), want.centroids.cols());
  for (Eigen::Index e = 0; e < want.centroids.size(); ++e)
    EXPECT_NEAR(got.centroids.data()[e], want.centroids.data()[e], 1e-5 * std::max(1.0, std::abs(want.centroids.data()[e])));
}

// ---------------------------------------------------------------------------------------------
// Context

TEST(Vulkan, ListsDevicesAndNamesItself) {
  REQUIRE_VULKAN();
  auto gpu = make_gpu();
  EXPECT_EQ(gpu->name().rfind("vulkan: ", 0), 0u) << gpu->name();
  EXPECT_GT(gpu->name().size(), 8u);
  auto factory = anyrig::make_compute("vulkan");
  EXPECT_EQ(factory->name().rfind("vulkan: ", 0), 0u);
  std::string chosen;
  auto any = anyrig::make_compute("auto", -1, &chosen);
  EXPECT_NE(chosen.find("vulkan"), std::string::npos) << chosen;
}

TEST(Vulkan, DeviceIndexOutOfRangeThrows) {
  REQUIRE_VULKAN();
  const int count = static_cast<int>(anyrig::list_vulkan_devices().size());
  EXPECT_THROW(anyrig::make_vulkan_compute(count), anyrig::BackendError);
  EXPECT_THROW(anyrig::make_compute("vulkan", count + 5), anyrig::BackendError);
  EXPECT_NO_THROW(anyrig::make_vulkan_compute(0));
}

TEST(Vulkan, ValidationLayerIsOnAndCatchesABadCall) {
  REQUIRE_VULKAN();
  ASSERT_TRUE(validation_wanted()) << "tests must run with ANYRIG_VALIDATION=1";
  auto gpu = make_gpu();
  ASSERT_TRUE(gpu->validation_enabled());
  try {
    gpu->provoke_validation_error();
    FAIL() << "a buffer with no usage flags was not reported by the validation layer";
  } catch (const anyrig::BackendError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("VUID-VkBufferCreateInfo-usage"), std::string::npos) << what;
  }
  // The message was consumed: the next operation runs clean.
  EXPECT_NO_THROW(gpu->dtw(anyrig::testing::random_dtw_batch(2, 3, 4, 3, 1)));
}

TEST(Vulkan, ReportsKernelTimeAndKeepsAPipelineCache) {
  REQUIRE_VULKAN();
  std::string path;
  {
    auto gpu = make_gpu();
    gpu->dtw(anyrig::testing::random_dtw_batch(64, 20, 20, 3, 2));
    EXPECT_GT(gpu->last_kernel_ms(), 0.0);
    path = gpu->pipeline_cache_path();
  }
  if (!path.empty()) {
    EXPECT_TRUE(std::filesystem::exists(path)) << path;
  }
}

// ---------------------------------------------------------------------------------------------
// Gradient descent

TEST(VulkanGd, MatchesCpuAcrossSizes) {
  REQUIRE_VULKAN();
  auto gpu = make_gpu();
  auto cpu = anyrig::make_cpu_compute();
  anyrig::GdParams params;  // alpha 0.01, 1000 iterations
  struct Case {
    int problems, n;
    std::vector<int> targets;
  };
  const std::vector<Case> cases = {
      {1, 1, {1}}, {3, 9, {70, 1, 0}}, {31, 9, {130}}, {2, 16, {65, 3}}, {4, 5, {7, 0, 64, 129}}, {2, 20, {5, 3}}};
  unsigned seed = 10;
  for (const auto& c : cases) {
    SCOPED_TRACE("problems " + std::to_string(c.problems) + " n " + std::to_string(c.n));
    const auto ps = gd_problems(c.problems, c.n, c.targets, seed++);
    const auto want = cpu->gradient_descent(ps, params);
    const auto got = gpu->gradient_descent(ps, params);
    expect_gd_close(got, want, 1e-4);
    // And against the definition, once per case.
    expect_gd_close({got[0]}, {gd_brute(ps[0].G, ps[0].B, params.alpha, params.iterations)}, 1e-4);
  }
}

TEST(VulkanGd, EmptyBatchesAndZeroIterations) {
  REQUIRE_VULKAN();
  auto gpu = make_gpu();
  EXPECT_TRUE(gpu->gradient_descent({}, {}).empty());
  const auto ps = gd_problems(2, 4, {3, 0}, 3);
  anyrig::GdParams zero;
  zero.iterations = 0;
  const auto out = gpu->gradient_descent(ps, zero);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].rows(), 4);
  EXPECT_EQ(out[0].cols(), 3);
  EXPECT_EQ(out[1].cols(), 0);
  EXPECT_EQ(out[0].cwiseAbs().maxCoeff(), 0.0);
  anyrig::GdParams bad;
  bad.iterations = -1;
  EXPECT_THROW(gpu->gradient_descent(ps, bad), std::invalid_argument);
  std::vector<anyrig::GramProblem> mixed = {ps[0], gd_problems(1, 3, {2}, 4)[0]};
  EXPECT_THROW(gpu->gradient_descent(mixed, {}), std::invalid_argument);
}

TEST(VulkanGd, ChunksBeyondDispatchAndBufferLimits) {
  REQUIRE_VULKAN();
  anyrig::VulkanOptions o;
  o.max_groups = 1;           // 64 columns a dispatch
  o.max_buffer_bytes = 1024;  // and at most a few problems' G a chunk
  auto gpu = make_gpu(o);
  auto cpu = anyrig::make_cpu_compute();
  anyrig::GdParams params;
  params.iterations = 300;
  const auto ps = gd_problems(9, 6, {150, 1, 40, 0, 70}, 5);
  expect_gd_close(gpu->gradient_descent(ps, params), cpu->gradient_descent(ps, params), 1e-4);
}

// ---------------------------------------------------------------------------------------------
// DTW

TEST(VulkanDtw, MatchesCpuAndBruteForceAcrossSizes) {
  REQUIRE_VULKAN();
  auto gpu = make_gpu();
  auto cpu = anyrig::make_cpu_compute();
  struct Case {
    int pairs, la, lb, ch;
  };
  const std::vector<Case> cases = {{1, 1, 1, 3},    {3, 5, 7, 3},     {100, 120, 120, 3}, {65, 85, 85, 3},
                                   {7, 200, 150, 3}, {10, 30, 300, 3}, {5, 17, 9, 1},      {70, 40, 33, 7}};
  unsigned seed = 20;
  for (const auto& c : cases) {
    SCOPED_TRACE(std::to_string(c.pairs) + " pairs " + std::to_string(c.la) + "x" + std::to_string(c.lb) +
                 " ch " + std::to_string(c.ch));
    const auto b = anyrig::testing::random_dtw_batch(c.pairs, c.la, c.lb, c.ch, seed++);
    const auto got = gpu->dtw(b);
    expect_dtw_close(got, cpu->dtw(b), 1e-5);
    const size_t p = got.size() - 1;
    EXPECT_NEAR(got[p],
                dtw_brute(b.a.data() + p * c.la * c.ch, b.b.data() + p * c.lb * c.ch, c.la, c.lb, c.ch),
                1e-5 * got[p]);
  }
}

TEST(VulkanDtw, ZeroPairsNarrowBlocksAndChunks) {
  REQUIRE_VULKAN();
  auto cpu = anyrig::make_cpu_compute();
  {
    auto gpu = make_gpu();
    EXPECT_TRUE(gpu->dtw(anyrig::DtwBatch{}).empty());
    anyrig::DtwBatch bad = anyrig::testing::random_dtw_batch(2, 3, 3, 3, 1);
    bad.a.pop_back();
    EXPECT_THROW(gpu->dtw(bad), std::invalid_argument);
  }
  anyrig::VulkanOptions o;
  o.dtw_block = 8;    // many column blocks: the edge column path
  o.max_groups = 1;   // 64 pairs a dispatch
  auto gpu = make_gpu(o);
  const auto b = anyrig::testing::random_dtw_batch(150, 50, 61, 3, 7);
  expect_dtw_close(gpu->dtw(b), cpu->dtw(b), 1e-5);
}

// ---------------------------------------------------------------------------------------------
// k-means

void kmeans_parity(anyrig::Compute& gpu, anyrig::Compute& cpu, int n, int d, int k, int max_it, unsigned seed) {
  SCOPED_TRACE("n " + std::to_string(n) + " d " + std::to_string(d) + " k " + std::to_string(k) + " max_it " +
               std::to_string(max_it));
  const auto in = kmeans_input(n, d, k, seed);
  const auto want = cpu.kmeans(in.points, in.init, max_it);
  const auto got = gpu.kmeans(in.points, in.init, max_it);
  expect_kmeans_same(got, want);
}

TEST(VulkanKMeans, MatchesCpuAcrossSizesFused) {
  REQUIRE_VULKAN();
  auto gpu = make_gpu();
  auto cpu = anyrig::make_cpu_compute();
  kmeans_parity(*gpu, *cpu, 1, 8, 31, 10, 1);
  kmeans_parity(*gpu, *cpu, 63, 8, 31, 50, 2);
  kmeans_parity(*gpu, *cpu, 5000, 8, 31, 100, 3);
  kmeans_parity(*gpu, *cpu, 70001, 8, 31, 100, 4);
  kmeans_parity(*gpu, *cpu, 1000, 8, 31, 0, 5);
  kmeans_parity(*gpu, *cpu, 1000, 8, 31, 1, 6);
  kmeans_parity(*gpu, *cpu, 777, 2, 3, 100, 7);
  kmeans_parity(*gpu, *cpu, 0, 8, 31, 5, 8);
}

// The fused kernel's two accumulations (one-hot over every cluster for small k*(d+1), each
// point into its own cluster by index for large): the same labels and centroids as the CPU,
// and the same sums to the bit as each other, on sizes off the workgroup size and with a
// cluster no point reaches.
TEST(VulkanKMeans, IndexedAndOneHotAccumulationAgree) {
  REQUIRE_VULKAN();
  auto cpu = anyrig::make_cpu_compute();
  anyrig::VulkanOptions indexed, one_hot;
  indexed.kmeans_indexed_above_slots = 0;
  one_hot.kmeans_indexed_above_slots = 1 << 20;
  auto gi = make_gpu(indexed);
  auto go = make_gpu(one_hot);
  auto gd = make_gpu();  // the default picks indexed for k = 56, d = 6 (56 x 9 slots)
  for (const auto& [n, d, k, seed] : std::vector<std::tuple<int, int, int, unsigned>>{
           {70001, 6, 56, 31}, {4099, 8, 31, 32}, {129, 3, 5, 33}}) {
    SCOPED_TRACE("n " + std::to_string(n) + " d " + std::to_string(d) + " k " + std::to_string(k));
    auto in = kmeans_input(n, d, k, seed);
    in.init.row(k - 1).setConstant(1e4);  // far from every point: an empty cluster
    const auto want = cpu->kmeans(in.points, in.init, 100);
    const auto a = gi->kmeans(in.points, in.init, 100);
    const auto b = go->kmeans(in.points, in.init, 100);
    expect_kmeans_same(a, want);
    expect_kmeans_same(b, want);
    EXPECT_EQ(a.labels, b.labels);
    EXPECT_EQ(a.centroids, b.centroids);
    EXPECT_EQ(a.centroids.row(k - 1), in.init.row(k - 1));  // the empty cluster kept its centroid
    EXPECT_EQ(gd->kmeans(in.points, in.init, 100).centroids, a.centroids);
  }
}

TEST(VulkanKMeans, MatchesCpuGenericKernels) {
  REQUIRE_VULKAN();
  anyrig::VulkanOptions o;
  o.kmeans_force_generic = true;
  auto gpu = make_gpu(o);
  auto cpu = anyrig::make_cpu_compute();
  kmeans_parity(*gpu, *cpu, 5000, 8, 31, 100, 11);
  kmeans_parity(*gpu, *cpu, 9000, 13, 5, 100, 12);
  kmeans_parity(*gpu, *cpu, 1, 13, 5, 100, 13);
  // Wide features (k-means with curves): generic by default.
  auto plain = make_gpu();
  kmeans_parity(*plain, *cpu, 3000, 100, 20, 100, 14);
}

TEST(VulkanKMeans, EmptyClusterKeepsItsCentroidAndSingletonCluster) {
  REQUIRE_VULKAN();
  auto cpu = anyrig::make_cpu_compute();
  for (bool generic : {false, true}) {
    SCOPED_TRACE(generic ? "generic" : "fused");
    anyrig::VulkanOptions o;
    o.kmeans_force_generic = generic;
    auto gpu = make_gpu(o);
    auto in = kmeans_input(2001, 8, 4, 21);
    // One far point with its own centroid (a cluster of one), one centroid nobody is near.
    in.points.row(2000).setConstant(500.0);
    RowMatrix init(6, 8);
    init.topRows(4) = in.init;
    init.row(4).setConstant(500.0);
    init.row(5).setConstant(-1e4);
    const auto want = cpu->kmeans(in.points, init, 100);
    const auto got = gpu->kmeans(in.points, init, 100);
    expect_kmeans_same(got, want);
    EXPECT_EQ(std::count(got.labels.begin(), got.labels.end(), 4), 1);
    EXPECT_EQ(std::count(got.labels.begin(), got.labels.end(), 5), 0);
    for (int c = 0; c < 8; ++c) EXPECT_EQ(got.centroids(5, c), -1e4);
    for (int c = 0; c < 8; ++c) EXPECT_EQ(got.centroids(4, c), 500.0);
  }
}

TEST(VulkanKMeans, ChunksBeyondBufferLimits) {
  REQUIRE_VULKAN();
  auto cpu = anyrig::make_cpu_compute();
  for (bool generic : {false, true}) {
    SCOPED_TRACE(generic ? "generic" : "fused");
    anyrig::VulkanOptions o;
    o.kmeans_force_generic = generic;
    o.max_buffer_bytes = 1 << 20;  // 32768 points of d = 8 a chunk
    o.max_groups = 3;
    auto gpu = make_gpu(o);
    kmeans_parity(*gpu, *cpu, 70001, 8, 31, 100, 31);
    // A limit too small for the fused kernel's partial sums: the generic kernels take over.
    o.max_buffer_bytes = 64 * 1024;
    auto small = make_gpu(o);
    kmeans_parity(*small, *cpu, 10007, 8, 31, 100, 32);
  }
}

TEST(VulkanKMeans, RejectsBadShapesLikeTheCpu) {
  REQUIRE_VULKAN();
  auto gpu = make_gpu();
  RowMatrix x = RowMatrix::Zero(10, 3), init3 = RowMatrix::Zero(2, 3), init4 = RowMatrix::Zero(2, 4);
  EXPECT_THROW(gpu->kmeans(x, init4, 5), std::invalid_argument);
  EXPECT_THROW(gpu->kmeans(x, RowMatrix(0, 3), 5), std::invalid_argument);
  EXPECT_THROW(gpu->kmeans(x, init3, -1), std::invalid_argument);
}

}  // namespace
