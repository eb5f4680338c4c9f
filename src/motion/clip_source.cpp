#include "motion/clip_source.hpp"

#include "core/error.hpp"
#include "rig/bvh.hpp"

namespace anyrig {

int resampled_frames(int frames, double frame_time, double fps) {
  // resample() itself, on a motion of no channels: only the frame count is computed.
  Motion m;
  m.frames = frames;
  m.channels = 0;
  m.frame_time = frame_time;
  return resample(Skeleton{}, m, fps).frames;
}

ClipRig VectorClipSource::rig(int i) const {
  const Clip& c = clips_[i];
  return ClipRig{c.source, c.skeleton, c.reference, c.frames};
}

FileClipSource::FileClipSource(std::vector<std::string> paths, ClipOptions options)
    : paths_(std::move(paths)), options_(options) {
  options_.check();
}

ClipRig FileClipSource::rig(int i) const {
  const BvhFile f = read_bvh(paths_[i]);
  ClipRig out;
  out.source = f.source;
  out.skeleton = f.skeleton;
  out.reference = reference_pose(f.skeleton, &f.motion, f.source, options_.reference);
  check_clip_frames(f.source, f.motion.frames);
  out.frames = resampled_frames(f.motion.frames, f.motion.frame_time, options_.fps);
  return out;
}

const Clip& FileClipSource::clip(int i, Clip& storage) const {
  storage = prepare_clip(read_bvh(paths_[i]), options_);
  return storage;
}

}  // namespace anyrig
