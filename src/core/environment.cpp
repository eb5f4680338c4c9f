#include "core/environment.hpp"

#include <cstdlib>
#include <string>

namespace anyrig {

namespace {

std::string text(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

}  // namespace

const Environment& environment() {
  static const Environment e = [] {
    Environment env;
    const std::string threads = text("ANYRIG_CPU_THREADS");
    if (!threads.empty()) {
      char* end = nullptr;
      const long v = std::strtol(threads.c_str(), &end, 10);
      if (end && *end == '\0' && v >= 1 && v <= 256) env.cpu_threads = static_cast<int>(v);
    }
    env.validation = text("ANYRIG_VALIDATION") == "1";
    env.pipeline_cache = text("ANYRIG_PIPELINE_CACHE");
    env.data = text("ANYRIG_DATA");
    if (const std::string x = text("XDG_CACHE_HOME"); !x.empty())
      env.cache_dir = x + "/anyrig";
    else if (const std::string h = text("HOME"); !h.empty())
      env.cache_dir = h + "/.cache/anyrig";
    return env;
  }();
  return e;
}

std::string data_folder() { return environment().data.empty() ? std::string(ANYRIG_DEFAULT_DATA) : environment().data; }

const std::vector<EnvironmentVariable>& environment_variables() {
  static const std::vector<EnvironmentVariable> v = {
      {"ANYRIG_CPU_THREADS", "threads of the CPU work, 1 to 256 (default: the hardware's); same results on any count"},
      {"ANYRIG_VALIDATION", "1: run the Vulkan backend under the Khronos validation layer; any message is an error"},
      {"ANYRIG_PIPELINE_CACHE", "the Vulkan pipeline cache file, or off (default: $XDG_CACHE_HOME/anyrig or ~/.cache/anyrig)"},
      {"ANYRIG_DATA", "the real data folder of the tests and benchmarks (default: ../shared/data beside the project)"},
  };
  return v;
}

}  // namespace anyrig
