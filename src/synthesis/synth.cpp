// Procedural humanoid rigs with a walk, the project's embedded default data. See docs/SYNTH.md.
//
// A clip is built in three steps: draw a rig (topology, proportions, names, channels, units),
// draw a gait (stride, cadence, amplitudes, phase, heading), then evaluate the gait frame by
// frame: every joint's local rotation is built as a matrix in the rig's rest frame (Y up,
// facing +Z, left at +X) and decomposed into the joint's declared channel order. The root
// height is set from the rig's own geometry so that the lowest point touches y = 0, and the
// forward speed is the speed at which the supporting foot stays planted.
#include "synthesis/synth.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <system_error>

#include "rig/bvh.hpp"
#include "motion/clip.hpp"
#include "motion/resample.hpp"
#include "core/error.hpp"
#include "rig/kinematics.hpp"

namespace anyrig {

void SynthParams::check() const {
  if (rigs < 1) throw std::invalid_argument("synth: rigs must be at least 1 (got " + std::to_string(rigs) + ")");
  if (!(seconds > 0.0) || !std::isfinite(seconds))
    throw std::invalid_argument("synth: seconds must be a positive number (got " + std::to_string(seconds) + ")");
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

// ---------------------------------------------------------------------------------------------
// Randomness: splitmix64 to seed, xoshiro256** to draw, and conversions written out here so
// that the same seed gives the same numbers with every standard library.

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint64_t mix(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t a = seed;
  std::uint64_t h = splitmix64(a);
  std::uint64_t b = h ^ (index * 0xD1B54A32D192ED03ull + 0x8CB92BA72F3D8DD7ull);
  return splitmix64(b);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    std::uint64_t sm = seed;
    for (auto& w : s_) w = splitmix64(sm);
  }
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Approximately standard normal: the sum of four uniforms, rescaled (bounded by +-3.46).
  double normal() {
    double s = uniform() + uniform() + uniform() + uniform();
    return (s - 2.0) * 1.7320508075688772;
  }
  /// mean + sd * normal, clamped to [lo, hi].
  double normal(double mean, double sd, double lo, double hi) {
    return std::clamp(mean + sd * normal(), lo, hi);
  }
  bool chance(double p) { return uniform() < p; }
  /// Index drawn with the given (unnormalised) weights.
  int pick(std::initializer_list<double> weights) {
    double total = 0;
    for (double w : weights) total += w;
    double u = uniform() * total;
    int i = 0;
    for (double w : weights) {
      if (u < w) return i;
      u -= w;
      ++i;
    }
    return i - 1;
  }
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(uniform() * (hi - lo + 1));
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

// ---------------------------------------------------------------------------------------------
// Rig description.

enum class Role { Root, HipJoint, UpLeg, Leg, Foot, Toe, Spine, Neck, Head, Clavicle, Arm, ForeArm, Hand, Finger };

enum class Style { Cmu, Mixamo, Snake, Unreal };

const char* const kFingerCmu[5] = {"Thumb", "Index", "Middle", "Ring", "Pinky"};
const char* const kFingerLow[5] = {"thumb", "index", "middle", "ring", "pinky"};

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
  std::vector<int> axes;
  bool six = false;
};

std::string part_name(Style style, Role role, int side, int index, int seg) {
  const bool left = side > 0;
  const std::string LR = left ? "Left" : "Right";
  const std::string lr = left ? "l" : "r";
  auto num = [](int n, int width) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%0*d", width, n);
    return std::string(buf);
  };
  switch (style) {
    case Style::Cmu:
    case Style::Mixamo: {
      const std::string pre = style == Style::Mixamo ? "mixamorig:" : "";
      switch (role) {
        case Role::Root: return pre + "Hips";
        case Role::HipJoint: return pre + (style == Style::Cmu ? std::string(left ? "LHipJoint" : "RHipJoint") : LR + "HipJoint");
        case Role::UpLeg: return pre + LR + "UpLeg";
        case Role::Leg: return pre + LR + "Leg";
        case Role::Foot: return pre + LR + "Foot";
        case Role::Toe: return pre + LR + "ToeBase";
        case Role::Spine: return pre + "Spine" + (index == 0 ? "" : std::to_string(index));
        case Role::Neck: return pre + "Neck" + (index == 0 ? "" : std::to_string(index));
        case Role::Head: return pre + "Head";
        case Role::Clavicle: return pre + LR + "Shoulder";
        case Role::Arm: return pre + LR + "Arm";
        case Role::ForeArm: return pre + LR + "ForeArm";
        case Role::Hand: return pre + LR + "Hand";
        case Role::Finger: return pre + LR + "Hand" + kFingerCmu[index] + std::to_string(seg + 1);
      }
      break;
    }
    case Style::Snake:
      switch (role) {
        case Role::Root: return "hips";
        case Role::HipJoint: return lr + "_hip";
        case Role::UpLeg: return lr + "_thigh";
        case Role::Leg: return lr + "_shin";
        case Role::Foot: return lr + "_foot";
        case Role::Toe: return lr + "_toe";
        case Role::Spine: return "spine_" + std::to_string(index + 1);
        case Role::Neck: return "neck_" + std::to_string(index + 1);
        case Role::Head: return "head";
        case Role::Clavicle: return lr + "_clavicle";
        case Role::Arm: return lr + "_upperarm";
        case Role::ForeArm: return lr + "_forearm";
        case Role::Hand: return lr + "_hand";
        case Role::Finger: return lr + "_" + kFingerLow[index] + "_" + std::to_string(seg + 1);
      }
      break;
    case Style::Unreal:
      switch (role) {
        case Role::Root: return "pelvis";
        case Role::HipJoint: return "hip_" + lr;
        case Role::UpLeg: return "thigh_" + lr;
        case Role::Leg: return "calf_" + lr;
        case Role::Foot: return "foot_" + lr;
        case Role::Toe: return "ball_" + lr;
        case Role::Spine: return "spine_" + num(index + 1, 2);
        case Role::Neck: return "neck_" + num(index + 1, 2);
        case Role::Head: return "head";
        case Role::Clavicle: return "clavicle_" + lr;
        case Role::Arm: return "upperarm_" + lr;
        case Role::ForeArm: return "lowerarm_" + lr;
        case Role::Hand: return "hand_" + lr;
        case Role::Finger: return std::string(kFingerLow[index]) + "_" + num(seg + 1, 2) + "_" + lr;
      }
      break;
  }
  return "joint";
}

std::vector<int> order_axes(const char* order) {
  std::vector<int> axes;
  for (const char* c = order; *c; ++c) axes.push_back(*c - 'X');
  return axes;
}

const char* const kOrders[6] = {"ZXY", "ZYX", "XYZ", "YXZ", "YZX", "XZY"};
int draw_order(Rng& rng) { return rng.pick({0.26, 0.26, 0.2, 0.1, 0.09, 0.09}); }

/// Rest-pose world positions of every joint and End Site (rest: every rotation identity).
void rest_extent(const std::vector<Part>& parts, double& ymin, double& ymax) {
  std::vector<Vec3> pos(parts.size());
  ymin = std::numeric_limits<double>::infinity();
  ymax = -ymin;
  for (std::size_t j = 0; j < parts.size(); ++j) {
    pos[j] = parts[j].parent < 0 ? parts[j].offset : pos[parts[j].parent] + parts[j].offset;
    ymin = std::min(ymin, pos[j].y());
    ymax = std::max(ymax, pos[j].y());
    if (parts[j].end) {
      const Vec3 e = pos[j] + parts[j].end_offset;
      ymin = std::min(ymin, e.y());
      ymax = std::max(ymax, e.y());
    }
  }
}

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

/// Builds a rig: parts in depth-first order, offsets in metres for a ~1.0 m reference body
/// before scaling to the drawn height and units.
void draw_rig(Rng& rng, Design& d) {
  // Topology.
  const double profile = rng.uniform();
  const bool minimal = profile < 0.08, maximal = profile >= 0.08 && profile < 0.16;
  bool hipjoint = rng.chance(0.3), toes = rng.chance(0.7), head = rng.chance(0.9), clav = rng.chance(0.7);
  int spines = 1 + rng.pick({0.2, 0.3, 0.35, 0.15});
  int necks = rng.pick({0.2, 0.6, 0.2});
  const int fseg_pick = rng.pick({0.4, 0.3, 0.3});
  int finger_segs = fseg_pick == 0 ? 0 : fseg_pick == 1 ? 1 : 3;
  int fingers = rng.integer(1, 5);
  if (minimal) {
    hipjoint = toes = clav = false;
    head = true;
    spines = 1;
    necks = 0;
    finger_segs = 0;
  } else if (maximal) {
    hipjoint = toes = clav = head = true;
    spines = 4;
    necks = 2;
    finger_segs = 3;
    fingers = 5;
  }
  if (necks == 0) head = true;
  const Style style = static_cast<Style>(rng.pick({0.3, 0.25, 0.25, 0.2}));
  const bool legs_first = rng.chance(0.6);
  const bool left_first_child = rng.chance(0.75);
  const bool cmu_zero = rng.chance(0.35);  // zero-length hip joints / clavicles / first spine, as CMU

  // Proportions (fractions of height before the final rescale).
  const double legr = rng.normal(1.0, 0.04, 0.9, 1.1);
  const double torsor = rng.normal(1.0, 0.04, 0.9, 1.1);
  const double armr = rng.normal(1.0, 0.04, 0.9, 1.1);
  const double hipw = 0.052 * rng.normal(1.0, 0.06, 0.85, 1.15);
  const double shw = 0.13 * rng.normal(1.0, 0.05, 0.88, 1.12);
  const double headr = rng.normal(1.0, 0.05, 0.88, 1.12);
  const double footr = rng.normal(1.0, 0.05, 0.88, 1.12);
  const double thigh = 0.245 * legr, shank = 0.246 * legr, ankle_h = 0.043 * footr;
  const double hip_drop = 0.045;
  const double foot_fwd = 0.08 * footr, toe_len = 0.035 * footr, toe_h = 0.008;
  const double chest = 0.20 * torsor;  // root to top spine joint
  const double neck_base = 0.065 * torsor, neck_len = 0.06, head_len = 0.11 * headr;
  const double clav_up = 0.02, arm_up = 0.03;
  const double upper = 0.186 * armr, fore = 0.146 * armr, palm = 0.055 * armr, finger = 0.05 * armr;
  d.arm_pose_deg = rng.chance(0.4) ? rng.uniform(20, 45) : 0.0;
  const double ca = std::cos(d.arm_pose_deg * kPi / 180), sa = std::sin(d.arm_pose_deg * kPi / 180);
  auto asym = [&]() { return rng.normal(1.0, 0.002, 0.995, 1.005); };  // left/right

  // Channel orders.
  const int rig_order = draw_order(rng);
  const int root_order = rng.chance(0.3) ? draw_order(rng) : rig_order;
  const int order_mode = rng.pick({0.65, 0.2, 0.15});  // one order / per joint / arms differ
  const int arm_order = draw_order(rng);
  const int six_mode = rng.pick({0.6, 0.2, 0.2});      // none / every joint / some joints
  const double six_p = rng.uniform(0.1, 0.4);

  auto add = [&](Role role, int side, int index, int seg, int parent, Vec3 off) {
    Part p;
    p.role = role;
    p.side = side;
    p.index = index;
    p.seg = seg;
    p.parent = parent;
    p.offset = off;
    p.name = part_name(style, role, side, index, seg);
    int order = rig_order;
    if (role == Role::Root) order = root_order;
    else if (order_mode == 1) order = draw_order(rng);
    else if (order_mode == 2 && (role == Role::Clavicle || role == Role::Arm || role == Role::ForeArm || role == Role::Hand || role == Role::Finger)) order = arm_order;
    p.axes = order_axes(kOrders[order]);
    if (role != Role::Root) p.six = six_mode == 1 || (six_mode == 2 && rng.chance(six_p));
    d.parts.push_back(p);
    return static_cast<int>(d.parts.size()) - 1;
  };
  auto leaf = [&](int j, Vec3 end) {
    d.parts[j].end = true;
    d.parts[j].end_offset = end;
  };

  add(Role::Root, 0, 0, 0, -1, Vec3::Zero());
  auto leg = [&](int s) {
    const double k = asym();
    Vec3 hip(s * hipw, -hip_drop, 0.01);
    int parent = 0;
    if (hipjoint) {
      const Vec3 first = cmu_zero ? Vec3::Zero() : Vec3(hip * 0.5);
      parent = add(Role::HipJoint, s, 0, 0, parent, first);
      hip -= first;
    }
    int j = add(Role::UpLeg, s, 0, 0, parent, hip);
    j = add(Role::Leg, s, 0, 0, j, Vec3(0, -thigh * k, 0.004));
    j = add(Role::Foot, s, 0, 0, j, Vec3(0, -shank * k, -0.01));
    if (toes) {
      j = add(Role::Toe, s, 0, 0, j, Vec3(0, -(ankle_h - toe_h), foot_fwd));
      leaf(j, Vec3(0, 0, toe_len));
    } else {
      leaf(j, Vec3(0, -ankle_h, foot_fwd + toe_len));
    }
  };
  auto arm = [&](int s, int top) {
    const double k = asym();
    Vec3 shoulder(s * shw, neck_base - arm_up, -0.01);  // from the top spine joint
    int parent = top;
    if (clav) {
      const Vec3 first = cmu_zero ? Vec3::Zero() : Vec3(s * 0.02, clav_up, 0.0);
      parent = add(Role::Clavicle, s, 0, 0, parent, first);
      shoulder -= first;
    }
    const Vec3 dir(s * ca, -sa, 0);
    int j = add(Role::Arm, s, 0, 0, parent, shoulder);
    j = add(Role::ForeArm, s, 0, 0, j, dir * upper * k);
    const int hand = add(Role::Hand, s, 0, 0, j, dir * fore * k);
    if (finger_segs == 0) {
      leaf(hand, dir * (palm + finger));
      return;
    }
    static const int sets[6][5] = {{0}, {1}, {0, 1}, {0, 1, 2}, {0, 1, 2, 3}, {0, 1, 2, 3, 4}};
    const Vec3 across(0, 0, 1);  // fingers spread front (thumb, index) to back (pinky)
    for (int f = 0; f < fingers; ++f) {
      const int which = sets[fingers][f];
      Vec3 base, fdir;
      double len;
      if (which == 0) {  // thumb: nearer the wrist, pointing forward and along the arm
        base = dir * (palm * 0.3) + across * 0.02;
        fdir = (dir + across).normalized();
        len = finger * 0.9;
      } else {
        base = dir * palm + across * (0.012 * (2.5 - which));
        fdir = dir;
        len = finger * (which == 2 ? 1.05 : which == 4 ? 0.8 : 1.0);
      }
      int p = add(Role::Finger, s, which, 0, hand, base);
      if (finger_segs == 1) {
        leaf(p, fdir * len);
      } else {
        p = add(Role::Finger, s, which, 1, p, fdir * len * 0.45);
        p = add(Role::Finger, s, which, 2, p, fdir * len * 0.3);
        leaf(p, fdir * len * 0.25);
      }
    }
  };
  auto upper_body = [&]() {
    int j = 0;
    for (int k = 0; k < spines; ++k) {
      Vec3 off(0, chest / spines, k == 0 ? -0.01 : 0.004);
      if (k == 0 && cmu_zero && spines > 1) off = Vec3::Zero();
      if (cmu_zero && spines > 1 && k > 0) off = Vec3(0, chest / (spines - 1), 0.004);
      j = add(Role::Spine, 0, k, 0, j, off);
    }
    const int top = j;
    // neck and head
    int n = top;
    for (int k = 0; k < necks; ++k) n = add(Role::Neck, 0, k, 0, n, Vec3(0, k == 0 ? neck_base : neck_len / necks, 0.005));
    const double to_head = necks == 0 ? neck_base + neck_len : necks == 1 ? neck_len : neck_len / necks;
    if (head) {
      n = add(Role::Head, 0, 0, 0, n, Vec3(0, to_head, 0.01));
      leaf(n, Vec3(0, head_len, 0.0));
    } else {
      leaf(n, Vec3(0, to_head + head_len, 0.01));
    }
    if (left_first_child) {
      arm(+1, top);
      arm(-1, top);
    } else {
      arm(-1, top);
      arm(+1, top);
    }
  };
  auto legs = [&]() {
    if (left_first_child) {
      leg(+1);
      leg(-1);
    } else {
      leg(-1);
      leg(+1);
    }
  };
  if (legs_first) {
    legs();
    upper_body();
  } else {
    upper_body();
    legs();
  }

  // Scale to the drawn height and units.
  d.height_m = rng.uniform(1.4, 2.0);
  const int unit = rng.pick({0.4, 0.2, 0.15, 0.25});
  d.units = unit == 0 ? 100.0 : unit == 1 ? 1.0 : unit == 2 ? 1.0 / 0.0254 : 1.0 / 0.0564;
  double ymin, ymax;
  rest_extent(d.parts, ymin, ymax);
  const double to_m = d.height_m / (ymax - ymin);
  const double scale = to_m * d.units;
  for (auto& p : d.parts) {
    p.offset *= scale;
    p.end_offset *= scale;
  }
  d.heel = Vec3(0, -ankle_h, -0.04 * footr) * scale;
  d.leg_m = (thigh + shank + ankle_h) * to_m;
  d.fps = std::array<double, 3>{30.0, 60.0, 120.0}[rng.pick({0.35, 0.35, 0.3})];
}

/// Gait parameters, drawn after the rig (they depend on its leg length).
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
// The gait, as joint angles over the cycle phase.

/// Periodic bump centred at c with widths w_rise before and w_fall after (phase units).
double bump(double p, double c, double w_rise, double w_fall) {
  double x = p - c;
  x -= std::floor(x + 0.5);  // wrapped to [-0.5, 0.5)
  const double w = x < 0 ? w_rise : w_fall;
  return std::exp(-0.5 * (x / w) * (x / w));
}
double bump(double p, double c, double w) { return bump(p, c, w, w); }

/// Smooth (C1) periodic curve through keys (phase, value), phases increasing in [0, 1):
/// a Catmull-Rom spline, with the first key following the last.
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

/// Thigh flexion over the cycle, -1 (most extended, 53%) to +1 (most flexed, 90%), after
/// Winter's normal-gait hip angle: fast flexion in swing, slow extension in stance.
double hip_curve(double p) {
  return keyed(p, {{0.0, 0.9}, {0.1, 0.8}, {0.2, 0.43}, {0.3, -0.05}, {0.4, -0.5}, {0.53, -1.0}, {0.6, -0.6},
                   {0.7, 0.3}, {0.8, 0.82}, {0.9, 1.0}});
}

/// 1 while the foot is on the ground (heel strike to toe-off), 0 in swing, smooth between.
double stance_weight(double p) {
  return std::clamp(keyed(p, {{0.0, 1.0}, {0.56, 1.0}, {0.63, 0.5}, {0.7, 0.0}, {0.88, 0.0}, {0.94, 0.5}, {0.98, 1.0}}), 0.0, 1.0);
}

Mat3 rx(double deg) { return axis_rotation(0, deg); }
Mat3 ry(double deg) { return axis_rotation(1, deg); }
Mat3 rz(double deg) { return axis_rotation(2, deg); }
Mat3 about(const Vec3& axis, double deg) {
  return Eigen::AngleAxisd(deg * kPi / 180.0, axis.normalized()).toRotationMatrix();
}
Mat3 partial(const Mat3& r, double t) {
  return Quat::Identity().slerp(t, Quat(r)).normalized().toRotationMatrix();
}

struct PoseOut {
  std::vector<Mat3> local;   // local rotation of each joint
  std::vector<Vec3> points;  // world positions of joints, End Sites and heels (root at the origin)
  std::vector<Mat3> world;   // scratch: world rotation of each joint
  std::vector<Vec3> pos;     // scratch: world position of each joint
};

/// What a pose at cycle phase p shares between its joints: the pelvis' motion.
struct GaitPhase {
  double p = 0;
  double hipc = 0, hipc_other = 0;  // hip_curve of the left and of the right side
  double pyaw = 0, plist = 0, ptilt = 0;
};

GaitPhase gait_phase(const Design& d, double p) {
  const double w = kTwoPi;
  GaitPhase g;
  g.p = p;
  g.hipc = hip_curve(p);                                  // +1: left hip most flexed
  g.hipc_other = hip_curve(p < 0.5 ? p + 0.5 : p - 0.5);  // the right side's
  g.pyaw = -d.pelvis_yaw * g.hipc;                        // left side forward with left leg
  g.plist = d.pelvis_list * std::sin(w * (p - 0.05));     // raise left in left stance
  g.ptilt = d.pelvis_tilt + d.pelvis_tilt_osc * std::cos(2 * w * p);
  return g;
}

bool is_leg_role(Role r) {
  return r == Role::Root || r == Role::HipJoint || r == Role::UpLeg || r == Role::Leg || r == Role::Foot ||
         r == Role::Toe;
}

/// The factors of a leg joint's (root to toes) local rotation at one phase that do not depend
/// on the hip amplitude, the one quantity the stride calibration changes; leg_rotation() puts
/// them together. Split so that the calibration computes them once for its four tables.
struct LegFactors {
  Mat3 a = Mat3::Identity(), b = Mat3::Identity(), c = Mat3::Identity();
  Quat qa = Quat::Identity();  // the foot's: Quat(a), for the slerp
  double x = 0;
  int leg_phase = -1;  // the thigh's, in the leg table: the phase of its leg on the table's grid
  Mat3 swing = Mat3::Identity();  // the foot's, in the leg table: qa's matrix (its rotation at x = 0)
  Mat3 planted = Mat3::Identity();  // the foot's, in the leg table: its world rotation at x = 1, b c
};

/// What a leg's joints take of the gait at one phase of that leg (leg_p: 0 = its heel strike),
/// whichever side: computed once a leg and a pose, shared by its joints.
struct LegScalars {
  double abd = 0;     // the hip's abduction bump
  double knee = 0;    // knee flexion
  double dorsi = 0;   // ankle dorsiflexion (swing)
  double pitch = 0;   // the foot's ground pitch (stance), the toes' too
  double stance = 0;  // stance_weight
};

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

/// `leg`: leg_scalars at this joint's side's leg phase (unused by the root and hip joints).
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
      f.b = ry(heading_deg + s * d.toe_out);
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

/// The thigh's flexion, the one factor with the hip amplitude in it; x: hip_curve at its leg's phase.
Mat3 thigh_flex(const Design& d, double x) {
  const double flex = d.hip_mean + d.hip_amp * x;
  return rx(-flex);
}

/// The thigh's local rotation from its factors and its flexion (thigh_flex()).
Mat3 thigh_rotation(const LegFactors& f, const Mat3& flex) { return f.a * flex * f.c; }

/// A leg joint's local rotation from its factors; `world_parent`: its parent's world rotation
/// in this pose (the foot follows the ground).
Mat3 leg_rotation(const Design& d, Role role, const LegFactors& f, const Mat3* world_parent) {
  switch (role) {
    case Role::UpLeg: return thigh_rotation(f, thigh_flex(d, f.x));
    case Role::Foot: {
      const Mat3 ground = world_parent->transpose() * f.b * f.c;
      // slerp(a, ground, x); at x = 0 (swing) and x = 1 (stance, the clamped stance weight:
      // 74% of the cycle) the slerp's weights are exactly 1 and 0, and its ends come out as
      // they go in (the sign of a quaternion does not change its matrix).
      if (f.x == 0.0) return f.qa.toRotationMatrix();
      if (f.x == 1.0) return Quat(ground).toRotationMatrix();
      return f.qa.slerp(f.x, Quat(ground)).toRotationMatrix();
    }
    default: return f.a;
  }
}

/// Joint j's world rotation, position and points from its local rotation R.
inline void place_joint(const Design& d, std::size_t j, const Mat3& R, PoseOut& out) {
  const Part& q = d.parts[j];
  std::vector<Mat3>& world = out.world;
  std::vector<Vec3>& pos = out.pos;
  out.local[j] = R;
  if (q.parent < 0) {
    world[j] = R;
    pos[j] = Vec3::Zero();
  } else {
    world[j].noalias() = world[q.parent] * R;
    pos[j].noalias() = pos[q.parent] + world[q.parent] * q.offset;
  }
  out.points.push_back(pos[j]);
  if (q.end) out.points.push_back(pos[j] + world[j] * q.end_offset);
  // The heel touches the ground at heel strike; BVH rigs have no joint there.
  if (q.role == Role::Foot) out.points.push_back(pos[j] + world[j] * d.heel);
}

inline void skip_joint(const Part& q, PoseOut& out) {
  const int count = 1 + q.end + (q.role == Role::Foot);
  for (int c = 0; c < count; ++c) out.points.push_back(Vec3::Zero());
}

/// Which of a side's 8 shared hand rotations a Hand or Finger joint takes (0-15): the hand, or
/// the thumb's or the other fingers' segment 0, 1 or 2+.
int hand_slot(const Part& q) {
  return (q.side > 0 ? 8 : 0) + (q.role == Role::Hand ? 0 : 1 + (q.index == 0 ? 0 : 3) + std::min(q.seg, 2));
}

/// Local rotations of every joint at cycle phase p (0: left heel strike) and the world points
/// with the root translation at the origin. With `only`, the joints j where only[j] is false are
/// skipped (identity rotation, points at the origin); the others come out exactly as without
/// it, provided every one of them has its parent among them.
void gait_pose(const Design& d, double p, double heading_deg, PoseOut& out,
               const std::vector<char>* only = nullptr) {
  const auto& parts = d.parts;
  const std::size_t n = parts.size();
  out.local.assign(n, Mat3::Identity());
  out.world.resize(n);
  out.pos.resize(n);
  std::vector<Mat3>& world = out.world;
  out.points.clear();
  const double w = kTwoPi;
  // Pelvis.
  const GaitPhase g = gait_phase(d, p);
  const double hipc = g.hipc, hipc_other = g.hipc_other, pyaw = g.pyaw, plist = g.plist;
  const Mat3 target_head = ry(heading_deg) * rx(d.head_pitch + d.head_nod * std::cos(2 * w * (p - 0.1)));
  const Vec3 arm_dir_l(std::cos(d.arm_pose_deg * kPi / 180), -std::sin(d.arm_pose_deg * kPi / 180), 0);

  // How many steadying joints (necks + head) there are, for sharing the head correction.
  int steady_total = 0;
  for (const auto& q : parts) steady_total += q.role == Role::Neck || q.role == Role::Head;
  int steady_seen = 0;
  int spines = 0;
  for (const auto& q : parts) spines += q.role == Role::Spine;
  Mat3 hand_rot[16];
  bool hand_done[16] = {};
  Mat3 spine_rot;
  bool spine_done = false;
  double hand_wave[2];  // 2 cos(w leg_p) of each side's hand, once a pose
  bool wave_done[2] = {};
  LegScalars leg_sc[2];  // right, left: once a pose
  bool leg_done[2] = {};

  for (std::size_t j = 0; j < n; ++j) {
    const Part& q = parts[j];
    if (only && !(*only)[j]) {
      if (q.role == Role::Neck || q.role == Role::Head) ++steady_seen;
      skip_joint(q, out);
      continue;
    }
    const int s = q.side;
    const double leg_p = s > 0 ? p : (p < 0.5 ? p + 0.5 : p - 0.5);  // 0 = this side's heel strike
    const double lc = s > 0 ? hipc : hipc_other;  // hip_curve(leg_p), once a pose a side
    Mat3 R = Mat3::Identity();
    switch (q.role) {
      case Role::Root:
      case Role::HipJoint:
      case Role::UpLeg:
      case Role::Leg:
      case Role::Foot:
      case Role::Toe: {
        LegFactors f;
        if (s != 0 && !leg_done[s > 0]) {
          leg_sc[s > 0] = leg_scalars(d, leg_p);
          leg_done[s > 0] = true;
        }
        leg_factors(d, q, g, heading_deg, leg_sc[s > 0], f);
        R = leg_rotation(d, q.role, f, q.parent < 0 ? nullptr : &world[q.parent]);
        break;
      }
      case Role::Spine: {
        // every spine segment takes the same share of the pelvis' counter-motion: made once a pose
        if (!spine_done) {
          const double k = 1.0 / spines;
          spine_rot = ry(-pyaw * d.spine_counter * k) * rz(-0.7 * plist * k) *
                      rx((d.spine_lean + 0.6 * std::cos(2 * w * p)) * k);
          spine_done = true;
        }
        R = spine_rot;
        break;
      }
      case Role::Neck:
      case Role::Head: {
        const Mat3 corr = world[q.parent].transpose() * target_head;
        R = partial(corr, 1.0 / (steady_total - steady_seen));
        ++steady_seen;
        break;
      }
      case Role::Clavicle: R = rz(s * d.clav_elev * (0.5 + 0.5 * std::cos(2 * w * p))) * ry(s * 1.5 * lc); break;
      case Role::Arm: {
        const double swing = d.arm_mean - d.arm_swing * lc;  // forward when the other leg is
        R = rx(-swing) * rz(-s * d.arm_down);
        break;
      }
      case Role::ForeArm: {
        const Vec3 dir(s * arm_dir_l.x(), arm_dir_l.y(), 0);
        const double e = d.elbow_base + d.elbow_swing * 0.5 * (1.0 - lc);
        R = about(dir.cross(Vec3::UnitZ()), e);
        break;
      }
      case Role::Hand:
      case Role::Finger: {
        // A side's hand and fingers of one kind (the thumb or not, segment 0-2) share one
        // rotation at a phase: computed once a pose (the same numbers, made once).
        const int slot = hand_slot(q);
        if (hand_done[slot]) {
          R = hand_rot[slot];
          break;
        }
        const Vec3 dir(s * arm_dir_l.x(), arm_dir_l.y(), 0);
        Vec3 palm = -Vec3::UnitY() - dir * dir.dot(-Vec3::UnitY());
        const Vec3 axis = dir.cross(palm.normalized());
        double a = q.role == Role::Hand ? d.wrist : d.finger_curl * (1.0 + 0.3 * q.seg);
        if (q.role == Role::Finger && q.index == 0) a *= 0.4;
        if (!wave_done[s > 0]) {
          hand_wave[s > 0] = 2.0 * std::cos(w * leg_p);
          wave_done[s > 0] = true;
        }
        a += hand_wave[s > 0];
        R = about(axis, a);
        hand_rot[slot] = R;
        hand_done[slot] = true;
        break;
      }
    }
    place_joint(d, j, R, out);
  }
}

int lowest(const std::vector<Vec3>& pts) {
  int best = 0;
  for (int i = 1; i < static_cast<int>(pts.size()); ++i)
    if (pts[i].y() < pts[best].y()) best = i;
  return best;
}

/// Forward travel of the root over one gait cycle, as a table over the phase: the root
/// moves so that the supporting foot stays planted. At each phase the root's forward velocity
/// is minus the velocity (relative to the root) of each foot's contact point, its lowest point,
/// averaged over the feet with their stance weights. The stride is the travel over a cycle.
struct Travel {
  std::vector<double> x;  // travel at phase i / N, i = 0..N (x[0] = 0, x[N] = stride)
  double stride() const { return x.back(); }
  double at(double p) const {  // any phase, cycles accumulate
    const double cycles = std::floor(p);
    const double u = (p - cycles) * (x.size() - 1);
    const std::size_t i = std::min(static_cast<std::size_t>(u), x.size() - 2);
    const double t = u - i;
    return cycles * stride() + x[i] + (x[i + 1] - x[i]) * t;
  }
};

/// The points of each foot (ankle, heel, toe, End Sites) within PoseOut::points, and its side.
struct Feet {
  std::vector<std::vector<int>> points;
  std::vector<int> side;
};

Feet foot_points(const Design& d) {
  Feet out;
  auto& feet = out.points;
  auto& foot_side = out.side;
  {
    std::vector<int> owner(d.parts.size(), -1);
    int k = 0;
    for (std::size_t j = 0; j < d.parts.size(); ++j) {
      const Part& q = d.parts[j];
      if (q.role == Role::Foot) {
        owner[j] = static_cast<int>(feet.size());
        feet.emplace_back();
        foot_side.push_back(q.side);
      } else if (q.parent >= 0) {
        owner[j] = owner[q.parent];
      }
      const int count = 1 + q.end + (q.role == Role::Foot);
      for (int c = 0; c < count; ++c, ++k)
        if (owner[j] >= 0) feet[owner[j]].push_back(k);
    }
  }
  return out;
}

/// Height of the root above the ground: the feet on the ground (by stance weight) touch it,
/// and no point goes more than `slack` below it.
double root_height(const Design& d, const Feet& feet, const PoseOut& pose, double p, double slack) {
  double sum = 0, weight = 0;
  for (std::size_t f = 0; f < feet.points.size(); ++f) {
    double low = std::numeric_limits<double>::infinity();
    for (int k : feet.points[f]) low = std::min(low, pose.points[k].y());
    double leg_p = feet.side[f] > 0 ? p : p + 0.5;
    leg_p -= std::floor(leg_p);
    const double w = stance_weight(leg_p) + 1e-6;
    sum += w * low;
    weight += w;
  }
  const double all = pose.points[lowest(pose.points)].y();
  return std::max(-sum / weight, -all - slack);
}

/// The joints the feet's points depend on: the legs (root to toes), when every joint on the
/// way is one of them; else every joint.
std::vector<char> leg_joints(const Design& d) {
  const std::size_t n = d.parts.size();
  std::vector<char> on(n, 0);
  for (std::size_t j = 0; j < n; ++j) {
    const Part& q = d.parts[j];
    const bool leg = q.role == Role::Root || q.role == Role::HipJoint || q.role == Role::UpLeg ||
                     q.role == Role::Leg || q.role == Role::Foot || q.role == Role::Toe;
    on[j] = leg && (q.parent < 0 || on[q.parent]);
  }
  // every point of a foot must be computed: the foot's subtree entirely among the legs
  std::vector<int> owner(n, -1);
  for (std::size_t j = 0; j < n; ++j) {
    const Part& q = d.parts[j];
    if (q.role == Role::Foot) owner[j] = static_cast<int>(j);
    else if (q.parent >= 0) owner[j] = owner[q.parent];
    if (owner[j] >= 0 && !on[j]) return std::vector<char>(n, 1);
  }
  return on;
}

constexpr int kTravelPhases = 256;  ///< phases of travel_table

/// travel_table's leg factors at each of its phases, for one design: the calibration's four
/// tables differ in the hip amplitude alone, so what does not depend on it is computed once.
struct LegTable {
  std::vector<int> joints;    // the leg joints, in order
  std::vector<LegFactors> f;  // phase after phase: f[i * joints.size() + k]
  bool usable = false;        // every joint computed is a leg joint
};

/// Fills `t` (its vectors' storage reused: a table is 0.6 MB, and allocating it afresh for
/// every clip cost as much in page faults as a travel table does).
void leg_table(const Design& d, const std::vector<char>& legs, LegTable& t) {
  t.joints.clear();
  t.usable = false;
  for (std::size_t j = 0; j < legs.size(); ++j) {
    if (!legs[j]) continue;
    if (!is_leg_role(d.parts[j].role)) return;
    t.joints.push_back(static_cast<int>(j));
  }
  const std::size_t K = t.joints.size();
  t.f.resize(K * kTravelPhases);
  // a leg's phase is the pose's (left) or half a cycle on (right): on this grid, phase i of the
  // left leg and phase i + N/2 of the right are the same number (exact halves), so each leg
  // phase's scalars are computed once for both legs
  LegScalars sc[kTravelPhases];
  for (int i = 0; i < kTravelPhases; ++i) sc[i] = leg_scalars(d, static_cast<double>(i) / kTravelPhases);
  // The knee's, the foot's and the toes' factors depend on the leg's phase alone (and the
  // foot's b on its side, the same at every phase here, heading 0): a left joint's at phase i
  // are the right one's at i + N/2, computed once and copied. first[r][L]: the entry of t.f
  // that has role r's factors at leg phase L, or -1.
  int first[3][kTravelPhases];
  std::fill_n(&first[0][0], 3 * kTravelPhases, -1);
  int foot_b[2] = {-1, -1};  // the entry that has each side's foot b
  for (int i = 0; i < kTravelPhases; ++i) {
    const GaitPhase g = gait_phase(d, static_cast<double>(i) / kTravelPhases);
    for (std::size_t k = 0; k < K; ++k) {
      const Part& q = d.parts[t.joints[k]];
      const int leg_i = q.side > 0 ? i : (i + kTravelPhases / 2) % kTravelPhases;
      const int r = q.role == Role::Leg ? 0 : q.role == Role::Foot ? 1 : q.role == Role::Toe ? 2 : -1;
      const int at = static_cast<int>(i * K + k);
      LegFactors& f = t.f[at];
      const bool foot_side_known = r != 1 || foot_b[q.side > 0] >= 0;
      if (r >= 0 && first[r][leg_i] >= 0 && foot_side_known) {
        f = t.f[first[r][leg_i]];
        if (r == 1) {  // this side's b, and what is made of it
          f.b = t.f[foot_b[q.side > 0]].b;
          f.planted = f.b * f.c;
        }
        continue;
      }
      f = LegFactors{};
      leg_factors(d, q, g, 0.0, sc[leg_i], f);
      if (q.role == Role::UpLeg) f.leg_phase = leg_i;
      if (q.role == Role::Foot) {
        f.swing = f.qa.toRotationMatrix();
        f.planted = f.b * f.c;
      }
      if (r >= 0 && first[r][leg_i] < 0) first[r][leg_i] = at;
      if (r == 1 && foot_b[q.side > 0] < 0) foot_b[q.side > 0] = at;
    }
  }
  t.usable = true;
}

/// Where travel_table keeps the points of each leg joint of a table (pos, End Site, heel):
/// their index in a phase's block of foot points, or -1 for a point no foot has.
struct LegPoints {
  std::vector<int> pos, end, heel;  // per entry of LegTable::joints
};

LegPoints leg_points(const Design& d, const LegTable& t, const Feet& feet, const std::vector<std::size_t>& first) {
  // the index of each point in PoseOut::points (gait_pose's order) -> its place in the block
  std::vector<int> place;
  for (std::size_t f = 0; f < feet.points.size(); ++f)
    for (std::size_t e = 0; e < feet.points[f].size(); ++e) {
      const int k = feet.points[f][e];
      if (static_cast<int>(place.size()) <= k) place.resize(k + 1, -1);
      place[k] = static_cast<int>(first[f] + e);
    }
  auto at = [&](int k) { return k < static_cast<int>(place.size()) ? place[k] : -1; };
  std::vector<int> first_point(d.parts.size() + 1, 0);
  for (std::size_t j = 0; j < d.parts.size(); ++j) {
    const Part& q = d.parts[j];
    first_point[j + 1] = first_point[j] + 1 + q.end + (q.role == Role::Foot);
  }
  LegPoints lp;
  for (int j : t.joints) {
    const Part& q = d.parts[j];
    int k = first_point[j];
    lp.pos.push_back(at(k++));
    lp.end.push_back(q.end ? at(k++) : -1);
    lp.heel.push_back(q.role == Role::Foot ? at(k) : -1);
  }
  return lp;
}

/// thigh_flex() at each leg phase of one table: the left thigh's at phase i is the right's at
/// i + N/2 (the same x), made once. Reset for every table (the hip amplitude changes).
struct FlexCache {
  double x[kTravelPhases];
  Mat3 r[kTravelPhases];
  bool have[kTravelPhases];
  void reset() { std::fill_n(have, kTravelPhases, false); }
  const Mat3& at(const Design& d, const LegFactors& f) {
    const int L = f.leg_phase;
    if (!have[L] || x[L] != f.x) {  // (x is the same number for both legs; checked all the same)
      x[L] = f.x;
      r[L] = thigh_flex(d, f.x);
      have[L] = true;
    }
    return r[L];
  }
};

/// gait_pose(d, i / kTravelPhases, 0, out, &legs) from the table, for the feet's points alone,
/// written into `block` (travel_table's layout): place_joint's expressions, for the leg joints
/// only; the same numbers but for the planted foot's rotation (below). `world`, `pos`: scratch
/// of d.parts.size().
void leg_pose(const Design& d, const LegTable& t, const LegPoints& lp, int i, std::vector<Mat3>& world,
              std::vector<Vec3>& pos, Vec3* block, FlexCache& flex) {
  const LegFactors* f = &t.f[static_cast<std::size_t>(i) * t.joints.size()];
  for (std::size_t k = 0; k < t.joints.size(); ++k) {
    const int j = t.joints[k];
    const Part& q = d.parts[j];
    if (q.parent < 0) {
      world[j] = leg_rotation(d, q.role, f[k], nullptr);
      pos[j] = Vec3::Zero();
    } else if (q.role == Role::Foot && f[k].x == 1.0) {
      // A planted foot lies on the ground whatever the leg above does: its world rotation,
      // W (W^T b c) through leg_rotation(), is b c to rounding, made once for the four tables.
      // Only the root travel sees the rounding (up to 5e-14 body heights or degrees in the
      // clips, and the same bytes in the files written); the poses come from gait_pose().
      world[j] = f[k].planted;
      pos[j].noalias() = pos[q.parent] + world[q.parent] * q.offset;
    } else {
      // leg_rotation(), with what the table holds: the thigh's flexion made once for both
      // legs, the swinging foot's matrix once for the four tables
      const Mat3 R = q.role == Role::UpLeg                     ? thigh_rotation(f[k], flex.at(d, f[k]))
                     : q.role == Role::Foot && f[k].x == 0.0 ? f[k].swing
                                                             : leg_rotation(d, q.role, f[k], &world[q.parent]);
      world[j].noalias() = world[q.parent] * R;
      pos[j].noalias() = pos[q.parent] + world[q.parent] * q.offset;
    }
    if (lp.pos[k] >= 0) block[lp.pos[k]] = pos[j];
    if (lp.end[k] >= 0) block[lp.end[k]] = pos[j] + world[j] * q.end_offset;
    if (lp.heel[k] >= 0) block[lp.heel[k]] = pos[j] + world[j] * d.heel;
  }
}

/// `legs`: leg_joints(d); `table`: leg_table(d, legs) where usable, else null.
/// travel_table's stance weight of each foot at each phase: weights[f * N + i] (the hip
/// amplitude is not in it, so the calibration computes it once).
std::vector<double> foot_weights(const Feet& fp) {
  constexpr int N = kTravelPhases;
  std::vector<double> w(fp.points.size() * N);
  for (std::size_t f = 0; f < fp.points.size(); ++f)
    for (int i = 0; i < N; ++i) {
      const double leg_p = fp.side[f] > 0 ? static_cast<double>(i) / N : static_cast<double>(i) / N + 0.5;
      w[f * N + i] = stance_weight(leg_p - std::floor(leg_p)) + 1e-6;
    }
  return w;
}

/// travel_table's buffers, kept from call to call (per thread: one design at a time).
struct TravelScratch {
  std::vector<Vec3> pts;
  std::vector<Mat3> world;
  std::vector<Vec3> pos;
  FlexCache flex;
};

Travel travel_table(const Design& d, const std::vector<char>& legs, const LegTable* table,
                    const std::vector<double>& weights, TravelScratch& scratch) {
  constexpr int N = kTravelPhases;
  const Feet fp = foot_points(d);
  const auto& feet = fp.points;
  // Only the feet's points are used: the legs' joints alone are computed, and the points of
  // each foot kept, foot after foot, for every phase.
  std::vector<std::size_t> first(feet.size() + 1, 0);
  for (std::size_t f = 0; f < feet.size(); ++f) first[f + 1] = first[f] + feet[f].size();
  const std::size_t per = first.back();
  std::vector<Vec3>& pts = scratch.pts;
  pts.resize(per * N);
  if (table) {
    const LegPoints lp = leg_points(d, *table, fp, first);
    scratch.world.resize(d.parts.size());
    scratch.pos.resize(d.parts.size());
    scratch.flex.reset();
    for (int i = 0; i < N; ++i) leg_pose(d, *table, lp, i, scratch.world, scratch.pos, &pts[per * i], scratch.flex);
  } else {
    PoseOut pose;
    for (int i = 0; i < N; ++i) {
      gait_pose(d, static_cast<double>(i) / N, 0.0, pose, &legs);
      for (std::size_t f = 0; f < feet.size(); ++f)
        for (std::size_t e = 0; e < feet[f].size(); ++e) pts[per * i + first[f] + e] = pose.points[feet[f][e]];
    }
  }
  std::vector<double> v(N, 0.0);  // forward velocity per unit phase
  for (int i = 0; i < N; ++i) {
    const Vec3* prev = &pts[per * ((i + N - 1) % N)];
    const Vec3* next = &pts[per * ((i + 1) % N)];
    const Vec3* here = &pts[per * i];
    double sum = 0, weight = 0;
    for (std::size_t f = 0; f < feet.size(); ++f) {
      std::size_t c = first[f];
      for (std::size_t e = first[f]; e < first[f + 1]; ++e)
        if (here[e].y() < here[c].y()) c = e;
      const double w = weights[f * N + i];
      sum += w * -(next[c].z() - prev[c].z()) * N / 2.0;
      weight += w;
    }
    v[i] = weight > 0 ? sum / weight : 0.0;
  }
  // Keep 70% of the within-cycle speed changes that planting asks for: a pelvis speeds up and
  // slows down a little in every step, but exact planting exaggerates it where the contact
  // point rolls from heel to toe.
  double mean = 0;
  for (double x : v) mean += x / N;
  for (double& x : v) x = 0.7 * x + 0.3 * mean;
  Travel t;
  t.x.assign(N + 1, 0.0);
  for (int i = 0; i < N; ++i) t.x[i + 1] = t.x[i] + 0.5 * (v[i] + v[(i + 1) % N]) / N;
  return t;
}

/// Scales the hip amplitude so that the planted stride is the drawn one; returns the travel.
Travel calibrate_stride(Design& d) {
  const double target = d.stride_ratio * d.leg_m * d.units;
  const std::vector<char> legs = leg_joints(d);
  thread_local LegTable table;  // storage kept from clip to clip
  thread_local TravelScratch scratch;
  leg_table(d, legs, table);  // hip_amp is not in it
  const LegTable* tab = table.usable ? &table : nullptr;
  const std::vector<double> weights = foot_weights(foot_points(d));  // nor in these
  Travel t = travel_table(d, legs, tab, weights, scratch);
  for (int it = 0; it < 3; ++it) {
    if (!(t.stride() > 0)) break;
    const double amp = std::clamp(d.hip_amp * target / t.stride(), 12.0, 32.0);
    if (amp == d.hip_amp) break;  // the same table again (a clamped amplitude): no change left
    d.hip_amp = amp;
    t = travel_table(d, legs, tab, weights, scratch);
  }
  return t;
}

double quantise(double v) {
  const double r = std::round(v * 1e6) / 1e6;
  return r == 0.0 ? 0.0 : r;  // no "-0"
}

/// The rig's hierarchy from its design: quantised offsets, channels, End Sites. The design's
/// offsets become the quantised ones, so the ground contact matches what is written.
Skeleton build_skeleton(Design& d) {
  Skeleton sk;
  int channel = 0;
  for (const Part& q : d.parts) {
    Joint jt;
    jt.name = q.name;
    jt.parent = q.parent;
    for (int c = 0; c < 3; ++c) jt.offset[c] = quantise(q.offset[c]);
    if (q.parent < 0 || q.six)
      jt.channels = {ChannelType::Xposition, ChannelType::Yposition, ChannelType::Zposition};
    for (int a : q.axes) jt.channels.push_back(static_cast<ChannelType>(3 + a));
    jt.first_channel = channel;
    channel += static_cast<int>(jt.channels.size());
    jt.has_end_site = q.end;
    if (q.end)
      for (int c = 0; c < 3; ++c) jt.end_site[c] = quantise(q.end_offset[c]);
    sk.joints.push_back(jt);
    if (q.parent >= 0) sk.joints[q.parent].children.push_back(static_cast<int>(sk.joints.size()) - 1);
  }
  for (std::size_t j = 0; j < d.parts.size(); ++j) {
    d.parts[j].offset = sk.joints[j].offset;
    d.parts[j].end_offset = sk.joints[j].end_site;
  }
  return sk;
}

std::string clip_name(std::uint64_t seed, int index) {
  char name[64];
  std::snprintf(name, sizeof name, "synth_s%llu_%03d", static_cast<unsigned long long>(seed), index);
  return name;
}

void check_draw(int index, double seconds) {
  if (index < 0) throw std::invalid_argument("synth: clip index must be >= 0");
  SynthParams check_only;
  check_only.seconds = seconds;
  check_only.check();
}

int frame_count(const Design& d, double seconds) {
  return std::max(1, static_cast<int>(std::lround(seconds * d.fps)));
}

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
    const double ground = -root_height(d, feet, pose, p - std::floor(p), 0.003 * d.height_m * d.units);
    const double sway = d.sway * d.units * std::sin(kTwoPi * (p - 0.05));
    const double p_start = d.left_first ? d.phase0 : d.phase0 + 0.5;
    Vec3 root = d.start + fwd * (travel.at(p) - travel.at(p_start)) + left * sway;
    root.y() = -ground;
    emit(k, root);
  }
}

}  // namespace

SynthRig synth_rig(std::uint64_t seed, int index, double seconds) {
  check_draw(index, seconds);
  // The rig is drawn first from the clip's generator; nothing after it changes the hierarchy.
  Rng rng(mix(seed, static_cast<std::uint64_t>(index)));
  Design d;
  draw_rig(rng, d);
  SynthRig rig;
  rig.name = clip_name(seed, index);
  rig.skeleton = build_skeleton(d);
  rig.frame_time = 1.0 / d.fps;
  rig.frames = frame_count(d, seconds);
  return rig;
}

namespace {

/// synth_clip; with fps > 0, its motion as resample(skeleton, motion, fps) gives it, where only
/// the frames resample() keeps are synthesised when it drops frames.
SynthClip synth_walk(std::uint64_t seed, int index, double seconds, double fps) {
  check_draw(index, seconds);

  Rng rng(mix(seed, static_cast<std::uint64_t>(index)));
  Design d;
  draw_rig(rng, d);
  draw_gait(rng, d);

  SynthClip clip;
  clip.name = clip_name(seed, index);
  clip.bvh.source = clip.name;

  // Hierarchy.
  Skeleton& sk = clip.bvh.skeleton;
  sk = build_skeleton(d);
  const int channel = sk.joints.empty() ? 0 : [&] {
    const Joint& last = sk.joints.back();
    return last.first_channel + static_cast<int>(last.channels.size());
  }();

  // Motion.
  const Travel travel = calibrate_stride(d);
  const double speed = travel.stride() * d.cadence;  // rig units per second
  Motion& m = clip.bvh.motion;
  const double dt = 1.0 / d.fps;
  const int frames = frame_count(d, seconds);
  // Frames 0, step, 2 step, ... of the motion at the rig's own rate (step 1: every frame).
  const int step = fps > 0 ? resample_step(dt, fps) : 1;
  const int kept = step > 0 ? (frames + step - 1) / step : frames;
  m.frame_time = fps > 0 && step > 0 ? 1.0 / fps : dt;
  m.frames = kept;
  m.channels = channel;
  m.values.assign(static_cast<std::size_t>(m.frames) * channel, 0.0);
  std::vector<double> prev(d.parts.size() * 3, 0.0);
  PoseOut pose;
  walk_poses(d, travel, m.frames, std::max(step, 1), pose, [&](int k, const Vec3& root) {
    double* row = m.frame(k);
    for (std::size_t j = 0; j < d.parts.size(); ++j) {
      const Joint& jt = sk.joints[j];
      double* out = row + jt.first_channel;
      if (j == 0) {
        for (int c = 0; c < 3; ++c) *out++ = quantise(root[c]);
      } else if (d.parts[j].six) {
        for (int c = 0; c < 3; ++c) *out++ = jt.offset[c];
      }
      double ang[3];
      matrix_to_euler(pose.local[j], d.parts[j].axes, ang, k > 0 ? &prev[3 * j] : nullptr);
      for (int c = 0; c < 3; ++c) {
        prev[3 * j + c] = ang[c];
        out[c] = quantise(ang[c]);
      }
    }
  });

  clip.info.units_per_metre = d.units;
  clip.info.height_m = d.height_m;
  clip.info.leg_m = d.leg_m;
  clip.info.heading_deg = d.heading_deg;
  clip.info.speed_mps = speed / d.units;
  clip.info.cadence_hz = d.cadence;
  clip.info.stride_m = clip.info.speed_mps / d.cadence;
  if (fps > 0 && step == 0) m = resample(sk, m, fps);
  return clip;
}

}  // namespace

bool synth_prepared_clip(std::uint64_t seed, int index, double seconds, const ClipOptions& options, Clip& clip) {
  check_draw(index, seconds);
  options.check();
  Rng rng(mix(seed, static_cast<std::uint64_t>(index)));
  Design d;
  draw_rig(rng, d);
  draw_gait(rng, d);
  const int frames = frame_count(d, seconds);
  const int step = resample_step(1.0 / d.fps, options.fps);
  if (step == 0) return false;  // resampling interpolates: channel values it is
  clip.source = clip_name(seed, index);
  clip.subject = subject_of(clip.source);
  clip.rig = make_rig(build_skeleton(d), nullptr, clip.source, options.reference);
  clip.fps = options.fps;
  // prepare_clip's order: the reference pose, then the refusal of a clip without a walk
  if (clip.rig.reference.wants_motion) return false;  // it wants the first frame's channels
  if (frames < 2)
    throw InputError(clip.source, 0, "the clip has " + std::to_string(frames) +
                                         " frame(s) of motion; training needs a walk");
  const Travel travel = calibrate_stride(d);
  const int n = clip.rig.skeleton.size();
  const int kept = (frames + step - 1) / step;
  clip.frames = kept;
  clip.heading_degrees = 0.0;
  const std::size_t cells = static_cast<std::size_t>(kept) * n;
  clip.position.resize(cells);
  clip.rotation.resize(cells);
  // per thread, reused from clip to clip
  thread_local std::vector<Vec3> ends;
  thread_local std::vector<Mat3> root_rot;
  thread_local PoseOut pose;
  ends.resize(cells);
  root_rot.resize(kept);
  // Joints that gait_pose gives one shared rotation (a side's fingers of one kind) get the
  // same angles frame after frame (the same matrix, the same previous angles): converted once.
  int slot_joint[16];
  std::fill_n(slot_joint, 16, -1);
  std::vector<int> same_as(n, -1);
  for (int j = 1; j < n; ++j) {
    const Part& q = d.parts[j];
    if (q.role != Role::Hand && q.role != Role::Finger) continue;
    int& first = slot_joint[hand_slot(q)];
    if (first < 0) first = j;
    else same_as[j] = first;
  }
  walk_poses(d, travel, kept, step, pose, [&](int k, const Vec3& root) {
    // what the file holds and prepare_clip's forward kinematics makes of it, less the
    // round trip of each rotation through quantised channel values: the root's translation
    // as written (to 1e-6), every joint where the gait put it
    const Vec3 r0(quantise(root[0]), quantise(root[1]), quantise(root[2]));
    Vec3* pos = &clip.position[static_cast<std::size_t>(k) * n];
    Vec3* end = &ends[static_cast<std::size_t>(k) * n];
    Vec3* rot = &clip.rotation[static_cast<std::size_t>(k) * n];
    const Vec3* prev = k > 0 ? rot - n : nullptr;
    root_rot[k] = pose.world[0];
    for (int j = 0; j < n; ++j) {
      const Part& q = d.parts[j];
      pos[j] = r0 + pose.pos[j];
      end[j] = q.end ? Vec3(pos[j] + pose.world[j] * q.end_offset) : pos[j];
      if (same_as[j] >= 0) rot[j] = rot[same_as[j]];
      else if (j > 0)
        matrix_to_euler(pose.local[j], canonical_order(), rot[j].data(), prev ? prev[j].data() : nullptr);
    }
  });
  prepare_posed_clip(clip, ends, root_rot, options);
  return true;
}

SynthClip synth_clip(std::uint64_t seed, int index, double seconds) {
  return synth_walk(seed, index, seconds, 0.0);
}

SynthClip synth_clip_resampled(std::uint64_t seed, int index, double seconds, double fps) {
  if (!(fps > 0) || !std::isfinite(fps))
    throw std::invalid_argument("synth: fps must be a positive number (got " + std::to_string(fps) + ")");
  return synth_walk(seed, index, seconds, fps);
}

std::vector<SynthClip> synth_clips(const SynthParams& params) {
  params.check();
  std::vector<SynthClip> clips;
  clips.reserve(static_cast<std::size_t>(params.rigs));
  for (int i = 0; i < params.rigs; ++i) clips.push_back(synth_clip(params.seed, i, params.seconds));
  return clips;
}

std::vector<std::filesystem::path> write_synth(const std::filesystem::path& dir, const SynthParams& params) {
  params.check();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw InputError(dir.string(), 0, "cannot create folder: " + (ec ? ec.message() : std::string("not a folder")));
  std::vector<std::filesystem::path> paths;
  for (int i = 0; i < params.rigs; ++i) {
    const SynthClip clip = synth_clip(params.seed, i, params.seconds);
    const auto path = dir / (clip.name + ".bvh");
    write_bvh(path, clip.bvh.skeleton, clip.bvh.motion);
    paths.push_back(path);
  }
  return paths;
}

}  // namespace anyrig
