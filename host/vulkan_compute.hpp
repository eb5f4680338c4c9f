// The Vulkan backend of anyrig::Compute (kernels/*.comp on a Vulkan device). See docs/VULKAN.md.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "compute/compute.hpp"

namespace anyrig {

/// Tuning and limits of the Vulkan backend (defaults suit every device; tests shrink the
/// limits to exercise chunking).
/// $name as an int, or fallback (tuning knobs of VulkanOptions' defaults).
int env_int(const char* name, int fallback);

struct VulkanOptions {
  /// Largest storage buffer a chunk may bind, in bytes (0: the device's maxStorageBufferRange).
  uint64_t max_buffer_bytes = 0;
  /// Most workgroups one dispatch may use in x (0: the device's maxComputeWorkGroupCount[0]).
  uint32_t max_groups = 0;
  /// Widest DTW column block held in registers (the DP splits longer curves into blocks).
  int dtw_block = env_int("ANYRIG_VK_DTW_BLOCK", 128);
  /// DTW rows computed together as a skewed wavefront (overlapping dependency chains).
  int dtw_rows = env_int("ANYRIG_VK_DTW_ROWS", 4);
  /// k-means: fused register kernel when k*(d+1) (d rounded up to a multiple of 4) is at most this.
  int kmeans_fused_max_slots = 512;
  /// k-means, fused kernel: where k*(d+1) is above this, each point is added into its own
  /// cluster's sums by index; at or below it, by a one-hot pass over every cluster (unrolled,
  /// no dynamic indexing). The sums are the same to the bit either way. llvmpipe, 2.9M points,
  /// d = 6: one-hot 54 / 58 / 91 / 115 ms an iteration at k = 24 / 31 / 40 / 56, indexed
  /// 56 / 57 / 82 / 73 ms.
  int kmeans_indexed_above_slots = env_int("ANYRIG_VK_KM_INDEXED", 288);
  /// k-means: force the generic (any k, d) kernels.
  bool kmeans_force_generic = false;
};

/// The Vulkan compute backend; name() is "vulkan: <device name>".
class VulkanCompute : public Compute {
 public:
  ~VulkanCompute() override = default;
  /// Device time of the last operation's kernels in ms (timestamp queries; the sum over its
  /// submits, transfers included, host conversions not).
  virtual double last_kernel_ms() const = 0;
  /// Whether the validation layer is on (ANYRIG_VALIDATION=1).
  virtual bool validation_enabled() const = 0;
  /// Where the pipeline cache is kept ("" when off).
  virtual std::string pipeline_cache_path() const = 0;
  /// Test hook: makes one invalid Vulkan call, then checks for validation messages (throws
  /// BackendError naming the message when the layer is on; does nothing visible otherwise).
  virtual void provoke_validation_error() = 0;
};

/// Device -1: the best device (discrete, integrated, virtual, CPU); >= 0: that index of
/// list_vulkan_devices(). Throws BackendError when no device answers or the index is out of range.
std::unique_ptr<Compute> make_vulkan_compute(int device);
std::unique_ptr<VulkanCompute> make_vulkan_compute(int device, const VulkanOptions& options);

/// "0: NVIDIA GeForce RTX 4090 (discrete GPU)" per device, in enumeration order; empty when the
/// loader finds none (never throws).
std::vector<std::string> list_vulkan_devices();

}  // namespace anyrig
