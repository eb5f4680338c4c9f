// Streaming training: clips come from a source one at a time instead of a vector held in
// memory, so a training set far larger than memory (100k procedural clips: 3.1 million joints,
// 9 GB of curves) trains in two passes. Pass 1 reads only the rigs (skeleton, reference pose,
// frame count): the rig features of every joint, the Standardiser and k-means. Pass 2
// prepares each clip, labels its joints and adds them into per-cluster sums G = sum x x^T,
// B = sum x y^T, sum y^2 and a row count, which are then divided by the rows: exactly the
// ClusterGram that cluster_grams() makes, so gradient descent, the exact solve and
// everything after them are those of train_model(). The sums are also what a run split over
// several machines would add together. See docs/SCALING.md.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "clip.hpp"
#include "model.hpp"

namespace anyrig {

/// What pass 1 needs of a clip: everything of a prepared Clip but its curves.
struct ClipRig {
  std::string source;   ///< as Clip::source
  Skeleton skeleton;
  Reference reference;  ///< equal to prepare_clip()'s
  int frames = 0;       ///< frames after resampling, equal to prepare_clip()'s
};

/// Clips on demand. Both functions may be called from several threads at once, for
/// different or equal indices, and must give the same result on every call.
class ClipSource {
 public:
  virtual ~ClipSource() = default;
  virtual int count() const = 0;
  /// The rig of clip i, cheaply (no motion where the source can avoid it). Throws what
  /// prepare_clip would for a clip it cannot use.
  virtual ClipRig rig(int i) const = 0;
  /// The prepared clip i. Returns either `storage` (filled) or a clip the source holds.
  virtual const Clip& clip(int i, Clip& storage) const = 0;
};

/// Clips already in memory (what train_model() trains on). Holds a reference to `clips`.
class VectorClipSource : public ClipSource {
 public:
  explicit VectorClipSource(const std::vector<Clip>& clips) : clips_(clips) {}
  int count() const override { return static_cast<int>(clips_.size()); }
  ClipRig rig(int i) const override;
  const Clip& clip(int i, Clip& storage) const override { return clips_[i]; }

 private:
  const std::vector<Clip>& clips_;
};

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

/// BVH files, read twice (once per pass) and never held all at once.
class FileClipSource : public ClipSource {
 public:
  FileClipSource(std::vector<std::string> paths, ClipOptions options = {});
  int count() const override { return static_cast<int>(paths_.size()); }
  ClipRig rig(int i) const override;
  const Clip& clip(int i, Clip& storage) const override;

 private:
  std::vector<std::string> paths_;
  ClipOptions options_;
};

/// Frames after resampling a motion of `frames` frames at 1 / frame_time fps to `fps`: the
/// count resample() gives.
int resampled_frames(int frames, double frame_time, double fps);

/// Trains from a source in two passes (above); the same model as train_model() on the same
/// clips, up to the order of floating-point sums (~1e-15 relative), on any thread count.
/// Curve features (FeatureSet::curve) are handled, but need every joint's 3T translation
/// curve in memory for the clustering (an extra pass over the clips; 3.1 million joints at
/// T = 120: 9 GB), which is what streaming otherwise avoids. Pass 2 runs on
/// options.threads threads (0: ANYRIG_CPU_THREADS where set, else the hardware's).
/// `report->seconds` gets "rigs", "curves" (with curve features), "kmeans", "grams",
/// "gradient_descent" and "exact_solve".
Model train_model_streaming(const ClipSource& source, const TrainOptions& options, Compute& compute,
                            TrainReport* report = nullptr, const Progress& progress = {});

}  // namespace anyrig
