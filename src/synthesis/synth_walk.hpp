// A clip's walk (internal to src/synthesis): its design drawn from (seed, index), and its poses
// frame by frame with the root on the ground and travelling. Both outputs are made from
// walk_poses(): the BVH's channel values (synth.cpp) and the prepared clip (synth_prepared.cpp).
#pragma once
#include <cmath>
#include <cstdint>
#include <string>

#include "synthesis/synth_travel.hpp"

namespace anyrig::synth {

/// Throws std::invalid_argument for a negative index or a length SynthParams::check() refuses.
void check_draw(int index, double seconds);

/// The design of clip `index` of the set drawn from `seed`: the rig, and with `gait` the walk
/// after it (the rig's draws come first, so the rig is the same either way).
Design draw_design(std::uint64_t seed, int index, bool gait);

/// "synth_s<seed>_<index, 3 digits>".
std::string clip_name(std::uint64_t seed, int index);

/// The motion's frames at the rig's own rate: round(seconds x fps), at least 1.
int frame_count(const Design& d, double seconds);

/// The walk's poses at frames 0, step, 2 step, ... (of the rig's rate), `kept` of them: for each,
/// gait_pose() into `pose` and emit(k, root), the root's translation (before quantising).
template <class Emit>
void walk_poses(const Design& d, const Travel& travel, int kept, int step, PoseOut& pose, Emit&& emit) {
  const double dt = 1.0 / d.fps;
  const double h = d.heading_deg * kPi / 180;
  const Vec3 fwd(std::sin(h), 0, std::cos(h)), left(std::cos(h), 0, -std::sin(h));
  const Feet feet = foot_points(d);
  for (int k = 0; k < kept; ++k) {
    const int f = k * step;  // the frame at the rig's rate
    const double t = f * dt;
    const double cyc = d.phase0 + d.cadence * t;
    const double p = d.left_first ? cyc : cyc + 0.5;
    gait_pose(d, p - std::floor(p), d.heading_deg, pose);
    const double ground = -root_height(feet, pose, p - std::floor(p), 0.003 * d.height_m * d.units);
    const double sway = d.sway * d.units * std::sin(kTwoPi * (p - 0.05));
    const double p_start = d.left_first ? d.phase0 : d.phase0 + 0.5;
    Vec3 root = d.start + fwd * (travel.at(p) - travel.at(p_start)) + left * sway;
    root.y() = -ground;
    emit(k, root);
  }
}

}  // namespace anyrig::synth
