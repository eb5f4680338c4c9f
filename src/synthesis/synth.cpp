// Procedural humanoid rigs with a walk, the project's embedded default data (docs/SYNTH.md):
// the public interface and the BVH output. A clip is drawn in two steps, a rig (synth_rig.cpp)
// and a gait (synth_gait.cpp); its stride is calibrated (synth_travel.cpp), and the walk's poses
// (synth_walk.hpp) are written as channel values here: every joint's local rotation decomposed
// into its declared channel order. The prepared clips of the streaming source are made from the
// same poses in synth_prepared.cpp.
#include "synthesis/synth.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <system_error>

#include "core/error.hpp"
#include "motion/clip.hpp"
#include "motion/resample.hpp"
#include "rig/bvh.hpp"
#include "rig/kinematics.hpp"
#include "synthesis/synth_rig.hpp"
#include "synthesis/synth_walk.hpp"

namespace anyrig {

void SynthParams::check() const {
  if (rigs < 1) throw std::invalid_argument("synth: rigs must be at least 1 (got " + std::to_string(rigs) + ")");
  if (!(seconds > 0.0) || !std::isfinite(seconds))
    throw std::invalid_argument("synth: seconds must be a positive number (got " + std::to_string(seconds) + ")");
}

SynthRig synth_rig(std::uint64_t seed, int index, double seconds) {
  synth::check_draw(index, seconds);
  // The rig is drawn first from the clip's generator; nothing after it changes the hierarchy.
  synth::Design d = synth::draw_design(seed, index, false);
  SynthRig rig;
  rig.name = synth::clip_name(seed, index);
  rig.skeleton = synth::build_skeleton(d);
  rig.frame_time = 1.0 / d.fps;
  rig.frames = synth::frame_count(d, seconds);
  return rig;
}

namespace {

int channel_count(const Skeleton& sk) {
  if (sk.joints.empty()) return 0;
  const Joint& last = sk.joints.back();
  return last.first_channel + static_cast<int>(last.channels.size());
}

/// The channel values of the walk's frames 0, step, 2 step, ... into m (m.frames of them): the
/// root's translation, the OFFSET in a 6-channel joint's position channels, and each joint's
/// rotation in its own channel order, unwrapped against the frame before; all quantised.
void write_channels(const synth::Design& d, const Skeleton& sk, const synth::Travel& travel, int step, Motion& m) {
  std::vector<double> prev(d.parts.size() * 3, 0.0);
  synth::PoseOut pose;
  synth::walk_poses(d, travel, m.frames, step, pose, [&](int k, const Vec3& root) {
    double* row = m.frame(k);
    for (std::size_t j = 0; j < d.parts.size(); ++j) {
      const Joint& jt = sk.joints[j];
      double* out = row + jt.first_channel;
      if (j == 0) {
        for (int c = 0; c < 3; ++c) *out++ = synth::quantise(root[c]);
      } else if (d.parts[j].six) {
        for (int c = 0; c < 3; ++c) *out++ = jt.offset[c];
      }
      double ang[3];
      matrix_to_euler(pose.local[j], d.parts[j].axes, ang, k > 0 ? &prev[3 * j] : nullptr);
      for (int c = 0; c < 3; ++c) {
        prev[3 * j + c] = ang[c];
        out[c] = synth::quantise(ang[c]);
      }
    }
  });
}

SynthInfo synth_info(const synth::Design& d, const synth::Travel& travel) {
  const double speed = travel.stride() * d.cadence;  // rig units per second
  SynthInfo info;
  info.units_per_metre = d.units;
  info.height_m = d.height_m;
  info.leg_m = d.leg_m;
  info.heading_deg = d.heading_deg;
  info.speed_mps = speed / d.units;
  info.cadence_hz = d.cadence;
  info.stride_m = info.speed_mps / d.cadence;
  return info;
}

/// synth_clip; with fps > 0, its motion as resample(skeleton, motion, fps) gives it, where only
/// the frames resample() keeps are synthesised when it drops frames.
SynthClip synth_walk(std::uint64_t seed, int index, double seconds, double fps) {
  synth::check_draw(index, seconds);
  synth::Design d = synth::draw_design(seed, index, true);
  SynthClip clip;
  clip.name = synth::clip_name(seed, index);
  clip.bvh.source = clip.name;
  Skeleton& sk = clip.bvh.skeleton;
  sk = synth::build_skeleton(d);
  const synth::Travel travel = synth::calibrate_stride(d);
  Motion& m = clip.bvh.motion;
  const double dt = 1.0 / d.fps;
  const int frames = synth::frame_count(d, seconds);
  // Frames 0, step, 2 step, ... of the motion at the rig's own rate (step 1: every frame).
  const int step = fps > 0 ? resample_step(dt, fps) : 1;
  m.frames = step > 0 ? (frames + step - 1) / step : frames;
  m.frame_time = fps > 0 && step > 0 ? 1.0 / fps : dt;
  m.channels = channel_count(sk);
  m.values.assign(static_cast<std::size_t>(m.frames) * m.channels, 0.0);
  write_channels(d, sk, travel, std::max(step, 1), m);
  clip.info = synth_info(d, travel);
  if (fps > 0 && step == 0) m = resample(sk, m, fps);
  return clip;
}

}  // namespace

SynthClip synth_clip(std::uint64_t seed, int index, double seconds) {
  return synth_walk(seed, index, seconds, 0.0);
}

SynthClip synth_clip_resampled(std::uint64_t seed, int index, double seconds, double fps) {
  if (!(fps > 0) || !std::isfinite(fps))
    throw std::invalid_argument("synth: fps must be a positive number (got " + std::to_string(fps) + ")");
  return synth_walk(seed, index, seconds, fps);
}

std::vector<SynthClip> synth_clips(const SynthParams& params) {
  params.check();
  std::vector<SynthClip> clips;
  clips.reserve(static_cast<std::size_t>(params.rigs));
  for (int i = 0; i < params.rigs; ++i) clips.push_back(synth_clip(params.seed, i, params.seconds));
  return clips;
}

std::vector<std::filesystem::path> write_synth(const std::filesystem::path& dir, const SynthParams& params) {
  params.check();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError(dir.string(), 0, "cannot create folder: " + (ec ? ec.message() : std::string("not a folder")));
  std::vector<std::filesystem::path> paths;
  for (int i = 0; i < params.rigs; ++i) {
    const SynthClip clip = synth_clip(params.seed, i, params.seconds);
    const auto path = dir / (clip.name + ".bvh");
    write_bvh(path, clip.bvh.skeleton, clip.bvh.motion);
    paths.push_back(path);
  }
  return paths;
}

}  // namespace anyrig
