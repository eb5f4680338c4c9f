// Pictures of a generated walk beside the rig's own walk: a side-view strip of one gait cycle
// (real and generated skeletons at the same phases), the height of each foot over two cycles
// and each hand's travel along the walk over one. `anyrig generate --plots DIR` writes them for a rig that came with a walk.
#pragma once
#include <string>
#include <vector>

#include "compute/compute.hpp"
#include "evaluation/quality.hpp"
#include "motion/clip.hpp"
#include "motion/gait.hpp"

namespace anyrig {

/// A clip's positions time-normalised to `T` frames (frame t at phase t/T) in the joints x 6T
/// layout of the figures (translation channels; rotation channels zero).
RowMatrix phase_curves(const Clip& clip, int T);

/// The height of each foot's lowest point (lowest_foot_joint) over frames [first, first +
/// count) of a clip, in cm for a body of options.body_cm; one series per leg.
std::vector<std::vector<double>> foot_heights(const Clip& clip, int first, int count, const QualityOptions& options);

/// Each hand's (arm tip's) place along the walking direction (+Z) relative to the hub over
/// the clip, in cm for a body of options.body_cm (arm_swing()'s curve); one series per arm.
std::vector<std::vector<double>> hand_travel(const Clip& clip, const QualityOptions& options);

/// What the figures show.
struct WalkFigures {
  std::string dir;       ///< folder to write into (made where missing)
  std::string stem;      ///< file names: STEM_strip.png, STEM_feet.png and STEM_arms.png
  std::string subtitle;  ///< second heading line of each
  QualityOptions quality;  ///< body height of the foot-height axis
};

/// Writes the figures: `truth` is the rig's own walk (prepared), `cycles` its straight walking
/// cycles (the first one is drawn), `one` and `two` the generated walk as clips of one and two
/// cycles. The arms' figure is left out on a rig without two arms. Returns the paths written.
/// Throws InputError when a file cannot be written.
std::vector<std::string> write_walk_figures(const WalkFigures& figures, const Clip& truth,
                                            const std::vector<GaitCycle>& cycles, const Clip& one, const Clip& two);

}  // namespace anyrig
