// The compute interface: the data-parallel steps of training and evaluation. The algorithms
// (kmeans.cpp, regression.cpp, dtw.cpp, evaluate.cpp) call it and never know which backend
// runs: the CPU reference (compute_cpu.cpp, plain loops, the same bits on every instruction
// set) is the one the others are judged by; its SIMD fast path (compute_cpu_fast.cpp) and
// VulkanCompute (host/, kernels/, GLSL compute shaders) run the same steps.
#pragma once
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace anyrig {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Lloyd's k-means from given initial centroids.
/// Assignment: nearest centroid by squared Euclidean distance, ties to the lowest index.
/// Update: each cluster's mean; an empty cluster keeps its centroid.
/// Stops when no label changes (converged) or after max_iterations updates.
struct KMeansResult {
  std::vector<int> labels;  ///< one per point
  RowMatrix centroids;      ///< k x d
  int iterations = 0;       ///< assignment+update rounds run
  bool converged = false;   ///< true when the last assignment changed no label
};

/// One least-squares problem in Gram form: G = X^T X / m (n x n), B = X^T Y / m (n x targets).
struct GramProblem {
  RowMatrix G;
  RowMatrix B;
};

/// Batched gradient descent: for each problem, theta (n x targets) starts at zero and runs
/// `iterations` steps of theta <- theta - alpha * (G theta - B).
struct GdParams {
  double alpha = 0.01;    ///< learning rate (the paper's default)
  int iterations = 1000;  ///< iterations (the paper's default)
};

/// A batch of DTW problems: `pairs` pairs of curves, curve a of length_a frames and curve b of
/// length_b frames, `channels` values per frame, row-major: a[(p*length_a + i)*channels + c].
/// Local cost = Euclidean distance of the two frame vectors; D(i,j) = cost(i,j) +
/// min(D(i-1,j), D(i,j-1), D(i-1,j-1)); the result of a pair is D(length_a, length_b).
struct DtwBatch {
  int pairs = 0;
  int length_a = 0;
  int length_b = 0;
  int channels = 3;
  std::vector<double> a;
  std::vector<double> b;
};

class Compute {
 public:
  virtual ~Compute() = default;
  /// "cpu" or "vulkan", with the device in words after a colon: "vulkan: llvmpipe (LLVM 15)".
  virtual std::string name() const = 0;

  /// points: n x d, init: k x d. Throws std::invalid_argument on mismatched shapes.
  virtual KMeansResult kmeans(const RowMatrix& points, const RowMatrix& init,
                              int max_iterations) = 0;

  /// All problems share the coefficient count n (rows of B); target counts may differ.
  /// Returns theta per problem (n x targets of that problem).
  virtual std::vector<RowMatrix> gradient_descent(const std::vector<GramProblem>& problems,
                                                  const GdParams& params) = 0;

  /// One distance per pair.
  virtual std::vector<double> dtw(const DtwBatch& batch) = 0;

  /// Device time of the last operation in ms (Vulkan: timestamp queries, summed over its
  /// submits, transfers included, host conversions not); none where the backend has no device
  /// clock (the CPU).
  virtual std::optional<double> last_device_ms() const { return std::nullopt; }

  /// What runs the work, in the words of ComputeDevice::type: "CPU" for the CPU backends and
  /// for a Vulkan CPU renderer (lavapipe), else the GPU's type ("discrete GPU", ...).
  virtual std::string device_type() const { return "CPU"; }
};

/// The argument checks every backend makes, with the same messages: std::invalid_argument for
/// mismatched shapes (d differs, k = 0, problems of different n, curve arrays of the wrong size)
/// and negative counts.
void check_kmeans_arguments(const RowMatrix& points, const RowMatrix& init, int max_iterations);
void check_gd_arguments(const std::vector<GramProblem>& problems, const GdParams& params);
void check_dtw_arguments(const DtwBatch& batch);

/// The CPU reference backend ("cpu"): plain loops in double precision, no fused multiply-add,
/// the same bits with or without -march=native and on any thread count.
std::unique_ptr<Compute> make_cpu_compute();

/// One device a backend can run on.
struct ComputeDevice {
  int index = 0;     ///< as --device takes it (enumeration order)
  std::string name;  ///< the driver's name: "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string type;  ///< "discrete GPU", "integrated GPU", "virtual GPU", "CPU" or "other"
};

/// A backend's devices and the one it runs on when no device is named (device -1).
struct DeviceList {
  std::vector<ComputeDevice> devices;  ///< empty when the driver finds none
  int automatic = -1;                  ///< the index device -1 opens; -1 when none opens
  std::string why_none;                ///< why not, where automatic is -1 and there are devices
};

/// The CPU fast path ("cpu-fast"): the same steps with SIMD inner loops, double precision;
/// its last bits depend on the instruction set it was built for (docs/COMPUTE.md gives its
/// tested distance from the reference).
std::unique_ptr<Compute> make_cpu_fast_compute();

/// A backend other than the CPU reference, built as its own target (host/: Vulkan) and
/// registered with register_backend() when that target is linked in, so that the library never
/// includes it (docs/ARCHITECTURE.md).
struct BackendFactory {
  std::string name;                                          ///< as --backend spells it: "vulkan"
  std::function<std::unique_ptr<Compute>(int device)> make;  ///< device -1: the best one
  /// The devices, and which one make(-1) opens (found by opening it); never throws.
  std::function<DeviceList()> devices;
};
void register_backend(BackendFactory factory);
/// The registered backend of that name, or nullptr.
const BackendFactory* find_backend(const std::string& name);

/// "cpu" (the reference), "cpu-fast", "vulkan" or "auto": a hardware GPU through Vulkan where
/// one answers, else the CPU reference (a Vulkan CPU renderer such as lavapipe is slower than
/// the CPU backend, so auto passes it by). `device` picks a Vulkan device by index (-1: the
/// best one); naming one (>= 0) asks for Vulkan on it, as "vulkan" does. `chosen`, when given,
/// receives a line saying which backend runs and why. Throws UsageError for an unknown name and
/// BackendError when Vulkan is asked for and the device does not answer.
std::unique_ptr<Compute> make_compute(const std::string& backend, int device = -1,
                                      std::string* chosen = nullptr);

}  // namespace anyrig
