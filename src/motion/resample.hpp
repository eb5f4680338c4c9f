// Resampling a motion to the common rate (SPEC step 2): integer ratios drop frames, other
// ratios interpolate (positions linearly, rotations by quaternion slerp).
#pragma once
#include <string>

#include "rig/skeleton.hpp"

namespace anyrig {

/// Channel values resampled to `fps`. Integer ratios drop frames (120 -> 30: every 4th);
/// other ratios interpolate (positions linearly, rotations by quaternion slerp, converted back
/// to each joint's own channel order). A motion of zero frames stays empty.
Motion resample(const Skeleton& skeleton, const Motion& motion, double fps);

/// The frame step resample() takes from a motion at 1 / frame_time fps to `fps` where it drops
/// frames (the ratio of the rates an integer, within 1e-3: 120 -> 30 gives 4, 30 -> 30 gives 1);
/// 0 where it interpolates.
int resample_step(double frame_time, double fps);

/// Frames after resampling a motion of `frames` frames at 1 / frame_time fps to `fps`: the
/// count resample() gives.
int resampled_frames(int frames, double frame_time, double fps);

/// The same count, computed without allocating and in floating point, so that it may exceed
/// any int (a Frame Time of an hour resampled to 1000 fps).
double resampled_count(int frames, double frame_time, double fps);

/// Refuses, with an InputError naming `source`, a motion whose resampling to `fps` would give
/// more than limits::kMaxFrames frames, kMaxMotionValues channel values or (for a rig of
/// `joints` joints; 0: not checked) kMaxPoses poses: checked before anything is allocated.
/// resample() itself refuses more than kMaxFrames frames.
void check_resample(const std::string& source, const Motion& motion, int joints, double fps);

}  // namespace anyrig
