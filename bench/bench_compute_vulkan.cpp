// Benchmarks of the Vulkan backend (BM_Vulkan_*), twins of bench_compute_cpu.cpp's BM_Cpu_*:
// the same sizes and inputs. Each case builds its backend (and pipelines) once and runs one
// warm-up call before timing, so a cold shader compile never lands in the numbers; the
// "kernel_ms" counter is the device time of the last call (timestamp queries). Without the
// Vulkan backend (-DANYRIG_VULKAN=OFF) this file compiles to nothing.
#ifdef ANYRIG_HAVE_VULKAN
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "compute/compute.hpp"
#include "compute/workloads.hpp"
#include "vulkan_compute.hpp"

namespace {

using anyrig::RowMatrix;

std::unique_ptr<anyrig::VulkanCompute> vulkan_or_skip(benchmark::State& state) {
  try {
    auto gpu = anyrig::make_vulkan_compute(-1, anyrig::VulkanOptions{});
    state.SetLabel(gpu->name());
    return gpu;
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("no Vulkan device: ") + e.what()).c_str());
    return nullptr;
  }
}

void BM_Vulkan_Gd_CmuScale(benchmark::State& state) {
  auto gpu = vulkan_or_skip(state);
  if (!gpu) return;
  const std::vector<anyrig::GramProblem> ps = anyrig::gd_workload(1);
  anyrig::GdParams params;  // alpha 0.01, 1000 iterations
  benchmark::DoNotOptimize(gpu->gradient_descent(ps, params));  // warm-up: pipeline build
  for (auto _ : state) benchmark::DoNotOptimize(gpu->gradient_descent(ps, params));
  const double flops = 31.0 * 720 * 1000 * 9 * 9 * 2;
  state.counters["flops"] = benchmark::Counter(flops, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["kernel_ms"] = gpu->last_kernel_ms();
}
BENCHMARK(BM_Vulkan_Gd_CmuScale)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Vulkan_Dtw_120x120(benchmark::State& state) {
  auto gpu = vulkan_or_skip(state);
  if (!gpu) return;
  const int pairs = static_cast<int>(state.range(0)), T = 120;
  const anyrig::DtwBatch b = anyrig::dtw_workload(pairs, 2);
  benchmark::DoNotOptimize(gpu->dtw(b));
  for (auto _ : state) benchmark::DoNotOptimize(gpu->dtw(b));
  const double cells = static_cast<double>(pairs) * T * T;
  state.counters["cells_per_s"] = benchmark::Counter(cells, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["kernel_ms"] = gpu->last_kernel_ms();
}
BENCHMARK(BM_Vulkan_Dtw_120x120)->Arg(1024)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Vulkan_KMeansIteration(benchmark::State& state) {
  auto gpu = vulkan_or_skip(state);
  if (!gpu) return;
  const int n = static_cast<int>(state.range(0));
  RowMatrix x, init;
  anyrig::kmeans_workload(n, 3, x, init);
  benchmark::DoNotOptimize(gpu->kmeans(x, init, 1));
  for (auto _ : state) benchmark::DoNotOptimize(gpu->kmeans(x, init, 1));
  state.counters["points_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["kernel_ms"] = gpu->last_kernel_ms();
}
BENCHMARK(BM_Vulkan_KMeansIteration)
    ->Arg(31000)
    ->Arg(310000)
    ->Arg(3100000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
#endif  // ANYRIG_HAVE_VULKAN
