// Clips on demand: a source that hands out prepared clips one at a time (and their rigs alone,
// cheaply) instead of a vector held in memory, so that training can stream a set far larger
// than memory (learning/train.hpp, docs/SCALING.md). Sources for clips in memory and for BVH
// files live here; the procedural one is synthesis/synth_source.hpp.
#pragma once
#include <string>
#include <vector>

#include "motion/clip.hpp"
#include "motion/resample.hpp"

namespace anyrig {

/// What pass 1 needs of a clip: everything of a prepared Clip but its curves.
struct ClipRig {
  std::string source;   ///< as Clip::source
  Rig rig;              ///< equal to prepare_clip()'s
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

}  // namespace anyrig
