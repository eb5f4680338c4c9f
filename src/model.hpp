// The trained artefact: training configuration, feature statistics, centroids and the
// coefficients of every cluster; training (joint table -> k-means -> regression) and
// prediction (paper IV-C). Stored as a versioned, self-describing JSON file.
#pragma once
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "clip.hpp"
#include "features.hpp"
#include "kmeans.hpp"
#include "regression.hpp"

namespace anyrig {

using Progress = std::function<void(const std::string&)>;

struct TrainOptions {
  ClipOptions clip;              ///< resampling rate and heading
  int frames = 0;                ///< T; 0: the shortest training clip after resampling
  FeatureSet features;           ///< paper default: position, offset, depth, children
  KMeansOptions kmeans;          ///< k = 0: the largest joint count
  RegressionOptions regression;  ///< solver, alpha, iterations, ridge
  /// Threads that read and prepare clips while training (0: ANYRIG_CPU_THREADS where set,
  /// else the hardware's). The model does not depend on it.
  int threads = 0;
  void check() const;            ///< throws std::invalid_argument
};

struct TrainReport {
  int clips = 0, joints = 0, k = 0, frames = 0, kmeans_iterations = 0;
  bool kmeans_converged = false;
  std::string backend;
  double gd_cost = 0, exact_cost = 0;  ///< mean of (x.theta - y)^2 / 2 over every target value
  std::map<std::string, double> seconds;  ///< wall time of each stage
};

struct Model {
  static constexpr int kFormatVersion = 1;
  static constexpr const char* kFormatName = "anyrig-model";

  // training configuration
  double fps = 30.0;
  int frames = 0;
  FeatureSet features;
  std::string solver = "gd";
  double alpha = 0.01;
  int iterations = 1000;
  double ridge = 0.0;
  bool heading = true;
  std::string rotation_order = "ZYX";  ///< order of the rotation targets (canonical_order())

  Standardiser rig_std;            ///< over the rig features
  Standardiser curve_std;          ///< over the curve features, when features.curve
  RowMatrix centroids;             ///< k x (rig features [+ 3T curve]) in standardised units
  std::vector<RowMatrix> theta;    ///< per cluster: (rig features + 1 bias) x 6T
  std::vector<int> sizes;          ///< training joints per cluster
  int train_clips = 0, train_joints = 0;
  std::vector<std::string> train_sources;

  int k() const { return static_cast<int>(theta.size()); }
};

/// Trains on prepared clips. `report` and `progress` may be null/empty. The stages are those
/// of train_model_streaming() (stream.hpp) over the clips in memory; `report->seconds` has
/// "joint_table" (both passes over the clips), "kmeans", "gradient_descent", "exact_solve"
/// and the streaming stage names.
Model train_model(const std::vector<Clip>& clips, const TrainOptions& options, Compute& compute,
                  TrainReport* report = nullptr, const Progress& progress = {});

/// X matrix of the regression: standardised rig features and a bias column of ones.
RowMatrix design_matrix(const Model& model, const RowMatrix& raw_rig_features);

/// Predicted curves (joints x 6T) of every joint of a rig; `labels` receives each joint's
/// cluster when given.
RowMatrix predict_curves(const Model& model, const Skeleton& rig, const Reference& reference,
                         std::vector<int>* labels = nullptr);

/// Writes the model atomically. Reads it back refusing corrupt, truncated or foreign files
/// and other format versions with an InputError naming the file.
void save_model(const std::filesystem::path& path, const Model& model);
Model load_model(const std::filesystem::path& path);

}  // namespace anyrig
