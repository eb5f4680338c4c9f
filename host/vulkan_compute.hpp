// The Vulkan backend of anyrig::Compute (kernels/*.comp on a Vulkan device). See docs/VULKAN.md.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "compute/compute.hpp"

namespace anyrig {

/// Tuning and limits of the Vulkan backend. The defaults suit every device (docs/VULKAN.md
/// says how they were chosen); tests shrink the limits to exercise chunking and set the
/// tuning fields to reach every kernel variant.
struct VulkanOptions {
  /// Largest storage buffer a chunk may bind, in bytes (0: the device's maxStorageBufferRange).
  uint64_t max_buffer_bytes = 0;
  /// Most workgroups one dispatch may use in x (0: the device's maxComputeWorkGroupCount[0]).
  uint32_t max_groups = 0;
  /// DTW: widest column block held in registers, >= 1 (the DP splits longer curves into
  /// blocks; the host also caps a block at about 512 values of frames and cells).
  int dtw_block = 128;
  /// DTW: rows computed together as a skewed wavefront (overlapping dependency chains), >= 1.
  int dtw_rows = 4;
  /// Gradient descent with n <= 16: targets one gd.comp invocation iterates together, 1 to 8
  /// (independent FMA chains that hide each other's latency).
  int gd_columns = 3;
  /// k-means: the fused register kernel when k*(d+1) (d rounded up to a multiple of 4) is at
  /// most this, >= 0; the generic kernels above it.
  int kmeans_fused_max_slots = 512;
  /// k-means, fused kernel: where k*(d+1) is above this (>= 0), each point is added into its
  /// own cluster's sums by index; at or below it, by a one-hot pass over every cluster
  /// (unrolled, no dynamic indexing). The sums are the same to the bit either way.
  int kmeans_indexed_above_slots = 288;
  /// k-means, fused kernel: points one loop trip handles together, 1 to 8 (they share each
  /// centroid register and each accumulator update; the order of the float sums follows).
  int kmeans_points_per_trip = 2;
  /// k-means, fused kernel: points one invocation covers, i.e. per partial sum, >= 1 (fewer
  /// partials to store and add; the order of the float sums follows).
  int kmeans_points_per_invocation = 1024;
  /// k-means: force the generic (any k, d) kernels.
  bool kmeans_force_generic = false;
};

/// Throws std::invalid_argument naming the first field outside the range its comment gives.
void check_vulkan_options(const VulkanOptions& options);

/// The Vulkan compute backend; name() is "vulkan: <device name>", last_device_ms() always has
/// a value.
class VulkanCompute : public Compute {
 public:
  ~VulkanCompute() override = default;
  /// Whether the validation layer is on (ANYRIG_VALIDATION=1, core/environment.hpp).
  virtual bool validation_enabled() const = 0;
  /// Where the pipeline cache is kept ("" when off).
  virtual std::string pipeline_cache_path() const = 0;
  /// Test hook: makes one invalid Vulkan call, then checks for validation messages (throws
  /// BackendError naming the message when the layer is on; does nothing visible otherwise).
  virtual void provoke_validation_error() = 0;
};

/// Device -1: the best device (discrete, integrated, virtual, CPU); >= 0: that index of
/// list_vulkan_devices(). Throws BackendError when no device answers or the index is out of
/// range, std::invalid_argument for options out of range.
std::unique_ptr<Compute> make_vulkan_compute(int device);
std::unique_ptr<VulkanCompute> make_vulkan_compute(int device, const VulkanOptions& options);

/// The Vulkan devices in enumeration order; empty when the loader finds none (never throws).
std::vector<ComputeDevice> list_vulkan_devices();
/// list_vulkan_devices() and the one make_vulkan_compute(-1) opens (found by opening it, so
/// that a device the driver lists but cannot open is not named); never throws.
DeviceList describe_vulkan_devices();

}  // namespace anyrig
