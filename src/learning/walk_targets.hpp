// The walk method's targets (docs/PIPELINE.md §12): every straight walking cycle of the
// training clips, time-normalised, with each joint's position made relative to its parent
// (the bone vector, which carries over between rigs far better than where the joint is) and
// the hub's path kept apart; and the way back to world positions at generation.
#pragma once
#include <string>
#include <vector>

#include "learning/model.hpp"
#include "motion/clip.hpp"
#include "motion/gait.hpp"

namespace anyrig {

/// What the training cycles' peaks measure, which their average flattens (a mean of peaks,
/// where a prediction's peak is a peak of means): Model::foot_clearance and Model::arm_swing.
/// Each is a mean over the subjects (Clip::subject) of the subject's mean over its cycles and
/// limbs, so a performer who walks 44 cycles counts as much as one who walks a single cycle:
/// the peaks of people, not of a dataset's takes.
struct WalkPeaks {
  double foot_clearance = 0;  ///< of foot_lift() (heights)
  double arm_swing = 0;       ///< of arm_swing() / arm_length() (0: no arms)
  /// Each cycle's own measures, in the cycles' order (mean over its legs, its arms; NaN where
  /// it has none): what fit_pace() learns the peaks' slopes on speed from.
  std::vector<double> cycle_clearance, cycle_swing;
};

/// The walk method's training clips: every straight walking cycle, time-warped onto common
/// contact phases (phase_aligned_cycles: `phases` where given and not empty, else these
/// cycles' mean, which `phases` then receives), with its positions made parent-relative
/// (to_parent_relative). Other arguments as walking_cycles'; `hub_path` (when given) receives
/// the mean hub path over the cycles, `peaks` what the cycles' peaks measure (WalkPeaks).
std::vector<Clip> walk_cycles(const std::vector<Clip>& clips, int frames, const GaitOptions& options,
                              std::vector<std::string>* skipped = nullptr, std::vector<double>* seconds = nullptr,
                              std::vector<Vec3>* hub_path = nullptr, std::vector<double>* phases = nullptr,
                              std::vector<GaitCycle>* cut = nullptr, WalkPeaks* peaks = nullptr);
/// The second half of walk_cycles: cycles already cut (walking_cycles) given the walk method's
/// parent-relative targets, in place; `hub_path` and `peaks` as walk_cycles'.
void to_walk_targets(std::vector<Clip>& cycles, std::vector<Vec3>* hub_path = nullptr, WalkPeaks* peaks = nullptr);

/// Model::peak_gain for a walk model trained on `cycles` (walk_cycles' targets): for each
/// cluster and axis, the square root of the ratio of the training cycles' own RMS swing to that
/// of the model's predictions for the same joints (each joint's position curve about its mean
/// over the cycle, relative to the bone vector's length, pooled over the cluster's joints and
/// frames), at least 1 and at most kMaxPeakGain. An average over cycles whose peaks differ in
/// timing and size swings less than any one of them; the full ratio gives back a training
/// cycle's swing but overshoots on unseen subjects and rigs (the arms most: docs/QUALITY.md),
/// its square root sits half way, in proportion, between the average and a cycle. 1 where a
/// cluster's predictions do not swing.
std::vector<double> peak_gains(const Model& model, const std::vector<Clip>& cycles);
constexpr double kMaxPeakGain = 2;

/// Model::pace for a walk model trained on `cycles` (walk_cycles' targets) cut from the gait
/// cycles `cut` (one each): their speeds (hub travel over duration, heights per second), the
/// least-squares line of cadence on speed, and per cluster the least-squares slope, on speed,
/// of what the model's prediction misses of each training cycle's position curves; with `peaks`
/// (walk_cycles' for the same cycles), the peaks' slopes on speed within a subject
/// (WalkPace::foot_clearance_slope, arm_swing_slope).
WalkPace fit_pace(const Model& model, const std::vector<Clip>& cycles, const std::vector<GaitCycle>& cut,
                  const WalkPeaks* peaks = nullptr);

/// The peaks a walk model asks of a walk at `speed` (heights per second, held to the training
/// walks' range): Model::foot_clearance and Model::arm_swing moved along their slopes on speed
/// (WalkPace), at least half of what they are at the mean pace. The model's own where it has
/// no pace or the peak is 0.
double foot_clearance_at(const Model& model, double speed);
double arm_swing_at(const Model& model, double speed);

/// predict_curves() of a walk model for a walk at `speed` (heights per second): the position
/// curves moved by (speed - pace.mean) times the joint's cluster's pace slope, but the arms'
/// (BodyRole::arm), which keep the mean pace's (their swing's size follows speed through
/// arm_swing_at(): the line had turned the hands' swing through zero in slow walks). Throws
/// std::invalid_argument for a model without a pace.
RowMatrix predict_at_speed(const Model& model, const Rig& rig, double speed);

/// Cadence in steps per minute of a gait cycle (two steps) of `seconds`.
inline double cadence_of(double seconds) { return 120.0 / seconds; }

/// The walk method's position targets: every joint below the hub relative to its parent
/// (the bone vector, which carries over between rigs far better than where the joint is; a
/// body joint below a segment relative to its body parent, the whole bone the segment cuts),
/// joints above the hub relative to the hub, and the hub itself zero (one joint per rig, whose
/// path the model keeps apart as Model::hub_path: regressed with the zero-length joints its
/// features share, it would corrupt them). In place, frames x joints; `hub_path` (when given)
/// receives the hub's positions, one per frame.
void to_parent_relative(const Rig& rig, std::vector<Vec3>& positions, int frames,
                        std::vector<Vec3>* hub_path = nullptr);
/// The inverse: world positions from to_parent_relative()'s and the hub's path (one position
/// per frame), frames x joints.
void from_parent_relative(const Rig& rig, std::vector<Vec3>& positions, int frames,
                          const std::vector<Vec3>& hub_path);

}  // namespace anyrig
