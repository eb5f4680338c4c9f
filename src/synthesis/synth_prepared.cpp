// The in-memory streaming source's prepared clips, made straight from the synthesised poses
// (synth_prepared_clip, docs/SYNTH.md): the walk_poses() that the BVH output writes as channel
// values, each joint's rotation target the canonical-order Euler decomposition of the gait's own
// local rotation, each position the gait's own forward kinematics.
#include "core/error.hpp"
#include "motion/clip.hpp"
#include "motion/resample.hpp"
#include "rig/kinematics.hpp"
#include "synthesis/synth.hpp"
#include "synthesis/synth_rig.hpp"
#include "synthesis/synth_walk.hpp"

namespace anyrig {

namespace {

/// The raw world positions, End Sites, root world rotations and (but the root's) rotation
/// targets of the walk's frames 0, step, 2 step, ..., clip.frames of them, into the clip.
void fill_poses(const synth::Design& d, const synth::Travel& travel, int step, Clip& clip, std::vector<Vec3>& ends,
                std::vector<Mat3>& root_rot) {
  const int n = clip.rig.skeleton.size();
  const int kept = clip.frames;
  const std::size_t cells = static_cast<std::size_t>(kept) * n;
  clip.position.resize(cells);
  clip.rotation.resize(cells);
  ends.resize(cells);
  root_rot.resize(kept);
  // Joints that gait_pose gives another's rotation get its angles frame after frame (the same
  // matrix, the same previous angles): converted once.
  const std::vector<int> same_as = synth::shared_rotations(d);
  thread_local synth::PoseOut pose;  // per thread, reused from clip to clip
  synth::walk_poses(d, travel, kept, step, pose, [&](int k, const Vec3& root) {
    // what the file holds and prepare_clip's forward kinematics makes of it, less the
    // round trip of each rotation through quantised channel values: the root's translation
    // as written (to 1e-6), every joint where the gait put it
    const Vec3 r0(synth::quantise(root[0]), synth::quantise(root[1]), synth::quantise(root[2]));
    Vec3* pos = &clip.position[static_cast<std::size_t>(k) * n];
    Vec3* end = &ends[static_cast<std::size_t>(k) * n];
    Vec3* rot = &clip.rotation[static_cast<std::size_t>(k) * n];
    const Vec3* prev = k > 0 ? rot - n : nullptr;
    root_rot[k] = pose.world[0];
    for (int j = 0; j < n; ++j) {
      const synth::Part& q = d.parts[j];
      pos[j] = r0 + pose.pos[j];
      end[j] = q.end ? Vec3(pos[j] + pose.world[j] * q.end_offset) : pos[j];
      if (same_as[j] >= 0) rot[j] = rot[same_as[j]];
      else if (j > 0)
        matrix_to_euler(pose.local[j], canonical_order(), rot[j].data(), prev ? prev[j].data() : nullptr);
    }
  });
}

}  // namespace

bool synth_prepared_clip(std::uint64_t seed, int index, double seconds, const ClipOptions& options, Clip& clip) {
  synth::check_draw(index, seconds);
  options.check();
  synth::Design d = synth::draw_design(seed, index, true);
  const int frames = synth::frame_count(d, seconds);
  const int step = resample_step(1.0 / d.fps, options.fps);
  if (step == 0) return false;  // resampling interpolates: channel values it is
  clip.source = synth::clip_name(seed, index);
  clip.subject = subject_of(clip.source);
  clip.rig = make_rig(synth::build_skeleton(d), nullptr, clip.source, options.reference);
  clip.fps = options.fps;
  // prepare_clip's order: the reference pose, then the refusal of a clip without a walk
  if (clip.rig.reference.wants_motion) return false;  // it wants the first frame's channels
  check_clip_frames(clip.source, frames);
  const synth::Travel travel = synth::calibrate_stride(d);
  clip.frames = (frames + step - 1) / step;
  clip.heading_degrees = 0.0;
  thread_local std::vector<Vec3> ends;  // per thread, reused from clip to clip
  thread_local std::vector<Mat3> root_rot;
  fill_poses(d, travel, step, clip, ends, root_rot);
  prepare_posed_clip(clip, ends, root_rot, options);
  return true;
}

}  // namespace anyrig
