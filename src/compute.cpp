// Backend choice: --backend cpu|vulkan|auto.
#include "compute.hpp"

#include "error.hpp"

#ifdef ANYRIG_HAVE_VULKAN
#include "vulkan_compute.hpp"
#endif

namespace anyrig {

std::unique_ptr<Compute> make_compute(const std::string& backend, int device, std::string* chosen) {
  auto say = [&](const std::string& line) {
    if (chosen) *chosen = line;
  };
  if (backend == "cpu") {
    say("backend: cpu (Eigen)");
    return make_cpu_compute();
  }
  if (backend != "vulkan" && backend != "auto")
    throw UsageError("unknown backend '" + backend + "' (expected cpu, vulkan or auto)");
#ifdef ANYRIG_HAVE_VULKAN
  try {
    auto gpu = make_vulkan_compute(device);
    say("backend: " + gpu->name() + (backend == "auto" ? " (auto: a Vulkan device answered)" : ""));
    return gpu;
  } catch (const std::exception& e) {
    if (backend == "vulkan") throw BackendError(std::string("--backend vulkan: ") + e.what());
    say(std::string("backend: cpu (auto: no Vulkan device: ") + e.what() + ")");
    return make_cpu_compute();
  }
#else
  if (backend == "vulkan")
    throw BackendError("--backend vulkan: this anyrig was built without Vulkan (libvulkan-dev and glslang-tools were missing)");
  say("backend: cpu (auto: built without Vulkan)");
  return make_cpu_compute();
#endif
}

}  // namespace anyrig
