// The rigs artists have, built in the tests from a clip of the CMU layout (a real CMU walk or a
// procedural walk on a CMU-named rig): the same motion on another hierarchy, with another rest
// pose, names, channels, up axis and extra bones. Every body joint of the rewritten rig moves
// where the source joint it stands for moves (up to the up-axis turn and the scale); joints a
// class has and the source lacks (fingers, twist and IK helper bones, a ground root, end joints)
// keep their rest relation to their parent, IK helpers follow the feet and hands.
#pragma once
#include <string>
#include <vector>

#include "rig/bvh.hpp"

namespace anyrig::testing {

enum class RigClass {
  mixamo,   ///< mixamorig: names, 3-joint fingers, HeadTop_End and Toe_End end joints, as Blender exports it
  unreal,   ///< root on the ground, pelvis, spine_01-03, neck_01, clavicle/upperarm/lowerarm/hand, twist bones, ik_foot_root and ik_hand_root chains
  rigify,   ///< Blender Rigify deform bones (DEF-spine ..., DEF-thigh.L with its .001 segment, DEF-upper_arm.L ...)
  vroid,    ///< VRoid / VRM humanoid (Root, J_Bip_C_Hips, J_Bip_L_UpperArm, ..., fingers)
  blender,  ///< the CMU hierarchy as Blender's BVH exporter writes it (every joint 6 channels)
};
const char* rig_class_name(RigClass c);

struct RigClassOptions {
  bool a_pose = false;  ///< the rest pose with the arms 45 degrees down (else the source's T-pose)
  bool z_up = false;    ///< offsets and motion in a Z-up world (Blender's armature space)
  /// Blender writes a leaf bone's End Site at its bone tail: a HeadTop_End's tail this share of
  /// the body's height above the top of the head (0: at the head's top, where the joint is).
  double head_tail = 0.0;
  double scale = 1.0;   ///< units of the rewritten rig per source unit
  /// A root on the ground (unreal's root, vroid's Root) this far (source units) below the
  /// source's floor: the rig's own walk keeps its foot joints that much higher above its root,
  /// as a game character's toe joints stand inside its feet, above the soles.
  double floor = 0.0;
};

/// `source` (the CMU joint names: Hips, LHipJoint, LeftUpLeg, ..., LowerBack, Spine, Spine1,
/// Neck, Neck1, Head, LeftShoulder, LeftArm, ...) rewritten as a rig of class `c`. Throws
/// std::invalid_argument naming a CMU joint the source lacks.
BvhFile rewrite_as(const BvhFile& source, RigClass c, const RigClassOptions& options = {});

/// The largest distance (source units) between a body joint of `rewritten` and the source joint
/// it stands for, over every frame: how far the rewrite is from the same motion.
double rewrite_error(const BvhFile& source, const BvhFile& rewritten, RigClass c, const RigClassOptions& options = {});

/// Names of the rewritten rig's body joints standing for the source's `cmu` joint ("" where the
/// class has none): the upper arm of a side is "LeftArm" / "RightArm", the hand "LeftHand".
std::string class_joint(RigClass c, const std::string& cmu);

}  // namespace anyrig::testing
