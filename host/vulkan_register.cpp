// Registers the Vulkan backend with the compute interface (compute/compute.hpp). CMake adds
// this file to every program that links anyrig_vulkan (an INTERFACE source), so that the
// registration runs before main() without the library knowing the backend exists.
#include "compute/compute.hpp"
#include "vulkan_compute.hpp"

namespace {

const bool registered = [] {
  anyrig::register_backend({"vulkan", [](int device) { return anyrig::make_vulkan_compute(device); },
                            [] { return anyrig::describe_vulkan_devices(); }});
  return true;
}();

}  // namespace
