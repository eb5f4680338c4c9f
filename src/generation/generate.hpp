// Prediction to BVH motion (SPEC step 11): the rig's own hierarchy, names, offsets and
// channel orders unchanged, a MOTION of T frames at the model's rate.
#pragma once
#include "motion/clip.hpp"
#include "learning/model.hpp"
#include "generation/retarget.hpp"

namespace anyrig {

struct GenerateOptions {
  int frames = 0;  ///< frames to write; 0: the model's T. More than T repeats the cycle, the root carrying on.
  void check() const;
};

/// Channel values for `rig` from predicted curves (joints x 6T, the model's layout):
/// root position from the predicted root translation scaled back to the rig's units (ground
/// at y = 0, starting at x = z = 0, walking +Z), root rotation from the predicted root
/// rotation turned back through the reference orientation, every other rotation from its
/// predicted curve converted to the joint's own channel order; position channels of other
/// joints keep their OFFSET.
Motion curves_to_motion(const Rig& rig, const RowMatrix& curves, int model_frames, double fps,
                        const GenerateOptions& options);

/// The predicted joint positions of a rig (T frames x joints, normalised): the translation
/// channels of predict_curves().
std::vector<Vec3> predicted_positions(const RowMatrix& curves, int frames);

/// A walk model's predicted world positions of a rig (T frames x joints, normalised): the
/// parent-relative predictions put together from the model's hub path.
std::vector<Vec3> walk_positions(const Model& model, const Rig& rig, const RowMatrix& curves);

/// `options` with what it leaves unset taken from a walk model: the rate (fps 0), the cycle's
/// duration (cycle_seconds 0) and the stance schedule (empty).
WalkOptions walk_options_for(const Model& model, WalkOptions options);

/// Speeds in metres per second are those of a body kBodyMetres tall (the quality measures'
/// body); a rig walks at the same speed in its own heights per second.
constexpr double kBodyMetres = 1.7;

/// A walk's pace as asked for (generate --speed, --cadence); 0: not asked.
struct Pace {
  double speed = 0;    ///< metres per second (kBodyMetres body)
  double cadence = 0;  ///< steps per minute
  bool asked() const { return speed > 0 || cadence > 0; }
  void check() const;  ///< throws std::invalid_argument for a negative or non-finite value
};

/// The pace a walk came out at.
struct PaceResult {
  double speed = 0;    ///< metres per second (kBodyMetres body)
  double cadence = 0;  ///< steps per minute
  double stride = 0;   ///< hub travel over one cycle, body heights
  double pose_speed = 0;  ///< the speed (heights per second) the pose was predicted for
};

/// A walk for `rig` from a Method::walk model: predicted positions solved on the rig
/// (solve_walk) with walk_options_for(model, options). Throws std::invalid_argument for a
/// paper model. With a pace asked for (the model's Model::pace learned how stride and cadence
/// follow speed on the training walks): the pose is predicted for the speed (predict_at_speed),
/// so a brisk walk has the longer stride of a brisk walk rather than the mean walk's played
/// faster, and:
/// - speed alone: the cycle lasts the predicted stride over the speed (the walk goes at exactly
///   that speed; its cadence follows from the stride);
/// - cadence alone: the pose for the speed the learned line gives that cadence, the cycle
///   lasting two steps at the cadence;
/// - both: the cycle two steps at the cadence, the pose for the speed whose learned stride at
///   that pace covers speed x cycle.
/// The pose's speed is moved within the training walks' range until it plants that stride; its
/// peaks are those of the walk's speed (foot_clearance_at, arm_swing_at: walk_targets.hpp),
/// where the options leave them 0.
/// A speed or cadence outside the training walks' range (Model::pace), or any pace with a
/// model that has none, is an InputError naming the range. `result` (when given) receives the
/// pace the walk came out at.
Motion generate_walk(const Model& model, const Rig& rig, const WalkOptions& options, const Pace& pace = {},
                     PaceResult* result = nullptr);

/// Predict and convert in one step (the paper's method).
Motion generate_motion(const Model& model, const Rig& rig, const GenerateOptions& options);

}  // namespace anyrig
