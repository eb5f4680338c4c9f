// The host side of kernels/interface.glsl: the workgroup size, each kernel's binding indices
// (GLSL's FOO_BAR is the enumerator kFooBar) and push-constant struct (the same name and
// members; sizes and offsets asserted below), and one KernelLayout per kernel from which Context::kernel() builds its descriptor set and
// pipeline layouts. tests/test_vulkan.cpp reads the embedded SPIR-V of every kernel and checks
// its workgroup size, bindings and push-constant block size against these layouts.
#pragma once
#include <cstddef>
#include <cstdint>

namespace anyrig::vkc {

/// local_size_x of every kernel (WORKGROUP_SIZE).
constexpr uint32_t kWorkgroupSize = 64;

/// What Context::kernel() needs to know of a kernel besides its specialization constants.
struct KernelLayout {
  const char* name;           ///< the .comp stem
  uint32_t bindings;          ///< storage or uniform buffers at bindings 0 .. bindings-1 of set 0
  uint32_t push_bytes;        ///< size of the push-constant block (0: none)
  uint32_t uniform_mask = 0;  ///< bit i: binding i is a uniform buffer (else a storage buffer)
};

// gd.comp
enum GdBinding : uint32_t { kGdM, kGdB, kGdProblem, kGdTheta, kGdBindings };
struct GdPush {
  uint32_t groups;
  uint32_t iterations;
};
static_assert(sizeof(GdPush) == 8 && offsetof(GdPush, iterations) == 4);
constexpr KernelLayout kGdKernel{"gd", kGdBindings, sizeof(GdPush)};

// gd_wide.comp
enum GdWideBinding : uint32_t { kGdWideG, kGdWideB, kGdWideProblem, kGdWideTheta, kGdWideBindings };
struct GdWidePush {
  uint32_t columns;
  uint32_t iterations;
  float alpha;
};
static_assert(sizeof(GdWidePush) == 12 && offsetof(GdWidePush, alpha) == 8);
constexpr KernelLayout kGdWideKernel{"gd_wide", kGdWideBindings, sizeof(GdWidePush)};

// dtw.comp
enum DtwBinding : uint32_t { kDtwA, kDtwB, kDtwEdge, kDtwResult, kDtwBindings };
struct DtwPush {
  uint32_t pairs;
  uint32_t la;
  uint32_t lb;
};
static_assert(sizeof(DtwPush) == 12 && offsetof(DtwPush, lb) == 8);
constexpr KernelLayout kDtwKernel{"dtw", kDtwBindings, sizeof(DtwPush)};

// kmeans_assign.comp (the centroids are a uniform buffer)
enum KMeansAssignBinding : uint32_t {
  kAssignPoints,
  kAssignLabels,
  kAssignCentroids,
  kAssignPartials,
  kAssignChanged,
  kAssignBindings
};
struct KMeansAssignPush {
  uint32_t n;
  uint32_t part_base;
};
static_assert(sizeof(KMeansAssignPush) == 8 && offsetof(KMeansAssignPush, part_base) == 4);
constexpr KernelLayout kKMeansAssignKernel{"kmeans_assign", kAssignBindings, sizeof(KMeansAssignPush),
                                           1u << kAssignCentroids};

// kmeans_assign_generic.comp
enum KMeansGenericBinding : uint32_t {
  kGenericPoints,
  kGenericLabels,
  kGenericCentroids,
  kGenericChanged,
  kGenericBindings
};
struct KMeansGenericPush {
  uint32_t n;
};
static_assert(sizeof(KMeansGenericPush) == 4);
constexpr KernelLayout kKMeansGenericKernel{"kmeans_assign_generic", kGenericBindings, sizeof(KMeansGenericPush)};

// kmeans_reduce.comp
enum KMeansReduceBinding : uint32_t { kReducePoints, kReduceLabels, kReducePartials, kReduceBindings };
struct KMeansReducePush {
  uint32_t n;
  uint32_t part_base;
  uint32_t chunk_points;
};
static_assert(sizeof(KMeansReducePush) == 12 && offsetof(KMeansReducePush, chunk_points) == 8);
constexpr KernelLayout kKMeansReduceKernel{"kmeans_reduce", kReduceBindings, sizeof(KMeansReducePush)};

// kmeans_update.comp
enum KMeansUpdateBinding : uint32_t { kUpdatePartials, kUpdateCentroids, kUpdateBindings };
struct KMeansUpdatePush {
  uint32_t parts;
};
static_assert(sizeof(KMeansUpdatePush) == 4);
constexpr KernelLayout kKMeansUpdateKernel{"kmeans_update", kUpdateBindings, sizeof(KMeansUpdatePush)};

/// Every kernel's layout (the test checks each embedded kernel has one).
constexpr KernelLayout kKernelLayouts[] = {kGdKernel,           kGdWideKernel,        kDtwKernel,
                                           kKMeansAssignKernel, kKMeansGenericKernel, kKMeansReduceKernel,
                                           kKMeansUpdateKernel};

}  // namespace anyrig::vkc
