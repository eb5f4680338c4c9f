// Walk quality: how close a predicted walk is to a true one (pose error after time alignment,
// stride) and how physically plausible a walk is on its own (foot skating, ground
// penetration). All inputs are normalised clips (height 1, Y up, ground at y = 0); results are
// reported in cm for a body of QualityOptions::body_cm.
#pragma once
#include <limits>

#include "motion/clip.hpp"
#include "motion/gait.hpp"

namespace anyrig {

struct QualityOptions {
  double body_cm = 170;  ///< body height the normalised units are scaled to
  GaitOptions gait;      ///< contact detection for foot skating
  /// Throws std::invalid_argument when body_cm is not positive and finite, or gait is invalid.
  void check() const;
};

/// The measures of one predicted walk against its true walk (NaN where not computed).
struct WalkQuality {
  double pose_error_cm = std::numeric_limits<double>::quiet_NaN();        ///< see pose_error_cm()
  double stride_ratio = std::numeric_limits<double>::quiet_NaN();         ///< predicted / true
  double foot_skate_cm_per_s = std::numeric_limits<double>::quiet_NaN();  ///< of the predicted walk
  double penetration_cm = std::numeric_limits<double>::quiet_NaN();       ///< of the predicted walk
  double true_foot_skate_cm_per_s = std::numeric_limits<double>::quiet_NaN();  ///< of the true walk
  double foot_lift_ratio = std::numeric_limits<double>::quiet_NaN();  ///< see foot_lift_ratio()
  double arm_swing_ratio = std::numeric_limits<double>::quiet_NaN();  ///< see arm_swing_ratio()
  /// The same limbs' measures themselves, in cm (mean over the feet or the arms) of the
  /// predicted and the true walk; a row of many walks (evaluate_walk.hpp) keeps their means, and
  /// the ratio of those means beside the mean of the ratios.
  double foot_lift_cm = std::numeric_limits<double>::quiet_NaN();
  double true_foot_lift_cm = std::numeric_limits<double>::quiet_NaN();
  double arm_swing_cm = std::numeric_limits<double>::quiet_NaN();
  double true_arm_swing_cm = std::numeric_limits<double>::quiet_NaN();
  /// Of a row: mean foot_lift_cm over mean true_foot_lift_cm, and the same for the arms (a
  /// ratio a clip that barely swings cannot lead, as it leads a mean of ratios). Of one walk:
  /// the ratio of its two means over the limbs.
  double foot_lift_ratio_of_means = std::numeric_limits<double>::quiet_NaN();
  double arm_swing_ratio_of_means = std::numeric_limits<double>::quiet_NaN();
};

/// Mean horizontal speed (cm/s) of each foot's lowest joint (its leg tip or the tip's parent,
/// whichever is lower at the later frame) over every pair of consecutive frames in which
/// foot_contacts says that foot is planted, both feet pooled. NaN when no such pair exists.
double foot_skate_cm_per_s(const Clip& walk, const QualityOptions& options);

/// The deepest any foot's lowest joint (leg tip or its parent) goes below y = 0 over the
/// clip, in cm; 0 when none does. The clip is taken as given (y = 0 is the ground).
double penetration_cm(const Clip& walk, const QualityOptions& options);

/// Forward (Z) range of leg tip `foot` (0 left, 1 right, as find_layout orders the legs)
/// relative to the hub over the clip, in heights: 95th minus 5th percentile (linear
/// interpolation). Throws std::invalid_argument for a clip of no frames or no such foot.
double foot_swing(const Clip& walk, int foot);

/// foot_lift() (the foot's clearance) and arm_swing() (the hand's travel along the walk) are
/// gait measures: motion/gait.hpp (training learns them too).

/// Mean joint position error in cm after time alignment: each joint's position relative to the
/// hub (find_layout's, not joint 0), over the hub and the joints below it (a ground helper above
/// the hips is no part of the pose), DTW over frames (steps (1,0), (0,1), (1,1)) with local
/// cost the mean over joints of the Euclidean distance, then total cost / path length, times
/// body_cm. Frame counts may differ. Throws std::invalid_argument when the joint counts differ
/// or either clip has no frames.
double pose_error_cm(const Clip& pred, const Clip& truth, const QualityOptions& options);

/// Mean over the feet of foot_swing(pred) / foot_swing(truth) (NaN for a foot whose true swing
/// is zero). Throws std::invalid_argument when the joint counts differ, either clip has no
/// frames, or the rig has no legs.
double stride_ratio(const Clip& pred, const Clip& truth);

/// Mean over the feet of foot_lift(pred) / foot_lift(truth), and over the arms of
/// arm_swing(pred) / arm_swing(truth) (NaN for a limb whose true range is zero, and where the
/// rig has no such limbs). Throw std::invalid_argument when the joint counts differ or either
/// clip has no frames.
double foot_lift_ratio(const Clip& pred, const Clip& truth);
double arm_swing_ratio(const Clip& pred, const Clip& truth);

/// Sets q's ratios of means from its foot_lift_cm, arm_swing_cm and their true values (NaN
/// where a true value is not positive).
void set_ratios_of_means(WalkQuality& q);

/// Every measure above for one predicted walk and its true walk (same throws as each).
WalkQuality walk_quality(const Clip& pred, const Clip& truth, const QualityOptions& options);

}  // namespace anyrig
