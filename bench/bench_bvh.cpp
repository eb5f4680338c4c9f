// BVH parse throughput: the largest real CMU file (when the data folder is there), a large
// synthetic file built in memory, and a plain strtod scan of the same buffers as the yardstick.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "rig/bvh.hpp"
#include "core/environment.hpp"
#include "core/fileio.hpp"

namespace {
namespace fs = std::filesystem;

fs::path data_dir() { return anyrig::data_folder(); }

/// The largest .bvh file under data/cmu-walk, read into memory once ("" when absent).
const std::string& largest_cmu() {
  static const std::string text = [] {
    std::string out;
    std::error_code ec;
    fs::path dir = data_dir() / "cmu-walk";
    if (!fs::is_directory(dir, ec)) return out;
    fs::path best;
    std::uintmax_t size = 0;
    for (auto& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".bvh" && e.file_size() > size) size = e.file_size(), best = e.path();
    if (!best.empty()) out = anyrig::read_file(best);
    return out;
  }();
  return text;
}

/// A CMU-like rig (31 joints, 96 channels) with 20000 frames of varied values: about 17 MB.
const std::string& synthetic() {
  static const std::string text = [] {
    anyrig::Skeleton sk;
    for (int i = 0; i < 31; ++i) {
      anyrig::Joint j;
      j.name = "joint" + std::to_string(i);
      j.parent = i - 1;
      j.offset = anyrig::Vec3(0.1 * i, 1.5, -0.25);
      if (i == 0)
        j.channels = {anyrig::ChannelType::Xposition, anyrig::ChannelType::Yposition, anyrig::ChannelType::Zposition,
                      anyrig::ChannelType::Zrotation, anyrig::ChannelType::Yrotation, anyrig::ChannelType::Xrotation};
      else
        j.channels = {anyrig::ChannelType::Zrotation, anyrig::ChannelType::Yrotation, anyrig::ChannelType::Xrotation};
      if (i > 0) sk.joints[i - 1].children.push_back(i);
      sk.joints.push_back(j);
    }
    sk.joints.back().has_end_site = true;
    int c = 0;
    for (auto& j : sk.joints) j.first_channel = c, c += static_cast<int>(j.channels.size());
    anyrig::Motion m;
    m.frames = 20000;
    m.channels = sk.channel_count();
    m.frame_time = 1.0 / 120.0;
    m.values.resize(static_cast<std::size_t>(m.frames) * m.channels);
    // CMU-style values: 5-6 significant digits, mixed signs and magnitudes.
    std::uint64_t s = 12345;
    for (double& v : m.values) {
      s = s * 6364136223846793005ULL + 1442695040888963407ULL;
      long r = static_cast<long>((s >> 33) % 36000000) - 18000000;
      v = static_cast<double>(r) / 100000.0;
    }
    return anyrig::format_bvh(sk, m);
  }();
  return text;
}

void parse_buffer(benchmark::State& state, const std::string& text) {
  if (text.empty()) {
    state.SkipWithError("no data folder (set ANYRIG_DATA)");
    return;
  }
  for (auto _ : state) {
    anyrig::BvhFile b = anyrig::parse_bvh(text, "bench");
    benchmark::DoNotOptimize(b.motion.values.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(text.size()));
}

/// The yardstick: strtod over the whole buffer, stepping one byte where it finds no number.
void strtod_scan(benchmark::State& state, const std::string& text) {
  if (text.empty()) {
    state.SkipWithError("no data folder (set ANYRIG_DATA)");
    return;
  }
  for (auto _ : state) {
    const char* p = text.c_str();
    const char* end = p + text.size();
    double sum = 0;
    while (p < end) {
      char* q;
      double v = std::strtod(p, &q);
      if (q == p) ++p;
      else sum += v, p = q;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(text.size()));
}

void BM_BvhParseLargestCmu(benchmark::State& state) { parse_buffer(state, largest_cmu()); }
void BM_BvhStrtodScanLargestCmu(benchmark::State& state) { strtod_scan(state, largest_cmu()); }
void BM_BvhParseSynthetic(benchmark::State& state) { parse_buffer(state, synthetic()); }
void BM_BvhStrtodScanSynthetic(benchmark::State& state) { strtod_scan(state, synthetic()); }
void BM_BvhFormatSynthetic(benchmark::State& state) {
  anyrig::BvhFile b = anyrig::parse_bvh(synthetic(), "bench");
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::string s = anyrig::format_bvh(b.skeleton, b.motion);
    bytes = s.size();
    benchmark::DoNotOptimize(s.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(bytes));
}

BENCHMARK(BM_BvhParseLargestCmu)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BvhStrtodScanLargestCmu)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BvhParseSynthetic)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BvhStrtodScanSynthetic)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BvhFormatSynthetic)->Unit(benchmark::kMillisecond);

}  // namespace
