// The trained artefact: training configuration, feature statistics, centroids and the
// coefficients of every cluster, and prediction from it (paper IV-C). Stored as a versioned,
// self-describing JSON file. Training is learning/train.hpp.
#pragma once
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/fileio.hpp"
#include "learning/features.hpp"
#include "learning/regression.hpp"
#include "motion/clip.hpp"
#include "rig/body.hpp"
#include "rig/limbs.hpp"

namespace anyrig {

/// What a model learns and how it makes a walk.
enum class Method {
  /// The paper's: the first T frames of each clip, rotations regressed and written as they
  /// come out (SPEC). `reproduce` and `--paper` use it.
  paper,
  /// Ours (docs/PIPELINE.md §12-13): every straight walking cycle time-normalised to
  /// T frames, the canonical reference pose, and at generation the predicted joint positions
  /// solved into rotations on the target rig with the feet planted (retarget.hpp).
  walk,
};
const char* method_name(Method m);
Method parse_method(const std::string& name);  ///< throws std::invalid_argument

/// How the training walks' pace varies (walk models; speeds in body heights per second).
struct WalkPace {
  double mean = 0, min = 0, max = 0;  ///< speed of the training cycles (hub travel over duration)
  /// Least-squares line of the cycles' cadence (steps per minute) on their speed: a + b * speed.
  double cadence_a = 0, cadence_b = 0;
  double cadence_min = 0, cadence_max = 0;  ///< cadence of the training cycles
  /// Per cluster (k x 3T, x y z blocks of T frames): how the predicted position curves change
  /// per unit of speed above the mean (least squares over the training cycles).
  std::vector<double> slope;
  /// How the peaks follow speed within a walker (per unit of speed, heights per second): the
  /// least-squares slope over the training cycles of Model::foot_clearance's and
  /// Model::arm_swing's per-cycle measures on the cycle's speed, each taken about its subject's
  /// means, so a walker who walks faster is compared with itself, not with another performer.
  /// 0 in a model written before them.
  double foot_clearance_slope = 0, arm_swing_slope = 0;
  bool known() const { return max > 0 && !slope.empty(); }
};

struct Model {
  static constexpr int kFormatVersion = 1;
  static constexpr const char* kFormatName = "anyrig-model";

  // how it was trained: the options of train_model that a prediction depends on
  Method method = Method::paper;
  ClipOptions clip;                ///< rate, heading and reference pose of the training clips
  int frames = 0;                  ///< T, frames of every target curve
  FeatureSet features;
  RegressionOptions regression;    ///< the solver that made theta, with its alpha, iterations, ridge
  std::string rotation_order = "ZYX";  ///< order of the rotation targets (canonical_order())
  double cycle_seconds = 0;        ///< walk: mean duration of the training cycles
  int train_cycles = 0;            ///< walk: cycles trained on
  std::vector<double> stance;      ///< walk: stance_schedule() of the training cycles (2 x frames)
  std::vector<Vec3> hub_path;      ///< walk: mean hub position over the training cycles, per frame
  /// walk: per cluster and axis (k x 3, x y z), how much the predicted position curves'
  /// swing about their mean over the cycle is scaled (peak_gains() in walk_targets.hpp); empty:
  /// none (a model written before them)
  std::vector<double> peak_gain;
  WalkPace pace;                   ///< walk: speed and cadence of the training walks (fit_pace())
  /// walk: the training cycles' mean foot clearance (foot_lift() over the feet and cycles, in
  /// heights): a mean of peaks, where the prediction's peak is a peak of means; the walk's swing
  /// feet are lifted to it (solve_walk). 0: none (a model written before it; no lift).
  double foot_clearance = 0;
  /// walk: the training cycles' mean arm swing over the arm's length (arm_swing() over
  /// limb_length() of each arm, over the arms and cycles; dimensionless): the hands' travel as
  /// a share of the arm, which carries over between rigs of other proportions; the walk's arms
  /// are swung to it (solve_walk). 0: none (a model written before it; the arms as solved).
  double arm_swing = 0;

  Standardiser rig_std;            ///< over the rig features
  Standardiser curve_std;          ///< over the curve features, when features.curve
  RowMatrix centroids;             ///< k x (rig features [+ 3T curve]) in standardised units
  std::vector<RowMatrix> theta;    ///< per cluster: (rig features + 1 bias) x 6T
  std::vector<int> sizes;          ///< training joints per cluster
  /// walk: per cluster, the body parts of its training joints (part_bits() of each: its BodyRole,
  /// rig/body.hpp, and for an elbow, a wrist, a knee or an ankle which long bone of the limb
  /// ends there, rig/limbs.hpp): a joint of a new rig is assigned to the nearest cluster that
  /// holds joints of its own part and, at the end of a long bone, of the same bone (an elbow to
  /// a cluster of elbows, never to a wrist's or a knee's), else of its part (an arm joint to an
  /// arm cluster), else the nearest of all. Empty: the nearest of all (the paper's method; a
  /// walk model written before it). A model written before the long bones (no bit above the
  /// BodyRoles') is matched on the parts alone.
  std::vector<int> cluster_parts;
  int train_clips = 0, train_joints = 0;
  std::vector<std::string> train_sources;

  int k() const { return static_cast<int>(theta.size()); }
};

/// The bit of Model::cluster_parts (above kBodyRoles) for the pair of an arm's or a leg's long
/// bone `bone`, which names the part too; 0 for LongBone::none or another part.
int long_bone_bit(BodyRole role, LongBone bone);
/// The bits of Model::cluster_parts for a joint of body part `role` at which `bone` ends:
/// 1 << role and long_bone_bit().
int part_bits(BodyRole role, LongBone bone);
constexpr int kPartBits = kBodyRoles + 4;  ///< bits part_bits() may set

/// X matrix of the regression: standardised rig features and a bias column of ones.
RowMatrix design_matrix(const Model& model, const RowMatrix& raw_rig_features);

/// Predicted curves (joints x 6T) of every joint of a rig, position curves scaled about their
/// mean by the model's peak_gain where it has one; `labels` receives each joint's cluster when
/// given (0 for an extra). Each body joint takes the nearest centroid among the clusters of its
/// body part where the model knows them (cluster_parts). An extra (rig/body.hpp) is not predicted: no rotation from its rest
/// relation and its reference-pose bone from its parent.
RowMatrix predict_curves(const Model& model, const Rig& rig, std::vector<int>* labels = nullptr);
/// A body joint below segments (BodyRole::segment) has the whole bone predicted, from its body
/// parent; the segments take their shares of it in the rest lengths' proportions, so that each
/// lies on the line from the body parent to the joint (parent-relative position targets: a
/// segment relative to its parent, the joint to its body parent; walk_targets.hpp). In place on
/// predict_curves' rows; predict_curves calls it, and so must whatever changes a body joint's row.
void spread_over_segments(const Rig& rig, RowMatrix& curves, int frames);

/// Writes the model atomically. Reads it back refusing corrupt, truncated or foreign files
/// and other format versions with an InputError naming the file.
void save_model(const std::filesystem::path& path, const Model& model);
/// Every field is range-checked (docs/LIMITS.md), the message naming it.
Model load_model(const std::filesystem::path& path);
/// save_model() staged in `outputs` (one of its paths) to be committed with the others.
void save_model(OutputSet& outputs, const std::filesystem::path& path, const Model& model);
/// The text save_model() writes.
std::string format_model(const Model& model);

}  // namespace anyrig
