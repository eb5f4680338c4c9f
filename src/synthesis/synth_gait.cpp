// The gait model: curves over the cycle phase after Winter's normal-gait data, and each
// joint's local rotation at a phase (docs/SYNTH.md, "The gait model").
#include "synthesis/synth_gait.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace anyrig::synth {

void draw_gait(Rng& rng, Design& d) {
  d.stride_ratio = rng.uniform(1.2, 1.65);
  const double stride_m = d.stride_ratio * d.leg_m;
  // Froude-like cadence: longer legs swing slower.
  d.cadence = rng.uniform(0.24, 0.29) * std::sqrt(9.81 / d.leg_m);
  d.phase0 = rng.uniform();
  d.left_first = rng.chance(0.5);
  d.heading_deg = rng.uniform(-180.0, 180.0);
  d.start = Vec3(rng.uniform(-2, 2), 0, rng.uniform(-2, 2)) * d.units;
  // Hip: the feet sweep about one step (half a stride) under the hip in each stance.
  const double s = std::clamp(stride_m / (4.0 * d.leg_m), 0.1, 0.6);
  d.hip_amp = std::asin(s) * 180 / kPi * rng.normal(1.0, 0.03, 0.92, 1.08);
  d.hip_mean = rng.uniform(-2, 3);  // the thigh swings about the vertical
  const double vigour = (d.stride_ratio - 1.2) / 0.45;  // 0 slow .. 1 brisk
  d.knee_stance = rng.uniform(10, 18) + 4 * vigour;
  d.knee_swing = rng.uniform(56, 64) + 4 * vigour;
  d.knee_base = rng.uniform(2, 6);
  d.ankle_dorsi = rng.uniform(7, 12);
  d.ankle_plantar = rng.uniform(12, 20) + 4 * vigour;
  d.ankle_load = rng.uniform(3, 7);
  d.toe_ext = rng.uniform(20, 35);
  d.heel_strike = rng.uniform(10, 20);
  d.heel_rise = rng.uniform(8, 15);
  d.toe_off = rng.uniform(35, 50);
  d.toe_out = rng.uniform(2, 10);
  d.pelvis_yaw = rng.uniform(3, 6) + 2 * vigour;
  d.pelvis_list = rng.uniform(2.5, 5.5);
  d.pelvis_tilt = rng.uniform(0, 4);
  d.pelvis_tilt_osc = rng.uniform(0.8, 2.0);
  d.sway = rng.uniform(0.015, 0.035) * d.height_m / 1.75;
  d.spine_counter = rng.uniform(0.8, 1.5);
  d.spine_lean = rng.uniform(1, 5);
  d.head_pitch = rng.uniform(-3, 5);
  d.head_nod = rng.uniform(0.5, 1.5);
  d.arm_down = 90.0 - d.arm_pose_deg - rng.uniform(6, 12);
  d.arm_swing = d.hip_amp * rng.uniform(0.55, 1.0);
  d.arm_mean = rng.uniform(0, 5);
  d.elbow_base = rng.uniform(12, 25);
  d.elbow_swing = rng.uniform(5, 15);
  d.wrist = rng.uniform(3, 12);
  d.finger_curl = rng.uniform(8, 25);
  d.clav_elev = rng.uniform(0.5, 2.5);
}

// ---------------------------------------------------------------------------------------------
// Curves over the cycle phase.

double bump(double p, double c, double w_rise, double w_fall) {
  double x = p - c;
  x -= std::floor(x + 0.5);  // wrapped to [-0.5, 0.5)
  const double w = x < 0 ? w_rise : w_fall;
  return std::exp(-0.5 * (x / w) * (x / w));
}

double keyed(double p, const std::initializer_list<std::pair<double, double>>& keys) {
  const auto* k = keys.begin();
  const int n = static_cast<int>(keys.size());
  p -= std::floor(p);
  auto at = [&](int i) {  // key i with its phase unwrapped around the cycle
    const int m = ((i % n) + n) % n;
    const double shift = std::floor(static_cast<double>(i) / n);
    return std::pair<double, double>{k[m].first + shift, k[m].second};
  };
  int i = n - 1;
  for (int j = 0; j < n; ++j)
    if (k[j].first <= p) i = j;
  if (p < k[0].first) i = -1;
  const auto p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
  const double t = (p - p1.first) / (p2.first - p1.first);
  // tangents from the neighbours (non-uniform spacing)
  const double m1 = (p2.second - p0.second) / (p2.first - p0.first) * (p2.first - p1.first);
  const double m2 = (p3.second - p1.second) / (p3.first - p1.first) * (p2.first - p1.first);
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * p1.second + (t3 - 2 * t2 + t) * m1 + (-2 * t3 + 3 * t2) * p2.second +
         (t3 - t2) * m2;
}

double hip_curve(double p) {
  return keyed(p, {{0.0, 0.9}, {0.1, 0.8}, {0.2, 0.43}, {0.3, -0.05}, {0.4, -0.5}, {0.53, -1.0}, {0.6, -0.6},
                   {0.7, 0.3}, {0.8, 0.82}, {0.9, 1.0}});
}

double stance_weight(double p) {
  return std::clamp(keyed(p, {{0.0, 1.0}, {0.56, 1.0}, {0.63, 0.5}, {0.7, 0.0}, {0.88, 0.0}, {0.94, 0.5}, {0.98, 1.0}}), 0.0, 1.0);
}

// ---------------------------------------------------------------------------------------------
// The legs: the pelvis' motion, a leg's scalars, its joints' factors.

GaitPhase gait_phase(const Design& d, double p) {
  const double w = kTwoPi;
  GaitPhase g;
  g.p = p;
  g.hipc = hip_curve(p);                      // +1: left hip most flexed
  g.hipc_other = hip_curve(right_leg_phase(p));  // the right side's
  g.pyaw = -d.pelvis_yaw * g.hipc;            // left side forward with left leg
  g.plist = d.pelvis_list * std::sin(w * (p - 0.05));  // raise left in left stance
  g.ptilt = d.pelvis_tilt + d.pelvis_tilt_osc * std::cos(2 * w * p);
  return g;
}

LegScalars leg_scalars(const Design& d, double leg_p) {
  LegScalars c;
  c.abd = bump(leg_p, 0.72, 0.12);
  c.knee = d.knee_base + d.knee_stance * bump(leg_p, 0.13, 0.06) + d.knee_swing * bump(leg_p, 0.72, 0.11, 0.09);
  c.dorsi = keyed(leg_p, {{0.0, 0.0}, {0.06, -d.ankle_load}, {0.25, 0.5 * d.ankle_dorsi},
                          {0.42, d.ankle_dorsi}, {0.52, 0.3 * d.ankle_dorsi}, {0.62, -d.ankle_plantar},
                          {0.7, -0.3 * d.ankle_plantar}, {0.8, 1.0}, {0.9, 2.0}});
  // In stance the foot follows the ground (heel strike, flat, heel rise, toe-off),
  // whatever the leg above does; in swing the ankle follows its own curve.
  c.pitch = keyed(leg_p, {{0.0, d.heel_strike}, {0.08, 0.0}, {0.3, 0.0}, {0.4, -0.3 * d.heel_rise}, {0.5, -d.heel_rise},
                          {0.62, -d.toe_off}, {0.7, -0.7 * d.toe_off}, {0.88, 5.0}});
  c.stance = stance_weight(leg_p);
  return c;
}

void leg_factors(const Design& d, const Part& q, const GaitPhase& g, double heading_deg, const LegScalars& leg,
                 LegFactors& f) {
  const int s = q.side;
  const double lc = s > 0 ? g.hipc : g.hipc_other;  // hip_curve(leg_p), once a pose a side
  switch (q.role) {
    case Role::Root: f.a = ry(heading_deg + g.pyaw) * rx(g.ptilt) * rz(g.plist); break;
    case Role::UpLeg: {
      const double abd = -0.8 * g.plist + s * 2.0 * leg.abd;
      const double rot = -0.6 * g.pyaw + s * d.toe_out;
      f.a = rz(abd);
      f.c = ry(rot);
      f.x = lc;
      break;
    }
    case Role::Leg: f.a = rx(leg.knee); break;
    case Role::Foot: {
      f.a = rx(-leg.dorsi);
      f.qa = Quat(f.a);
      f.swing = f.qa.toRotationMatrix();
      f.b = foot_heading(d, s, heading_deg);
      f.c = rx(-leg.pitch);
      f.x = leg.stance;
      break;
    }
    case Role::Toe: {
      // The toes stay flat on the ground as the heel rises.
      const double w = leg.stance;
      f.a = rx(-(w * std::max(0.0, -leg.pitch) * 0.9 + (1 - w) * 0.2 * d.toe_ext));
      break;
    }
    default: f.a = Mat3::Identity(); break;  // HipJoint
  }
}

Mat3 thigh_flex(const Design& d, double x) {
  const double flex = d.hip_mean + d.hip_amp * x;
  return rx(-flex);
}

// ---------------------------------------------------------------------------------------------
// A whole pose.

namespace {

Mat3 about(const Vec3& axis, double deg) {
  return Eigen::AngleAxisd(deg * kPi / 180.0, axis.normalized()).toRotationMatrix();
}
Mat3 partial(const Mat3& r, double t) {
  return Quat::Identity().slerp(t, Quat(r)).normalized().toRotationMatrix();
}

/// Which of a side's 8 shared hand rotations a Hand or Finger joint takes (0-15): the hand, or
/// the thumb's or the other fingers' segment 0, 1 or 2+.
int hand_slot(const Part& q) {
  return (q.side > 0 ? 8 : 0) + (q.role == Role::Hand ? 0 : 1 + (q.index == 0 ? 0 : 3) + std::min(q.seg, 2));
}

/// The local rotations of one pose, joint after joint in depth-first order. What joints share
/// at a phase is made once a pose: a side's leg scalars, the spine segments' one rotation, a
/// side's hand wave, and the rotation of each hand slot (hand_slot()).
class PoseRotations {
 public:
  PoseRotations(const Design& d, double p, double heading_deg)
      : d_(d), p_(p), heading_(heading_deg), g_(gait_phase(d, p)) {
    const double w = kTwoPi;
    target_head_ = ry(heading_deg) * rx(d.head_pitch + d.head_nod * std::cos(2 * w * (p - 0.1)));
    arm_dir_l_ = Vec3(std::cos(d.arm_pose_deg * kPi / 180), -std::sin(d.arm_pose_deg * kPi / 180), 0);
    // how many steadying joints (necks + head) there are, for sharing the head correction
    for (const auto& q : d.parts) steady_total_ += q.role == Role::Neck || q.role == Role::Head;
    for (const auto& q : d.parts) spines_ += q.role == Role::Spine;
  }

  /// Joint q's local rotation; `world`: the world rotations of the joints before it.
  Mat3 local(const Part& q, const std::vector<Mat3>& world) {
    const int s = q.side;
    const double leg_p = s > 0 ? p_ : right_leg_phase(p_);  // 0 = this side's heel strike
    const double lc = s > 0 ? g_.hipc : g_.hipc_other;     // hip_curve(leg_p), once a pose a side
    if (is_leg_role(q.role)) return leg(q, leg_p, q.parent < 0 ? nullptr : &world[q.parent]);
    switch (q.role) {
      case Role::Spine: return spine();
      case Role::Neck:
      case Role::Head: return steadying(world[q.parent]);
      case Role::Hand:
      case Role::Finger: return hand(q, leg_p);
      default: return arm(q, lc);  // Clavicle, Arm, ForeArm
    }
  }

 private:
  Mat3 leg(const Part& q, double leg_p, const Mat3* world_parent) {
    const int s = q.side;
    if (s != 0 && !leg_done_[s > 0]) {
      leg_sc_[s > 0] = leg_scalars(d_, leg_p);
      leg_done_[s > 0] = true;
    }
    LegFactors f;
    leg_factors(d_, q, g_, heading_, leg_sc_[s > 0], f);
    return leg_rotation(q.role, f, world_parent, [&](const LegFactors& t) { return thigh_flex(d_, t.x); });
  }

  // every spine segment takes the same share of the pelvis' counter-motion
  Mat3 spine() {
    if (!spine_done_) {
      const double w = kTwoPi;
      const double k = 1.0 / spines_;
      spine_rot_ = ry(-g_.pyaw * d_.spine_counter * k) * rz(-0.7 * g_.plist * k) *
                   rx((d_.spine_lean + 0.6 * std::cos(2 * w * p_)) * k);
      spine_done_ = true;
    }
    return spine_rot_;
  }

  // the neck joints and the head share the correction that keeps the head on its target
  Mat3 steadying(const Mat3& world_parent) {
    const Mat3 corr = world_parent.transpose() * target_head_;
    const Mat3 R = partial(corr, 1.0 / (steady_total_ - steady_seen_));
    ++steady_seen_;
    return R;
  }

  Mat3 arm(const Part& q, double lc) {
    const int s = q.side;
    const double w = kTwoPi;
    switch (q.role) {
      case Role::Clavicle: return rz(s * d_.clav_elev * (0.5 + 0.5 * std::cos(2 * w * p_))) * ry(s * 1.5 * lc);
      case Role::Arm: {
        const double swing = d_.arm_mean - d_.arm_swing * lc;  // forward when the other leg is
        return rx(-swing) * rz(-s * d_.arm_down);
      }
      default: {  // ForeArm
        const Vec3 dir(s * arm_dir_l_.x(), arm_dir_l_.y(), 0);
        const double e = d_.elbow_base + d_.elbow_swing * 0.5 * (1.0 - lc);
        return about(dir.cross(Vec3::UnitZ()), e);
      }
    }
  }

  // wrist and finger curl towards the palm, with a side's wave
  Mat3 hand(const Part& q, double leg_p) {
    const int s = q.side;
    const int slot = hand_slot(q);
    if (hand_done_[slot]) return hand_rot_[slot];
    const double w = kTwoPi;
    const Vec3 dir(s * arm_dir_l_.x(), arm_dir_l_.y(), 0);
    Vec3 palm = -Vec3::UnitY() - dir * dir.dot(-Vec3::UnitY());
    const Vec3 axis = dir.cross(palm.normalized());
    double a = q.role == Role::Hand ? d_.wrist : d_.finger_curl * (1.0 + 0.3 * q.seg);
    if (q.role == Role::Finger && q.index == 0) a *= 0.4;
    if (!wave_done_[s > 0]) {
      hand_wave_[s > 0] = 2.0 * std::cos(w * leg_p);
      wave_done_[s > 0] = true;
    }
    a += hand_wave_[s > 0];
    hand_rot_[slot] = about(axis, a);
    hand_done_[slot] = true;
    return hand_rot_[slot];
  }

  const Design& d_;
  double p_, heading_;
  GaitPhase g_;
  Mat3 target_head_;
  Vec3 arm_dir_l_;
  int steady_total_ = 0, steady_seen_ = 0, spines_ = 0;
  LegScalars leg_sc_[2];  // right, left
  bool leg_done_[2] = {};
  Mat3 spine_rot_;
  bool spine_done_ = false;
  double hand_wave_[2];  // 2 cos(w leg_p) of each side's hand
  bool wave_done_[2] = {};
  Mat3 hand_rot_[16];
  bool hand_done_[16] = {};
};

}  // namespace

void gait_pose(const Design& d, double p, double heading_deg, PoseOut& out) {
  const std::size_t n = d.parts.size();
  out.local.resize(n);
  out.world.resize(n);
  out.pos.resize(n);
  out.points.clear();
  PoseRotations rotations(d, p, heading_deg);
  for (std::size_t j = 0; j < n; ++j) {
    const Part& q = d.parts[j];
    out.local[j] = rotations.local(q, out.world);
    place(q, j, out.local[j], out.world, out.pos);
    joint_points(d, q, out.world[j], out.pos[j], [&](const auto& v) { out.points.push_back(v); });
  }
}

std::vector<int> shared_rotations(const Design& d) {
  const std::size_t n = d.parts.size();
  int slot_joint[16];
  std::fill_n(slot_joint, 16, -1);
  std::vector<int> same_as(n, -1);
  for (std::size_t j = 0; j < n; ++j) {
    const Part& q = d.parts[j];
    if (q.role != Role::Hand && q.role != Role::Finger) continue;
    int& first = slot_joint[hand_slot(q)];
    if (first < 0) first = static_cast<int>(j);
    else same_as[j] = first;
  }
  return same_as;
}

}  // namespace anyrig::synth
