// Retargeting a predicted walk onto the target rig (docs/PIPELINE.md §13): the stage
// between prediction and file for the default method. The model predicts where every joint
// is over one gait cycle; this stage solves each joint's rotation on the rig's own rest pose
// and local axes (so any joint-orient convention comes out right), closes the cycle into a
// loop, puts the feet on the ground and moves the root by what the planted feet push.
#pragma once
#include <vector>

#include "motion/clip.hpp"

namespace anyrig {

struct WalkOptions {
  int cycles = 1;              ///< gait cycles to write; each flows into the next (and the last into the first)
  /// > 0: exactly this many frames, as many cycles as that takes with the last one cut (`cycles`
  /// is then not used); 0: `cycles` whole cycles.
  int frames = 0;
  bool in_place = false;       ///< keep the hub over the origin (no horizontal root travel)
  /// Which joint carries the travel (travel_joint()); none is in_place.
  RootMotion root_motion = RootMotion::automatic;
  bool plant_feet = true;      ///< ground the lowest foot each frame, root travel from the stance feet
  /// With plant_feet: after the root's travel, hold each stance foot where it stands (the leg
  /// IK moves the ankle to it) through each run of its stance.
  bool lock_feet = true;
  double cycle_seconds = 0;    ///< duration of one cycle; 0: the model's (generate_walk)
  double fps = 0;              ///< rate of the written motion; 0: the model's (generate_walk)
  /// Stance weight falls from 1 to 0 as a foot rises this far (heights) above the lower one
  /// (where no stance schedule is given).
  double stance_height = 0.02;
  /// The learned stance schedule (Model::stance: 2 x T shares of planted cycles, left foot
  /// first, over the T input phases); empty: from the feet's heights alone (generate_walk
  /// gives the model's).
  std::vector<double> stance;
  /// The clearance a swinging foot should have (Model::foot_clearance, heights): where the
  /// solved walk's feet rise less or more (foot_lift()), their swing is lifted or lowered to it
  /// by leg IK, at most three times as high or a third as high. 0: as solved (generate_walk
  /// gives the model's, at a pace asked for foot_clearance_at() its speed).
  double foot_clearance = 0;
  /// How far the hands should swing, as a share of the arm's length (Model::arm_swing): each
  /// arm's shoulder and elbow turn from their mean by as much more (or less) as brings the
  /// hand's travel there, at most twice (or half) as far (swing_arms()). 0: as solved
  /// (generate_walk gives the model's, at a pace asked for arm_swing_at() its speed).
  double arm_swing = 0;
  void check() const;          ///< throws std::invalid_argument
  /// Frames of one written cycle: cycle_seconds at fps, at least 2 (both must be set).
  int cycle_frames() const;
  /// Frames written: `frames`, or `cycles` whole cycles.
  int total_frames() const;
};

/// Local rotations of every joint that point each bone of `rig` at the `targets` (world
/// positions of every joint, rig units). Each joint starts from its carried frame: the parent's
/// world rotation times, where `canonical` (the reference pose's joints) is given, the joint's
/// local rotation in that pose (solved once from the rest pose the same way), else the rest
/// relation. A joint with one bone (or several along one line: a limb bone with its twist
/// bones) turns by the smallest rotation from there to the predicted direction, so the twist
/// is the carried one; a joint of several bones takes the best fit over them (weighted by bone
/// length) pulled towards the carried frame: weakly (0.05 of the bones' weight) without a
/// canonical pose; with one firmly (0.5) in the torso (hub, pelvis, spine and chest: the joints
/// from the hub to the legs' and arms' first joints), so the body keeps facing forward, and
/// lightly (0.05) elsewhere (hands, head: they follow their own bones). Zero-length
/// bones are looked through to the bones below them; leaves keep the carried relation; joints
/// above the hub and extras (rig/body.hpp: a tail, a prop, a helper) keep their rest relation,
/// and an extra is no bone of its parent's fit. `world` receives the world rotations.
std::vector<Mat3> solve_rotations(const Skeleton& rig, const RigLayout& layout, const std::vector<Vec3>& targets,
                                  const std::vector<Vec3>* canonical = nullptr, std::vector<Mat3>* world = nullptr);

/// The motion of `rig` from predicted positions: `positions` holds T frames x joints of
/// normalised world positions (from_parent_relative() of a walk model's prediction; height 1
/// in the units of the rig's reference pose; frame t at phase t/T of one cycle). Steps: close the cycle (a linear ramp removes the jump from the last
/// frame to the first, relative to the hub), resample to cycle_seconds at fps, solve the
/// rotations, then (plant_feet) lift or lower the body so the lowest foot point touches y = 0
/// and move the root horizontally by minus the stance feet's motion relative to it (weighted
/// by how near the ground each foot is), so a stance foot does not slide and the speed is the
/// one this rig's legs make; repeat `cycles` times (or write `frames` frames). The joint that
/// options.root_motion names carries the travel (travel_joint()); a root helper above the hub keeps
/// its own rotation (Reference::root) and stands on the ground under the hub, or stays where it
/// stands while the hub travels. Other position channels keep their OFFSET.
Motion solve_walk(const Rig& rig, const std::vector<Vec3>& positions, int T, const WalkOptions& options);

}  // namespace anyrig
