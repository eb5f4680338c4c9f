// The long bones of a limb: along a leg or an arm, the two consecutive bones that are longest
// together in the reference pose (the thigh and the shin, the upper arm and the forearm),
// whatever the rig adds around them (twist segments, a clavicle, a hand, toes). The leg IK
// turns the leg's (generation/leg_ik.hpp); the arm swing is measured against the arm's
// length and scaled on its (generation/arm_swing.hpp).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "rig/rig.hpp"

namespace anyrig {

/// The three joints of a limb's two long bones: where the first starts (hip, shoulder), where
/// it meets the second (knee, elbow) and where that ends (ankle, wrist).
struct LimbBones {
  int root = -1, middle = -1, end = -1;
  bool found() const { return root >= 0; }
};

/// Along the body joints from `tip` up to `first` (segments looked through), the three joints
/// whose two consecutive bones are longest together in the reference pose. Not found (root -1)
/// on a limb of fewer than three body joints, or on a rig without a reference pose.
LimbBones long_bones(const Rig& rig, int first, int tip);

/// Arm `arm` of the layout's upper arm and forearm: `end` the hand (the arm's deepest joint of
/// the body map's role arm; the fingers are below it), `middle` the elbow and `root` the
/// shoulder, the body joints above it in turn (joints that stand where the one below them
/// stands, a zero-length bone, looked through). By roles, not lengths: a clavicle as long as
/// the forearm (CMU's) would otherwise pass for one. On a layout without roles, long_bones().
/// Not found (root -1) where the arm has no elbow and shoulder above its hand.
LimbBones arm_bones(const Rig& rig, int arm);

/// The length of a limb from `bones.root` down to `tip`, in heights (the reference pose's
/// bones, each body joint to the next below it, added up; so a bent rest arm measures as a
/// straight one). 0 where the bones are not found.
double limb_length(const Rig& rig, const LimbBones& bones, int tip);
/// limb_length(arm_bones(rig, arm), the arm's tip): the arm from the shoulder to the tip the
/// arm swing is measured at (arm_swing() in motion/gait.hpp); 0 without arm bones.
double arm_length(const Rig& rig, int arm);

/// Which of its limb's two long bones ends at a joint (the bone from its body parent to it):
/// the upper one (upper arm, thigh: the joint is the elbow or the knee) or the lower one
/// (forearm, shin: the wrist or the ankle). `none` elsewhere: above the limb's first long bone
/// (a shoulder, whose bone is a clavicle on one rig, a sternum bone on another, zero long on
/// CMU's), below the end (hand, toes), outside the limbs, or on a limb whose bones are not found.
enum class LongBone : std::uint8_t { none, upper, lower };

/// LongBone of every joint of the rig: each arm's by arm_bones(), each leg's by long_bones().
std::vector<LongBone> long_bone_ends(const Rig& rig);

/// One point of a foot: a joint, or that joint's End Site.
struct FootPoint {
  int joint = -1;
  bool end_site = false;
};

/// The points a leg's foot stands on, the one rule of "where the foot is" for every stage (the
/// gait's contacts and clearance, the walk's grounding and foot locking, the rig's floor, the
/// quality measures): [0] the ball, the joint that carries the toes; [1] the toe tip; [2] the
/// ankle, where the leg's long bones end (long_bones()). The toe tip is the leg tip's End Site
/// where it has one that counts (RigLayout::end_site_counts), else the tip itself; the ball is
/// then the tip (CMU: LeftToeBase, its End Site, LeftFoot), else the tip's parent where that is
/// below the ankle (a tip that marks the end, as Mixamo's LeftToe_End: LeftToeBase, LeftToe_End,
/// LeftFoot), else the tip. Where the long bones end at the tip (a leg without toes) or are not
/// found, the tip's parent stands for the ankle. Points may repeat (a tip with no End Site and
/// its parent the ankle: the tip, the tip, the ankle).
using FootPoints = std::array<FootPoint, 3>;
FootPoints foot_points(const Rig& rig, int leg);
/// foot_points() of every leg of the layout, in its order.
std::vector<FootPoints> all_foot_points(const Rig& rig);

/// Where foot point `q` stands in `pose`: its joint's position, or that joint's End Site.
inline Vec3 foot_point_at(const Pose& pose, const FootPoint& q) {
  return q.end_site ? pose.end_site[q.joint] : pose.position[q.joint];
}

/// Of a foot's ball and ankle (points[0] and [2]), the lower by `y` (y(joint), its height; the
/// ball on a tie): the foot's lowest joint of the gait measures, which read joint positions. The
/// toe tip is left out, as it is a joint on one rig (Mixamo's LeftToe_End) and an End Site on
/// another (CMU's), so that a foot is measured at the same places on both.
template <class Height>
int lowest_foot_joint(const FootPoints& points, Height y) {
  return y(points[2].joint) < y(points[0].joint) ? points[2].joint : points[0].joint;
}

}  // namespace anyrig
