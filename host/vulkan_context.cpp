// Vulkan context: see vulkan_context.hpp and docs/VULKAN.md.
#include "vulkan_context.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>

#include "core/environment.hpp"
#include "core/error.hpp"
#include "vulkan_kernels.hpp"

namespace anyrig::vkc {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                          VkDebugUtilsMessageTypeFlagsEXT,
                                          const VkDebugUtilsMessengerCallbackDataEXT* data,
                                          void* user) {
  auto* sink = static_cast<MessageSink*>(user);
  std::string text = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error: " : "warning: ";
  if (data && data->pMessageIdName) text += std::string(data->pMessageIdName) + ": ";
  if (data && data->pMessage) text += data->pMessage;
  std::lock_guard<std::mutex> lock(sink->mutex);
  sink->messages.push_back(std::move(text));
  return VK_FALSE;
}

/// Preference of device -1: discrete GPU, integrated, virtual, CPU, other.
int rank(vk::PhysicalDeviceType t) {
  switch (t) {
    case vk::PhysicalDeviceType::eDiscreteGpu: return 0;
    case vk::PhysicalDeviceType::eIntegratedGpu: return 1;
    case vk::PhysicalDeviceType::eVirtualGpu: return 2;
    case vk::PhysicalDeviceType::eCpu: return 3;
    default: return 4;
  }
}

bool has_compute_queue(const vk::raii::PhysicalDevice& pd) {
  for (const auto& q : pd.getQueueFamilyProperties())
    if (q.queueFlags & vk::QueueFlagBits::eCompute) return true;
  return false;
}

/// The enumeration index Context(device) opens: `device` itself (checked), or for device < 0
/// the best-ranked Vulkan 1.1 device with a compute queue.
size_t device_index(const vk::raii::PhysicalDevices& all, int device) {
  if (all.empty()) throw BackendError("vulkan: no Vulkan device (vkEnumeratePhysicalDevices found none)");
  if (device >= 0) {
    if (device >= static_cast<int>(all.size())) {
      std::string names;
      for (size_t i = 0; i < all.size(); ++i) {
        if (i) names += ", ";
        names += std::to_string(i);
        names += ": ";
        names += all[i].getProperties().deviceName.data();
      }
      throw BackendError("vulkan: device index " + std::to_string(device) + " is out of range (" +
                         std::to_string(all.size()) + " device(s): " + names + ")");
    }
    if (!has_compute_queue(all[device]))
      throw BackendError("vulkan: device " + std::to_string(device) + " has no compute queue");
    return static_cast<size_t>(device);
  }
  int chosen = -1;
  for (size_t i = 0; i < all.size(); ++i) {
    if (!has_compute_queue(all[i]) || all[i].getProperties().apiVersion < VK_API_VERSION_1_1) continue;
    if (chosen < 0 || rank(all[i].getProperties().deviceType) < rank(all[chosen].getProperties().deviceType))
      chosen = static_cast<int>(i);
  }
  if (chosen < 0) throw BackendError("vulkan: no Vulkan 1.1 device with a compute queue");
  return static_cast<size_t>(chosen);
}

std::string default_cache_dir() { return environment().cache_dir; }

/// The pipeline cache file: ANYRIG_PIPELINE_CACHE (a file, or off / 0), else one file per
/// device and driver version under the user's cache folder; "" when off.
std::string pipeline_cache_file(const vk::PhysicalDeviceProperties& props) {
  const std::string& chosen = environment().pipeline_cache;
  if (!chosen.empty()) return chosen == "off" || chosen == "0" ? "" : chosen;
  const std::string dir = default_cache_dir();
  if (dir.empty()) return "";
  char name[96];
  std::snprintf(name, sizeof name, "/pipeline-cache-%04x-%04x-%08x.bin", props.vendorID, props.deviceID,
                props.driverVersion);
  return dir + name;
}

/// The cache file's contents where its header (VkPipelineCacheHeaderVersionOne: length,
/// version, vendor, device, UUID) names this device and driver; empty otherwise.
std::vector<uint8_t> load_pipeline_cache(const std::string& path, const vk::PhysicalDeviceProperties& props) {
  std::vector<uint8_t> blob;
  if (path.empty()) return blob;
  std::ifstream in(path, std::ios::binary);
  if (in) blob.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  bool ok = blob.size() >= 32;
  if (ok) {
    uint32_t h[4];
    std::memcpy(h, blob.data(), sizeof h);
    ok = h[0] >= 32 && h[1] == 1 && h[2] == props.vendorID && h[3] == props.deviceID &&
         std::memcmp(blob.data() + 16, props.pipelineCacheUUID.data(), VK_UUID_SIZE) == 0;
  }
  if (!ok) blob.clear();
  return blob;
}

bool instance_has_extension(const vk::raii::Context& ctx, const char* name, const char* layer) {
  try {
    auto exts = layer ? ctx.enumerateInstanceExtensionProperties(std::string(layer))
                      : ctx.enumerateInstanceExtensionProperties();
    for (const auto& e : exts)
      if (std::strcmp(e.extensionName, name) == 0) return true;
  } catch (const vk::SystemError&) {
  }
  return false;
}

/// The instance's layers and extensions: the validation layer with debug utils (and
/// synchronization validation where the layer has it) when asked, portability enumeration
/// where the loader has it.
struct InstanceSetup {
  std::vector<const char*> layers, extensions;
  vk::InstanceCreateFlags flags;
  bool sync_validation = false;
};

InstanceSetup instance_setup(const vk::raii::Context& ctx, bool validation) {
  InstanceSetup s;
  if (validation) {
    bool found = false;
    for (const auto& l : ctx.enumerateInstanceLayerProperties())
      if (std::strcmp(l.layerName, kValidationLayer) == 0) found = true;
    if (!found)
      throw BackendError(std::string("ANYRIG_VALIDATION=1 but the Vulkan layer ") + kValidationLayer +
                         " is not installed (Debian/Ubuntu: vulkan-validationlayers)");
    if (!instance_has_extension(ctx, VK_EXT_DEBUG_UTILS_EXTENSION_NAME, nullptr) &&
        !instance_has_extension(ctx, VK_EXT_DEBUG_UTILS_EXTENSION_NAME, kValidationLayer))
      throw BackendError("ANYRIG_VALIDATION=1 but VK_EXT_debug_utils is not available");
    s.layers.push_back(kValidationLayer);
    s.extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    s.sync_validation = instance_has_extension(ctx, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME, kValidationLayer);
    if (s.sync_validation) s.extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
  }
  if (instance_has_extension(ctx, VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME, nullptr)) {
    s.extensions.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
    s.flags |= vk::InstanceCreateFlagBits::eEnumeratePortabilityKHR;
  }
  return s;
}

}  // namespace

const char* device_type_name(vk::PhysicalDeviceType t) {
  switch (t) {
    case vk::PhysicalDeviceType::eDiscreteGpu: return "discrete GPU";
    case vk::PhysicalDeviceType::eIntegratedGpu: return "integrated GPU";
    case vk::PhysicalDeviceType::eVirtualGpu: return "virtual GPU";
    case vk::PhysicalDeviceType::eCpu: return "CPU";
    default: return "other";
  }
}

// ---------------------------------------------------------------------------------------------
// Instance and device

std::vector<DeviceInfo> Context::list_devices() {
  vk::raii::Context ctx;
  vk::ApplicationInfo app("anyrig", 1, "anyrig", 1, VK_API_VERSION_1_1);
  vk::InstanceCreateInfo ici({}, &app);
  vk::raii::Instance inst(ctx, ici);
  std::vector<DeviceInfo> out;
  uint32_t i = 0;
  for (const auto& pd : inst.enumeratePhysicalDevices()) {
    const auto p = pd.getProperties();
    out.push_back({i++, std::string(p.deviceName.data()), p.deviceType, p.apiVersion});
  }
  return out;
}

Context::Context(int device) : sink_(std::make_unique<MessageSink>()) {
  validation_ = environment().validation;
  create_instance();
  choose_physical_device(device);
  create_device();
  open_pipeline_cache();
  check_messages("vulkan: creating the context");
}

void Context::create_instance() {
  const InstanceSetup setup = instance_setup(context_, validation_);
  vk::ApplicationInfo app("anyrig", 1, "anyrig", 1, VK_API_VERSION_1_1);
  vk::DebugUtilsMessengerCreateInfoEXT mci(
      {},
      vk::DebugUtilsMessageSeverityFlagBitsEXT::eWarning | vk::DebugUtilsMessageSeverityFlagBitsEXT::eError,
      vk::DebugUtilsMessageTypeFlagBitsEXT::eGeneral | vk::DebugUtilsMessageTypeFlagBitsEXT::eValidation |
          vk::DebugUtilsMessageTypeFlagBitsEXT::ePerformance,
      &on_message, sink_.get());
  vk::ValidationFeatureEnableEXT enables[] = {vk::ValidationFeatureEnableEXT::eSynchronizationValidation};
  vk::ValidationFeaturesEXT features(enables, {});
  vk::InstanceCreateInfo ici(setup.flags, &app, setup.layers, setup.extensions);
  if (validation_) {
    // The messenger also sees instance creation and destruction.
    if (setup.sync_validation) {
      features.pNext = &mci;
      ici.pNext = &features;
    } else {
      ici.pNext = &mci;
    }
  }
  instance_ = vk::raii::Instance(context_, ici);
  if (validation_) messenger_ = vk::raii::DebugUtilsMessengerEXT(instance_, mci);
}

void Context::choose_physical_device(int device) {
  vk::raii::PhysicalDevices all(instance_);
  const size_t chosen = device_index(all, device);
  physical_ = std::move(all[chosen]);
  props_ = physical_.getProperties();
  memory_props_ = physical_.getMemoryProperties();
  info_ = {static_cast<uint32_t>(chosen), std::string(props_.deviceName.data()), props_.deviceType,
           props_.apiVersion};
  if (props_.apiVersion < VK_API_VERSION_1_1)
    throw BackendError("vulkan: device '" + info_.name + "' supports only Vulkan " +
                       std::to_string(VK_API_VERSION_MAJOR(props_.apiVersion)) + "." +
                       std::to_string(VK_API_VERSION_MINOR(props_.apiVersion)) + " (1.1 needed)");
  host_visible_default_ = props_.deviceType != vk::PhysicalDeviceType::eDiscreteGpu;
  auto chain = physical_.getProperties2<vk::PhysicalDeviceProperties2, vk::PhysicalDeviceSubgroupProperties>();
  const auto& sg = chain.get<vk::PhysicalDeviceSubgroupProperties>();
  subgroup_arithmetic_ = (sg.supportedStages & vk::ShaderStageFlagBits::eCompute) &&
                         (sg.supportedOperations & vk::SubgroupFeatureFlagBits::eArithmetic) &&
                         (sg.supportedOperations & vk::SubgroupFeatureFlagBits::eBasic);
}

void Context::create_device() {
  // Queue: a compute family, preferring one with timestamps.
  const auto families = physical_.getQueueFamilyProperties();
  int family = -1;
  for (size_t i = 0; i < families.size(); ++i) {
    if (!(families[i].queueFlags & vk::QueueFlagBits::eCompute)) continue;
    if (family < 0 || (families[family].timestampValidBits == 0 && families[i].timestampValidBits > 0))
      family = static_cast<int>(i);
  }
  queue_family_ = static_cast<uint32_t>(family);
  timestamp_valid_bits_ = families[family].timestampValidBits;
  const float priority = 1.0f;
  vk::DeviceQueueCreateInfo qci({}, queue_family_, 1, &priority);
  vk::DeviceCreateInfo dci({}, qci);
  device_ = vk::raii::Device(physical_, dci);
  queue_ = vk::raii::Queue(device_, queue_family_, 0);
  command_pool_ = vk::raii::CommandPool(
      device_, vk::CommandPoolCreateInfo(vk::CommandPoolCreateFlagBits::eResetCommandBuffer, queue_family_));
}

void Context::open_pipeline_cache() {
  cache_path_ = pipeline_cache_file(props_);
  const std::vector<uint8_t> blob = load_pipeline_cache(cache_path_, props_);
  cache_loaded_bytes_ = blob.size();
  pipeline_cache_ = vk::raii::PipelineCache(device_, vk::PipelineCacheCreateInfo({}, blob.size(), blob.data()));
}

Context::~Context() {
  try {
    save_pipeline_cache();
  } catch (...) {
  }
  if (validation_) {
    // Messages from here on cannot throw; say them.
    for (const auto& m : take_messages()) std::fprintf(stderr, "anyrig: vulkan validation %s\n", m.c_str());
  }
}

void Context::save_pipeline_cache() {
  if (cache_path_.empty() || !*pipeline_cache_) return;
  const std::vector<uint8_t> data = pipeline_cache_.getData();
  if (data.empty() || data.size() == cache_loaded_bytes_) return;  // nothing new
  std::error_code ec;
  const std::filesystem::path path(cache_path_);
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  // Write beside and rename: concurrent processes never see half a file.
  const std::string tmp = cache_path_ + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return;
    out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    if (!out) {
      std::filesystem::remove(tmp, ec);
      return;
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) std::filesystem::remove(tmp, ec);
  else cache_loaded_bytes_ = data.size();
}

std::vector<std::string> Context::take_messages() {
  std::lock_guard<std::mutex> lock(sink_->mutex);
  std::vector<std::string> out;
  out.swap(sink_->messages);
  return out;
}

void Context::check_messages(const std::string& what) {
  const auto messages = take_messages();
  if (messages.empty()) return;
  std::string text = what + ": Vulkan validation " + messages.front();
  if (messages.size() > 1) text += " (and " + std::to_string(messages.size() - 1) + " more)";
  throw BackendError(text);
}

void Context::provoke_validation_error() {
  VkBufferCreateInfo bci{};
  bci.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  bci.size = 16;
  bci.usage = 0;  // VUID-VkBufferCreateInfo-usage-requiredbitmask
  bci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VkBuffer buffer = VK_NULL_HANDLE;
  const auto* d = device_.getDispatcher();
  if (d->vkCreateBuffer(*device_, &bci, nullptr, &buffer) == VK_SUCCESS && buffer != VK_NULL_HANDLE)
    d->vkDestroyBuffer(*device_, buffer, nullptr);
}

uint32_t Context::memory_type(uint32_t type_bits, bool host_access) const {
  using F = vk::MemoryPropertyFlagBits;
  const vk::MemoryPropertyFlags host = F::eHostVisible | F::eHostCoherent;
  std::vector<vk::MemoryPropertyFlags> wanted;
  if (host_access || host_visible_default_) {
    wanted = {host | F::eDeviceLocal, host};
  } else {
    wanted = {vk::MemoryPropertyFlags(F::eDeviceLocal), host};
  }
  for (const auto& w : wanted)
    for (uint32_t i = 0; i < memory_props_.memoryTypeCount; ++i)
      if ((type_bits & (1u << i)) && (memory_props_.memoryTypes[i].propertyFlags & w) == w) return i;
  throw BackendError("vulkan: no suitable memory type for a storage buffer");
}

double Context::take_device_ms() {
  const double ms = device_ms_;
  device_ms_ = 0.0;
  return ms;
}

// ---------------------------------------------------------------------------------------------
// Kernels

namespace {

vk::DescriptorType descriptor_type(const KernelLayout& layout, uint32_t binding) {
  return (layout.uniform_mask >> binding) & 1u ? vk::DescriptorType::eUniformBuffer
                                               : vk::DescriptorType::eStorageBuffer;
}

}  // namespace

Kernel& Context::kernel(const KernelLayout& interface, const std::vector<int32_t>& spec) {
  std::string key = interface.name;
  for (int32_t v : spec) key.append(":").append(std::to_string(v));
  if (auto it = kernels_.find(key); it != kernels_.end()) return *it->second;

  const std::string name = interface.name;
  auto mod = modules_.find(name);
  if (mod == modules_.end()) {
    const KernelBinary* bin = nullptr;
    for (const auto& k : kernel_binaries())
      if (name == k.name) bin = &k;
    if (!bin) throw BackendError("vulkan: no embedded kernel named '" + name + "'");
    vk::ShaderModuleCreateInfo smci({}, bin->count * sizeof(uint32_t), bin->words);
    mod = modules_.emplace(name, vk::raii::ShaderModule(device_, smci)).first;
  }
  std::vector<vk::DescriptorSetLayoutBinding> b;
  for (uint32_t i = 0; i < interface.bindings; ++i)
    b.emplace_back(i, descriptor_type(interface, i), 1, vk::ShaderStageFlagBits::eCompute);
  vk::raii::DescriptorSetLayout dsl(device_, vk::DescriptorSetLayoutCreateInfo({}, b));
  const uint32_t push_bytes = interface.push_bytes;
  vk::PushConstantRange range(vk::ShaderStageFlagBits::eCompute, 0, push_bytes);
  vk::DescriptorSetLayout raw = *dsl;
  vk::PipelineLayoutCreateInfo plci({}, 1, &raw, push_bytes ? 1 : 0, push_bytes ? &range : nullptr);
  vk::raii::PipelineLayout layout(device_, plci);

  std::vector<vk::SpecializationMapEntry> entries;
  for (uint32_t i = 0; i < spec.size(); ++i)
    entries.emplace_back(i, static_cast<uint32_t>(i * sizeof(int32_t)), sizeof(int32_t));
  vk::SpecializationInfo si(static_cast<uint32_t>(entries.size()), entries.data(),
                            spec.size() * sizeof(int32_t), spec.data());
  vk::PipelineShaderStageCreateInfo stage({}, vk::ShaderStageFlagBits::eCompute, *mod->second, "main",
                                          spec.empty() ? nullptr : &si);
  vk::ComputePipelineCreateInfo cpci({}, stage, *layout);
  vk::raii::Pipeline pipeline(device_, pipeline_cache_, cpci);
  auto k = std::make_unique<Kernel>(Kernel{std::move(dsl), std::move(layout), std::move(pipeline), interface});
  check_messages("vulkan: building kernel " + key);
  return *kernels_.emplace(key, std::move(k)).first->second;
}

// ---------------------------------------------------------------------------------------------
// Buffers

Buffer::Buffer(Context& ctx, vk::DeviceSize bytes, bool host_access)
    : buffer_(nullptr), memory_(nullptr), size_(std::max<vk::DeviceSize>(bytes, 16)) {
  size_ = (size_ + 15) / 16 * 16;
  const bool host = host_access || ctx.host_visible_default();
  buffer_ = vk::raii::Buffer(
      ctx.device(), vk::BufferCreateInfo({}, size_,
                                         vk::BufferUsageFlagBits::eStorageBuffer |
                                             vk::BufferUsageFlagBits::eUniformBuffer |
                                             vk::BufferUsageFlagBits::eTransferSrc |
                                             vk::BufferUsageFlagBits::eTransferDst));
  const auto req = buffer_.getMemoryRequirements();
  const uint32_t type = ctx.memory_type(req.memoryTypeBits, host);
  memory_ = vk::raii::DeviceMemory(ctx.device(), vk::MemoryAllocateInfo(req.size, type));
  buffer_.bindMemory(*memory_, 0);
  using F = vk::MemoryPropertyFlagBits;
  const auto flags = ctx.physical().getMemoryProperties().memoryTypes[type].propertyFlags;
  if (flags & F::eHostVisible) mapped_ = memory_.mapMemory(0, size_);
}

namespace {
/// One-time command buffer: record(cmd), submit, wait.
void run_once(Context& ctx, const std::function<void(vk::CommandBuffer)>& record) {
  vk::raii::CommandBuffers cbs(ctx.device(),
                               vk::CommandBufferAllocateInfo(*ctx.command_pool(), vk::CommandBufferLevel::ePrimary, 1));
  vk::raii::CommandBuffer& cb = cbs[0];
  cb.begin(vk::CommandBufferBeginInfo(vk::CommandBufferUsageFlagBits::eOneTimeSubmit));
  record(*cb);
  cb.end();
  vk::raii::Fence fence(ctx.device(), vk::FenceCreateInfo());
  vk::CommandBuffer raw = *cb;
  ctx.queue().submit(vk::SubmitInfo({}, {}, raw), *fence);
  if (ctx.device().waitForFences(*fence, VK_TRUE, UINT64_MAX) != vk::Result::eSuccess)
    throw BackendError("vulkan: vkWaitForFences did not complete");
}
}  // namespace

void Context::write(Buffer& dst, size_t bytes, const std::function<void(void*)>& fill) {
  if (bytes == 0) return;
  if (dst.mapped()) {
    fill(dst.mapped());
    return;
  }
  Buffer staging(*this, bytes, true);
  fill(staging.mapped());
  run_once(*this, [&](vk::CommandBuffer cb) { cb.copyBuffer(staging.handle(), dst.handle(), vk::BufferCopy(0, 0, bytes)); });
}

void Context::read(const Buffer& src, size_t bytes, const std::function<void(const void*)>& use) {
  if (bytes == 0) return;
  if (src.mapped()) {
    use(src.mapped());
    return;
  }
  Buffer staging(*this, bytes, true);
  run_once(*this, [&](vk::CommandBuffer cb) { cb.copyBuffer(src.handle(), staging.handle(), vk::BufferCopy(0, 0, bytes)); });
  use(staging.mapped());
}

// ---------------------------------------------------------------------------------------------
// Batches

Batch::Batch(Context& ctx) : ctx_(ctx) {
  vk::raii::CommandBuffers cbs(ctx.device(),
                               vk::CommandBufferAllocateInfo(*ctx.command_pool(), vk::CommandBufferLevel::ePrimary, 1));
  cmd_ = std::move(cbs[0]);
  fence_ = vk::raii::Fence(ctx.device(), vk::FenceCreateInfo());
  cmd_.begin(vk::CommandBufferBeginInfo());
  if (ctx.timestamps()) {
    queries_ = vk::raii::QueryPool(ctx.device(), vk::QueryPoolCreateInfo({}, vk::QueryType::eTimestamp, 2));
    cmd_.resetQueryPool(*queries_, 0, 2);
    cmd_.writeTimestamp(vk::PipelineStageFlagBits::eTopOfPipe, *queries_, 0);
  }
}

vk::DescriptorSet Batch::allocate_set(const Kernel& k) {
  constexpr uint32_t kSetsPerPool = 64, kBindingsPerSet = 8;
  if (k.interface.bindings > kBindingsPerSet) throw BackendError("vulkan: too many bindings in a kernel");
  if (pools_.empty() || sets_in_pool_ == kSetsPerPool) {
    const std::array<vk::DescriptorPoolSize, 2> sizes{
        vk::DescriptorPoolSize(vk::DescriptorType::eStorageBuffer, kSetsPerPool * kBindingsPerSet),
        vk::DescriptorPoolSize(vk::DescriptorType::eUniformBuffer, kSetsPerPool * kBindingsPerSet)};
    pools_.emplace_back(ctx_.device(), vk::DescriptorPoolCreateInfo(vk::DescriptorPoolCreateFlagBits::eFreeDescriptorSet,
                                                                    kSetsPerPool, sizes));
    sets_in_pool_ = 0;
  }
  vk::DescriptorSetLayout layout = *k.set_layout;
  vk::raii::DescriptorSets sets(ctx_.device(), vk::DescriptorSetAllocateInfo(*pools_.back(), layout));
  ++sets_in_pool_;
  sets_.push_back(std::move(sets[0]));
  return *sets_.back();
}

void Batch::record_dispatch(Kernel& k, std::initializer_list<Binding> bindings, const void* push,
                            uint32_t push_bytes, uint32_t groups_x, uint32_t groups_y) {
  const KernelLayout& in = k.interface;
  if (push_bytes != in.push_bytes)
    throw BackendError(std::string("vulkan: kernel ") + in.name + " takes " + std::to_string(in.push_bytes) +
                       " push-constant bytes, given " + std::to_string(push_bytes));
  uint32_t given = 0;
  for (const Binding& b : bindings) {
    if (b.index >= in.bindings || (given >> b.index) & 1u || !b.buffer)
      throw BackendError(std::string("vulkan: kernel ") + in.name + ": binding " + std::to_string(b.index) +
                         " is out of range, repeated or null");
    given |= 1u << b.index;
  }
  if (bindings.size() != in.bindings)
    throw BackendError(std::string("vulkan: kernel ") + in.name + " has " + std::to_string(in.bindings) +
                       " bindings, given " + std::to_string(bindings.size()));
  if (groups_x == 0 || groups_y == 0) return;
  const vk::DescriptorSet set = allocate_set(k);
  std::vector<vk::DescriptorBufferInfo> infos;
  for (const Binding& b : bindings) infos.emplace_back(b.buffer->handle(), 0, VK_WHOLE_SIZE);
  std::vector<vk::WriteDescriptorSet> writes;
  size_t i = 0;
  for (const Binding& b : bindings)
    writes.emplace_back(set, b.index, 0, 1, descriptor_type(in, b.index), nullptr, &infos[i++]);
  ctx_.device().updateDescriptorSets(writes, {});
  cmd_.bindPipeline(vk::PipelineBindPoint::eCompute, *k.pipeline);
  cmd_.bindDescriptorSets(vk::PipelineBindPoint::eCompute, *k.layout, 0, set, {});
  if (push_bytes) cmd_.pushConstants<uint8_t>(*k.layout, vk::ShaderStageFlagBits::eCompute, 0,
                                               vk::ArrayProxy<const uint8_t>(push_bytes, static_cast<const uint8_t*>(push)));
  cmd_.dispatch(groups_x, groups_y, 1);
}

void Batch::barrier() {
  using A = vk::AccessFlagBits;
  using S = vk::PipelineStageFlagBits;
  vk::MemoryBarrier mb(A::eShaderWrite | A::eTransferWrite,
                       A::eShaderRead | A::eUniformRead | A::eShaderWrite | A::eTransferRead | A::eTransferWrite);
  cmd_.pipelineBarrier(S::eComputeShader | S::eTransfer, S::eComputeShader | S::eTransfer, {}, mb, {}, {});
}

void Batch::fill(const Buffer& dst, uint32_t value) { cmd_.fillBuffer(dst.handle(), 0, VK_WHOLE_SIZE, value); }

void Batch::copy(const Buffer& src, const Buffer& dst, vk::DeviceSize bytes) {
  cmd_.copyBuffer(src.handle(), dst.handle(), vk::BufferCopy(0, 0, bytes));
}

void Batch::submit() {
  if (!ended_) {
    // Host reads after the batch: make device writes visible to the host.
    using A = vk::AccessFlagBits;
    using S = vk::PipelineStageFlagBits;
    vk::MemoryBarrier mb(A::eShaderWrite | A::eTransferWrite, A::eHostRead);
    cmd_.pipelineBarrier(S::eComputeShader | S::eTransfer, S::eHost, {}, mb, {}, {});
    if (*queries_) cmd_.writeTimestamp(vk::PipelineStageFlagBits::eBottomOfPipe, *queries_, 1);
    cmd_.end();
    ended_ = true;
  }
  const auto t0 = std::chrono::steady_clock::now();
  ctx_.device().resetFences(*fence_);
  vk::CommandBuffer raw = *cmd_;
  ctx_.queue().submit(vk::SubmitInfo({}, {}, raw), *fence_);
  if (ctx_.device().waitForFences(*fence_, VK_TRUE, UINT64_MAX) != vk::Result::eSuccess)
    throw BackendError("vulkan: vkWaitForFences did not complete");
  if (*queries_) {
    auto [result, ts] = queries_.getResults<uint64_t>(0, 2, 2 * sizeof(uint64_t), sizeof(uint64_t),
                                                      vk::QueryResultFlagBits::e64 | vk::QueryResultFlagBits::eWait);
    if (result == vk::Result::eSuccess) {
      const uint32_t bits = ctx_.timestamp_bits();
      const uint64_t mask = bits >= 64 ? ~uint64_t{0} : ((uint64_t{1} << bits) - 1);
      const uint64_t ticks = (ts[1] - ts[0]) & mask;
      ctx_.add_device_ms(static_cast<double>(ticks) * ctx_.properties().limits.timestampPeriod * 1e-6);
    }
  } else {
    ctx_.add_device_ms(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
}

}  // namespace anyrig::vkc
