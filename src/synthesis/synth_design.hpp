// One procedural clip as drawn (internal to src/synthesis): the rig's parts in depth-first
// order and every number of its walk. draw_rig (synth_rig.hpp) fills the rig's half, draw_gait
// (synth_gait.hpp) the walk's; the pose model, the travel and both outputs read it.
#pragma once
#include <string>
#include <vector>

#include "rig/skeleton.hpp"

namespace anyrig::synth {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

enum class Role { Root, HipJoint, UpLeg, Leg, Foot, Toe, Spine, Neck, Head, Clavicle, Arm, ForeArm, Hand, Finger };

/// The joints from the root to the toes, whose rotations the gait model builds from leg factors.
inline bool is_leg_role(Role r) {
  return r == Role::Root || r == Role::HipJoint || r == Role::UpLeg || r == Role::Leg || r == Role::Foot ||
         r == Role::Toe;
}

struct Part {
  Role role = Role::Root;
  int side = 0;    ///< +1 left, -1 right, 0 centre
  int index = 0;   ///< spine/neck segment, finger number (0 = thumb)
  int seg = 0;     ///< finger segment
  int parent = -1;
  Vec3 offset = Vec3::Zero();  ///< metres until scaled, then rig units
  bool end = false;
  Vec3 end_offset = Vec3::Zero();
  std::string name;
  std::vector<int> axes;  ///< rotation channel order (0 = X)
  bool six = false;       ///< position channels too
};

/// How many points a joint adds to a pose's points (PoseOut::points): its position, its End
/// Site, and under a foot the heel (a contact point that is not a joint).
inline int point_count(const Part& q) { return 1 + q.end + (q.role == Role::Foot); }

/// Every drawn quantity of one clip.
struct Design {
  std::vector<Part> parts;
  double units = 1.0;        // rig units per metre
  double height_m = 1.7;
  double leg_m = 0.9;        // hip joint centre to the ground at rest
  double fps = 30.0;
  Vec3 heel = Vec3::Zero();  // heel contact point from the ankle (rig units; not a joint)
  double arm_pose_deg = 0;   // rest arm angle below horizontal (0: T-pose)
  // gait
  double stride_ratio = 1.4; // stride / leg length
  double cadence = 1.0;      // cycles per second
  double phase0 = 0;         // cycle phase at t = 0
  bool left_first = true;
  double heading_deg = 0;
  Vec3 start = Vec3::Zero(); // start position on the ground (rig units)
  double hip_amp = 20, hip_mean = 6;
  double knee_stance = 15, knee_swing = 60, knee_base = 4;
  double ankle_dorsi = 10, ankle_plantar = 16, ankle_load = 5;
  double toe_ext = 28;
  double heel_strike = 15, heel_rise = 18, toe_off = 42;  // stance foot pitch keys
  double toe_out = 6;
  double pelvis_yaw = 4, pelvis_list = 4, pelvis_tilt = 2, pelvis_tilt_osc = 1.5;
  double sway = 0.025;       // metres
  double spine_counter = 1.2, spine_lean = 3;
  double head_pitch = 0, head_nod = 1;
  double arm_down = 80, arm_swing = 16, arm_mean = 3;
  double elbow_base = 18, elbow_swing = 10;
  double wrist = 8, finger_curl = 15;
  double clav_elev = 1.5;
};

}  // namespace anyrig::synth
