// The upright reference pose of a rig (SPEC step 4): the pose its features are read from and the
// map from the rig's units to normalised units (height 1, the ground at y = 0). Either the
// paper's (the rest pose where it stands upright, else the first frame of motion, else the rest
// pose turned upright) or a canonical T-pose built from the body's layout (docs/PIPELINE.md §12).
#pragma once
#include <string>
#include <vector>

#include "rig/body.hpp"
#include "rig/kinematics.hpp"

namespace anyrig {

/// A pose whose body's up is within 30 degrees of +Y counts as upright.
constexpr double kUprightCos = 0.866;
/// The hub's height as a share of the body's in the canonical pose (CMU's and Bandai Namco's
/// rigs: 0.64): a rig without a head (legs alone, no neck) is scaled as the body those legs
/// would carry.
constexpr double kHubShare = 0.64;

/// The joint above the hub at the top of the hierarchy, where there is one (Bandai Namco's
/// joint_Root, Reallusion's RL_BoneRoot, Unreal's root, LaFAN1's SimulationBone, a scene node):
/// what a generated walk keeps of it. Read from the rig's own first frame of motion where it has
/// one, else from the rest pose.
struct RootHelper {
  bool present = false;    ///< the root is not the hub
  bool on_ground = false;  ///< it stands on the ground (within a tenth of the body's height of its lowest point)
  /// Its local rotation in a generated walk: the first frame's less its turn about the vertical
  /// (the walk sets the heading), else the turn that stands the rest body upright; snapped to a
  /// quarter turn about an axis where within a degree of one (a Z-up root's -90 degrees about X).
  Mat3 rotation = Mat3::Identity();
  double height = 0.0;     ///< its height above the lowest point of that pose (rig units)
  /// Which joint travels in the rig's own motion: 1 the root (it moves with the hub), 0 the hub
  /// (the root stays while the hub walks away), -1 unknown (no motion, or the hub stays too).
  int root_travels = -1;
};

/// The turn that stands `pose` upright (its body's up, body_axes(), onto +Y): the identity where
/// that up is within 30 degrees of +Y (kUprightCos) or the body has no axes; `already` (when
/// given) says whether it stood so. A Z-up file's world, a rest pose lying down.
Mat3 upright_turn(const Skeleton& skeleton, const RigLayout& layout, const Pose& pose, bool* already = nullptr);

/// The root helper of a rig whose body is `layout` (`motion` may be null or empty).
RootHelper find_root_helper(const Skeleton& skeleton, const RigLayout& layout, const Motion* motion);

/// Which joint carries a generated walk's travel over the ground.
enum class RootMotion {
  automatic,  ///< as the rig's own motion does, else the root where it is a ground root, else the hips
  root,       ///< the root joint (the game-engine convention); the hips move under it
  hips,       ///< the hub (the hips); a root helper stays where it stands
  none,       ///< in place: the body stays over the origin
};
const char* root_motion_name(RootMotion mode);
RootMotion parse_root_motion(const std::string& name);  ///< throws std::invalid_argument

/// The joint that carries the travel of a walk written for the rig under `mode` (none: the one
/// automatic would choose, kept over the origin). automatic: the joint that travels in the
/// rig's own motion, else the root where it is a ground root or the hub, else the hub where it
/// has position channels, else the root. root: the root. hips: the hub; throws
/// std::invalid_argument where the hub is below the root and has no position channels (it
/// cannot move without the root).
int travel_joint(const Skeleton& skeleton, const RigLayout& layout, const RootHelper& root, RootMotion mode);

/// The upright reference pose of a rig and the map from rig units to normalised units.
struct Reference {
  /// "rest" (the all-zero pose stands upright), "first-frame" (it does not, and the first
  /// frame of motion does) or "rest-reoriented" (neither: the rest pose turned upright).
  std::string source;
  std::vector<Vec3> joints;     ///< normalised reference position of each joint
  std::vector<Vec3> end_sites;  ///< normalised End Site (its joint's position if none)
  Mat3 orient = Mat3::Identity();  ///< rotation applied to the pose before scaling
  double scale = 1.0;              ///< 1 / height of the oriented pose, in rig units
  Vec3 shift = Vec3::Zero();       ///< normalised = scale * orient * x + shift
  double height = 0.0;             ///< height in rig units
  /// Whether the first frame of motion decides (or, called without one, would decide) part
  /// of this pose: the paper's mode where the rest pose is not upright; the canonical mode
  /// where neither the names nor the rest pose tell left from right.
  bool wants_motion = false;
  RootHelper root;  ///< the joint above the hub, where there is one
};

/// How the reference pose is found.
enum class ReferenceMode {
  /// The paper's (SPEC step 4): the rest pose if it stands upright, else the first frame of
  /// motion if that does, else the rest pose turned upright as a whole.
  paper,
  /// A canonical T-pose built from the rig's topology and bone lengths (docs/PIPELINE.md
  /// §12): legs straight down with the feet forward, spine and head up, arms out to the
  /// sides, every bone its own length; the same pose for every rig whatever its rest pose
  /// or joint-orient convention, so that matching joints of different rigs land together.
  /// Left and right from the names, else from the rest pose or the first frame of motion;
  /// side branches (face, fingers, toes, twist bones) keep their shape from the rest pose where
  /// it stands, else from the first frame of motion.
  canonical,
};
const char* reference_mode_name(ReferenceMode mode);
ReferenceMode parse_reference_mode(const std::string& name);  ///< throws std::invalid_argument

/// The units a rig's height (of its reference pose, in the file's units) most likely is in, for
/// a standing adult: "metres", "centimetres", "millimetres", "inches", "CMU units (1 = 0.0564
/// m)" or "unknown".
std::string units_guess(double height);

/// Finds the reference pose of a rig whose body is `layout`. `motion` may be null or empty.
/// Throws InputError (naming `source`) for a rig of one joint or of zero height.
Reference reference_pose(const Skeleton& skeleton, const RigLayout& layout, const Motion* motion,
                         const std::string& source, ReferenceMode mode = ReferenceMode::paper);

}  // namespace anyrig
