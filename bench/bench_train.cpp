// The whole `train` (parsing, normalisation, joint table, k-means, gradient descent, exact
// solve) on the real CMU walks, CPU against Vulkan in the same run.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "motion/clip.hpp"
#include "core/environment.hpp"
#include "core/fileio.hpp"
#include "learning/model.hpp"
#include "synthesis/synth.hpp"
#include "learning/train.hpp"

using namespace anyrig;

namespace {

std::vector<std::string> cmu_paths() {
  std::filesystem::path d = anyrig::data_folder();
  d /= "cmu-walk";
  std::vector<std::string> out;
  if (!std::filesystem::exists(d)) return out;
  for (const auto& p : list_bvh_files({d.string()})) out.push_back(p.string());
  return out;
}

// The backend, or nullptr with the case skipped saying why (no Vulkan device, say).
std::unique_ptr<Compute> compute_or_skip(benchmark::State& state, const char* backend) {
  try {
    return make_compute(backend);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return nullptr;
  }
}

void train_cmu(benchmark::State& state, const char* backend) {
  const auto paths = cmu_paths();
  if (paths.empty()) {
    state.SkipWithError("../shared/data/cmu-walk not found (set ANYRIG_DATA)");
    return;
  }
  const std::unique_ptr<Compute> compute = compute_or_skip(state, backend);
  if (!compute) return;
  for (auto _ : state) {
    const auto clips = load_clips(paths, ClipOptions{});
    const Model m = train_model(clips, TrainOptions{}, *compute);
    benchmark::DoNotOptimize(m.theta.data());
  }
  state.SetLabel(compute->name());
}

void train_synth(benchmark::State& state, const char* backend) {
  SynthParams p;
  p.rigs = static_cast<int>(state.range(0));
  p.seed = 5;
  std::vector<Clip> clips;
  for (const SynthClip& s : synth_clips(p)) clips.push_back(prepare_clip(s.bvh, ClipOptions{}));
  const std::unique_ptr<Compute> compute = compute_or_skip(state, backend);
  if (!compute) return;
  for (auto _ : state) {
    const Model m = train_model(clips, TrainOptions{}, *compute);
    benchmark::DoNotOptimize(m.theta.data());
  }
  state.SetLabel(compute->name());
}

}  // namespace

BENCHMARK_CAPTURE(train_cmu, Cpu, "cpu")->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK_CAPTURE(train_cmu, Vulkan, "vulkan")->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK_CAPTURE(train_synth, Cpu, "cpu")->Arg(40)->Arg(200)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(train_synth, Vulkan, "vulkan")->Arg(40)->Arg(200)->Unit(benchmark::kMillisecond)->UseRealTime();
