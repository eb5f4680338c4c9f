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
#include "gait.hpp"
#include "kmeans.hpp"
#include "regression.hpp"

namespace anyrig {

using Progress = std::function<void(const std::string&)>;

/// What a model learns and how it makes a walk.
enum class Method {
  /// The paper's: the first T frames of each clip, rotations regressed and written as they
  /// come out (SPEC). `reproduce` and `--paper` use it.
  paper,
  /// Ours (issue 5, docs/PIPELINE.md §12-13): every straight walking cycle time-normalised to
  /// T frames, the canonical reference pose, and at generation the predicted joint positions
  /// solved into rotations on the target rig with the feet planted (retarget.hpp).
  walk,
};
const char* method_name(Method m);
Method parse_method(const std::string& name);  ///< throws std::invalid_argument

/// T of the walk method when --frames is not given: frames per time-normalised cycle.
constexpr int kWalkFrames = 60;
/// Ridge term of the walk method's exact solve where cross-validation cannot choose one (fewer
/// than two clips) and none is given (docs/PIPELINE.md §14).
constexpr double kWalkRidge = 0.1;

struct TrainOptions {
  Method method = Method::paper;  ///< walk: train_model() cuts the clips into gait cycles first
  GaitOptions gait;              ///< cycle detection (walk)
  ClipOptions clip;              ///< resampling rate, heading, reference pose
  int frames = 0;                ///< T; 0: the shortest training clip after resampling
  FeatureSet features;           ///< paper default: position, offset, depth, children
  KMeansOptions kmeans;          ///< k = 0: the largest joint count
  RegressionOptions regression;  ///< solver, alpha, iterations, ridge
  /// Threads that read and prepare clips while training (0: ANYRIG_CPU_THREADS where set,
  /// else the hardware's). The model does not depend on it.
  int threads = 0;
  void check() const;            ///< throws std::invalid_argument
};

/// What `anyrig train` uses for a method where no option says otherwise: walk: position,offset
/// features, the exact solve with ridge kWalkRidge (select_solver() may choose another), the
/// canonical reference; paper: the four rig features, gradient descent, no ridge, the paper's
/// reference. Everything else is TrainOptions' own default.
TrainOptions default_train_options(Method method);

struct TrainReport {
  int clips = 0, joints = 0, k = 0, frames = 0, kmeans_iterations = 0;
  bool kmeans_converged = false;
  std::string backend;
  double gd_cost = 0, exact_cost = 0;  ///< mean of (x.theta - y)^2 / 2 over every target value
  std::map<std::string, double> seconds;  ///< wall time of each stage
  /// Set by the caller: keep the per-cluster Gram statistics and the gradient-descent
  /// coefficients (model selection re-solves them for several ridge terms).
  bool keep_grams = false;
  std::vector<ClusterGram> grams;
  std::vector<RowMatrix> gd_theta;  ///< empty where gradient descent diverged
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
  Method method = Method::paper;
  ReferenceMode reference = ReferenceMode::paper;  ///< how reference poses were found
  double cycle_seconds = 0;        ///< walk: mean duration of the training cycles
  int train_cycles = 0;            ///< walk: cycles trained on
  std::vector<double> stance;      ///< walk: stance_schedule() of the training cycles (2 x frames)
  std::vector<Vec3> hub_path;      ///< walk: mean hub position over the training cycles, per frame

  Standardiser rig_std;            ///< over the rig features
  Standardiser curve_std;          ///< over the curve features, when features.curve
  RowMatrix centroids;             ///< k x (rig features [+ 3T curve]) in standardised units
  std::vector<RowMatrix> theta;    ///< per cluster: (rig features + 1 bias) x 6T
  std::vector<int> sizes;          ///< training joints per cluster
  int train_clips = 0, train_joints = 0;
  std::vector<std::string> train_sources;

  int k() const { return static_cast<int>(theta.size()); }
};

/// The walk method's training clips: every straight walking cycle (walking_cycles) with its
/// positions made parent-relative (to_parent_relative in retarget.hpp). Arguments as
/// walking_cycles'; `hub_path` (when given) receives the mean hub path over the cycles.
std::vector<Clip> walk_cycles(const std::vector<Clip>& clips, int frames, const GaitOptions& options,
                              std::vector<std::string>* skipped = nullptr, std::vector<double>* seconds = nullptr,
                              std::vector<Vec3>* hub_path = nullptr);
/// The second half of walk_cycles: cycles already cut (walking_cycles) given the walk method's
/// parent-relative targets, in place.
void to_walk_targets(std::vector<Clip>& cycles, std::vector<Vec3>* hub_path = nullptr);

/// Trains on prepared clips (for Method::walk, prepared with the reference mode the options
/// name: their walking cycles are cut here; InputError when there are none). `report` and
/// `progress` may be null/empty. The stages are those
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
