// Two-bone leg IK for the feet on the ground (docs/PIPELINE.md §13, "feet"): the stage that
// turns a leg's hip and knee so that its ankle goes where the ground wants it, the foot
// keeping its own world rotation. retarget.cpp uses it to put the stance feet on the ground
// and to lift a swinging foot that would dip below it.
#pragma once
#include <vector>

#include "rig/rig.hpp"

namespace anyrig {

/// The two long bones of a leg: the joints at the hip, the knee and the ankle.
struct LegBones {
  int hip = -1, knee = -1, ankle = -1;
  bool found() const { return hip >= 0; }
};

/// For each of the layout's leg tips (left first): the leg's long bones (rig/limbs.hpp's
/// long_bones), the thigh and the shin. Not found (hip -1) on a leg of fewer than three body
/// joints.
std::vector<LegBones> leg_bones(const Rig& rig);

/// World rotations and positions of every joint from local rotations, the root at the origin
/// with its OFFSET as its place (the geometry the walk solve works in: only relative positions
/// matter).
struct LocalPose {
  std::vector<Mat3> world;
  std::vector<Vec3> position;
  Vec3 end_site(const Skeleton& s, int j) const;  ///< j's End Site, or its position without one
};
LocalPose local_pose(const Skeleton& s, const std::vector<Mat3>& local);

/// Moves the ankle of `leg` by `delta` (rig units) by turning the hip and the knee, the knee
/// staying in the plane it bends in (forward, +Z, where the leg is straight), the foot keeping
/// its world rotation. The reach is held within 99.9% of the thigh and shin together (and
/// beyond their difference), so a leg asked to stretch further straightens and stops short.
/// `pose` is local_pose(s, local) and is not updated.
void move_ankle(const Skeleton& s, const LegBones& leg, const LocalPose& pose, const Vec3& delta,
                std::vector<Mat3>& local);

}  // namespace anyrig
