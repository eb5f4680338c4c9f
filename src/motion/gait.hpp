// Gait: foot contacts and gait cycles of a normalised clip (the stage between clips and joint
// tables when training on aligned cycles). A cycle runs from one left-foot contact to the
// next, is turned to head +Z from the origin, and is time-normalised to T frames with phase 0
// at the left foot's contact, so that the regression averages aligned steps instead of
// cancelling the swing of walks whose phases differ.
#pragma once
#include <algorithm>
#include <vector>

#include "motion/clip.hpp"
#include "rig/limbs.hpp"

namespace anyrig {

struct GaitOptions {
  double contact_height = 0.04;  ///< foot within this (heights) of its lowest level ...
  double contact_speed = 0.35;   ///< ... and moving slower than this (heights per second)
  int min_contact_frames = 3;    ///< shorter contact runs are noise
  double min_swing_seconds = 0.2;  ///< shorter lifts belong to the stance around them
  double min_cycle_seconds = 0.6, max_cycle_seconds = 1.8;
  double min_stride = 0.25;      ///< root travel over a cycle, in heights (standing is not walking)
  double max_turn_degrees = 25;  ///< heading change within a cycle (straight walking only)
  void check() const;            ///< throws std::invalid_argument
};

/// A foot's lowest joint at a frame: of the ball and the ankle of `foot` (foot_points() of the
/// clip's rig), the lower. The rule of "where the foot is" of foot_contacts,
/// foot_lift, foot_skate_cm_per_s, penetration_cm and the walk figures.
int lowest_foot_joint(const Clip& c, const FootPoints& foot, int frame);
/// Height range of foot `foot`'s lowest joint (lowest_foot_joint) over
/// the clip, in heights: 98th minus 2nd percentile, i.e. how high the swing foot rises above
/// its stance level (its clearance). Throws std::invalid_argument for a clip of no frames or no
/// such foot.
double foot_lift(const Clip& walk, int foot);
/// Forward (Z: the walking direction of a cycle or a generated walk) range of arm tip `arm`
/// (the hand; 0 left, 1 right) relative to the hub over the clip, in heights: 98th minus 2nd
/// percentile (the arm swing, peak to peak). Throws std::invalid_argument for a clip of no
/// frames or no such arm.
double arm_swing(const Clip& walk, int arm);
/// Per frame, how far arm tip `arm` is ahead of the hub along Z, in heights: the curve whose
/// range arm_swing() is. Throws as arm_swing().
std::vector<double> hand_ahead(const Clip& walk, int arm);

/// Per frame, whether each foot (left, then right, as find_layout orders the legs) is planted.
struct FootContacts {
  std::vector<std::vector<bool>> planted;  ///< [foot][frame]
  std::vector<std::vector<int>> strikes;   ///< [foot] frames where a contact begins
  std::vector<std::vector<double>> height; ///< [foot][frame] height of the foot's lowest point
};
FootContacts foot_contacts(const Clip& clip, const GaitOptions& options);

/// One gait cycle of a clip: frames [start, end) of the source clip (end: the next contact).
struct GaitCycle {
  int start = 0, end = 0;
  double stride = 0;       ///< root travel, heights
  double seconds = 0;      ///< duration
  double turn_degrees = 0; ///< heading change between its two halves
  /// The contact events inside the cycle as phases in (0, 1), in the order a walk has them:
  /// the right foot's toe-off, the right foot's strike, the left foot's toe-off. Empty where
  /// the contacts do not give all three in that order.
  std::vector<double> events;
};

/// Events of a walk's cycle: right toe-off, right strike, left toe-off (GaitCycle::events).
constexpr int kCycleEvents = 3;

/// The straight walking cycles of a clip (left contact to left contact), in time order.
std::vector<GaitCycle> find_cycles(const Clip& clip, const GaitOptions& options);

/// A cycle as a clip of exactly `frames` frames: time-normalised (frame t at phase t/frames),
/// hub (find_layout) starting at x = z = 0 and the cycle's travel pointing +Z. Its source reads
/// "FILE#cycleN".
/// With `phases` (kCycleEvents increasing phases in (0, 1)) and a cycle that has its events,
/// the cycle is time-warped piecewise linearly so that its events fall at those phases: every
/// cycle cut onto the same phases has its toe-offs and strikes at the same frames, so an
/// average over cycles keeps the peaks of the swing instead of smearing them.
Clip cycle_clip(const Clip& clip, const GaitCycle& cycle, int frames, int index,
                const std::vector<double>* phases = nullptr);

/// Source frame of `cycle` at frame t of the cycle cut to T frames (cycle_clip's time map).
double cycle_source_frame(const GaitCycle& cycle, int t, int T, const std::vector<double>* phases = nullptr);

/// Mean events of the cycles that have them (kCycleEvents phases); empty when none has.
std::vector<double> mean_events(const std::vector<GaitCycle>& cycles);

}  // namespace anyrig

namespace anyrig {

/// Every straight walking cycle of every clip as a clip of `frames` frames (see cycle_clip),
/// in clip order; clips without one are left out and named in `skipped` when given;
/// `seconds` (when given) receives each cycle's duration.
std::vector<Clip> walking_cycles(const std::vector<Clip>& clips, int frames, const GaitOptions& options,
                                 std::vector<std::string>* skipped = nullptr, std::vector<double>* seconds = nullptr);

/// walking_cycles() with every cycle time-warped onto common event phases (cycle_clip):
/// `phases` where given and not empty, else the mean events of these cycles (mean_events),
/// which `phases` then receives.
/// `cut` (when given) receives the GaitCycle of each clip returned.
std::vector<Clip> phase_aligned_cycles(const std::vector<Clip>& clips, int frames, const GaitOptions& options,
                                       std::vector<double>* phases, std::vector<std::string>* skipped = nullptr,
                                       std::vector<double>* seconds = nullptr, std::vector<GaitCycle>* cut = nullptr);

}  // namespace anyrig

namespace anyrig {

/// The stance schedule of a set of walks: for each foot (left, right) and each of `frames`
/// phases of the cycle (phase 0: the left foot's contact), the share of the straight walking
/// cycles of `clips` in which that foot is planted. 2 x frames values, left foot first; empty
/// when there is no cycle.
/// With `phases`, each cycle's phases are those of cycle_clip's warp onto them.
std::vector<double> stance_schedule(const std::vector<Clip>& clips, int frames, const GaitOptions& options,
                                    const std::vector<double>* phases = nullptr);

/// How planted a foot counts at a share of stance_schedule(): 0 at 0.25 or less (swing), 1 at
/// 0.75 or more (stance), linear between.
inline double stance_weight(double share) { return std::clamp((share - 0.25) / 0.5, 0.0, 1.0); }

}  // namespace anyrig

namespace anyrig {

/// The paper's own future-work idea (alignment by cross-correlation against a reference clip):
/// the lag, in frames from 0 to clip.frames - frames, at which `clip`'s stride signal (left leg
/// tip's forward position minus the right's, in heights: rig-independent and carrying which foot
/// leads) best matches the first `frames` frames of `reference`'s, by normalised
/// cross-correlation. Throws std::invalid_argument when either clip is shorter than `frames`.
int xcorr_lag(const Clip& reference, const Clip& clip, int frames);

/// Room left for the lag of xcorr_frames(): about one gait cycle.
constexpr double kXcorrLagSeconds = 1.2;

/// The default window of cross-correlation alignment: the shortest clip less kXcorrLagSeconds
/// at `fps`, so that every clip has a cycle's worth of lags to choose from. Throws InputError
/// where that leaves fewer than two frames.
int xcorr_frames(const std::vector<Clip>& clips, double fps);

/// Each clip's `frames` frames from its best lag against `reference` (xcorr_lag), the hub
/// moved back to x = z = 0 at the window's first frame.
std::vector<Clip> xcorr_aligned(const std::vector<Clip>& clips, const Clip& reference, int frames);

}  // namespace anyrig
