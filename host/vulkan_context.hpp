// The Vulkan context of the compute backend: instance (with the validation layer and a debug
// messenger when ANYRIG_VALIDATION=1, read by core/environment.hpp), physical device choice,
// logical device and compute queue, buffers, kernels (pipelines built from the embedded SPIR-V
// with specialization constants, through a pipeline cache kept on disk), command batches with
// timestamp queries.
// RAII throughout (vulkan_raii.hpp); every Vulkan failure surfaces as vk::SystemError naming
// the call, which VulkanCompute turns into anyrig::BackendError. See docs/VULKAN.md.
#pragma once
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include <vulkan/vulkan_raii.hpp>

#include "vulkan_interface.hpp"

namespace anyrig::vkc {

/// Validation messages collected by the debug messenger (warnings and errors).
struct MessageSink {
  std::mutex mutex;
  std::vector<std::string> messages;
};

/// One physical device as listed: enumeration index, name, type.
struct DeviceInfo {
  uint32_t index = 0;
  std::string name;
  vk::PhysicalDeviceType type = vk::PhysicalDeviceType::eOther;
  uint32_t api_version = 0;
};

/// "discrete GPU", "integrated GPU", "virtual GPU", "CPU" or "other".
const char* device_type_name(vk::PhysicalDeviceType type);

class Context;

/// A storage buffer with its own memory. Host-visible (and then persistently mapped) where the
/// device shares memory with the host (CPU, integrated) or when asked; device-local on a
/// discrete GPU, filled and read through a staging buffer.
class Buffer {
 public:
  Buffer(Context& ctx, vk::DeviceSize bytes, bool host_access);
  vk::Buffer handle() const { return *buffer_; }
  vk::DeviceSize size() const { return size_; }
  /// The mapped memory, or nullptr where the buffer is device-local only.
  void* mapped() const { return mapped_; }

 private:
  vk::raii::Buffer buffer_;
  vk::raii::DeviceMemory memory_;
  vk::DeviceSize size_;
  void* mapped_ = nullptr;
};

/// A compute pipeline: a kernel's layout (its buffers in set 0, one push-constant block) and
/// specialization constants.
struct Kernel {
  vk::raii::DescriptorSetLayout set_layout;
  vk::raii::PipelineLayout layout;
  vk::raii::Pipeline pipeline;
  KernelLayout interface;
};

/// One buffer at one binding of a kernel (an enumerator of vulkan_interface.hpp).
struct Binding {
  uint32_t index;
  const Buffer* buffer;
};

class Batch;

class Context {
 public:
  /// device < 0: the best device (discrete GPU, then integrated, then virtual, then CPU);
  /// device >= 0: that index in enumeration order (list_devices()).
  explicit Context(int device);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  static std::vector<DeviceInfo> list_devices();

  const std::string& device_name() const { return info_.name; }
  const DeviceInfo& device_info() const { return info_; }
  bool validation_enabled() const { return validation_; }
  const vk::PhysicalDeviceProperties& properties() const { return props_; }
  bool subgroup_arithmetic() const { return subgroup_arithmetic_; }
  bool host_visible_default() const { return host_visible_default_; }

  /// Throws BackendError naming `what` and the first message if the validation layer reported
  /// anything since the last check (and forgets the messages).
  void check_messages(const std::string& what);
  /// Pending validation messages (taken, i.e. cleared).
  std::vector<std::string> take_messages();

  /// The kernel of that layout (vulkan_interface.hpp) with these specialization constants
  /// (constant_id 0, 1, ...), built on first use.
  Kernel& kernel(const KernelLayout& layout, const std::vector<int32_t>& spec);

  /// Writes `bytes` into the buffer: fill(dst) writes them into host memory (the mapped buffer
  /// itself, or a staging buffer copied over afterwards).
  void write(Buffer& dst, size_t bytes, const std::function<void(void*)>& fill);
  /// Reads `bytes` of the buffer: use(src) reads host memory holding them.
  void read(const Buffer& src, size_t bytes, const std::function<void(const void*)>& use);

  /// Device time of the batches submitted since the last call, in ms (timestamp queries).
  double take_device_ms();

  /// Test hook: makes one invalid Vulkan call (a buffer with no usage flags) so that the
  /// validation layer, when on, reports it.
  void provoke_validation_error();

  /// Where the pipeline cache lives ("" when off).
  const std::string& pipeline_cache_path() const { return cache_path_; }
  void save_pipeline_cache();

  // For Batch and Buffer.
  const vk::raii::Device& device() const { return device_; }
  const vk::raii::PhysicalDevice& physical() const { return physical_; }
  const vk::raii::Queue& queue() const { return queue_; }
  uint32_t queue_family() const { return queue_family_; }
  const vk::raii::CommandPool& command_pool() const { return command_pool_; }
  uint32_t memory_type(uint32_t type_bits, bool host_access) const;
  bool timestamps() const { return timestamp_valid_bits_ > 0; }
  uint32_t timestamp_bits() const { return timestamp_valid_bits_; }
  void add_device_ms(double ms) { device_ms_ += ms; }

 private:
  // The constructor's steps, in order.
  void create_instance();
  void choose_physical_device(int device);
  void create_device();
  void open_pipeline_cache();

  std::unique_ptr<MessageSink> sink_;  // outlives the instance and its messenger
  bool validation_ = false;
  vk::raii::Context context_;
  vk::raii::Instance instance_{nullptr};
  vk::raii::DebugUtilsMessengerEXT messenger_{nullptr};
  vk::raii::PhysicalDevice physical_{nullptr};
  DeviceInfo info_;
  vk::PhysicalDeviceProperties props_;
  vk::PhysicalDeviceMemoryProperties memory_props_;
  bool subgroup_arithmetic_ = false;
  bool host_visible_default_ = true;
  uint32_t queue_family_ = 0;
  uint32_t timestamp_valid_bits_ = 0;
  vk::raii::Device device_{nullptr};
  vk::raii::Queue queue_{nullptr};
  vk::raii::CommandPool command_pool_{nullptr};
  std::string cache_path_;
  size_t cache_loaded_bytes_ = 0;
  vk::raii::PipelineCache pipeline_cache_{nullptr};
  std::map<std::string, vk::raii::ShaderModule> modules_;
  std::map<std::string, std::unique_ptr<Kernel>> kernels_;
  double device_ms_ = 0.0;
};

/// One command buffer: dispatches, barriers, fills and copies, recorded once and submitted
/// (possibly several times); each submit waits for completion and adds the device time
/// between its first and last command (timestamp queries) to the context.
class Batch {
 public:
  explicit Batch(Context& ctx);
  /// Records a dispatch of k with every one of its bindings given once and its push-constant
  /// struct; throws BackendError when either does not match the kernel's layout.
  template <class Push>
  void dispatch(Kernel& k, std::initializer_list<Binding> bindings, const Push& push, uint32_t groups_x,
                uint32_t groups_y = 1) {
    static_assert(std::is_trivially_copyable_v<Push>);
    record_dispatch(k, bindings, &push, sizeof push, groups_x, groups_y);
  }
  /// Makes every earlier compute or transfer write visible to every later compute or transfer.
  void barrier();
  void fill(const Buffer& dst, uint32_t value);
  void copy(const Buffer& src, const Buffer& dst, vk::DeviceSize bytes);
  /// Ends recording (first time), submits, waits.
  void submit();

 private:
  void record_dispatch(Kernel& k, std::initializer_list<Binding> bindings, const void* push, uint32_t push_bytes,
                       uint32_t groups_x, uint32_t groups_y);
  vk::DescriptorSet allocate_set(const Kernel& k);

  Context& ctx_;
  vk::raii::CommandBuffer cmd_{nullptr};
  vk::raii::QueryPool queries_{nullptr};
  vk::raii::Fence fence_{nullptr};
  std::vector<vk::raii::DescriptorPool> pools_;
  uint32_t sets_in_pool_ = 0;
  std::vector<vk::raii::DescriptorSet> sets_;
  bool ended_ = false;
};

}  // namespace anyrig::vkc
