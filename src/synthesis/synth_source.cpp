#include "synthesis/synth_source.hpp"

#include "synthesis/synth.hpp"

namespace anyrig {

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
  // prepare_clip looks at the motion's first frame only where the reference wants it;
  // procedural rigs never need it, but where one did, take the clip's own.
  out.rig = make_rig(std::move(r.skeleton), nullptr, out.source, options_.reference);
  if (out.rig.reference.wants_motion) {
    const SynthClip c = synth_clip(seed_, i, seconds_);
    out.rig = make_rig(c.bvh.skeleton, &c.bvh.motion, out.source, options_.reference);
  }
  check_clip_frames(out.source, r.frames);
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

}  // namespace anyrig
