// The environment variables anyrig reads: diagnostics only (what runs where, how many threads,
// whether the validation layer watches), never a change to what is computed. They are read
// once, on first use, here and nowhere else; the README lists them.
#pragma once
#include <string>
#include <vector>

namespace anyrig {

struct Environment {
  /// ANYRIG_CPU_THREADS (1..256): threads of the CPU work; 0 where unset or out of range (the
  /// hardware's). Results are the same bits on any count.
  int cpu_threads = 0;
  /// ANYRIG_VALIDATION=1: the Khronos validation layer on the Vulkan backend, and any message
  /// it reports fails the operation (the tests set it).
  bool validation = false;
  /// ANYRIG_PIPELINE_CACHE: the Vulkan pipeline cache file, or "off"; "" where unset (the
  /// default under $XDG_CACHE_HOME or ~/.cache).
  std::string pipeline_cache;
  /// ANYRIG_DATA: the real data folder for tests and benchmarks; "" where unset (../shared/data).
  std::string data;
  /// The user's cache folder for anyrig: $XDG_CACHE_HOME/anyrig, else $HOME/.cache/anyrig; ""
  /// where neither is set.
  std::string cache_dir;
};

/// The variables as they were when first asked for.
const Environment& environment();

/// The real data folder: ANYRIG_DATA where set, else ../shared/data beside the project (fixed
/// at build time).
std::string data_folder();

/// Each variable's name and what it does, for the README and --help.
struct EnvironmentVariable {
  const char* name;
  const char* meaning;
};
const std::vector<EnvironmentVariable>& environment_variables();

}  // namespace anyrig
