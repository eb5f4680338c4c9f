// Clips: a BVH file resampled to a common rate, with an upright reference pose and its motion
// normalised (height 1, centred, canonical heading). This is the stage between files and
// joint tables; everything after it works in normalised units.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "rig/kinematics.hpp"
#include "rig/skeleton.hpp"

namespace anyrig {

/// Channel values resampled to `fps`. Integer ratios drop frames (120 -> 30: every 4th);
/// other ratios interpolate (positions linearly, rotations by quaternion slerp, converted back
/// to each joint's own channel order). A motion of zero frames stays empty.
Motion resample(const Skeleton& skeleton, const Motion& motion, double fps);

/// The frame step resample() takes from a motion at 1 / frame_time fps to `fps` where it drops
/// frames (the ratio of the rates an integer, within 1e-3: 120 -> 30 gives 4, 30 -> 30 gives 1);
/// 0 where it interpolates.
int resample_step(double frame_time, double fps);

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

/// Finds the reference pose. `motion` may be null or empty.
/// Throws InputError (naming `source`) for a rig of one joint or of zero height.
Reference reference_pose(const Skeleton& skeleton, const Motion* motion, const std::string& source,
                         ReferenceMode mode = ReferenceMode::paper);

struct ClipOptions {
  double fps = 30.0;          ///< the common rate (the paper's 30 fps)
  bool heading = true;        ///< rotate each clip so its walk heads +Z (ours; --no-heading)
  double heading_seconds = 1.2;  ///< window for the walk's average ground direction (~one cycle)
  ReferenceMode reference = ReferenceMode::paper;  ///< the reference pose (features, scale)
  /// Throws std::invalid_argument when fps <= 0 or heading_seconds <= 0.
  void check() const;
};

/// A clip ready for the joint table: reference pose plus normalised curves at `fps`.
struct Clip {
  std::string source;   ///< the file it came from
  std::string subject;  ///< the performer: "02" for CMU "02_01.bvh", else the file stem
  Skeleton skeleton;
  Reference reference;
  double fps = 30.0;
  int frames = 0;
  /// frames x joints, normalised world positions (height 1, hub starting at x = z = 0,
  /// lowest point of the clip at y = 0, heading +Z).
  std::vector<Vec3> position;
  /// frames x joints, Euler angles in canonical_order() (degrees, unwrapped over time): the
  /// root's world rotation after normalisation; every other joint's rotation relative to its
  /// parent.
  std::vector<Vec3> rotation;
  double heading_degrees = 0.0;  ///< rotation about +Y applied to the motion

  const Vec3& pos(int frame, int joint) const { return position[static_cast<std::size_t>(frame) * skeleton.size() + joint]; }
  const Vec3& rot(int frame, int joint) const { return rotation[static_cast<std::size_t>(frame) * skeleton.size() + joint]; }
};

/// prepare_clip's refusal of a motion of fewer than two frames (InputError naming `source`), for
/// the sources that count frames without preparing the clip.
void check_clip_frames(const std::string& source, int frames);

/// Resample, reference pose, normalise. Throws InputError naming the file for a clip it
/// cannot use (one joint, no frames).
Clip prepare_clip(const BvhFile& file, const ClipOptions& options);

/// prepare_clip's normalisation for a source that has each frame's pose itself (the in-memory
/// synth source: SynthClipSource), without channel values to decompose again. `clip` comes
/// with source, subject, skeleton, reference, fps and frames set, `position` (frames x joints)
/// the raw world positions, and `rotation` every non-root joint's target (Euler angles in
/// canonical_order() of its rotation relative to its parent, unwrapped over time; the root's
/// entries are filled here); `ends` the raw End Sites (a joint's position where it has none)
/// and `root_rot` the root's world rotation, frame by frame. Normalises as prepare_clip does
/// (up, scale, heading, ground, the root's target) to the same numbers up to the rounding
/// of the poses given; `ends` is changed. The caller refuses what prepare_clip refuses.
void prepare_posed_clip(Clip& clip, std::vector<Vec3>& ends, const std::vector<Mat3>& root_rot,
                        const ClipOptions& options);

/// The subject of a file: the digits before '_' for names like "02_01", else the stem.
std::string subject_of(const std::string& path);

/// Reads and prepares every file, in order, two at a time; `progress` (may be empty) is
/// called with a line per file read.
std::vector<Clip> load_clips(const std::vector<std::string>& paths, const ClipOptions& options,
                             const std::function<void(const std::string&)>& progress = {});

}  // namespace anyrig
