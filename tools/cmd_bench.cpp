// The measuring commands: `anyrig devices` (the Vulkan devices and the one `auto` picks) and
// `anyrig bench` (a short CPU-against-Vulkan run of the three compute steps at CMU scale).
// The full suite is the Google Benchmark binary (build/anyrig_bench, docs/BENCHMARKS.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "compute/compute.hpp"
#include "compute/workloads.hpp"
#include "core/error.hpp"

#ifdef ANYRIG_HAVE_VULKAN
#include "vulkan_compute.hpp"
#endif

namespace anyrig::cli {

namespace {

// ------------------------------------------------------------------------------------------
// devices

#ifdef ANYRIG_HAVE_VULKAN
/// Preference of `auto` (device -1) by the type list_vulkan_devices() prints, as the host
/// driver ranks them: discrete, integrated, virtual, CPU, other.
int type_rank(const std::string& line) {
  if (line.find("(discrete GPU)") != std::string::npos) return 0;
  if (line.find("(integrated GPU)") != std::string::npos) return 1;
  if (line.find("(virtual GPU)") != std::string::npos) return 2;
  if (line.find("(CPU)") != std::string::npos) return 3;
  return 4;
}
#endif

int cmd_devices(const std::string& json_path) {
#ifdef ANYRIG_HAVE_VULKAN
  const std::vector<std::string> devices = list_vulkan_devices();
  json j = {{"vulkan", true}, {"devices", devices}, {"auto", nullptr}};
  if (devices.empty()) {
    std::printf("no Vulkan device answered (the loader found none); --backend auto runs on the CPU\n");
    write_json(json_path, j);
    return 0;
  }
  // Ask the driver which device auto takes (it also skips devices without a compute queue or
  // Vulkan 1.1), then find that device in the list by name, best type first.
  int picked = -1;
  std::string why;
  try {
    auto gpu = make_vulkan_compute(-1);
    std::string name = gpu->name();
    const std::string prefix = "vulkan: ";
    if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
    for (int i = 0; i < static_cast<int>(devices.size()); ++i) {
      const std::string& d = devices[i];
      const auto colon = d.find(": ");
      const std::string dname = colon == std::string::npos ? d : d.substr(colon + 2);
      if (dname.rfind(name + " (", 0) != 0) continue;
      if (picked < 0 || type_rank(d) < type_rank(devices[picked])) picked = i;
    }
  } catch (const std::exception& e) {
    why = e.what();
  }
  std::printf("Vulkan devices (--device N):\n");
  for (int i = 0; i < static_cast<int>(devices.size()); ++i)
    std::printf("  %s%s\n", devices[i].c_str(), i == picked ? "   <- auto" : "");
  if (picked < 0)
    std::printf("auto: no device can run the backend (%s); --backend auto runs on the CPU\n",
                why.empty() ? "none matched" : why.c_str());
  j["auto"] = picked < 0 ? json(nullptr) : json(picked);
  write_json(json_path, j);
  return 0;
#else
  std::printf("this anyrig was built without Vulkan (libvulkan-dev and glslang-tools were missing); "
              "only --backend cpu runs\n");
  write_json(json_path, {{"vulkan", false}, {"devices", json::array()}, {"auto", nullptr}});
  return 0;
#endif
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

int cmd_bench(const BenchArgs& a, const std::string& backend, int device, const std::string& json_path) {
  if (a.reps < 1) throw std::invalid_argument("bench: --repetitions must be at least 1");
  if (a.dtw_pairs < 1) throw std::invalid_argument("bench: --dtw-pairs must be at least 1");
  for (int n : a.points)
    if (n < 31) throw std::invalid_argument("bench: --points must be at least 31 (k = 31)");
  if (a.points.empty()) throw std::invalid_argument("bench: --points needs at least one size");

  const bool want_cpu = backend != "vulkan";
  const bool want_vk = backend != "cpu";
  std::unique_ptr<Compute> cpu;
  if (want_cpu) cpu = make_cpu_compute();
  std::unique_ptr<Compute> vk;
  std::string vk_name, vk_note;
  std::function<double()> kernel_ms = [] { return std::nan(""); };
#ifdef ANYRIG_HAVE_VULKAN
  if (want_vk) {
    try {
      auto v = make_vulkan_compute(device, VulkanOptions{});
      VulkanCompute* raw = v.get();
      kernel_ms = [raw] { return raw->last_kernel_ms(); };
      vk_name = v->name();
      vk = std::move(v);
    } catch (const std::exception& e) {
      if (backend == "vulkan") throw BackendError(std::string("--backend vulkan: ") + e.what());
      vk_note = std::string("no Vulkan device: ") + e.what();
    }
  }
#else
  if (backend == "vulkan")
    throw BackendError("--backend vulkan: this anyrig was built without Vulkan (libvulkan-dev and glslang-tools were missing)");
  if (want_vk) vk_note = "built without Vulkan";
#endif
  progress(std::string("bench: CPU ") + (cpu ? "(Eigen, double, " + std::to_string(std::thread::hardware_concurrency()) + " threads)" : "skipped") +
           "; Vulkan " + (vk ? vk_name.substr(std::string("vulkan: ").size()) + " (float)" : (want_vk ? vk_note : "skipped")) +
           "; median of " + std::to_string(a.reps) + " after one warm-up");

  struct Row {
    std::string label, unit;
    std::optional<double> cpu, vk;     // the reported figure
    std::optional<double> cpu_ms, vk_ms;  // median wall time of one call
    std::optional<double> vk_kernel_ms;
    bool higher_is_better = false;
  };
  std::vector<Row> rows;
  json detail = json::object();
  auto run_both = [&](const std::string& key, const std::function<void(Compute&)>& op, Row& row) {
    json d = json::object();
    if (cpu) {
      progress("bench: " + row.label + " on the CPU");
      const Timing t = measure(a.reps, [&] { op(*cpu); });
      row.cpu_ms = t.median_ms;
      d["cpu_ms"] = t.ms;
    }
    if (vk) {
      progress("bench: " + row.label + " on Vulkan");
      const Timing t = measure(a.reps, [&] { op(*vk); });
      row.vk_ms = t.median_ms;
      row.vk_kernel_ms = kernel_ms();
      d["vulkan_ms"] = t.ms;
      if (std::isfinite(*row.vk_kernel_ms)) d["vulkan_kernel_ms_last"] = *row.vk_kernel_ms;
    }
    detail[key] = d;
  };

  // Gradient descent at CMU scale.
  {
    const auto ps = gd_workload(a.seed);
    const GdParams params;  // alpha 0.01, 1000 iterations
    Row r;
    r.label = "gradient descent 31 x 720 x 1000, n = 9";
    r.unit = "ms";
    run_both("gd", [&](Compute& c) { (void)c.gradient_descent(ps, params); }, r);
    r.cpu = r.cpu_ms;
    r.vk = r.vk_ms;
    rows.push_back(r);
  }
  // DTW 120 x 120, 3 channels.
  {
    const DtwBatch b = dtw_workload(a.dtw_pairs, a.seed + 1);
    const double cells = static_cast<double>(a.dtw_pairs) * 120.0 * 120.0;
    Row r;
    r.label = "DTW 120 x 120, 3 ch, " + std::to_string(a.dtw_pairs) + " pairs";
    r.unit = "cells/s";
    r.higher_is_better = true;
    run_both("dtw", [&](Compute& c) { (void)c.dtw(b); }, r);
    if (r.cpu_ms) r.cpu = cells / (*r.cpu_ms * 1e-3);
    if (r.vk_ms) r.vk = cells / (*r.vk_ms * 1e-3);
    rows.push_back(r);
  }
  // One Lloyd iteration, k = 31, d = 8, at each size.
  std::vector<std::size_t> kmeans_rows;
  for (int n : a.points) {
    RowMatrix x, init;
    kmeans_workload(n, a.seed + 2, x, init);
    Row r;
    r.label = "k-means iteration " + std::to_string(n) + " x 8, k = 31";
    r.unit = "ms";
    run_both("kmeans_" + std::to_string(n), [&](Compute& c) { (void)c.kmeans(x, init, 1); }, r);
    r.cpu = r.cpu_ms;
    r.vk = r.vk_ms;
    kmeans_rows.push_back(rows.size());
    rows.push_back(r);
  }

  // The table.
  std::printf("anyrig bench: CPU (Eigen, double) against %s; median of %d after one warm-up\n",
              vk ? vk_name.c_str() : ("Vulkan: " + (want_vk ? vk_note : std::string("skipped"))).c_str(), a.reps);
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
  if (vk && std::isfinite(rows[0].vk_kernel_ms.value_or(std::nan(""))))
    std::printf("(Vulkan times are wall time per call, upload and readback included; device time of the last "
                "call from timestamp queries is in --json)\n");

  // --json: the keys the issue fixes, then extras.
  auto ratio = [](const Row& r) { return r.cpu && r.vk ? json(*r.cpu / *r.vk) : json(nullptr); };
  const Row& gd = rows[0];
  const Row& dtw = rows[1];
  const Row& km = rows[kmeans_rows[0]];  // the first size (CMU scale by default)
  json by_points = json::object();
  for (std::size_t q = 0; q < kmeans_rows.size(); ++q) {
    const std::size_t i = kmeans_rows[q];
    const int n = a.points[q];
    by_points[std::to_string(n)] = {{"cpu", opt_json(rows[i].cpu)}, {"vulkan", opt_json(rows[i].vk)},
                                    {"ratio_cpu_over_vulkan", ratio(rows[i])}};
  }
  char when[64];
  const std::time_t now = std::time(nullptr);
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%S%z", std::localtime(&now));
  json kernel = json::object();
  for (const Row& r : rows)
    if (r.vk_kernel_ms && std::isfinite(*r.vk_kernel_ms)) kernel[r.label] = *r.vk_kernel_ms;
  json j = {
      {"device", vk ? json(vk_name) : json(nullptr)},
      {"gd_ms", {{"cpu", opt_json(gd.cpu)}, {"vulkan", opt_json(gd.vk)}}},
      {"dtw_cells_per_s", {{"cpu", opt_json(dtw.cpu)}, {"vulkan", opt_json(dtw.vk)}}},
      {"kmeans_iteration_ms", {{"cpu", opt_json(km.cpu)}, {"vulkan", opt_json(km.vk)}}},
      {"kmeans_iteration_points", a.points[0]},
      {"kmeans_iteration_ms_by_points", by_points},
      {"ratio_cpu_over_vulkan",
       {{"gd_ms", ratio(gd)}, {"dtw_cells_per_s", ratio(dtw)}, {"kmeans_iteration_ms", ratio(km)}}},
      {"vulkan_kernel_ms_last", kernel},
      {"vulkan_note", vk_note.empty() ? json(nullptr) : json(vk_note)},
      {"repetitions", a.reps},
      {"dtw_pairs", a.dtw_pairs},
      {"seed", a.seed},
      {"cpu_threads", std::thread::hardware_concurrency()},
      {"time", when},
      {"timings_ms", detail},
  };
  write_json(json_path, j);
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
