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
