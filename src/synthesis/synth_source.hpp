// The procedural walk set as a clip source (motion/clip_source.hpp): the embedded default
// streamed into training clip by clip, never written to disk.
#pragma once
#include <cstdint>

#include "motion/clip_source.hpp"

namespace anyrig {

/// The procedural set synth_clips({count, seed, seconds}) generated in memory, clip by clip:
/// rig() draws the rig alone (synth_rig), clip() the walk and prepares it; the walk is made
/// only at the frames resampling to options.fps keeps, and prepared straight from its poses
/// (synth_prepared_clip): prepare_clip(synth_clip(...).bvh) up to the 1e-6 quantisation of
/// the channel values it skips (positions ~1e-8 relative, rotation targets ~1e-6 degrees;
/// docs/SCALING.md). Where that path does not apply, prepare_clip(synth_clip_resampled(...)),
/// which is prepare_clip(synth_clip(...).bvh) byte for byte.
class SynthClipSource : public ClipSource {
 public:
  /// Throws std::invalid_argument as SynthParams::check() does.
  SynthClipSource(int count, std::uint64_t seed, double seconds = 4.0, ClipOptions options = {});
  int count() const override { return count_; }
  ClipRig rig(int i) const override;
  const Clip& clip(int i, Clip& storage) const override;

 private:
  int count_;
  std::uint64_t seed_;
  double seconds_;
  ClipOptions options_;
};

}  // namespace anyrig
