// The embedded default data: procedural humanoid rigs, each with a walk, written as BVH.
// Rigs vary in proportions, units, joint count (about 15 to 60: optional extra spine
// segments, neck, head, clavicles, toes, fingers), names, channel orders (ZXY, XYZ, ZYX and
// others), 3- and 6-channel joints, and frame rate (30/60/120); walks vary in speed, stride,
// cadence, phase and heading. Everything is drawn from one seed: the same seed gives the same
// bytes on every run and machine.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rig/skeleton.hpp"

namespace anyrig {
struct Clip;
struct ClipOptions;
}

namespace anyrig {

struct SynthParams {
  int rigs = 40;            ///< number of clips (one rig each)
  std::uint64_t seed = 1;   ///< every random choice comes from this
  double seconds = 4.0;     ///< length of each walk
  /// Throws std::invalid_argument when rigs < 1 or seconds <= 0.
  void check() const;
};

/// What was drawn for a clip, for checks and reports (none of it is needed to use the BVH).
struct SynthInfo {
  double units_per_metre = 1.0;  ///< rig units in one metre: 100 (cm), 1 (m), 39.37 (in), 17.73 (CMU)
  double height_m = 0.0;         ///< rest-pose height (y extent), in metres
  double leg_m = 0.0;            ///< hip joint to ground at rest, in metres
  double heading_deg = 0.0;      ///< walk direction: angle from +Z towards +X (about +Y)
  double speed_mps = 0.0;        ///< forward speed of the root, metres per second
  double cadence_hz = 0.0;       ///< gait cycles (strides) per second
  double stride_m = 0.0;         ///< distance covered in one cycle = speed / cadence
};

struct SynthClip {
  std::string name;  ///< file stem, e.g. "synth_s1_003"
  BvhFile bvh;
  SynthInfo info;
};

/// Clip `index` of the set drawn from `seed` (independent of how many others are drawn).
SynthClip synth_clip(std::uint64_t seed, int index, double seconds = 4.0);

/// synth_clip(seed, index, seconds) with its motion resampled to `fps` (resample()), made
/// cheaply where the rig's rate is an integer multiple of fps (60 or 120 fps to 30): only the
/// frames resample() keeps are synthesised. Every frame's pose is a function of its time
/// alone, so those frames are the full clip's, with one proviso: each Euler angle is unwrapped
/// against the previous frame synthesised, so where an angle turned by more than 180 degrees
/// between two kept frames (not seen in the procedural walks: tests/test_stream.cpp compares
/// 720 clips bit for bit) it would come out 360 degrees from the full clip's. For streaming
/// training (SynthClipSource, where synth_prepared_clip does not apply). Throws
/// std::invalid_argument where fps is not positive.
SynthClip synth_clip_resampled(std::uint64_t seed, int index, double seconds, double fps);

/// The prepared clip of synth_clip(seed, index, seconds) (what prepare_clip(synth_clip(...).bvh,
/// options) gives) made straight from the synthesised poses, for the in-memory streaming
/// source (SynthClipSource): no channel values are quantised and decomposed again; each
/// joint's rotation target comes from the gait's own rotation matrix and each position from
/// the gait's own forward kinematics (the root's translation as written, to 1e-6 rig units).
/// The clip differs from prepare_clip's by the channels' 1e-6 quantisation alone (positions
/// ~1e-8 relative, rotation targets ~1e-5 degrees: measured in tests/test_stream.cpp and
/// docs/SYNTH.md). Fills `clip`, reusing its storage; returns false, with `clip` unspecified,
/// where this path does not apply (the rig's rate is no integer multiple of options.fps, or
/// the reference pose wants the first frame's channel values): use prepare_clip then.
/// Throws what synth_clip and prepare_clip throw.
bool synth_prepared_clip(std::uint64_t seed, int index, double seconds, const ClipOptions& options, Clip& clip);

/// The rig of clip `index` alone, without its walk (for streaming training: every random draw
/// of the rig comes before the walk's, so this is the clip's skeleton bit for bit, at a
/// fraction of the cost). `frames` and `frame_time` describe the motion synth_clip would give.
struct SynthRig {
  std::string name;   ///< as SynthClip::name
  Skeleton skeleton;  ///< equal to synth_clip(seed, index, seconds).bvh.skeleton
  int frames = 0;     ///< motion frames at the rig's own rate
  double frame_time = 1.0 / 30.0;
};
SynthRig synth_rig(std::uint64_t seed, int index, double seconds = 4.0);

/// All clips of a set, in index order.
std::vector<SynthClip> synth_clips(const SynthParams& params);

/// Writes every clip as DIR/NAME.bvh (atomically); returns the paths written.
std::vector<std::filesystem::path> write_synth(const std::filesystem::path& dir,
                                               const SynthParams& params);

}  // namespace anyrig
