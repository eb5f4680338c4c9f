// Benchmarks of the Vulkan backend (BM_Vulkan_*), twins of bench_compute_cpu.cpp's BM_Cpu_*:
// the same sizes and inputs. Each case opens the registered backend (and builds its pipelines)
// once and runs one warm-up call before timing, so a cold shader compile never lands in the
// numbers; the "kernel_ms" counter is the device time of the last call. Without the Vulkan
// backend (-DANYRIG_VULKAN=OFF) or a device, every case is skipped with the reason.
// BM_VulkanTune_* sweep the tuning fields of VulkanOptions (the one part that needs the
// backend's own header) on the same inputs, to re-check their defaults on a new device.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "compute/compute.hpp"
#include "compute/workloads.hpp"
#ifdef ANYRIG_HAVE_VULKAN
#include "vulkan_compute.hpp"
#endif

namespace {

using anyrig::RowMatrix;

std::unique_ptr<anyrig::Compute> vulkan_or_skip(benchmark::State& state) {
  const anyrig::BackendFactory* vulkan = anyrig::find_backend("vulkan");
  if (!vulkan) {
    state.SkipWithError("this build has no Vulkan backend");
    return nullptr;
  }
  try {
    auto gpu = vulkan->make(-1);
    state.SetLabel(gpu->name());
    return gpu;
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("no Vulkan device: ") + e.what()).c_str());
    return nullptr;
  }
}

double device_ms(const anyrig::Compute& gpu) { return gpu.last_device_ms().value_or(0.0); }

void BM_Vulkan_Gd_CmuScale(benchmark::State& state) {
  auto gpu = vulkan_or_skip(state);
  if (!gpu) return;
  const std::vector<anyrig::GramProblem> ps = anyrig::gd_workload(1);
  anyrig::GdParams params;  // alpha 0.01, 1000 iterations
  benchmark::DoNotOptimize(gpu->gradient_descent(ps, params));  // warm-up: pipeline build
  for (auto _ : state) benchmark::DoNotOptimize(gpu->gradient_descent(ps, params));
  const double flops = 31.0 * 720 * 1000 * 9 * 9 * 2;
  state.counters["flops"] = benchmark::Counter(flops, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["kernel_ms"] = device_ms(*gpu);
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
  state.counters["kernel_ms"] = device_ms(*gpu);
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
  state.counters["kernel_ms"] = device_ms(*gpu);
}
BENCHMARK(BM_Vulkan_KMeansIteration)
    ->Arg(31000)
    ->Arg(310000)
    ->Arg(3100000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

#ifdef ANYRIG_HAVE_VULKAN
std::unique_ptr<anyrig::Compute> tuned_or_skip(benchmark::State& state, const anyrig::VulkanOptions& o) {
  try {
    return anyrig::make_vulkan_compute(-1, o);
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("no Vulkan device: ") + e.what()).c_str());
    return nullptr;
  }
}

/// Gradient descent at CMU scale with gd_columns = range(0).
void BM_VulkanTune_GdColumns(benchmark::State& state) {
  anyrig::VulkanOptions o;
  o.gd_columns = static_cast<int>(state.range(0));
  auto gpu = tuned_or_skip(state, o);
  if (!gpu) return;
  const auto ps = anyrig::gd_workload(1);
  const anyrig::GdParams params;
  benchmark::DoNotOptimize(gpu->gradient_descent(ps, params));
  for (auto _ : state) benchmark::DoNotOptimize(gpu->gradient_descent(ps, params));
  state.counters["kernel_ms"] = device_ms(*gpu);
}
BENCHMARK(BM_VulkanTune_GdColumns)->DenseRange(1, 4)->Unit(benchmark::kMillisecond)->UseRealTime();

/// DTW 120 x 120, 1024 pairs, with dtw_rows = range(0) and dtw_block = range(1).
void BM_VulkanTune_Dtw(benchmark::State& state) {
  anyrig::VulkanOptions o;
  o.dtw_rows = static_cast<int>(state.range(0));
  o.dtw_block = static_cast<int>(state.range(1));
  auto gpu = tuned_or_skip(state, o);
  if (!gpu) return;
  const anyrig::DtwBatch b = anyrig::dtw_workload(1024, 2);
  benchmark::DoNotOptimize(gpu->dtw(b));
  for (auto _ : state) benchmark::DoNotOptimize(gpu->dtw(b));
  state.counters["kernel_ms"] = device_ms(*gpu);
}
BENCHMARK(BM_VulkanTune_Dtw)
    ->ArgsProduct({{1, 2, 4, 8}, {32, 64, 128}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// One k-means iteration, 310k x 8 points, k = 31, with kmeans_points_per_trip = range(0),
/// kmeans_points_per_invocation = range(1), and indexed accumulation where range(2) is 1.
void BM_VulkanTune_KMeans(benchmark::State& state) {
  anyrig::VulkanOptions o;
  o.kmeans_points_per_trip = static_cast<int>(state.range(0));
  o.kmeans_points_per_invocation = static_cast<int>(state.range(1));
  o.kmeans_indexed_above_slots = state.range(2) ? 0 : 1 << 20;
  auto gpu = tuned_or_skip(state, o);
  if (!gpu) return;
  RowMatrix x, init;
  anyrig::kmeans_workload(310000, 3, x, init);
  benchmark::DoNotOptimize(gpu->kmeans(x, init, 1));
  for (auto _ : state) benchmark::DoNotOptimize(gpu->kmeans(x, init, 1));
  state.counters["kernel_ms"] = device_ms(*gpu);
}
BENCHMARK(BM_VulkanTune_KMeans)
    ->ArgsProduct({{1, 2, 4}, {256, 1024}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
#endif  // ANYRIG_HAVE_VULKAN

}  // namespace
