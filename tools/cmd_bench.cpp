// The measuring commands: `anyrig devices` (the Vulkan devices and the one `auto` picks) and
// `anyrig bench` (a short CPU-against-Vulkan run of the three compute steps at CMU scale).
// The full suite is the Google Benchmark binary (build/anyrig_bench, docs/BENCHMARKS.md).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "compute/compute.hpp"
#include "compute/workloads.hpp"
#include "core/error.hpp"

namespace anyrig::cli {

namespace {

constexpr const char* kNoVulkanBuild =
    "this anyrig was built without Vulkan (libvulkan-dev and glslang-tools were missing)";

// ------------------------------------------------------------------------------------------
// devices

/// "0: llvmpipe (LLVM 15.0.6, 256 bits) (CPU)"
std::string device_line(const ComputeDevice& d) {
  return std::to_string(d.index) + ": " + d.name + " (" + d.type + ")";
}

int cmd_devices(const std::string& json_path) {
  const BackendFactory* vulkan = find_backend("vulkan");
  if (!vulkan) {
    std::printf("%s; only --backend cpu runs\n", kNoVulkanBuild);
    write_json(json_path, {{"vulkan", false}, {"devices", json::array()}, {"auto", nullptr}});
    return 0;
  }
  const DeviceList list = vulkan->devices();
  std::vector<std::string> lines;
  for (const ComputeDevice& d : list.devices) lines.push_back(device_line(d));
  json j = {{"vulkan", true}, {"devices", lines}, {"auto", nullptr}};
  if (lines.empty()) {
    std::printf("no Vulkan device answered (the loader found none); --backend auto runs on the CPU\n");
    write_json(json_path, j);
    return 0;
  }
  std::printf("Vulkan devices (--device N):\n");
  for (const ComputeDevice& d : list.devices)
    std::printf("  %s%s\n", device_line(d).c_str(), d.index == list.automatic ? "   <- auto" : "");
  if (list.automatic < 0)
    std::printf("auto: no device can run the backend (%s); --backend auto runs on the CPU\n",
                list.why_none.empty() ? "none matched" : list.why_none.c_str());
  else
    j["auto"] = list.automatic;
  write_json(json_path, j);
  return 0;
}

// ------------------------------------------------------------------------------------------
// bench

using Clock = std::chrono::steady_clock;

struct Timing {
  double median_ms = 0;
  std::vector<double> ms;  ///< every timed repetition
};

/// One warm-up call (lavapipe compiles a shader at its first dispatch), then `reps` timed calls.
Timing measure(int reps, const std::function<void()>& f) {
  f();
  Timing t;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    f();
    t.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::vector<double> s = t.ms;
  std::sort(s.begin(), s.end());
  const std::size_t n = s.size();
  t.median_ms = n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
  return t;
}

struct BenchArgs {
  int reps = 5;
  int dtw_pairs = 2048;
  std::vector<int> points = {1674, 310000, 3100000};
  std::uint64_t seed = 1;
};

std::string fmt(double v, const char* f) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

json opt_json(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

/// "CPU 3.1x" / "Vulkan 1.4x": which backend is faster and by how much.
std::string faster(double cpu_time, double vk_time) {
  if (!(cpu_time > 0) || !(vk_time > 0)) return "";
  return cpu_time < vk_time ? "CPU " + fmt(vk_time / cpu_time, "%.2fx") : "Vulkan " + fmt(cpu_time / vk_time, "%.2fx");
}

void check_bench_args(const BenchArgs& a) {
  if (a.reps < 1) throw std::invalid_argument("bench: --repetitions must be at least 1");
  if (a.dtw_pairs < 1) throw std::invalid_argument("bench: --dtw-pairs must be at least 1");
  for (int n : a.points)
    if (n < 31) throw std::invalid_argument("bench: --points must be at least 31 (k = 31)");
  if (a.points.empty()) throw std::invalid_argument("bench: --points needs at least one size");
}

/// The backends a run times: the CPU unless --backend vulkan, Vulkan unless --backend cpu.
/// Vulkan asked for by name must open; under auto it may be absent, with a note saying why.
struct BenchBackends {
  bool want_vk = false;
  std::unique_ptr<Compute> cpu, vk;
  std::string vk_note;  ///< why vk is absent, where it was wanted
};

BenchBackends open_backends(const std::string& backend, int device) {
  BenchBackends b;
  b.want_vk = backend != "cpu";
  if (backend != "vulkan") b.cpu = make_cpu_compute();
  if (!b.want_vk) return b;
  const BackendFactory* vulkan = find_backend("vulkan");
  if (!vulkan) {
    if (backend == "vulkan") throw BackendError(std::string("--backend vulkan: ") + kNoVulkanBuild);
    b.vk_note = "built without Vulkan";
    return b;
  }
  try {
    b.vk = vulkan->make(device);
  } catch (const std::exception& e) {
    if (backend == "vulkan") throw BackendError(std::string("--backend vulkan: ") + e.what());
    b.vk_note = std::string("no Vulkan device: ") + e.what();
  }
  return b;
}

/// "Vulkan: skipped" or "Vulkan: no Vulkan device: ..." where Vulkan does not run.
std::string vulkan_absent(const BenchBackends& b) {
  return "Vulkan: " + (b.want_vk ? b.vk_note : std::string("skipped"));
}

/// One case of the table.
struct Row {
  Row(std::string l, std::string u) : label(std::move(l)), unit(std::move(u)) {}
  std::string label, unit;
  std::optional<double> cpu, vk;        // the reported figure
  std::optional<double> cpu_ms, vk_ms;  // median wall time of one call
  std::optional<double> vk_device_ms;   // device time of the last call
};

/// Times op on each backend into row (medians) and detail[key] (every repetition).
void time_case(const BenchBackends& b, int reps, const std::string& key, const std::function<void(Compute&)>& op,
               Row& row, json& detail) {
  json d = json::object();
  if (b.cpu) {
    progress("bench: " + row.label + " on the CPU");
    const Timing t = measure(reps, [&] { op(*b.cpu); });
    row.cpu_ms = t.median_ms;
    d["cpu_ms"] = t.ms;
  }
  if (b.vk) {
    progress("bench: " + row.label + " on Vulkan");
    const Timing t = measure(reps, [&] { op(*b.vk); });
    row.vk_ms = t.median_ms;
    row.vk_device_ms = b.vk->last_device_ms();
    d["vulkan_ms"] = t.ms;
    if (row.vk_device_ms) d["vulkan_kernel_ms_last"] = *row.vk_device_ms;
  }
  detail[key] = d;
}

/// The cases: gradient descent at CMU scale, DTW 120 x 120 with 3 channels, then one Lloyd
/// iteration (k = 31, d = 8) at each --points size.
std::vector<Row> run_cases(const BenchArgs& a, const BenchBackends& b, json& detail) {
  std::vector<Row> rows;
  {
    const auto ps = gd_workload(a.seed);
    const GdParams params;  // alpha 0.01, 1000 iterations
    Row r{"gradient descent 31 x 720 x 1000, n = 9", "ms"};
    time_case(b, a.reps, "gd", [&](Compute& c) { (void)c.gradient_descent(ps, params); }, r, detail);
    r.cpu = r.cpu_ms;
    r.vk = r.vk_ms;
    rows.push_back(r);
  }
  {
    const DtwBatch batch = dtw_workload(a.dtw_pairs, a.seed + 1);
    const double cells = static_cast<double>(a.dtw_pairs) * 120.0 * 120.0;
    Row r{"DTW 120 x 120, 3 ch, " + std::to_string(a.dtw_pairs) + " pairs", "cells/s"};
    time_case(b, a.reps, "dtw", [&](Compute& c) { (void)c.dtw(batch); }, r, detail);
    if (r.cpu_ms) r.cpu = cells / (*r.cpu_ms * 1e-3);
    if (r.vk_ms) r.vk = cells / (*r.vk_ms * 1e-3);
    rows.push_back(r);
  }
  for (int n : a.points) {
    RowMatrix x, init;
    kmeans_workload(n, a.seed + 2, x, init);
    Row r{"k-means iteration " + std::to_string(n) + " x 8, k = 31", "ms"};
    time_case(b, a.reps, "kmeans_" + std::to_string(n), [&](Compute& c) { (void)c.kmeans(x, init, 1); }, r, detail);
    r.cpu = r.cpu_ms;
    r.vk = r.vk_ms;
    rows.push_back(r);
  }
  return rows;
}

void print_table(const std::vector<Row>& rows, const BenchBackends& b, int reps) {
  std::printf("anyrig bench: CPU (Eigen, double) against %s; median of %d after one warm-up\n",
              b.vk ? b.vk->name().c_str() : vulkan_absent(b).c_str(), reps);
  std::printf("%-42s %-8s %12s %12s %10s  %s\n", "case", "unit", "CPU", "Vulkan", "CPU/Vulkan", "faster");
  for (const Row& r : rows) {
    const char* f = r.unit == "ms" ? "%.4g" : "%.3g";
    const std::string c = r.cpu ? fmt(*r.cpu, f) : "-";
    const std::string v = r.vk ? fmt(*r.vk, f) : "-";
    const std::string ratio = r.cpu && r.vk ? fmt(*r.cpu / *r.vk, "%.3f") : "-";
    const std::string fast = r.cpu_ms && r.vk_ms ? faster(*r.cpu_ms, *r.vk_ms) : "";
    std::printf("%-42s %-8s %12s %12s %10s  %s\n", r.label.c_str(), r.unit.c_str(), c.c_str(), v.c_str(),
                ratio.c_str(), fast.c_str());
  }
  if (b.vk && rows[0].vk_device_ms)
    std::printf("(Vulkan times are wall time per call, upload and readback included; device time of the last "
                "call from timestamp queries is in --json)\n");
}

/// The --json document: the headline keys (gd, DTW, the first k-means size), then the rest.
json bench_json(const std::vector<Row>& rows, const BenchBackends& b, const BenchArgs& a, json detail) {
  auto ratio = [](const Row& r) { return r.cpu && r.vk ? json(*r.cpu / *r.vk) : json(nullptr); };
  const Row& gd = rows[0];
  const Row& dtw = rows[1];
  const Row& km = rows[2];  // the first size (CMU scale by default)
  json by_points = json::object();
  for (std::size_t q = 0; q < a.points.size(); ++q) {
    const Row& r = rows[2 + q];
    by_points[std::to_string(a.points[q])] = {
        {"cpu", opt_json(r.cpu)}, {"vulkan", opt_json(r.vk)}, {"ratio_cpu_over_vulkan", ratio(r)}};
  }
  char when[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%S%z", std::localtime(&now));
  json device_ms = json::object();
  for (const Row& r : rows)
    if (r.vk_device_ms) device_ms[r.label] = *r.vk_device_ms;
  return {
      {"device", b.vk ? json(b.vk->name()) : json(nullptr)},
      {"gd_ms", {{"cpu", opt_json(gd.cpu)}, {"vulkan", opt_json(gd.vk)}}},
      {"dtw_cells_per_s", {{"cpu", opt_json(dtw.cpu)}, {"vulkan", opt_json(dtw.vk)}}},
      {"kmeans_iteration_ms", {{"cpu", opt_json(km.cpu)}, {"vulkan", opt_json(km.vk)}}},
      {"kmeans_iteration_points", a.points[0]},
      {"kmeans_iteration_ms_by_points", by_points},
      {"ratio_cpu_over_vulkan",
       {{"gd_ms", ratio(gd)}, {"dtw_cells_per_s", ratio(dtw)}, {"kmeans_iteration_ms", ratio(km)}}},
      {"vulkan_kernel_ms_last", device_ms},
      {"vulkan_note", b.vk_note.empty() ? json(nullptr) : json(b.vk_note)},
      {"repetitions", a.reps},
      {"dtw_pairs", a.dtw_pairs},
      {"seed", a.seed},
      {"cpu_threads", std::thread::hardware_concurrency()},
      {"time", when},
      {"timings_ms", std::move(detail)},
  };
}

int cmd_bench(const BenchArgs& a, const std::string& backend, int device, const std::string& json_path) {
  check_bench_args(a);
  const BenchBackends b = open_backends(backend, device);
  progress(std::string("bench: CPU ") +
           (b.cpu ? "(Eigen, double, " + std::to_string(std::thread::hardware_concurrency()) + " threads)" : "skipped") +
           "; " + (b.vk ? b.vk->name() + " (float)" : vulkan_absent(b)) + "; median of " + std::to_string(a.reps) +
           " after one warm-up");
  json detail = json::object();
  const std::vector<Row> rows = run_cases(a, b, detail);
  print_table(rows, b, a.reps);
  write_json(json_path, bench_json(rows, b, a, std::move(detail)));
  return 0;
}

}  // namespace

std::vector<Command> add_bench_commands(CLI::App& app, Globals& g) {
  auto args = std::make_shared<BenchArgs>();
  std::vector<Command> out;

  auto* devices = app.add_subcommand("devices", "list the Vulkan devices and the one --backend auto picks");
  devices->add_option("--json", g.json_path, "write the list as JSON");

  auto* bench = app.add_subcommand(
      "bench", "time k-means, gradient descent and DTW at CMU scale, CPU against Vulkan (under a minute)");
  bench->add_option("--json", g.json_path, "write the numbers as JSON");
  bench->add_option("--repetitions", args->reps, "timed calls per case (the median is reported)");
  bench->add_option("--dtw-pairs", args->dtw_pairs, "DTW pairs per call (120 x 120 frames, 3 channels)");
  bench->add_option("--points", args->points,
                    "k-means sizes (k = 31, d = 8); the first is the headline (default 1674 = CMU joints)")
      ->expected(1, -1);
  bench->add_option("--seed", args->seed, "seed of the random inputs");
  // --backend: auto (default) times the CPU and Vulkan where a device answers; cpu or vulkan
  // times that one alone (vulkan fails without a device).
  add_backend(bench, g);

  out.push_back({devices, [&g] { return cmd_devices(g.json_path); }});
  out.push_back({bench, [args, &g] { return cmd_bench(*args, g.backend, g.device, g.json_path); }});
  return out;
}

}  // namespace anyrig::cli
