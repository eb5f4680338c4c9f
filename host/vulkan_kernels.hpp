// The SPIR-V of every kernels/*.comp, embedded at build time by host/vulkan.cmake.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace anyrig::vkc {

struct KernelBinary {
  const char* name;             ///< the .comp file's stem: "gd", "dtw", "kmeans_assign", ...
  const std::uint32_t* words;   ///< SPIR-V words
  std::size_t count;            ///< number of words
};

/// All embedded kernels (generated: build/kernels/kernel_table.cpp).
const std::vector<KernelBinary>& kernel_binaries();

}  // namespace anyrig::vkc
