// Hostile rig shapes (docs/LIMITS.md): parsing and building the rig (layout and reference
// pose) of a chain N joints deep and of a root with N children, against N. Both should grow
// linearly (Google Benchmark fits the complexity); tests/test_hostile.cpp checks that the
// shapes at the joint limit finish.
#include <benchmark/benchmark.h>

#include <string>

#include "rig/bvh.hpp"
#include "rig/rig.hpp"

namespace {

std::string hostile_rig(int n, bool wide) {
  std::string s = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  for (int i = 0; i < n; ++i) s += "JOINT j" + std::to_string(i) + (wide ? "{ OFFSET 0 1 0 }\n" : "{ OFFSET 0 1 0\n");
  if (!wide) s.append(static_cast<std::size_t>(n), '}');
  return s + "\n}\nMOTION\nFrames: 2\nFrame Time: 0.0333333\n0 0 0 0 0 0\n0 0 1 0 0 0\n";
}

void rig_of(benchmark::State& state, bool wide) {
  const int n = static_cast<int>(state.range(0));
  const std::string text = hostile_rig(n, wide);
  for (auto _ : state) {
    const anyrig::BvhFile b = anyrig::parse_bvh(text, "bench");
    const anyrig::Rig r = anyrig::make_rig(b.skeleton, &b.motion, b.source);
    benchmark::DoNotOptimize(r.layout.hub);
  }
  state.SetComplexityN(n);
}

void BM_HostileDeepChain(benchmark::State& state) { rig_of(state, false); }
void BM_HostileWideRoot(benchmark::State& state) { rig_of(state, true); }

BENCHMARK(BM_HostileDeepChain)->RangeMultiplier(4)->Range(1 << 10, 1 << 16)->Complexity(benchmark::oN)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HostileWideRoot)->RangeMultiplier(4)->Range(1 << 10, 1 << 16)->Complexity(benchmark::oN)->Unit(benchmark::kMillisecond);

}  // namespace
