#include "learning/walk_targets.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <stdexcept>

#include "core/mean.hpp"
#include "rig/limbs.hpp"

namespace anyrig {

std::vector<Clip> walk_cycles(const std::vector<Clip>& clips, int frames, const GaitOptions& options,
                              std::vector<std::string>* skipped, std::vector<double>* seconds,
                              std::vector<Vec3>* hub_path, std::vector<double>* phases,
                              std::vector<GaitCycle>* cut, WalkPeaks* peaks) {
  std::vector<Clip> cycles = phase_aligned_cycles(clips, frames, options, phases, skipped, seconds, cut);
  to_walk_targets(cycles, hub_path, peaks);
  return cycles;
}

namespace {

struct SubjectPeaks {
  FiniteMean lift, swing;
};

}  // namespace

void to_walk_targets(std::vector<Clip>& cycles, std::vector<Vec3>* hub_path, WalkPeaks* peaks) {
  const int frames = cycles.empty() ? 0 : cycles.front().frames;
  std::vector<Vec3> sum(frames, Vec3::Zero()), one;
  std::map<std::string, SubjectPeaks> by_subject;
  for (Clip& c : cycles) {
    if (c.frames != frames) throw std::invalid_argument("to_walk_targets: cycles of one length");
    if (peaks) {  // before the positions turn parent-relative
      const RigLayout& L = c.rig.layout;
      SubjectPeaks& p = by_subject[c.subject];
      FiniteMean lift, swing;  // this cycle's
      for (int l = 0; l < static_cast<int>(L.leg_tips.size()); ++l) {
        const double y = foot_lift(c, l);
        p.lift.add(y), lift.add(y);
      }
      for (int a = 0; a < static_cast<int>(std::min(L.arm_tips.size(), L.arms.size())); ++a) {
        const double length = arm_length(c.rig, a);
        if (length > 0) {
          const double y = arm_swing(c, a) / length;
          p.swing.add(y), swing.add(y);
        }
      }
      peaks->cycle_clearance.push_back(lift.get());
      peaks->cycle_swing.push_back(swing.get());
    }
    to_parent_relative(c.rig, c.position, c.frames, &one);
    for (int t = 0; t < frames; ++t) sum[t] += one[t];
  }
  if (peaks) {
    FiniteMean lift, swing;  // each subject once, however many cycles it walks
    for (const auto& [subject, p] : by_subject) {
      lift.add(p.lift.get());  // NaN, left out, for a subject with none
      swing.add(p.swing.get());
    }
    peaks->foot_clearance = lift.get(0.0);
    peaks->arm_swing = swing.get(0.0);
  }
  if (hub_path) {
    *hub_path = sum;
    for (Vec3& p : *hub_path) p /= std::max<std::size_t>(cycles.size(), 1);
  }
}

std::vector<double> peak_gains(const Model& model, const std::vector<Clip>& cycles) {
  const int k = model.k(), T = model.frames;
  std::vector<double> own(3 * static_cast<std::size_t>(k), 0.0), predicted(own.size(), 0.0);
  // a joint's swing on axis a about its mean over the cycle, over the bone vector's mean
  // square length: the solve on the rig follows the bones' directions, not their lengths, and
  // an average of bone vectors that turn differently is shorter as well as stiller
  auto swing = [T](const auto& row, int a) {
    double length = 0;
    for (int b = 0; b < 3; ++b) length += row.segment(target_index(b, 0, T), T).squaredNorm();
    const auto curve = row.segment(target_index(a, 0, T), T);
    return length > 1e-24 ? (curve.array() - curve.mean()).square().sum() / length : 0.0;
  };
  Model plain = model;
  plain.peak_gain.clear();
  for (const Clip& c : cycles) {
    std::vector<int> labels;
    const RowMatrix pred = predict_curves(plain, c.rig, &labels);
    const RowMatrix truth = clip_targets(c, T);
    for (int j = 0; j < c.rig.size(); ++j)
      for (int a = 0; a < 3; ++a) {
        const std::size_t i = 3 * static_cast<std::size_t>(labels[j]) + a;
        own[i] += swing(truth.row(j), a);
        predicted[i] += swing(pred.row(j), a);
      }
  }
  std::vector<double> gain(own.size(), 1.0);
  for (std::size_t i = 0; i < gain.size(); ++i)
    if (predicted[i] > 1e-12 * own[i] && predicted[i] > 0)
      gain[i] = std::clamp(std::pow(own[i] / predicted[i], 0.25), 1.0, kMaxPeakGain);
  return gain;
}

namespace {

// The least-squares slope of y on v within groups: each taken about its group's means (pairs
// where y is not finite left out); 0 where the speeds do not vary within any group.
double slope_within(const std::vector<double>& v, const std::vector<double>& y, const std::vector<Clip>& cycles) {
  std::map<std::string, std::array<double, 3>> group;  // sum v, sum y, count
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::isfinite(y[i])) {
      std::array<double, 3>& g = group[cycles[i].subject];
      g[0] += v[i], g[1] += y[i], g[2] += 1;
    }
  double svv = 0, svy = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::isfinite(y[i])) {
      const std::array<double, 3>& g = group[cycles[i].subject];
      const double dv = v[i] - g[0] / g[2], dy = y[i] - g[1] / g[2];
      svv += dv * dv, svy += dv * dy;
    }
  return svv > 0 ? svy / svv : 0.0;
}

double peak_at(double peak, double slope, const WalkPace& pace, double speed) {
  if (!(peak > 0) || !pace.known()) return peak;
  const double v = std::clamp(speed, pace.min, pace.max);
  return std::max(0.5 * peak, peak + slope * (v - pace.mean));
}

}  // namespace

double foot_clearance_at(const Model& model, double speed) {
  return peak_at(model.foot_clearance, model.pace.foot_clearance_slope, model.pace, speed);
}

double arm_swing_at(const Model& model, double speed) {
  return peak_at(model.arm_swing, model.pace.arm_swing_slope, model.pace, speed);
}

WalkPace fit_pace(const Model& model, const std::vector<Clip>& cycles, const std::vector<GaitCycle>& cut,
                  const WalkPeaks* peaks) {
  if (cycles.size() != cut.size() || cycles.empty()) throw std::invalid_argument("fit_pace: one gait cycle per training cycle");
  if (peaks && (peaks->cycle_clearance.size() != cycles.size() || peaks->cycle_swing.size() != cycles.size()))
    throw std::invalid_argument("fit_pace: the peaks of other cycles");
  const int k = model.k(), T = model.frames;
  WalkPace p;
  std::vector<double> v(cut.size()), cadence(cut.size());
  p.min = p.cadence_min = 1e300;
  for (std::size_t i = 0; i < cut.size(); ++i) {
    v[i] = cut[i].stride / cut[i].seconds;
    cadence[i] = cadence_of(cut[i].seconds);
    p.mean += v[i] / static_cast<double>(v.size());
    p.min = std::min(p.min, v[i]), p.max = std::max(p.max, v[i]);
    p.cadence_min = std::min(p.cadence_min, cadence[i]), p.cadence_max = std::max(p.cadence_max, cadence[i]);
  }
  double cadence_mean = 0, svv = 0, svc = 0;
  for (double c : cadence) cadence_mean += c / static_cast<double>(cadence.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    svv += (v[i] - p.mean) * (v[i] - p.mean), svc += (v[i] - p.mean) * (cadence[i] - cadence_mean);
  p.cadence_b = svv > 0 ? svc / svv : 0;
  if (peaks) {
    p.foot_clearance_slope = slope_within(v, peaks->cycle_clearance, cycles);
    p.arm_swing_slope = slope_within(v, peaks->cycle_swing, cycles);
  }
  p.cadence_a = cadence_mean - p.cadence_b * p.mean;
  // per cluster: sum over its rows of (v - mean) * residual, over sum of (v - mean)^2
  const Eigen::Index cols = 3 * static_cast<Eigen::Index>(T);
  RowMatrix num = RowMatrix::Zero(k, cols);
  std::vector<double> den(k, 0.0);
  for (std::size_t i = 0; i < cycles.size(); ++i) {
    std::vector<int> labels;
    const RowMatrix pred = predict_curves(model, cycles[i].rig, &labels);
    const RowMatrix truth = clip_targets(cycles[i], T);
    const double dv = v[i] - p.mean;
    for (int j = 0; j < cycles[i].rig.size(); ++j) {
      num.row(labels[j]) += dv * (truth.row(j).head(cols) - pred.row(j).head(cols));
      den[labels[j]] += dv * dv;
    }
  }
  p.slope.assign(static_cast<std::size_t>(k) * cols, 0.0);
  for (int c = 0; c < k; ++c)
    if (den[c] > 0)
      for (Eigen::Index q = 0; q < cols; ++q) p.slope[static_cast<std::size_t>(c) * cols + q] = num(c, q) / den[c];
  return p;
}

namespace {

// For each joint below a leg's ankle (the end of its long bones: the foot and the toes), that
// leg; -1 for the others.
std::vector<int> foot_of(const Rig& rig) {
  std::vector<int> foot(static_cast<std::size_t>(rig.size()), -1);
  for (std::size_t l = 0; l < rig.layout.legs.size() && l < rig.layout.leg_tips.size() && l < 2; ++l) {
    const LimbBones b = long_bones(rig, rig.layout.legs[l], rig.layout.leg_tips[l]);
    if (!b.found()) continue;
    for (int j = 0; j < rig.size(); ++j)
      if (j != b.end && rig.skeleton.in_subtree(b.end, j)) foot[static_cast<std::size_t>(j)] = static_cast<int>(l);
  }
  return foot;
}

}  // namespace

RowMatrix predict_at_speed(const Model& model, const Rig& rig, double speed) {
  if (!model.pace.known()) throw std::invalid_argument("predict_at_speed: the model has no pace (train it again)");
  std::vector<int> labels;
  RowMatrix curves = predict_curves(model, rig, &labels);
  const Eigen::Index cols = 3 * static_cast<Eigen::Index>(model.frames);
  const double dv = speed - model.pace.mean;
  // extras keep their rest bone; segments their share, below; the arms their mean pace's pose
  // (the line turned the hands' swing through zero below 0.4 heights a second, the arms then
  // swinging with the leg of their own side; how far they swing at a speed is arm_swing_at's)
  const std::vector<JointRole>& roles = rig.layout.roles;
  // Below the mean pace a foot in stance keeps its mean pace's shape, flat on the ground: the
  // line, pooled over walkers, stood a slow walk's stance foot on its toes (CMU 07_01's rig at
  // 0.6 m/s: the ankle never below 17.6 cm, the foot spinning about its toe tip); in swing it
  // follows the line (each phase by the share of the learned stance schedule's swing). Above
  // the mean the line's feet are kept: there they planted better (the same rig at 1.9 m/s
  // skated 7.0 cm/s with them, 13.3 with the mean pace's).
  const std::vector<int> foot = foot_of(rig);
  const int T = model.frames;
  const bool scheduled = model.stance.size() == 2 * static_cast<std::size_t>(T);
  for (int j = 0; j < rig.size(); ++j) {
    if (!rig.layout.body(j) || (!roles.empty() && roles[j].role == BodyRole::arm)) continue;
    Eigen::RowVectorXd step =
        dv * Eigen::Map<const Eigen::RowVectorXd>(model.pace.slope.data() + static_cast<std::size_t>(labels[j]) * cols, cols);
    if (foot[j] >= 0 && dv < 0)
      for (int t = 0; t < T; ++t) {
        const double share = scheduled ? model.stance[static_cast<std::size_t>(foot[j]) * T + t] : 1.0;
        const double swing = 1.0 - stance_weight(share);
        for (int a = 0; a < 3; ++a) step(target_index(a, t, T)) *= swing;
      }
    curves.row(j).head(cols) += step;
  }
  spread_over_segments(rig, curves, model.frames);
  return curves;
}

namespace {

// The joint a position target is relative to: a body joint's body parent (past segments, the
// whole bone), any other joint's parent.
int target_parent(const Rig& rig, int j) {
  return rig.layout.body(j) ? rig.layout.body_parent(rig.skeleton, j) : rig.skeleton.joints[j].parent;
}

}  // namespace

void to_parent_relative(const Rig& rig, std::vector<Vec3>& P, int frames, std::vector<Vec3>* hub_path) {
  const int n = rig.size();
  if (P.size() != static_cast<std::size_t>(frames) * n) throw std::invalid_argument("to_parent_relative: frames x joints");
  const Skeleton& s = rig.skeleton;
  const int hub = rig.layout.hub;
  if (hub_path) hub_path->resize(frames);
  for (int f = 0; f < frames; ++f) {
    Vec3* row = P.data() + static_cast<std::size_t>(f) * n;
    for (int j = n - 1; j >= 0; --j) {  // children before parents: parents still absolute
      if (j == hub) continue;
      row[j] -= s.in_subtree(hub, j) ? row[target_parent(rig, j)] : row[hub];
    }
    if (hub_path) (*hub_path)[f] = row[hub];
    row[hub] = Vec3::Zero();
  }
}

void from_parent_relative(const Rig& rig, std::vector<Vec3>& P, int frames, const std::vector<Vec3>& hub_path) {
  const int n = rig.size();
  if (P.size() != static_cast<std::size_t>(frames) * n || hub_path.size() != static_cast<std::size_t>(frames))
    throw std::invalid_argument("from_parent_relative: frames x joints and one hub position a frame");
  const Skeleton& s = rig.skeleton;
  const int hub = rig.layout.hub;
  for (int f = 0; f < frames; ++f) {
    Vec3* row = P.data() + static_cast<std::size_t>(f) * n;
    row[hub] = hub_path[f];
    for (int j = 0; j < n; ++j)  // parents before children
      if (j != hub && s.in_subtree(hub, j)) row[j] += row[target_parent(rig, j)];
    for (int j = 0; j < n; ++j)
      if (!s.in_subtree(hub, j)) row[j] += row[hub];
  }
}

}  // namespace anyrig
