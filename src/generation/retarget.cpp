#include "generation/retarget.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "core/interpolate.hpp"
#include "core/limits.hpp"
#include "core/percentile.hpp"
#include "generation/arm_swing.hpp"
#include "generation/leg_ik.hpp"
#include "motion/gait.hpp"
#include "rig/limbs.hpp"

namespace anyrig {

namespace {

bool has_position_channels(const Joint& j) {
  return std::any_of(j.channels.begin(), j.channels.end(), [](ChannelType c) { return !is_rotation(c); });
}

// Periodic linear interpolation of a series of T values at phase u in [0, T): value T is
// value 0 plus `drift`.
Vec3 periodic_at(const std::vector<Vec3>& x, double u, const Vec3& drift) {
  const Bracket b = bracket_periodic(u, static_cast<int>(x.size()));
  const Vec3 next = b.i1 > b.i0 ? x[b.i1] : Vec3(x[0] + drift);
  return lerp(x[b.i0], next, b.t);
}

// Removes the jump from the last value to the first: the value one step past the end
// (extrapolated) is made to equal the first plus `keep` (the drift to keep).
void close_loop(std::vector<Vec3>& x, const Vec3& keep) {
  const int T = static_cast<int>(x.size());
  if (T < 3) return;
  const Vec3 end = x[T - 1] + (x[T - 1] - x[T - 2]);
  const Vec3 gap = end - x[0] - keep;
  for (int t = 0; t < T; ++t) x[t] -= (static_cast<double>(t) / T) * gap;
}

}  // namespace

int WalkOptions::cycle_frames() const { return std::max(2, static_cast<int>(std::lround(cycle_seconds * fps))); }

int WalkOptions::total_frames() const { return frames > 0 ? frames : cycles * cycle_frames(); }

void WalkOptions::check() const {
  if (cycles < 1) throw std::invalid_argument("--cycles must be at least 1");
  if (frames < 0) throw std::invalid_argument("--frames must be positive");
  if (!(cycle_seconds >= 0) || !std::isfinite(cycle_seconds)) throw std::invalid_argument("cycle duration must be positive");
  if (!(fps >= 0) || !std::isfinite(fps)) throw std::invalid_argument("fps must be positive");
  if (!(stance_height > 0)) throw std::invalid_argument("stance height must be positive");
  if (!(foot_clearance >= 0) || !std::isfinite(foot_clearance)) throw std::invalid_argument("foot clearance must be 0 or positive");
  if (!(arm_swing >= 0) || !std::isfinite(arm_swing)) throw std::invalid_argument("arm swing must be 0 or positive");
  // the written frames, before cycle_frames() converts them to an int
  if (!(cycle_seconds * fps <= limits::kMaxFrames)) limits::check_motion_size(limits::kMaxFrames + 1LL, 0, "one gait cycle");
  limits::check_motion_size(static_cast<std::int64_t>(cycles) * cycle_frames(), 0,
                            "--cycles " + std::to_string(cycles) + " of " + std::to_string(cycle_frames()) + " frames");
}

namespace {

// solve_rotations with the carried local rotations given (null: the rest relation).
std::vector<Mat3> solve_carried(const Skeleton& s, const RigLayout& L, const std::vector<Vec3>& X,
                                const std::vector<Mat3>* carried_local, std::vector<Mat3>* world_out) {
  const int n = s.size();
  if (static_cast<int>(X.size()) != n) throw std::invalid_argument("solve_rotations: one target per joint");
  double total = 0;
  for (const Joint& j : s.joints) total += j.offset.norm();
  const double eps = 1e-6 * std::max(total, 1e-12);
  std::vector<Mat3> W(n, Mat3::Identity()), local(n, Mat3::Identity());
  const bool canonical = carried_local != nullptr;
  const std::vector<Mat3> rest_relation(canonical ? 0 : n, Mat3::Identity());
  const std::vector<Mat3>& carried = canonical ? *carried_local : rest_relation;
  // the torso: the hub and the joints on the way from it to the legs' and arms' first joints
  // (pelvis, spine, chest), whose predicted hip and collar bones are short and noisy
  std::vector<char> torso(n, 0);
  for (const std::vector<int>* limbs : {&L.legs, &L.arms})
    for (int r : *limbs)
      for (int j = s.joints[r].parent; j >= 0 && s.in_subtree(L.hub, j); j = s.joints[j].parent) torso[j] = 1;
  std::vector<Vec3> a, b;
  std::vector<double> w;
  // Bones of joint j: (rest offset in j's frame, the joint whose target it points at), looking
  // through zero-length bones.
  // (extras point no bone of their parent; a segment is posed as a body joint, its target on
  // the line of the bone it cuts)
  // (a joint that marks the end of the bone, as Mixamo's LeftToe_End, aims none: it stands
  // where an End Site would, its parent posed as a joint with only an End Site)
  auto bones = [&](int j, auto&& visit) {
    for (int c : s.joints[j].children) {
      if (!L.posed(c) || L.marks_end(c)) continue;
      const Vec3& o = s.joints[c].offset;
      if (o.norm() >= eps) {
        visit(o, c);
      } else {
        for (int g : s.joints[c].children)
          if (L.posed(g) && !L.marks_end(g)) visit(o + s.joints[g].offset, g);
      }
    }
  };
  for (int j = 0; j < n; ++j) {
    const int p = s.joints[j].parent;
    // a ground-projected root or scene node, an extra (a tail, a prop, a helper): rest relation
    if (!s.in_subtree(L.hub, j) || !L.posed(j)) {
      W[j] = p >= 0 ? W[p] : Mat3::Identity();
      continue;
    }
    const Mat3 R0 = (p >= 0 ? W[p] : Mat3::Identity()) * carried[j];
    a.clear(), b.clear(), w.clear();
    auto add = [&](const Vec3& o, int target) {
      const Vec3 d = X[target] - X[j];
      if (o.norm() < eps || d.norm() < eps) return;
      a.push_back((R0 * o).normalized());
      b.push_back(d.normalized());
      w.push_back(o.norm());
    };
    bones(j, add);
    // Bones that all lie along one line (a limb bone and its twist or helper bones) fix no
    // twist: point the longest and carry the twist.
    if (a.size() >= 2) {
      Mat3 spread = Mat3::Zero();
      double sw = 0;
      for (std::size_t i = 0; i < a.size(); ++i) spread += w[i] * a[i] * a[i].transpose(), sw += w[i];
      const Eigen::SelfAdjointEigenSolver<Mat3> es(spread / sw);
      if (es.eigenvalues()(1) < 0.03 * es.eigenvalues()(2)) {
        const std::size_t longest = std::max_element(w.begin(), w.end()) - w.begin();
        a = {a[longest]}, b = {b[longest]}, w = {w[longest]};
      }
    }
    Mat3 Q = Mat3::Identity();
    if (a.size() == 1) {
      Q = Quat::FromTwoVectors(a[0], b[0]).toRotationMatrix();
    } else if (a.size() >= 2) {
      // The best fit over the bones, pulled towards the carried frame: weakly on the rest
      // relation (it only fixes a free twist); on the canonical one firmly in the torso (the
      // hub, pelvis and chest keep facing forward: a short or noisy hip or collar bone cannot
      // turn the body round), lightly elsewhere (a hand or a head follows its own bones: 0.15
      // turned a real face 0.38 rad and a hand 0.49 rad away from its bones).
      const double pull = !canonical ? 0.05 : (torso[j] ? 0.5 : 0.05);
      Mat3 M = Mat3::Zero();
      double sw = 0;
      for (std::size_t i = 0; i < a.size(); ++i) M += w[i] * b[i] * a[i].transpose(), sw += w[i];
      M += pull * sw * Mat3::Identity();
      Q = nearest_rotation(M);
    }
    W[j] = Q * R0;
    local[j] = p >= 0 ? W[p].transpose() * W[j] : W[j];
  }
  if (world_out) *world_out = W;
  return local;
}

// The carried frames of a canonical pose: each joint's local rotation in it, solved from the
// rest relation (a bone then starts from its T-pose direction relative to its parent).
std::vector<Mat3> canonical_locals(const Skeleton& s, const RigLayout& L, const std::vector<Vec3>& canonical) {
  return solve_carried(s, L, canonical, nullptr, nullptr);
}

}  // namespace

std::vector<Mat3> solve_rotations(const Skeleton& s, const RigLayout& L, const std::vector<Vec3>& X,
                                  const std::vector<Vec3>* canonical, std::vector<Mat3>* world_out) {
  if (!canonical) return solve_carried(s, L, X, nullptr, world_out);
  const std::vector<Mat3> carried = canonical_locals(s, L, *canonical);
  return solve_carried(s, L, X, &carried, world_out);
}

namespace {

// One closed cycle: every joint relative to the hub, and the hub's height, loop without a
// jump; the hub's predicted ground travel keeps its drift (used without plant_feet).
struct ClosedCycle {
  std::vector<std::vector<Vec3>> rel;  ///< [joint][frame] position relative to the hub
  std::vector<Vec3> hub_path;          ///< [frame]
  Vec3 drift = Vec3::Zero();           ///< ground travel of one cycle
};
ClosedCycle close_cycle(const std::vector<Vec3>& P, int T, int n, int hub) {
  ClosedCycle c;
  c.rel.assign(n, std::vector<Vec3>(T));
  c.hub_path.resize(T);
  for (int t = 0; t < T; ++t) {
    c.hub_path[t] = P[static_cast<std::size_t>(t) * n + hub];
    for (int j = 0; j < n; ++j) c.rel[j][t] = P[static_cast<std::size_t>(t) * n + j] - c.hub_path[t];
  }
  for (auto& r : c.rel) close_loop(r, Vec3::Zero());
  c.drift = c.hub_path[T - 1] + (c.hub_path[T - 1] - c.hub_path[T - 2]) - c.hub_path[0];
  c.drift.y() = 0;
  close_loop(c.hub_path, c.drift);
  return c;
}

// One output frame: the rotations that point the rig's bones at the targets, and where the
// hub is (rig units; its ground travel the prediction's).
struct SolvedFrame {
  std::vector<Mat3> local;
  Vec3 hub;
};
std::vector<SolvedFrame> solve_frames(const Rig& rig, const ClosedCycle& c, int T, int per) {
  const int n = rig.size();
  const double inv = 1.0 / rig.reference.scale;  // normalised -> rig units
  std::vector<SolvedFrame> frames(per);
  std::vector<Vec3> X(n);
  const std::vector<Mat3> carried = canonical_locals(rig.skeleton, rig.layout, rig.reference.joints);
  for (int i = 0; i < per; ++i) {
    const double u = static_cast<double>(i) * T / per;
    const Vec3 h = periodic_at(c.hub_path, u, c.drift) * inv;
    for (int j = 0; j < n; ++j) X[j] = h + periodic_at(c.rel[j], u, Vec3::Zero()) * inv;
    frames[i].local = solve_carried(rig.skeleton, rig.layout, X, &carried, nullptr);
    frames[i].hub = h;
  }
  return frames;
}

// Channel values of one frame with the hub at a given place (rig units). The joints above the
// hub keep their rotation (the root helper its own, the others their rest relation) and their
// OFFSETs. The travel joint (travel_joint()) carries the travel: the root, standing on the
// ground under the hub while the hub's position channels carry the rest (or, where the hub has
// none, placed so that the hub lands where it goes); or the hub, the root staying where it
// stands. Other position channels keep their OFFSET.
class FrameWriter {
 public:
  FrameWriter(const Rig& rig, RootMotion mode)
      : s_(rig.skeleton), hub_(rig.layout.hub), hub_moves_(hub_ != 0 && has_position_channels(s_.joints[hub_])),
        root_travels_(travel_joint(s_, rig.layout, rig.reference.root, mode) == 0),
        root_height_(rig.reference.root.on_ground ? 0.0 : rig.reference.root.height), fixed_(s_.size(), Mat3::Identity()) {
    if (hub_ == 0) return;
    fixed_[0] = rig.reference.root.rotation;
    // the world frame of each joint above the hub, the root at the origin
    std::vector<Mat3> W(s_.size(), Mat3::Identity());
    std::vector<Vec3> P(s_.size(), Vec3::Zero());
    for (int j = 0; j < s_.size(); ++j) {
      if (s_.in_subtree(hub_, j)) continue;
      const int p = s_.joints[j].parent;
      W[j] = p >= 0 ? Mat3(W[p] * fixed_[j]) : fixed_[j];
      if (p >= 0) P[j] = P[p] + W[p] * s_.joints[j].offset;
    }
    const int p = s_.joints[hub_].parent;
    above_ = W[p];
    above_at_ = P[p];
  }
  void write(const SolvedFrame& f, const Vec3& hub_at, double* out, const double* hint) const {
    Vec3 root_pos = hub_at, hub_trans = Vec3::Zero();
    if (hub_ != 0) {
      if (!root_travels_)
        root_pos = Vec3(0, root_height_, 0);
      else if (hub_moves_)
        root_pos = Vec3(hub_at.x(), root_height_, hub_at.z());
      else
        root_pos = hub_at - above_at_ - above_ * s_.joints[hub_].offset;
      hub_trans = above_.transpose() * (hub_at - root_pos - above_at_);
    }
    for (int j = 0; j < s_.size(); ++j) {
      const Joint& joint = s_.joints[j];
      const Vec3 pos = j == 0 ? root_pos : (j == hub_ && hub_moves_ ? hub_trans : joint.offset);
      // solve_rotations() gives the joints above the hub the identity: the hub's local rotation is its world one
      const Mat3 local = hub_ == 0 || s_.in_subtree(hub_, j) ? (j == hub_ ? Mat3(above_.transpose() * f.local[j]) : f.local[j])
                                                               : fixed_[j];
      set_local_rotation(joint, local, out, hint);
      for (std::size_t c = 0; c < joint.channels.size(); ++c) {
        const ChannelType ch = joint.channels[c];
        if (is_position(ch)) out[joint.first_channel + c] = pos[channel_axis(ch)];
      }
    }
  }

 private:
  const Skeleton& s_;
  int hub_;
  bool hub_moves_;     ///< the hub has position channels: it can move relative to the root
  bool root_travels_;  ///< the root carries the travel, else the hub
  double root_height_;  ///< the root's height above the ground
  std::vector<Mat3> fixed_;  ///< local rotation of each joint above the hub
  Mat3 above_ = Mat3::Identity();  ///< world rotation of the hub's parent
  Vec3 above_at_ = Vec3::Zero();   ///< position of the hub's parent relative to the root
};

// Where the hub goes in each frame of one cycle and how far a cycle carries it.
struct Travel {
  std::vector<Vec3> hub_at;
  Vec3 per_cycle = Vec3::Zero();
};

// Stance weight of leg l at output frame i from the learned schedule (a share of planted
// training cycles; 0.25 or less counts as swing, 0.75 or more as stance).
double scheduled_weight(const std::vector<double>& stance, int T, int l, int i, int per) {
  const Bracket b = bracket_periodic(static_cast<double>(i) * T / per, T);
  const double* share = stance.data() + static_cast<std::size_t>(l) * T;
  return stance_weight(lerp(share[b.i0], share[b.i1], b.t));
}

// Stance weights of the two legs at output frame i: the learned schedule, else how near the
// ground each foot is (its lowest point over the lower foot's, within `lift`).
std::array<double, 2> stance_weights(const WalkOptions& o, int T, int i, int per, const double foot_low[2], double lift) {
  std::array<double, 2> w{};
  const bool scheduled = o.stance.size() == 2 * static_cast<std::size_t>(T);
  const double low = std::min(foot_low[0], foot_low[1]);
  for (int l = 0; l < 2; ++l)
    w[l] = scheduled ? scheduled_weight(o.stance, T, l, i, per)
                     : std::pow(std::clamp(1.0 - (foot_low[l] - low) / lift, 0.0, 1.0), 2);
  return w;
}

// Where a foot's points (foot_points(): ball, toe tip, ankle) stand in a pose.
std::array<Vec3, 3> foot_at(const Skeleton& s, const LocalPose& p, const FootPoints& foot) {
  std::array<Vec3, 3> at;
  for (std::size_t q = 0; q < at.size(); ++q)
    at[q] = foot[q].end_site ? p.end_site(s, foot[q].joint) : p.position[foot[q].joint];
  return at;
}
std::array<Vec3, 3> foot_at(const Pose& p, const FootPoints& foot) {
  return {foot_point_at(p, foot[0]), foot_point_at(p, foot[1]), foot_point_at(p, foot[2])};
}

// Which of a foot's points (foot_at()) is lowest (the first of equals).
std::size_t lowest_point(const std::array<Vec3, 3>& pts) {
  std::size_t q = 0;
  for (std::size_t c = 1; c < pts.size(); ++c)
    if (pts[c].y() < pts[q].y()) q = c;
  return q;
}

// The output frame of leg l's fullest stance: the centre of the learned schedule's stance
// weight (the frame whose half cycle around it, weighted by a triangle, holds the most); -1
// without a schedule.
int fullest_stance_frame(const WalkOptions& o, int T, int l, int per) {
  if (o.stance.size() != 2 * static_cast<std::size_t>(T) || per < 1) return -1;
  std::vector<double> w(per);
  for (int i = 0; i < per; ++i) w[i] = scheduled_weight(o.stance, T, l, i, per);
  int best = -1;
  double most = 0;
  for (int i = 0; i < per; ++i) {
    double held = 0;
    for (int d = -per / 4; d <= per / 4; ++d) held += (per / 4 + 1 - std::abs(d)) * w[((i + d) % per + per) % per];
    if (held > most + 1e-12) most = held, best = i;
  }
  return best;
}

// Each foot point's height above the foot's lowest point at its fullest stance (the foot flat
// on the ground): a point's height less its own says how near the sole it is in any other
// frame. A foot drawn as one bone from the ankle to the toe tip has no heel joint: at a heel
// strike, the toes up, the ankle is its lowest point and would be put on the ground, the heel
// its height through it; less its flat-stance height it stands where the heel would. Zero
// (each point as it is) without a schedule, and for a point higher than kMaxSole of the body
// there (a knee, where the tip is the ankle: no point of the foot; less its height, a knee
// bent in a swing would pass for the lowest point of the body).
constexpr double kMaxSole = 0.1;  ///< heights: a foot point's most height above the sole in a flat stance
using FootSole = std::array<double, 3>;
FootSole foot_sole(const std::array<Vec3, 3>& at_fullest_stance, double height) {
  const double low = std::min({at_fullest_stance[0].y(), at_fullest_stance[1].y(), at_fullest_stance[2].y()});
  FootSole sole{};
  for (int q = 0; q < 3; ++q) {
    const double above = at_fullest_stance[q].y() - low;
    sole[q] = above <= kMaxSole * height ? above : 0.0;
  }
  return sole;
}

// The lowest of a foot's points, each less its flat-stance height (foot_sole()).
double foot_low(const std::array<Vec3, 3>& points, const FootSole& sole) {
  return std::min({points[0].y() - sole[0], points[1].y() - sole[1], points[2].y() - sole[2]});
}
double foot_low(const Skeleton& s, const LocalPose& p, const FootPoints& foot, const FootSole& sole) {
  return foot_low(foot_at(s, p, foot), sole);
}

// foot_sole() of both legs, each from its fullest stance frame of `per`: `points(l, i)` is leg
// l's foot_at() in output frame i.
template <class Points>
std::array<FootSole, 2> foot_soles(const Rig& rig, const WalkOptions& o, int T, int per, Points points) {
  std::array<FootSole, 2> soles{};
  for (int l = 0; l < 2; ++l) {
    const int i = fullest_stance_frame(o, T, l, per);
    if (i >= 0) soles[l] = foot_sole(points(l, i), rig.reference.height);
  }
  return soles;
}

constexpr double kSwingClearance = 0.01;  ///< a swinging foot's least clearance, heights
constexpr double kMaxSwingLift = 3;        ///< the learned clearance scales a swing within [1/this, this]
constexpr double kWeightSmoothing = 0.05;  ///< stance weights smoothed over this share of a cycle either side

// The lower of a foot's ball and ankle (lowest_foot_joint()'s rule, the gait's) in a pose.
double foot_joint_low(const LocalPose& p, const FootPoints& foot) {
  return p.position[lowest_foot_joint(foot, [&](int j) { return p.position[j].y(); })].y();
}

// Each foot's lowest point in each output frame's pose (`low`) and its stance weight, smoothed
// by a triangle over kWeightSmoothing of the cycle either side, round the loop: the schedule
// goes from swing to stance within a frame or two at a heel strike, and the IK would pull the
// foot down in one frame.
std::vector<std::array<double, 2>> smoothed_stance_weights(const Rig& rig, const std::vector<LocalPose>& poses,
                                                           const WalkOptions& o, int T,
                                                           std::vector<std::array<double, 2>>& low) {
  const Skeleton& s = rig.skeleton;
  const int per = static_cast<int>(poses.size());
  const double lift = o.stance_height * rig.reference.height;
  std::vector<std::array<double, 2>> raw(per), weight(per);
  low.resize(per);
  const std::vector<FootPoints> feet = all_foot_points(rig);
  const std::array<FootSole, 2> soles =
      foot_soles(rig, o, T, per, [&](int l, int i) { return foot_at(s, poses[i], feet[l]); });
  for (int i = 0; i < per; ++i) {
    for (int l = 0; l < 2; ++l) low[i][l] = foot_low(s, poses[i], feet[l], soles[l]);
    raw[i] = stance_weights(o, T, i, per, low[i].data(), lift);
  }
  const int half = std::max(1, static_cast<int>(std::lround(kWeightSmoothing * per)));
  for (int i = 0; i < per; ++i) {
    double sum[2] = {0, 0}, norm = 0;
    for (int d = -half; d <= half; ++d) {
      const double k = half + 1 - std::abs(d);
      const std::array<double, 2>& r = raw[((i + d) % per + per) % per];
      sum[0] += k * r[0], sum[1] += k * r[1], norm += k;
    }
    weight[i] = {sum[0] / norm, sum[1] / norm};
  }
  return weight;
}

// The swing brought to the learned clearance (WalkOptions::foot_clearance, heights): where the
// feet's lowest joints rise less or more above the ground (`ground`, per frame) than that, each
// foot's height above its stance level is scaled by the ratio (within 1 / kMaxSwingLift and
// kMaxSwingLift: a slow walk's pose lifts its feet least, a brisk one's most), in proportion
// to its swing share (1 - stance weight), by moving the ankle.
void lift_to_clearance(const Rig& rig, const std::vector<LegBones>& legs, const std::vector<double>& ground,
                       const std::vector<std::array<double, 2>>& weight, double foot_clearance,
                       std::vector<SolvedFrame>& frames) {
  const Skeleton& s = rig.skeleton;
  const int per = static_cast<int>(frames.size());
  std::vector<std::vector<double>> above(2, std::vector<double>(per));
  const std::vector<FootPoints> feet = all_foot_points(rig);
  for (int i = 0; i < per; ++i) {
    const LocalPose pose = local_pose(s, frames[i].local);
    for (int l = 0; l < 2; ++l) above[l][i] = foot_joint_low(pose, feet[l]) - ground[i];
  }
  const double solved = 0.5 * (range_98_2(above[0]) + range_98_2(above[1]));
  const double want = foot_clearance * rig.reference.height;
  if (!(solved > 0) || solved == want) return;
  const double k = std::clamp(want / solved, 1 / kMaxSwingLift, kMaxSwingLift);
  for (int l = 0; l < 2; ++l) {
    std::vector<double> sorted = above[l];
    std::sort(sorted.begin(), sorted.end());
    const double stance_level = percentile(sorted, 0.02);
    for (int i = 0; i < per; ++i) {
      const double dy = (k - 1) * std::max(0.0, above[l][i] - stance_level) * (1 - weight[i][l]);
      if (dy != 0) move_ankle(s, legs[l], local_pose(s, frames[i].local), Vec3(0, dy, 0), frames[i].local);
    }
  }
}

// The feet on the ground, before the body is placed (two-bone leg IK, leg_ik.hpp). In each
// frame the ground is the stance feet's level: their lowest points, weighted by their
// (smoothed) stance weights. A foot in stance is moved onto it (so both feet of a double support
// touch, and a stance foot no longer floats while the other foot's toe, swinging through, is
// the lowest point of the pose); a swinging foot is lifted only where it would pass below the
// ground plus a clearance (kSwingClearance of the height, in full as the stance weight reaches
// 0), and between the two the rule blends by the weight. The hip and knee turn; the foot keeps
// its world rotation, so a flat stance stays flat. Then, where the model knows its training
// walks' clearance and the feet rise less or more, the swing is brought to it (lift_to_clearance).
void ground_feet(const Rig& rig, std::vector<SolvedFrame>& frames, const WalkOptions& o, int T) {
  const Skeleton& s = rig.skeleton;
  const std::vector<LegBones> legs = leg_bones(rig);
  if (legs.size() != 2 || !legs[0].found() || !legs[1].found()) return;
  const int per = static_cast<int>(frames.size());
  const double clearance = kSwingClearance * rig.reference.height;
  std::vector<LocalPose> poses;
  poses.reserve(per);
  for (const SolvedFrame& f : frames) poses.push_back(local_pose(s, f.local));
  std::vector<std::array<double, 2>> low;
  const std::vector<std::array<double, 2>> weight = smoothed_stance_weights(rig, poses, o, T, low);
  std::vector<double> ground(per);
  for (int i = 0; i < per; ++i) {
    const LocalPose& pose = poses[i];
    const std::array<double, 2>& w = weight[i];
    const double eps = 1e-3;  // no foot in stance: the lower foot's level
    ground[i] = (w[0] * low[i][0] + w[1] * low[i][1] + eps * std::min(low[i][0], low[i][1])) / (w[0] + w[1] + eps);
    for (int l = 0; l < 2; ++l) {
      const double swing_to = ground[i] + (1 - w[l]) * clearance;
      const double dy = w[l] * (ground[i] - low[i][l]) + (1 - w[l]) * std::max(0.0, swing_to - low[i][l]);
      move_ankle(s, legs[l], pose, Vec3(0, dy, 0), frames[i].local);
    }
  }
  if (o.foot_clearance > 0) lift_to_clearance(rig, legs, ground, weight, o.foot_clearance, frames);
}

// The feet planted: the body lifted or lowered so the lowest foot point touches y = 0, and
// moved horizontally by minus the stance feet's motion (weighted by the schedule, else by how
// near the ground each foot is), so a stance foot does not slide.
Travel planted_travel(const Rig& rig, const std::vector<SolvedFrame>& frames, const FrameWriter& writer,
                      const WalkOptions& o, int T) {
  const Skeleton& s = rig.skeleton;
  const int per = static_cast<int>(frames.size());
  std::vector<double> buf(s.channel_count());
  Pose pose;
  // foot points of each leg (foot_points(): ball, toe tip, ankle)
  const std::vector<FootPoints> feet = all_foot_points(rig);
  std::vector<std::vector<std::array<Vec3, 3>>> pts(2, std::vector<std::array<Vec3, 3>>(per));
  for (int i = 0; i < per; ++i) {
    writer.write(frames[i], Vec3(0, frames[i].hub.y(), 0), buf.data(), nullptr);  // hub over the origin
    forward_kinematics(s, buf.data(), pose);
    for (int l = 0; l < 2; ++l) pts[l][i] = foot_at(pose, feet[l]);
  }
  // as ground_feet() put the stance feet
  const std::array<FootSole, 2> soles = foot_soles(rig, o, T, per, [&](int l, int i) { return pts[l][i]; });
  const double lift = o.stance_height * rig.reference.height;
  std::vector<double> dy(per);
  std::vector<Vec3> step(per, Vec3::Zero());
  for (int i = 0; i < per; ++i) {
    double low = 1e300;
    double sole_low[2];
    std::size_t lowest[2];
    for (int l = 0; l < 2; ++l) {
      lowest[l] = lowest_point(pts[l][i]);  // the point the root's travel holds still: the lowest as it is
      sole_low[l] = foot_low(pts[l][i], soles[l]);
      low = std::min(low, sole_low[l]);
    }
    const std::array<double, 2> w = stance_weights(o, T, i, per, sole_low, lift);
    const double wsum = w[0] + w[1];
    // height: the lowest foot point touches y = 0 (ground_feet() has put the stance feet on
    // one level and lifted a swinging foot that dipped below it)
    dy[i] = -low;
    const int next = (i + 1) % per;
    Vec3 push = Vec3::Zero();
    for (int l = 0; l < 2; ++l) {
      Vec3 d = pts[l][next][lowest[l]] - pts[l][i][lowest[l]];
      d.y() = 0;
      push += w[l] * d;
    }
    step[i] = wsum > 0 ? Vec3(-push / wsum) : Vec3::Zero();
  }
  Travel tr;
  tr.hub_at.resize(per);
  Vec3 travel = Vec3::Zero();
  for (int i = 0; i < per; ++i) {
    tr.hub_at[i] = Vec3(travel.x(), frames[i].hub.y() + dy[i], travel.z());
    travel += step[i];
  }
  tr.per_cycle = travel;
  return tr;
}

// Stance feet held where they stand (foot locking), after the root's travel: the root follows
// the stance feet's mean push, and where the two feet of a double support, or one foot's
// points, do not move alike relative to the body (a pose predicted for a slow pace most), a
// planted foot slides. Each run of frames where a foot's smoothed stance weight is at least
// kLockFrom holds the foot point lowest at the run's fullest frame at its weighted mean place
// over the run (in the world, the travel included; a run across the cycle's end a cycle's
// travel on), the ankle moved there horizontally by the leg IK, in full from kLockFull of the
// weight, blended below it, so a foot lands, holds and leaves without a jump.
constexpr double kLockFrom = 0.25, kLockFull = 0.6;

void lock_feet(const Rig& rig, std::vector<SolvedFrame>& frames, const Travel& travel, const WalkOptions& o, int T) {
  const Skeleton& s = rig.skeleton;
  const std::vector<LegBones> legs = leg_bones(rig);
  if (legs.size() != 2 || !legs[0].found() || !legs[1].found()) return;
  const int per = static_cast<int>(frames.size());
  if (per < 2) return;
  std::vector<LocalPose> poses;
  poses.reserve(per);
  for (const SolvedFrame& f : frames) poses.push_back(local_pose(s, f.local));
  std::vector<std::array<double, 2>> low;
  const std::vector<std::array<double, 2>> weight = smoothed_stance_weights(rig, poses, o, T, low);
  const int hub = rig.layout.hub;
  const std::vector<FootPoints> feet = all_foot_points(rig);
  for (int l = 0; l < 2; ++l) {
    const FootPoints& foot = feet[l];
    // a run starts where the weight rises to kLockFrom; none: nothing to hold
    int start = -1;
    for (int i = 0; i < per && start < 0; ++i)
      if (weight[i][l] >= kLockFrom && weight[(i + per - 1) % per][l] < kLockFrom) start = i;
    if (start < 0) continue;
    // world place of point q of the foot in frame i of the unrolled cycle (k >= per: the next cycle)
    auto place = [&](int k, std::size_t q) {
      const int i = k % per;
      Vec3 x = foot_at(s, poses[i], foot)[q] - poses[i].position[hub];
      x += Vec3(travel.hub_at[i].x(), 0, travel.hub_at[i].z()) + static_cast<double>(k / per) * travel.per_cycle;
      x.y() = 0;
      return x;
    };
    for (int k = start; k < start + per;) {
      if (weight[k % per][l] < kLockFrom) {
        ++k;
        continue;
      }
      int end = k;  // the run [k, end)
      while (end < start + per && weight[end % per][l] >= kLockFrom) ++end;
      int fullest = k;
      for (int j = k; j < end; ++j)
        if (weight[j % per][l] > weight[fullest % per][l]) fullest = j;
      const std::size_t q = lowest_point(foot_at(s, poses[fullest % per], foot));
      Vec3 held = Vec3::Zero();
      double sum = 0;
      for (int j = k; j < end; ++j) held += weight[j % per][l] * place(j, q), sum += weight[j % per][l];
      held /= sum;
      for (int j = k; j < end; ++j) {
        const int i = j % per;
        const double a = std::clamp((weight[i][l] - kLockFrom) / (kLockFull - kLockFrom), 0.0, 1.0);
        const Vec3 d = a * (held - place(j, q));
        move_ankle(s, legs[l], poses[i], Vec3(d.x(), 0, d.z()), frames[i].local);
      }
      k = end;
    }
  }
}

}  // namespace

// IK helpers that follow a body joint (JointRole::follows) written into one frame of channels:
// each copies its joint's world rotation, and its world position where it has position
// channels, relative to its parent's world frame as this frame leaves it (parents first, so a
// helper under a helper, Unreal's ik_hand_l under ik_hand_gun, follows too). The joints they
// follow are body joints, which no helper is above, so their world frames are the frame's own.
void write_followers(const Skeleton& s, const RigLayout& L, double* frame, const double* hint) {
  const int n = s.size();
  const Pose body = forward_kinematics(s, frame);
  std::vector<Mat3> W(n);
  std::vector<Vec3> X(n);
  for (int j = 0; j < n; ++j) {
    const Joint& joint = s.joints[j];
    const int p = joint.parent;
    const Mat3 Wp = p >= 0 ? W[p] : Mat3::Identity();
    const Vec3 Xp = p >= 0 ? X[p] : Vec3::Zero();
    const int t = L.roles.empty() ? -1 : L.roles[j].follows;
    if (t >= 0) {
      set_local_rotation(joint, Mat3(Wp.transpose() * body.rotation[t]), frame, hint);
      if (has_position_channels(joint)) {
        const Vec3 local = Wp.transpose() * (body.position[t] - Xp);
        for (std::size_t c = 0; c < joint.channels.size(); ++c)
          if (is_position(joint.channels[c])) frame[joint.first_channel + c] = local[channel_axis(joint.channels[c])];
      }
    }
    W[j] = Wp * local_rotation(joint, frame);
    X[j] = Xp + Wp * local_translation(joint, frame);
  }
}

Motion solve_walk(const Rig& rig, const std::vector<Vec3>& P, int T, const WalkOptions& o) {
  o.check();
  if (!(o.fps > 0) || !(o.cycle_seconds > 0)) throw std::invalid_argument("solve_walk: the rate and the cycle duration must be set");
  const int n = rig.size();
  if (T < 2 || P.size() != static_cast<std::size_t>(T) * n)
    throw std::invalid_argument("solve_walk: positions must be T >= 2 frames x the rig's joints");
  if (!(rig.reference.scale > 0)) throw std::invalid_argument("solve_walk: reference without a scale");
  limits::check_motion_size(static_cast<std::int64_t>(o.total_frames()), rig.skeleton.channel_count(),
                            "--cycles " + std::to_string(o.cycles) + " of " + std::to_string(o.cycle_frames()) + " frames");
  if (static_cast<std::int64_t>(o.cycle_frames()) * n > limits::kMaxPoses)
    throw std::invalid_argument("a gait cycle of " + std::to_string(o.cycle_frames()) + " frames on a rig of " +
                                std::to_string(n) + " joints is more than the " + std::to_string(limits::kMaxPoses) +
                                " poses anyrig holds (docs/LIMITS.md)");
  const ClosedCycle cycle = close_cycle(P, T, n, rig.layout.hub);
  const int per = o.cycle_frames();
  std::vector<SolvedFrame> frames = solve_frames(rig, cycle, T, per);
  if (o.arm_swing > 0) {
    std::vector<std::vector<Mat3>> locals;
    locals.reserve(frames.size());
    for (SolvedFrame& f : frames) locals.push_back(std::move(f.local));
    swing_arms(rig, o.arm_swing, locals);
    for (std::size_t i = 0; i < frames.size(); ++i) frames[i].local = std::move(locals[i]);
  }
  const FrameWriter writer(rig, o.root_motion);
  Travel travel;
  if (o.plant_feet && rig.layout.leg_tips.size() == 2) {
    ground_feet(rig, frames, o, T);
    travel = planted_travel(rig, frames, writer, o, T);
    if (o.lock_feet) lock_feet(rig, frames, travel, o, T);
  } else {
    for (const SolvedFrame& f : frames) travel.hub_at.push_back(f.hub);
    travel.per_cycle = cycle.drift * (1.0 / rig.reference.scale);  // rig units, as solve_frames()
  }
  // Repeat the cycle; the root carries on by one cycle's travel each time.
  Motion m;
  m.frames = o.total_frames();
  m.channels = rig.skeleton.channel_count();
  m.frame_time = 1.0 / o.fps;
  m.values.assign(static_cast<std::size_t>(m.frames) * m.channels, 0.0);
  const Vec3 start(travel.hub_at[0].x(), 0, travel.hub_at[0].z());
  const bool followers = std::any_of(rig.layout.roles.begin(), rig.layout.roles.end(),
                                     [](const JointRole& r) { return r.follows >= 0; });
  for (int f = 0; f < m.frames; ++f) {
    const int i = f % per, c = f / per;
    Vec3 at = travel.hub_at[i] - start + static_cast<double>(c) * travel.per_cycle;
    if (o.in_place || o.root_motion == RootMotion::none) at.x() = at.z() = 0;
    at.y() += rig.sole.depth;  // the soles on the floor, the lowest foot joints above it
    writer.write(frames[i], at, m.frame(f), f > 0 ? m.frame(f - 1) : nullptr);
    if (followers) write_followers(rig.skeleton, rig.layout, m.frame(f), f > 0 ? m.frame(f - 1) : nullptr);
  }
  return m;
}

}  // namespace anyrig
