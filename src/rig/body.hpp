// The body of a rig: which joints are the hub (pelvis), the legs, the spine, the arms and the
// head, found from the hierarchy's topology and bone lengths (mirror-image limbs), with the
// joint names helping to tell left from right. rig/rig.hpp builds it once per rig.
#pragma once
#include <string>
#include <vector>

#include "rig/skeleton.hpp"

namespace anyrig {

/// The structure of a humanoid rig found from its topology: the hub (the first joint from the
/// root with three or more children), its legs and its spine branch.
struct RigLayout {
  int hub = 0;
  int spine = -1;              ///< first joint of the spine branch (the largest subtree)
  std::vector<int> legs;       ///< first joint of each leg branch (two, when found)
  std::vector<int> leg_tips;   ///< deepest joint of each leg branch, or the joint carrying its toes
  std::vector<int> arms;       ///< first joint of each arm branch (two, when found)
  std::vector<int> arm_tips;   ///< deepest joint of each arm branch, or the joint carrying its fingers
  int head = -1;               ///< deepest joint of the spine branch outside the arms
};
/// Legs: the pair of sibling branches (chains of three joints or more) nearest to mirror
/// images (subtree size, chain length, bone lengths), at the shallowest joint that has one;
/// the hub is where they and the spine (the largest other branch) meet, walking up past a
/// pelvis joint that carries only the legs. Arms: the same search inside the spine branch.
/// Left first where the joint names tell ("Left", "L_", "_L", "LHip"), else sibling order.
/// Rigs with no mirror pair fall back to the first joint with three or more children.
RigLayout find_layout(const Skeleton& skeleton);

/// Side of a joint from its name: +1 left, -1 right, 0 unknown. Tokens split at non-letters
/// and lower-to-upper case changes ("LeftUpLeg", "l_thigh", "CC_Base_L_Thigh", "UpperLeg_L"),
/// or a leading capital L or R before another capital ("LHipJoint").
int name_side(const std::string& name);

/// Joints in the subtree of each joint, itself included.
std::vector<int> subtree_sizes(const Skeleton& skeleton);

/// Up and forward of the body in a pose (world positions of the joints and of their End Sites,
/// a joint's own position where it has none): up from the hub up the spine to the chest (the
/// first joint where the spine branches), forward from the legs, square to up and to the line
/// between the feet. False where the layout or the pose cannot tell.
bool body_axes(const Skeleton& skeleton, const RigLayout& layout, const std::vector<Vec3>& joints,
               const std::vector<Vec3>& end_sites, Vec3& up, Vec3& forward);

}  // namespace anyrig
