#include "evaluation/quality.hpp"

#include "core/percentile.hpp"
#include "rig/limbs.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace anyrig {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void check_pair(const Clip& pred, const Clip& truth, const char* what) {
  if (pred.rig.skeleton.size() != truth.rig.skeleton.size())
    throw std::invalid_argument(std::string(what) + ": predicted walk '" + pred.source + "' has " +
                                std::to_string(pred.rig.skeleton.size()) + " joints, true walk '" + truth.source +
                                "' has " + std::to_string(truth.rig.skeleton.size()) + "; they must share a skeleton");
  for (const Clip* c : {&pred, &truth})
    if (c->frames < 1) throw std::invalid_argument(std::string(what) + ": walk '" + c->source + "' has no frames");
}

// frames x joints positions relative to the hub joint.
std::vector<Vec3> hub_relative(const Clip& c) {
  const int hub = c.rig.layout.hub;
  const int n = c.rig.skeleton.size();
  std::vector<Vec3> r(static_cast<std::size_t>(c.frames) * n);
  for (int f = 0; f < c.frames; ++f)
    for (int j = 0; j < n; ++j) r[static_cast<std::size_t>(f) * n + j] = c.pos(f, j) - c.pos(f, hub);
  return r;
}

// Mean over limbs of measure(pred) / measure(truth); NaN where there is no limb or a true
// range is zero.
template <class Measure>
double limb_ratio(const Clip& pred, const Clip& truth, std::size_t limbs, const char* what, Measure measure) {
  check_pair(pred, truth, what);
  if (limbs == 0) return kNaN;
  double sum = 0;
  for (std::size_t i = 0; i < limbs; ++i) {
    const double t = measure(truth, static_cast<int>(i));
    sum += t > 0 ? measure(pred, static_cast<int>(i)) / t : kNaN;
  }
  return sum / static_cast<double>(limbs);
}

// Mean over limbs of measure(walk) in cm; NaN where there is no limb.
template <class Measure>
double limb_mean_cm(const Clip& walk, std::size_t limbs, double body_cm, Measure measure) {
  if (limbs == 0) return kNaN;
  double sum = 0;
  for (std::size_t i = 0; i < limbs; ++i) sum += measure(walk, static_cast<int>(i));
  return sum / static_cast<double>(limbs) * body_cm;
}

}  // namespace

void QualityOptions::check() const {
  if (!(body_cm > 0) || !std::isfinite(body_cm))
    throw std::invalid_argument("QualityOptions: body_cm must be positive and finite, got " + std::to_string(body_cm));
  gait.check();
}

double foot_skate_cm_per_s(const Clip& walk, const QualityOptions& options) {
  options.check();
  const FootContacts fc = foot_contacts(walk, options.gait);
  const RigLayout& L = walk.rig.layout;
  double sum = 0;
  int pairs = 0;
  for (std::size_t foot = 0; foot < L.leg_tips.size(); ++foot) {
    const auto& planted = fc.planted[foot];
    const FootPoints points = foot_points(walk.rig, static_cast<int>(foot));
    for (int f = 1; f < walk.frames; ++f) {
      if (!planted[f] || !planted[f - 1]) continue;
      const int j = lowest_foot_joint(walk, points, f);
      Vec3 d = walk.pos(f, j) - walk.pos(f - 1, j);
      d.y() = 0;
      sum += d.norm() * walk.fps;
      ++pairs;
    }
  }
  return pairs > 0 ? sum / pairs * options.body_cm : kNaN;
}

double penetration_cm(const Clip& walk, const QualityOptions& options) {
  options.check();
  const RigLayout& L = walk.rig.layout;
  double deepest = 0;
  for (int l = 0; l < static_cast<int>(L.leg_tips.size()); ++l) {
    const FootPoints points = foot_points(walk.rig, l);
    for (int f = 0; f < walk.frames; ++f) deepest = std::max(deepest, -walk.pos(f, lowest_foot_joint(walk, points, f)).y());
  }
  return deepest * options.body_cm;
}

double foot_swing(const Clip& walk, int foot) {
  const RigLayout& L = walk.rig.layout;
  if (foot < 0 || foot >= static_cast<int>(L.leg_tips.size()))
    throw std::invalid_argument("foot_swing: walk '" + walk.source + "' has " + std::to_string(L.leg_tips.size()) +
                                " feet, no foot " + std::to_string(foot));
  if (walk.frames < 1) throw std::invalid_argument("foot_swing: walk '" + walk.source + "' has no frames");
  const int tip = L.leg_tips[foot];
  std::vector<double> z(walk.frames);
  for (int f = 0; f < walk.frames; ++f) z[f] = walk.pos(f, tip).z() - walk.pos(f, L.hub).z();
  std::sort(z.begin(), z.end());
  return percentile(z, 0.95) - percentile(z, 0.05);
}

double foot_lift_ratio(const Clip& pred, const Clip& truth) {
  return limb_ratio(pred, truth, truth.rig.layout.leg_tips.size(), "foot_lift_ratio", foot_lift);
}

double arm_swing_ratio(const Clip& pred, const Clip& truth) {
  return limb_ratio(pred, truth, truth.rig.layout.arm_tips.size(), "arm_swing_ratio", arm_swing);
}

double pose_error_cm(const Clip& pred, const Clip& truth, const QualityOptions& options) {
  options.check();
  check_pair(pred, truth, "pose_error_cm");
  const std::vector<Vec3> a = hub_relative(pred), b = hub_relative(truth);
  const int n = pred.rig.skeleton.size(), la = pred.frames, lb = truth.frames;
  // the body: the hub and every joint below it (a ground-projected root or scene node above
  // the hips, as on Bandai Namco and LaFAN1 rigs, is no part of the pose)
  const Skeleton& sk = pred.rig.skeleton;
  const int hub = pred.rig.layout.hub;
  std::vector<int> body;
  for (int k = 0; k < n; ++k)
    if (sk.in_subtree(hub, k)) body.push_back(k);
  auto cost = [&](int i, int j) {
    double s = 0;
    for (int k : body) s += (a[static_cast<std::size_t>(i) * n + k] - b[static_cast<std::size_t>(j) * n + k]).norm();
    return s / static_cast<double>(body.size());
  };
  // D(i,j): least total cost of a path from (0,0) to (i,j); len: that path's cell count.
  // Ties go to the diagonal, then to the shorter path.
  std::vector<double> D(static_cast<std::size_t>(la) * lb);
  std::vector<int> len(D.size());
  auto at = [&](int i, int j) { return static_cast<std::size_t>(i) * lb + j; };
  for (int i = 0; i < la; ++i)
    for (int j = 0; j < lb; ++j) {
      double best = 0;
      int best_len = 0;
      if (i > 0 || j > 0) {
        best = std::numeric_limits<double>::infinity();
        const int steps[3][2] = {{1, 1}, {1, 0}, {0, 1}};
        for (const auto& s : steps) {
          const int pi = i - s[0], pj = j - s[1];
          if (pi < 0 || pj < 0) continue;
          const double d = D[at(pi, pj)];
          if (d < best || (d == best && len[at(pi, pj)] < best_len)) {
            best = d;
            best_len = len[at(pi, pj)];
          }
        }
      }
      D[at(i, j)] = best + cost(i, j);
      len[at(i, j)] = best_len + 1;
    }
  return D[at(la - 1, lb - 1)] / len[at(la - 1, lb - 1)] * options.body_cm;
}

double stride_ratio(const Clip& pred, const Clip& truth) {
  check_pair(pred, truth, "stride_ratio");
  const int feet = static_cast<int>(truth.rig.layout.leg_tips.size());
  if (feet == 0) throw std::invalid_argument("stride_ratio: the rig of '" + truth.source + "' has no legs");
  double sum = 0;
  for (int foot = 0; foot < feet; ++foot) {
    const double t = foot_swing(truth, foot);
    sum += t > 0 ? foot_swing(pred, foot) / t : kNaN;
  }
  return sum / feet;
}

void set_ratios_of_means(WalkQuality& q) {
  auto ratio = [](double a, double b) { return std::isfinite(a) && b > 0 ? a / b : kNaN; };
  q.foot_lift_ratio_of_means = ratio(q.foot_lift_cm, q.true_foot_lift_cm);
  q.arm_swing_ratio_of_means = ratio(q.arm_swing_cm, q.true_arm_swing_cm);
}

WalkQuality walk_quality(const Clip& pred, const Clip& truth, const QualityOptions& options) {
  WalkQuality q;
  q.pose_error_cm = pose_error_cm(pred, truth, options);
  q.stride_ratio = stride_ratio(pred, truth);
  q.foot_skate_cm_per_s = foot_skate_cm_per_s(pred, options);
  q.penetration_cm = penetration_cm(pred, options);
  q.true_foot_skate_cm_per_s = foot_skate_cm_per_s(truth, options);
  q.foot_lift_ratio = foot_lift_ratio(pred, truth);
  q.arm_swing_ratio = arm_swing_ratio(pred, truth);
  const std::size_t feet = truth.rig.layout.leg_tips.size(), arms = truth.rig.layout.arm_tips.size();
  q.foot_lift_cm = limb_mean_cm(pred, feet, options.body_cm, foot_lift);
  q.true_foot_lift_cm = limb_mean_cm(truth, feet, options.body_cm, foot_lift);
  q.arm_swing_cm = limb_mean_cm(pred, arms, options.body_cm, arm_swing);
  q.true_arm_swing_cm = limb_mean_cm(truth, arms, options.body_cm, arm_swing);
  set_ratios_of_means(q);
  return q;
}

}  // namespace anyrig
