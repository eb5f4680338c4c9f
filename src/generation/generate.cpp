#include "generation/generate.hpp"

#include "core/limits.hpp"
#include "learning/walk_targets.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "core/error.hpp"

namespace anyrig {

void GenerateOptions::check() const {
  if (frames < 0) throw std::invalid_argument("--frames must be positive");
  limits::check_motion_size(frames, 0, "--frames");
}

Motion curves_to_motion(const Rig& r, const RowMatrix& curves, int T, double fps,
                        const GenerateOptions& options) {
  const Skeleton& rig = r.skeleton;
  const Reference& ref = r.reference;
  options.check();
  if (curves.rows() != rig.size() || curves.cols() != kChannels * T)
    throw std::invalid_argument("curves_to_motion: curves do not match the rig and T");
  const int frames = options.frames > 0 ? options.frames : T;
  limits::check_motion_size(frames, rig.channel_count(), "--frames " + std::to_string(frames));
  Motion m;
  m.frames = frames;
  m.channels = rig.channel_count();
  m.frame_time = 1.0 / fps;
  m.values.assign(static_cast<std::size_t>(frames) * m.channels, 0.0);
  auto at = [&](int j, int channel, int t) { return curves(j, target_index(channel, t, T)); };
  // Root travel per repetition of the T-frame cycle, for frames beyond T.
  Vec3 per_cycle = Vec3::Zero();
  if (T >= 2)
    for (int a : {0, 2}) per_cycle[a] = at(0, a, T - 1) - at(0, a, 0) + (at(0, a, T - 1) - at(0, a, T - 2));
  std::vector<double> prev(m.channels, 0.0);
  for (int f = 0; f < frames; ++f) {
    const int t = f % T;
    const int cycle = f / T;
    double* out = m.frame(f);
    for (int j = 0; j < rig.size(); ++j) {
      const Joint& joint = rig.joints[j];
      if (joint.channels.empty()) continue;
      // position channels: the root travels, the others keep their OFFSET
      Vec3 pos = joint.offset;
      if (j == 0) {
        for (int a = 0; a < 3; ++a) pos[a] = (at(0, a, t) - at(0, a, 0) * (a != 1)) / ref.scale;
        pos += cycle * per_cycle / ref.scale;
      }
      if (joint.rotation_channel_count() > 0) {
        const double e[3] = {at(j, 3, t), at(j, 4, t), at(j, 5, t)};
        Mat3 R = euler_to_matrix(e, canonical_order());
        if (j == 0) R = R * ref.orient;
        set_local_rotation(joint, R, out, f > 0 ? prev.data() : nullptr);
      }
      for (std::size_t c = 0; c < joint.channels.size(); ++c) {
        const ChannelType ch = joint.channels[c];
        if (is_position(ch)) out[joint.first_channel + c] = pos[channel_axis(ch)];
      }
    }
    std::copy_n(out, m.channels, prev.begin());
  }
  return m;
}

std::vector<Vec3> predicted_positions(const RowMatrix& curves, int T) {
  const int n = static_cast<int>(curves.rows());
  if (curves.cols() != kChannels * T) throw std::invalid_argument("predicted_positions: curves do not match T");
  std::vector<Vec3> p(static_cast<std::size_t>(T) * n);
  for (int t = 0; t < T; ++t)
    for (int j = 0; j < n; ++j)
      for (int a = 0; a < 3; ++a) p[static_cast<std::size_t>(t) * n + j][a] = curves(j, target_index(a, t, T));
  return p;
}

std::vector<Vec3> walk_positions(const Model& model, const Rig& rig, const RowMatrix& curves) {
  std::vector<Vec3> positions = predicted_positions(curves, model.frames);
  from_parent_relative(rig, positions, model.frames, model.hub_path);
  return positions;
}

WalkOptions walk_options_for(const Model& model, WalkOptions options) {
  if (options.fps == 0) options.fps = model.clip.fps;
  if (options.cycle_seconds == 0) options.cycle_seconds = model.cycle_seconds;
  if (options.stance.empty()) options.stance = model.stance;
  if (options.foot_clearance == 0) options.foot_clearance = model.foot_clearance;
  if (options.arm_swing == 0) options.arm_swing = model.arm_swing;
  return options;
}

void Pace::check() const {
  if (!(speed >= 0) || !std::isfinite(speed)) throw std::invalid_argument("--speed must be a positive number of m/s");
  if (!(cadence >= 0) || !std::isfinite(cadence))
    throw std::invalid_argument("--cadence must be a positive number of steps per minute");
}

namespace {

std::string two(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

// The pose's speed (heights per second) and the cycle's duration (0: from the stride) for a
// pace, checked against the training walks' range.
struct PacePlan {
  double pose_speed = 0, cycle_seconds = 0;
};
PacePlan plan_pace(const WalkPace& p, const Pace& pace) {
  if (!p.known())
    throw InputError("--speed and --cadence need a walk model that knows its training walks' pace; train it again");
  auto speed_range = [&] {
    return "the training walks' " + two(p.min * kBodyMetres) + " to " + two(p.max * kBodyMetres) + " m/s";
  };
  auto check_speed = [&](double v, const std::string& what) {
    if (v < p.min || v > p.max) throw InputError(what + " is outside " + speed_range() + " (for a 1.70 m body)");
  };
  PacePlan plan;
  if (pace.cadence > 0) {
    if (pace.cadence < p.cadence_min || pace.cadence > p.cadence_max)
      throw InputError("--cadence " + two(pace.cadence) + " steps/min is outside the training walks' " +
                       two(p.cadence_min) + " to " + two(p.cadence_max) + " steps/min");
    plan.cycle_seconds = 120.0 / pace.cadence;
  }
  if (pace.speed > 0) {
    const double v = pace.speed / kBodyMetres;
    check_speed(v, "--speed " + two(pace.speed) + " m/s");
    plan.pose_speed = v;
    if (pace.cadence > 0) {
      // the speed whose learned stride, v * 120 / (a + b v), is the one this pace needs
      const double stride = v * plan.cycle_seconds;
      const double d = 120.0 - stride * p.cadence_b;
      plan.pose_speed = d > 0 ? stride * p.cadence_a / d : -1;
      check_speed(plan.pose_speed, "--speed " + two(pace.speed) + " m/s at --cadence " + two(pace.cadence) +
                                       " steps/min (the stride of a " + two(std::max(plan.pose_speed, 0.0) * kBodyMetres) +
                                       " m/s walk)");
    }
  } else {
    plan.pose_speed = std::abs(p.cadence_b) > 1e-9 ? (pace.cadence - p.cadence_a) / p.cadence_b : p.mean;
    plan.pose_speed = std::clamp(plan.pose_speed, p.min, p.max);
  }
  return plan;
}

// Hub travel over one cycle of a walk of at least two cycles, in heights.
double cycle_stride(const Rig& rig, const Motion& m, int per) {
  Pose a, b;
  forward_kinematics(rig.skeleton, m.frame(0), a);
  forward_kinematics(rig.skeleton, m.frame(per), b);
  Vec3 d = b.position[rig.layout.hub] - a.position[rig.layout.hub];
  d.y() = 0;
  return d.norm() * rig.reference.scale;
}

constexpr int kPaceSteps = 6;             ///< secant steps at most on the pose's speed for a stride
constexpr double kPaceTolerance = 0.005;  ///< a stride within this share of the one wanted is it

}  // namespace

Motion generate_walk(const Model& model, const Rig& rig, const WalkOptions& options, const Pace& pace,
                     PaceResult* result) {
  if (model.method != Method::walk) throw std::invalid_argument("generate_walk needs a model trained with the walk method");
  pace.check();
  WalkOptions o = walk_options_for(model, options);
  if (!pace.asked()) {
    const RowMatrix curves = predict_curves(model, rig);
    const Motion m = solve_walk(rig, walk_positions(model, rig, curves), model.frames, o);
    if (result) {
      WalkOptions two_cycles = o;
      two_cycles.cycles = 2, two_cycles.frames = 0, two_cycles.in_place = false;
      result->stride = cycle_stride(rig, solve_walk(rig, walk_positions(model, rig, curves), model.frames, two_cycles),
                                    two_cycles.cycle_frames());
      result->cadence = cadence_of(o.cycle_seconds);
      result->speed = result->stride / o.cycle_seconds * kBodyMetres;
      result->pose_speed = model.pace.mean;
    }
    return m;
  }
  const PacePlan plan = plan_pace(model.pace, pace);
  const WalkPace& law = model.pace;
  // The stride a pose plants, over two cycles (a cycle's travel does not depend on its
  // duration beyond the resampling).
  WalkOptions probe = o;
  probe.cycles = 2, probe.frames = 0, probe.in_place = false;
  probe.cycle_seconds = plan.cycle_seconds > 0 ? plan.cycle_seconds
                                               : 120.0 / (law.cadence_a + law.cadence_b * plan.pose_speed);
  probe.check();
  auto pose_at = [&](double v) { return walk_positions(model, rig, predict_at_speed(model, rig, v)); };
  auto stride_of = [&](const std::vector<Vec3>& p) {
    return cycle_stride(rig, solve_walk(rig, p, model.frames, probe), probe.cycle_frames());
  };
  double pose_speed = plan.pose_speed;
  std::vector<Vec3> positions = pose_at(pose_speed);
  double stride = stride_of(positions);
  // The pose's stride follows its speed less steeply than the training walks' strides do (an
  // average again): move the pose's speed until it plants the stride the learned cadence line
  // gives the pace, within the training walks' speeds (beyond them the poses are no walk's).
  // The stride is not a line in the pose's speed (it bends, and flattens where the legs reach
  // their length): secant steps, each through the last two tried, up to kPaceSteps, the
  // nearest kept.
  const double want = (pace.speed > 0 ? pace.speed / kBodyMetres : plan.pose_speed) * probe.cycle_seconds;
  const double span = law.max - law.min, dv = 0.25 * span;
  if (span > 0) {
    const double lo = law.min, hi = law.max;
    double v0 = pose_speed + (pose_speed + dv <= law.max ? dv : -dv), s0 = stride_of(pose_at(v0));
    double v1 = pose_speed, s1 = stride;
    for (int step = 0; step < kPaceSteps && std::abs(s1 - want) > kPaceTolerance * want; ++step) {
      const double per_speed = (s1 - s0) / (v1 - v0);
      if (!(per_speed > 1e-6)) break;
      const double v2 = std::clamp(v1 + (want - s1) / per_speed, lo, hi);
      if (v2 == v1) break;  // at a limit of the range
      std::vector<Vec3> p2 = pose_at(v2);
      const double s2 = stride_of(p2);
      if (std::abs(s2 - want) < std::abs(stride - want)) pose_speed = v2, positions = std::move(p2), stride = s2;
      v0 = v1, s0 = s1, v1 = v2, s1 = s2;
    }
  }
  o.cycle_seconds = plan.cycle_seconds > 0 ? plan.cycle_seconds : stride / (pace.speed / kBodyMetres);
  // the peaks of a walk at the speed it goes (not the pose's, which is moved to plant the stride)
  const double speed = stride / o.cycle_seconds;
  if (options.foot_clearance == 0) o.foot_clearance = foot_clearance_at(model, speed);
  if (options.arm_swing == 0) o.arm_swing = arm_swing_at(model, speed);
  o.check();
  if (result) {
    result->stride = stride;
    result->cadence = cadence_of(o.cycle_seconds);
    result->speed = stride / o.cycle_seconds * kBodyMetres;
    result->pose_speed = pose_speed;
  }
  return solve_walk(rig, positions, model.frames, o);
}

Motion generate_motion(const Model& model, const Rig& rig, const GenerateOptions& options) {
  const RowMatrix curves = predict_curves(model, rig);
  return curves_to_motion(rig, curves, model.frames, model.clip.fps, options);
}

}  // namespace anyrig
