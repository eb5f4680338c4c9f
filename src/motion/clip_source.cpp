#include "motion/clip_source.hpp"

#include "core/error.hpp"
#include "rig/gltf.hpp"

namespace anyrig {

ClipRig VectorClipSource::rig(int i) const {
  const Clip& c = clips_[i];
  return ClipRig{c.source, c.rig, c.frames};
}

FileClipSource::FileClipSource(std::vector<std::string> paths, ClipOptions options)
    : paths_(std::move(paths)), options_(options) {
  options_.check();
}

ClipRig FileClipSource::rig(int i) const {
  const BvhFile f = read_rig_file(paths_[i]);
  ClipRig out;
  out.source = f.source;
  out.rig = make_rig(f.skeleton, &f.motion, f.source, options_.reference, options_.body_map.get());
  check_clip_frames(f.source, f.motion.frames);
  out.frames = resampled_frames(f.motion.frames, f.motion.frame_time, options_.fps);
  return out;
}

const Clip& FileClipSource::clip(int i, Clip& storage) const {
  storage = prepare_clip(read_rig_file(paths_[i]), options_);
  return storage;
}

}  // namespace anyrig
