// The walk method's targets (docs/PIPELINE.md §12): every straight walking cycle of the
// training clips, time-normalised, with each joint's position made relative to its parent
// (the bone vector, which carries over between rigs far better than where the joint is) and
// the hub's path kept apart; and the way back to world positions at generation.
#pragma once
#include <string>
#include <vector>

#include "motion/clip.hpp"
#include "motion/gait.hpp"

namespace anyrig {

/// The walk method's training clips: every straight walking cycle (walking_cycles) with its
/// positions made parent-relative (to_parent_relative in retarget.hpp). Arguments as
/// walking_cycles'; `hub_path` (when given) receives the mean hub path over the cycles.
std::vector<Clip> walk_cycles(const std::vector<Clip>& clips, int frames, const GaitOptions& options,
                              std::vector<std::string>* skipped = nullptr, std::vector<double>* seconds = nullptr,
                              std::vector<Vec3>* hub_path = nullptr);
/// The second half of walk_cycles: cycles already cut (walking_cycles) given the walk method's
/// parent-relative targets, in place.
void to_walk_targets(std::vector<Clip>& cycles, std::vector<Vec3>* hub_path = nullptr);

/// The walk method's position targets: every joint below the hub relative to its parent
/// (the bone vector, which carries over between rigs far better than where the joint is),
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
