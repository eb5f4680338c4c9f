// Benchmarks of the CPU backends (BM_Cpu_*), each case twice: /reference (make_cpu_compute,
// `--backend cpu`) and /fast (make_cpu_fast_compute, `--backend cpu-fast`); the Vulkan twins
// are BM_Vulkan_*. docs/BENCHMARKS.md records reference against fast.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "compute/compute.hpp"
#include "compute/workloads.hpp"

namespace {

using anyrig::RowMatrix;
using MakeBackend = std::unique_ptr<anyrig::Compute> (*)();

// 31 problems (clusters), n = 9 coefficients, 720 targets each (6 channels x 120 frames),
// 1000 iterations: one CMU-scale training run's gradient descent.
void BM_Cpu_Gd_CmuScale(benchmark::State& state, MakeBackend make) {
  auto cpu = make();
  const std::vector<anyrig::GramProblem> ps = anyrig::gd_workload(1);
  anyrig::GdParams params;  // alpha 0.01, 1000 iterations
  for (auto _ : state) benchmark::DoNotOptimize(cpu->gradient_descent(ps, params));
  const double flops = 31.0 * 720 * 1000 * 9 * 9 * 2;
  state.counters["flops"] = benchmark::Counter(flops, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_CAPTURE(BM_Cpu_Gd_CmuScale, reference, anyrig::make_cpu_compute)
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK_CAPTURE(BM_Cpu_Gd_CmuScale, fast, anyrig::make_cpu_fast_compute)
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// 1024 pairs of 120-frame, 3-channel curves.
void BM_Cpu_Dtw_120x120(benchmark::State& state, MakeBackend make) {
  auto cpu = make();
  const int pairs = static_cast<int>(state.range(0)), T = 120;
  const anyrig::DtwBatch b = anyrig::dtw_workload(pairs, 2);
  for (auto _ : state) benchmark::DoNotOptimize(cpu->dtw(b));
  const double cells = static_cast<double>(pairs) * T * T;
  state.counters["cells_per_s"] = benchmark::Counter(cells, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_CAPTURE(BM_Cpu_Dtw_120x120, reference, anyrig::make_cpu_compute)
    ->Arg(1024)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK_CAPTURE(BM_Cpu_Dtw_120x120, fast, anyrig::make_cpu_fast_compute)
    ->Arg(1024)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// One Lloyd iteration (max_iterations 1 from a fixed init): k = 31, d = 8.
void BM_Cpu_KMeansIteration(benchmark::State& state, MakeBackend make) {
  auto cpu = make();
  const int n = static_cast<int>(state.range(0));
  RowMatrix x, init;
  anyrig::kmeans_workload(n, 3, x, init);
  for (auto _ : state) benchmark::DoNotOptimize(cpu->kmeans(x, init, 1));
  state.counters["points_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_CAPTURE(BM_Cpu_KMeansIteration, reference, anyrig::make_cpu_compute)
    ->Arg(31000)->Arg(310000)->Arg(3100000)
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK_CAPTURE(BM_Cpu_KMeansIteration, fast, anyrig::make_cpu_fast_compute)
    ->Arg(31000)->Arg(310000)->Arg(3100000)
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
