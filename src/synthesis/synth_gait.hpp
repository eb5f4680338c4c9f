// The walk as a pose model (internal to src/synthesis): the gait's parameters drawn into a
// Design, its curves over the cycle phase, and each joint's local rotation built as a matrix
// in the rig's rest frame (Y up, facing +Z, left at +X). gait_pose() makes a whole pose; the
// stride calibration (synth_travel.hpp) makes the legs' alone from the same pieces: the leg
// factors, leg_rotation(), place() and joint_points().
#pragma once
#include <initializer_list>
#include <utility>
#include <vector>

#include "rig/kinematics.hpp"
#include "synthesis/synth_design.hpp"
#include "synthesis/synth_random.hpp"

namespace anyrig::synth {

/// Draws the gait's parameters, after the rig (they depend on its leg length).
void draw_gait(Rng& rng, Design& d);

/// Periodic bump centred at c with widths w_rise before and w_fall after (phase units).
double bump(double p, double c, double w_rise, double w_fall);
inline double bump(double p, double c, double w) { return bump(p, c, w, w); }

/// Smooth (C1) periodic curve through keys (phase, value), phases increasing in [0, 1):
/// a Catmull-Rom spline, with the first key following the last.
double keyed(double p, const std::initializer_list<std::pair<double, double>>& keys);

/// Thigh flexion over the cycle, -1 (most extended, 53%) to +1 (most flexed, 90%), after
/// Winter's normal-gait hip angle: fast flexion in swing, slow extension in stance.
double hip_curve(double p);

/// 1 while the foot is on the ground (heel strike to toe-off), 0 in swing, smooth between.
double stance_weight(double p);

/// The right leg's phase at pose phase p in [0, 1): half a cycle on (0 = its heel strike).
inline double right_leg_phase(double p) { return p < 0.5 ? p + 0.5 : p - 0.5; }

inline Mat3 rx(double deg) { return axis_rotation(0, deg); }
inline Mat3 ry(double deg) { return axis_rotation(1, deg); }
inline Mat3 rz(double deg) { return axis_rotation(2, deg); }

/// What a pose at cycle phase p shares between its joints: the pelvis' motion.
struct GaitPhase {
  double p = 0;
  double hipc = 0, hipc_other = 0;  // hip_curve of the left and of the right side
  double pyaw = 0, plist = 0, ptilt = 0;
};
GaitPhase gait_phase(const Design& d, double p);

/// What a leg's joints take of the gait at one phase of that leg (leg_p: 0 = its heel strike),
/// whichever side: computed once a leg and a pose, shared by its joints.
struct LegScalars {
  double abd = 0;     // the hip's abduction bump
  double knee = 0;    // knee flexion
  double dorsi = 0;   // ankle dorsiflexion (swing)
  double pitch = 0;   // the foot's ground pitch (stance), the toes' too
  double stance = 0;  // stance_weight
};
LegScalars leg_scalars(const Design& d, double leg_p);

/// The factors of a leg joint's (root to toes) local rotation at one phase that do not depend
/// on the hip amplitude, the one quantity the stride calibration changes; leg_rotation() puts
/// them together. The knee's, the foot's and the toes' depend on their leg's phase alone, but
/// for the foot's b (foot_heading()); the root's and the thigh's on the pose's pelvis too.
struct LegFactors {
  Mat3 a = Mat3::Identity(), b = Mat3::Identity(), c = Mat3::Identity();
  Quat qa = Quat::Identity();       // the foot's: Quat(a), for the slerp
  Mat3 swing = Mat3::Identity();    // the foot's: qa's matrix, its rotation in swing (x = 0)
  double x = 0;                     // the thigh's hip_curve, the foot's stance weight
  int leg_phase = -1;               // the thigh's, in the leg table: its leg's phase on the table's grid
  Mat3 planted = Mat3::Identity();  // the foot's, in the leg table: its world rotation at x = 1, b c
};

/// `leg`: leg_scalars at this joint's side's leg phase (unused by the root and hip joints).
void leg_factors(const Design& d, const Part& q, const GaitPhase& g, double heading_deg, const LegScalars& leg,
                 LegFactors& f);

/// The foot's factor b: the walk's heading and the side's toe-out (the ground's yaw under it).
inline Mat3 foot_heading(const Design& d, int side, double heading_deg) { return ry(heading_deg + side * d.toe_out); }

/// The thigh's flexion, the one factor with the hip amplitude in it; x: hip_curve at its leg's phase.
Mat3 thigh_flex(const Design& d, double x);

/// A leg joint's local rotation from its factors; `world_parent`: its parent's world rotation
/// in this pose (null for the root; the foot follows the ground). `flex(f)` gives the thigh's
/// flexion, thigh_flex(d, f.x) or the same matrix kept from an earlier call.
template <class Flex>
Mat3 leg_rotation(Role role, const LegFactors& f, const Mat3* world_parent, Flex&& flex) {
  switch (role) {
    case Role::UpLeg: return f.a * flex(f) * f.c;
    case Role::Foot: {
      // slerp(a, ground, x); at x = 0 (swing) and x = 1 (stance, the clamped stance weight:
      // 74% of the cycle) the slerp's weights are exactly 1 and 0, and its ends come out as
      // they go in (the sign of a quaternion does not change its matrix).
      if (f.x == 0.0) return f.swing;
      const Mat3 ground = world_parent->transpose() * f.b * f.c;
      if (f.x == 1.0) return Quat(ground).toRotationMatrix();
      return f.qa.slerp(f.x, Quat(ground)).toRotationMatrix();
    }
    default: return f.a;
  }
}

/// Joint j's world rotation and position from its local rotation R and its parent's (the root
/// at the origin).
inline void place(const Part& q, std::size_t j, const Mat3& R, std::vector<Mat3>& world, std::vector<Vec3>& pos) {
  if (q.parent < 0) {
    world[j] = R;
    pos[j] = Vec3::Zero();
  } else {
    world[j].noalias() = world[q.parent] * R;
    pos[j].noalias() = pos[q.parent] + world[q.parent] * q.offset;
  }
}

/// Joint q's points (point_count(q) of them) from its world rotation W and position P, in
/// order: put(P), put(its End Site), put(the heel under a foot; BVH rigs have no joint there).
/// `put` takes each point as an Eigen expression and evaluates it where it stores it: made into
/// a Vec3 first, the compiler contracts the sum differently under -march=native and the last
/// bits change.
template <class Put>
void joint_points(const Design& d, const Part& q, const Mat3& W, const Vec3& P, Put&& put) {
  put(P);
  if (q.end) put(P + W * q.end_offset);
  if (q.role == Role::Foot) put(P + W * d.heel);
}

struct PoseOut {
  std::vector<Mat3> local;   // local rotation of each joint
  std::vector<Vec3> points;  // world positions of joints, End Sites and heels (root at the origin)
  std::vector<Mat3> world;   // world rotation of each joint
  std::vector<Vec3> pos;     // world position of each joint (root at the origin)
};

/// Local rotations of every joint at cycle phase p (0: left heel strike), their world
/// rotations and positions, and the pose's points (joint_points() of each joint in order), with
/// the root translation at the origin.
void gait_pose(const Design& d, double p, double heading_deg, PoseOut& out);

/// For each joint, the earlier joint whose local rotation gait_pose gives it at every phase
/// (a side's hand and fingers of one kind share one), or -1.
std::vector<int> shared_rotations(const Design& d);

}  // namespace anyrig::synth
