#include "stream.hpp"

#include "bvh.hpp"
#include "error.hpp"
#include "synth.hpp"

namespace anyrig {

namespace {

// prepare_clip's refusal of a clip without a walk, word for word.
void check_frames(const std::string& source, int frames) {
  if (frames < 2)
    throw InputError(source, 0, "the clip has " + std::to_string(frames) +
                                    " frame(s) of motion; training needs a walk");
}

}  // namespace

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

SynthClipSource::SynthClipSource(int count, std::uint64_t seed, double seconds, ClipOptions options)
    : count_(count), seed_(seed), seconds_(seconds), options_(options) {
  SynthParams p;
  p.rigs = count;
  p.seed = seed;
  p.seconds = seconds;
  p.check();
  options_.check();
}

ClipRig SynthClipSource::rig(int i) const {
  SynthRig r = synth_rig(seed_, i, seconds_);
  ClipRig out;
  out.source = r.name;
  out.skeleton = std::move(r.skeleton);
  // prepare_clip looks at the motion's first frame only where the reference wants it;
  // procedural rigs never need it, but where one did, take the clip's own.
  out.reference = reference_pose(out.skeleton, nullptr, out.source, options_.reference);
  if (out.reference.wants_motion) {
    const SynthClip c = synth_clip(seed_, i, seconds_);
    out.reference = reference_pose(c.bvh.skeleton, &c.bvh.motion, out.source, options_.reference);
  }
  check_frames(out.source, r.frames);
  out.frames = resampled_frames(r.frames, r.frame_time, options_.fps);
  return out;
}

const Clip& SynthClipSource::clip(int i, Clip& storage) const {
  // The rig's 60 or 120 fps reach the training rate by dropping frames: only the frames kept
  // are made, and straight into the clip (synth_prepared_clip: prepare_clip(synth_clip(...))
  // up to the channels' quantisation); else the channel values (synth_clip_resampled: the same
  // prepared clip).
  if (synth_prepared_clip(seed_, i, seconds_, options_, storage)) return storage;
  storage = prepare_clip(synth_clip_resampled(seed_, i, seconds_, options_.fps).bvh, options_);
  return storage;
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
  check_frames(f.source, f.motion.frames);
  out.frames = resampled_frames(f.motion.frames, f.motion.frame_time, options_.fps);
  return out;
}

const Clip& FileClipSource::clip(int i, Clip& storage) const {
  storage = prepare_clip(read_bvh(paths_[i]), options_);
  return storage;
}

}  // namespace anyrig
