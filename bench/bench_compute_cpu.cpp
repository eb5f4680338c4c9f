// Benchmarks of the Eigen/CPU backend (BM_Cpu_*); the Vulkan twins are BM_Vulkan_*.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "compute.hpp"

namespace {

using anyrig::RowMatrix;

// 31 problems (clusters), n = 9 coefficients, 720 targets each (6 channels x 120 frames),
// 1000 iterations: one CMU-scale training run's gradient descent.
void BM_Cpu_Gd_CmuScale(benchmark::State& state) {
  auto cpu = anyrig::make_cpu_compute();
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<anyrig::GramProblem> ps(31);
  for (auto& p : ps) {
    RowMatrix X(60, 9), Y(60, 720);
    for (int i = 0; i < X.size(); ++i) X.data()[i] = g(rng);
    for (int i = 0; i < Y.size(); ++i) Y.data()[i] = g(rng);
    p.G = X.transpose() * X / 60.0;
    p.B = X.transpose() * Y / 60.0;
  }
  anyrig::GdParams params;  // alpha 0.01, 1000 iterations
  for (auto _ : state) benchmark::DoNotOptimize(cpu->gradient_descent(ps, params));
  const double flops = 31.0 * 720 * 1000 * 9 * 9 * 2;
  state.counters["flops"] = benchmark::Counter(flops, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Cpu_Gd_CmuScale)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// 1024 pairs of 120-frame, 3-channel curves.
void BM_Cpu_Dtw_120x120(benchmark::State& state) {
  auto cpu = anyrig::make_cpu_compute();
  const int pairs = static_cast<int>(state.range(0)), T = 120;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  anyrig::DtwBatch b;
  b.pairs = pairs;
  b.length_a = b.length_b = T;
  b.channels = 3;
  b.a.resize(static_cast<size_t>(pairs) * T * 3);
  b.b.resize(b.a.size());
  for (auto& v : b.a) v = u(rng);
  for (auto& v : b.b) v = u(rng);
  for (auto _ : state) benchmark::DoNotOptimize(cpu->dtw(b));
  const double cells = static_cast<double>(pairs) * T * T;
  state.counters["cells_per_s"] = benchmark::Counter(cells, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Cpu_Dtw_120x120)->Arg(1024)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// One Lloyd iteration (max_iterations 1 from a fixed init): k = 31, d = 8.
void BM_Cpu_KMeansIteration(benchmark::State& state) {
  auto cpu = anyrig::make_cpu_compute();
  const int n = static_cast<int>(state.range(0)), d = 8, k = 31;
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  RowMatrix x(n, d);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < d; ++c) x(i, c) = g(rng) + 3.0 * (i % 7);
  RowMatrix init(k, d);
  for (int j = 0; j < k; ++j) init.row(j) = x.row((j * 104729) % n);
  for (auto _ : state) benchmark::DoNotOptimize(cpu->kmeans(x, init, 1));
  state.counters["points_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Cpu_KMeansIteration)
    ->Arg(31000)
    ->Arg(310000)
    ->Arg(3100000)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
