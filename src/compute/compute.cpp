// Backend choice: --backend cpu|cpu-fast|vulkan|auto.
#include "compute/compute.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/error.hpp"


namespace anyrig {

void check_kmeans_arguments(const RowMatrix& points, const RowMatrix& init, int max_iterations) {
  if (init.rows() <= 0) throw std::invalid_argument("kmeans: k must be at least 1 (init has no rows)");
  if (init.cols() <= 0) throw std::invalid_argument("kmeans: centroids have no columns (d = 0)");
  if (points.cols() != init.cols())
    throw std::invalid_argument("kmeans: points have " + std::to_string(points.cols()) +
                                " columns but centroids have " + std::to_string(init.cols()));
  if (max_iterations < 0) throw std::invalid_argument("kmeans: max_iterations must be >= 0");
  if (init.rows() > std::numeric_limits<int>::max() / 2) throw std::invalid_argument("kmeans: too many clusters");
}

void check_gd_arguments(const std::vector<GramProblem>& problems, const GdParams& params) {
  if (params.iterations < 0) throw std::invalid_argument("gradient_descent: iterations must be >= 0");
  if (!std::isfinite(params.alpha)) throw std::invalid_argument("gradient_descent: alpha is not finite");
  if (problems.empty()) return;
  const Eigen::Index n = problems[0].G.rows();
  for (size_t p = 0; p < problems.size(); ++p) {
    const auto& pr = problems[p];
    if (pr.G.rows() != n || pr.G.cols() != n || pr.B.rows() != n)
      throw std::invalid_argument("gradient_descent: problem " + std::to_string(p) + " has G " +
                                  std::to_string(pr.G.rows()) + "x" + std::to_string(pr.G.cols()) +
                                  " and B with " + std::to_string(pr.B.rows()) +
                                  " rows; all problems must share n = " + std::to_string(n));
  }
}

void check_dtw_arguments(const DtwBatch& b) {
  if (b.pairs < 0) throw std::invalid_argument("dtw: pairs must be >= 0");
  if (b.pairs == 0) return;
  if (b.length_a < 1 || b.length_b < 1)
    throw std::invalid_argument("dtw: curve lengths must be at least 1 (got " + std::to_string(b.length_a) +
                                " and " + std::to_string(b.length_b) + ")");
  if (b.channels < 1) throw std::invalid_argument("dtw: channels must be at least 1");
  const size_t want_a = static_cast<size_t>(b.pairs) * b.length_a * b.channels;
  const size_t want_b = static_cast<size_t>(b.pairs) * b.length_b * b.channels;
  if (b.a.size() != want_a || b.b.size() != want_b)
    throw std::invalid_argument("dtw: expected " + std::to_string(want_a) + " values in a and " +
                                std::to_string(want_b) + " in b, got " + std::to_string(b.a.size()) +
                                " and " + std::to_string(b.b.size()));
}

namespace {
std::vector<BackendFactory>& registry() {
  static std::vector<BackendFactory> backends;
  return backends;
}
}  // namespace

void register_backend(BackendFactory factory) { registry().push_back(std::move(factory)); }

const BackendFactory* find_backend(const std::string& name) {
  for (const BackendFactory& f : registry())
    if (f.name == name) return &f;
  return nullptr;
}

std::unique_ptr<Compute> make_compute(const std::string& backend, int device, std::string* chosen) {
  auto say = [&](const std::string& line) {
    if (chosen) *chosen = line;
  };
  if (backend == "cpu") {
    say("backend: cpu (reference)");
    return make_cpu_compute();
  }
  if (backend == "cpu-fast") {
    say("backend: cpu-fast (SIMD)");
    return make_cpu_fast_compute();
  }
  if (backend != "vulkan" && backend != "auto")
    throw UsageError("unknown backend '" + backend + "' (expected cpu, cpu-fast, vulkan or auto)");
  const BackendFactory* vulkan = find_backend("vulkan");
  const bool named = backend == "vulkan" || device >= 0;  // a Vulkan device was asked for by name
  if (!vulkan) {
    if (named)
      throw BackendError(std::string(backend == "vulkan" ? "--backend vulkan" : "--device") +
                         ": this anyrig was built without Vulkan (libvulkan-dev and glslang-tools were missing)");
    say("backend: cpu (auto: built without Vulkan)");
    return make_cpu_compute();
  }
  std::unique_ptr<Compute> gpu;
  try {
    gpu = vulkan->make(device);
  } catch (const std::exception& e) {
    if (named) throw BackendError(std::string(backend == "vulkan" ? "--backend vulkan: " : "--device: ") + e.what());
    say(std::string("backend: cpu (auto: no Vulkan device: ") + e.what() + ")");
    return make_cpu_compute();
  }
  if (!named && gpu->device_type() == "CPU") {
    // a CPU renderer runs the shaders slower than the CPU backend runs the same steps
    say("backend: cpu (auto: the only Vulkan device, " + gpu->name().substr(gpu->name().find(' ') + 1) +
        ", is a CPU renderer; --backend vulkan runs on it)");
    return make_cpu_compute();
  }
  say("backend: " + gpu->name() + (backend == "auto" ? " (auto: a " + gpu->device_type() + " answered)" : ""));
  return gpu;
}

}  // namespace anyrig
