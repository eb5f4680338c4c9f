// The arms swung as far as the training walks swing theirs (docs/PIPELINE.md §13, "arms"): a
// mean of cycles swings its hands less than any one of them (their peaks fall at different
// phases and sizes), and the model learns how far the training cycles' hands travel as a share
// of their arms (Model::arm_swing). This stage, on the solved rotations of one cycle, turns
// each arm's upper arm and forearm further from (or nearer to) their mean over the cycle until
// the hand travels that share of this rig's arm.
#pragma once
#include <vector>

#include "rig/rig.hpp"

namespace anyrig {

/// The hand's forward travel relative to the hub (arm_swing()'s measure: 98th minus 2nd
/// percentile of Z, in heights) for arm `arm` of the layout over frames of local rotations (the
/// walk solve's geometry: Y up, +Z the walking direction).
double solved_arm_swing(const Rig& rig, const std::vector<std::vector<Mat3>>& locals, int arm);

/// Each arm's swing brought to `arm_swing` times its limb_length(): its long bones' joints
/// (rig/limbs.hpp: the shoulder and the elbow) turn away from their mean rotation over the cycle
/// `gain` times as far as solved, the gain found by secant steps (the hand's travel is close
/// to, not quite, proportional to it; at most four, to 0.1%) and held within [1 / kMaxArmGain,
/// kMaxArmGain]. The other
/// joints (clavicle, hand, fingers, twist segments) keep their local rotations. An arm whose
/// long bones are not found, or that does not swing at all, is left as solved.
void swing_arms(const Rig& rig, double arm_swing, std::vector<std::vector<Mat3>>& locals);
constexpr double kMaxArmGain = 2;

}  // namespace anyrig
