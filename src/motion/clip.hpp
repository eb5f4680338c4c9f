// Clips: a BVH file resampled to a common rate, with an upright reference pose and its motion
// normalised (height 1, centred, canonical heading). This is the stage between files and
// joint tables; everything after it works in normalised units.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rig/kinematics.hpp"
#include "rig/rig.hpp"

namespace anyrig {

struct ClipOptions {
  double fps = 30.0;          ///< the common rate (the paper's 30 fps)
  bool heading = true;        ///< rotate each clip so its walk heads +Z (ours; --no-heading)
  double heading_seconds = 1.2;  ///< window for the walk's average ground direction (~one cycle)
  ReferenceMode reference = ReferenceMode::paper;  ///< the reference pose (features, scale)
  /// Body roles given by hand (`--map`), by joint name, for every rig loaded (find_layout);
  /// null: the roles found. Not saved with a model.
  std::shared_ptr<const RoleOverrides> body_map;
  /// Throws std::invalid_argument when fps <= 0 or heading_seconds <= 0.
  void check() const;
};

/// A clip ready for the joint table: reference pose plus normalised curves at `fps`.
struct Clip {
  std::string source;   ///< the file it came from
  std::string subject;  ///< the performer: "02" for CMU "02_01.bvh", else the file stem
  Rig rig;              ///< skeleton, body layout, reference pose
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

  const Vec3& pos(int frame, int joint) const { return position[static_cast<std::size_t>(frame) * rig.size() + joint]; }
  const Vec3& rot(int frame, int joint) const { return rotation[static_cast<std::size_t>(frame) * rig.size() + joint]; }
  /// Linear interpolation between frames (core/interpolate.hpp), at fractional frame `s`
  /// clamped to the clip; rotations are unwrapped angles, so blending them stays continuous.
  Vec3 pos_at(double s, int joint) const;
  Vec3 rot_at(double s, int joint) const;
};

/// prepare_clip's refusal of a motion of fewer than two frames (InputError naming `source`), for
/// the sources that count frames without preparing the clip.
void check_clip_frames(const std::string& source, int frames);

/// Resample, reference pose, normalise. Throws InputError naming the file for a clip it
/// cannot use (one joint, no frames).
Clip prepare_clip(const BvhFile& file, const ClipOptions& options);
/// The same for a rig already built (make_rig with options.reference) and its motion.
Clip prepare_clip(Rig rig, const Motion& motion, const std::string& source, const ClipOptions& options);

/// prepare_clip's normalisation for a source that has each frame's pose itself (the in-memory
/// synth source: SynthClipSource), without channel values to decompose again. `clip` comes
/// with source, subject, rig, fps and frames set, `position` (frames x joints)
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
/// The distinct subjects of some clips, sorted.
std::vector<std::string> subjects_of(const std::vector<Clip>& clips);

/// What load_clips does with a file it cannot read or prepare (an InputError: a broken or
/// foreign file, one beyond docs/LIMITS.md).
enum class BadFiles {
  stop,  ///< throw the error of the first such file in path order
  skip,  ///< leave it out, keep its error and go on with the others
};

struct LoadedClips {
  std::vector<Clip> clips;           ///< the files read, in path order
  std::vector<std::string> skipped;  ///< BadFiles::skip: one line per file left out ("FILE:LINE: problem"), in path order
};

/// Reads and prepares every file, in order, on thread_count() threads; rigs of more than
/// limits::kMaxClipJoints joints are refused. `progress` (may be empty) is called with a line
/// for the files read and one per file skipped. Errors other than InputError (out of memory,
/// a bug) always stop.
LoadedClips load_clips(const std::vector<std::string>& paths, const ClipOptions& options, BadFiles bad,
                       const std::function<void(const std::string&)>& progress = {});
/// load_clips(..., BadFiles::stop, ...).clips.
std::vector<Clip> load_clips(const std::vector<std::string>& paths, const ClipOptions& options,
                             const std::function<void(const std::string&)>& progress = {});

}  // namespace anyrig
