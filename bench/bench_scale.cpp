// The whole `train` at procedural scale (issue 3): 1k, 10k and 100k clips generated in memory
// and streamed through train_model_streaming(), CPU against Vulkan. Each run happens in a
// child process, so that the "peak_rss_mb" counter is that run's own peak (getrusage of the
// child: ru_maxrss) and not the largest of every case run before it; "seconds" is the wall
// time of the training, and the "s_*" counters the time of each stage. docs/SCALING.md has
// the measured curve.
#include <benchmark/benchmark.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>

#include "learning/model.hpp"
#include "learning/train.hpp"
#include "synthesis/synth_source.hpp"

using namespace anyrig;

namespace {

struct ScaleResult {
  double seconds = 0;
  double rigs = 0, kmeans = 0, grams = 0, gd = 0, exact = 0;
  int joints = 0, k = 0, kmeans_iterations = 0;
  char backend[128] = {0};
  char error[256] = {0};
};

ScaleResult train_scale(int clips, const char* backend) {
  ScaleResult r;
  try {
    std::unique_ptr<Compute> compute = make_compute(backend);
    std::snprintf(r.backend, sizeof r.backend, "%s", compute->name().c_str());
    const SynthClipSource source(clips, 5);
    TrainReport rep;
    const auto t0 = std::chrono::steady_clock::now();
    const Model m = train_model_streaming(source, TrainOptions{}, *compute, &rep);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(m.theta.data());
    auto at = [&](const char* s) { return rep.seconds.count(s) ? rep.seconds.at(s) : 0.0; };
    r.rigs = at("rigs"), r.kmeans = at("kmeans"), r.grams = at("grams");
    r.gd = at("gradient_descent"), r.exact = at("exact_solve");
    r.joints = rep.joints, r.k = rep.k, r.kmeans_iterations = rep.kmeans_iterations;
  } catch (const std::exception& e) {
    std::snprintf(r.error, sizeof r.error, "%s", e.what());
  }
  return r;
}

/// Runs train_scale in a child process; `peak_mb` gets the child's peak resident set.
ScaleResult train_in_child(int clips, const char* backend, double& peak_mb) {
  ScaleResult r;
  int fd[2];
  if (pipe(fd) != 0) {
    std::snprintf(r.error, sizeof r.error, "pipe failed");
    return r;
  }
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    const ScaleResult c = train_scale(clips, backend);
    const char* p = reinterpret_cast<const char*>(&c);
    for (std::size_t off = 0; off < sizeof c;) {
      const ssize_t w = write(fd[1], p + off, sizeof c - off);
      if (w <= 0) break;
      off += static_cast<std::size_t>(w);
    }
    _exit(0);
  }
  close(fd[1]);
  char* p = reinterpret_cast<char*>(&r);
  std::size_t got = 0;
  while (got < sizeof r) {
    const ssize_t n = read(fd[0], p + got, sizeof r - got);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  close(fd[0]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  peak_mb = ru.ru_maxrss / 1024.0;  // kilobytes on Linux
  if (got != sizeof r) {
    r = ScaleResult{};
    std::snprintf(r.error, sizeof r.error, "the training process ended without a result (status %d)", status);
  }
  return r;
}

void train_scale_case(benchmark::State& state, const char* backend) {
  const int clips = static_cast<int>(state.range(0));
  ScaleResult last;
  double peak = 0;
  for (auto _ : state) {
    double p = 0;
    last = train_in_child(clips, backend, p);
    if (last.error[0]) {
      state.SkipWithError(last.error);
      return;
    }
    state.SetIterationTime(last.seconds);
    peak = std::max(peak, p);
  }
  state.counters["seconds"] = last.seconds;
  state.counters["peak_rss_mb"] = peak;
  state.counters["joints"] = last.joints;
  state.counters["k"] = last.k;
  state.counters["kmeans_iters"] = last.kmeans_iterations;
  state.counters["s_rigs"] = last.rigs;
  state.counters["s_kmeans"] = last.kmeans;
  state.counters["s_grams"] = last.grams;
  state.counters["s_gd"] = last.gd;
  state.counters["s_exact"] = last.exact;
  state.counters["clips_per_s"] = clips / std::max(last.seconds, 1e-9);
  state.SetLabel(last.backend);
}

void BM_TrainScale_Cpu(benchmark::State& state) { train_scale_case(state, "cpu"); }
void BM_TrainScale_Vulkan(benchmark::State& state) { train_scale_case(state, "vulkan"); }

}  // namespace

// One run a size: each is seconds to a minute, and all of it is one training.
BENCHMARK(BM_TrainScale_Cpu)->Arg(1000)->Arg(10000)->Arg(100000)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
BENCHMARK(BM_TrainScale_Vulkan)->Arg(1000)->Arg(10000)->Arg(100000)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
