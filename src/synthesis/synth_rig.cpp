// The procedural rig: topology, proportions, names and channels drawn in a fixed order (every
// clip's generator draws the rig first, so a rig never depends on its walk), the parts built
// depth-first for a ~1 m reference body and then scaled to the drawn height and units.
#include "synthesis/synth_rig.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

namespace anyrig::synth {

namespace {

enum class Style { Cmu, Mixamo, Snake, Unreal };

const char* const kFingerCmu[5] = {"Thumb", "Index", "Middle", "Ring", "Pinky"};
const char* const kFingerLow[5] = {"thumb", "index", "middle", "ring", "pinky"};

std::string cmu_name(Style style, Role role, bool left, int index, int seg) {
  const std::string LR = left ? "Left" : "Right";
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
  return "joint";
}

std::string snake_name(Role role, bool left, int index, int seg) {
  const std::string lr = left ? "l" : "r";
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
  return "joint";
}

std::string two_digits(int n) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02d", n);
  return buf;
}

std::string unreal_name(Role role, bool left, int index, int seg) {
  const std::string lr = left ? "l" : "r";
  switch (role) {
    case Role::Root: return "pelvis";
    case Role::HipJoint: return "hip_" + lr;
    case Role::UpLeg: return "thigh_" + lr;
    case Role::Leg: return "calf_" + lr;
    case Role::Foot: return "foot_" + lr;
    case Role::Toe: return "ball_" + lr;
    case Role::Spine: return "spine_" + two_digits(index + 1);
    case Role::Neck: return "neck_" + two_digits(index + 1);
    case Role::Head: return "head";
    case Role::Clavicle: return "clavicle_" + lr;
    case Role::Arm: return "upperarm_" + lr;
    case Role::ForeArm: return "lowerarm_" + lr;
    case Role::Hand: return "hand_" + lr;
    case Role::Finger: return std::string(kFingerLow[index]) + "_" + two_digits(seg + 1) + "_" + lr;
  }
  return "joint";
}

std::string part_name(Style style, Role role, int side, int index, int seg) {
  const bool left = side > 0;
  switch (style) {
    case Style::Cmu:
    case Style::Mixamo: return cmu_name(style, role, left, index, seg);
    case Style::Snake: return snake_name(role, left, index, seg);
    case Style::Unreal: return unreal_name(role, left, index, seg);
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

/// The y extent of the rest pose (every rotation identity), End Sites included.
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

/// Which joints the rig has, their names and child order.
struct Topology {
  bool hipjoint = false, toes = false, head = false, clav = false;
  int spines = 1, necks = 0, finger_segs = 0, fingers = 1;
  Style style = Style::Cmu;
  bool legs_first = true;        // the legs before the spine among the root's children
  bool left_first_child = true;  // the left limb before the right
  bool cmu_zero = false;         // zero-length hip joints / clavicles / first spine, as CMU
};

Topology draw_topology(Rng& rng) {
  Topology t;
  const double profile = rng.uniform();
  const bool minimal = profile < 0.08, maximal = profile >= 0.08 && profile < 0.16;
  t.hipjoint = rng.chance(0.3);
  t.toes = rng.chance(0.7);
  t.head = rng.chance(0.9);
  t.clav = rng.chance(0.7);
  t.spines = 1 + rng.pick({0.2, 0.3, 0.35, 0.15});
  t.necks = rng.pick({0.2, 0.6, 0.2});
  const int fseg_pick = rng.pick({0.4, 0.3, 0.3});
  t.finger_segs = fseg_pick == 0 ? 0 : fseg_pick == 1 ? 1 : 3;
  t.fingers = rng.integer(1, 5);
  if (minimal) {
    t.hipjoint = t.toes = t.clav = false;
    t.head = true;
    t.spines = 1;
    t.necks = 0;
    t.finger_segs = 0;
  } else if (maximal) {
    t.hipjoint = t.toes = t.clav = t.head = true;
    t.spines = 4;
    t.necks = 2;
    t.finger_segs = 3;
    t.fingers = 5;
  }
  if (t.necks == 0) t.head = true;
  t.style = static_cast<Style>(rng.pick({0.3, 0.25, 0.25, 0.2}));
  t.legs_first = rng.chance(0.6);
  t.left_first_child = rng.chance(0.75);
  t.cmu_zero = rng.chance(0.35);
  return t;
}

/// Segment lengths and widths of a ~1 m reference body (metres before the final rescale),
/// and the rest direction of the arms.
struct Body {
  double hipw = 0, shw = 0, footr = 1;
  double thigh = 0, shank = 0, ankle_h = 0;
  double hip_drop = 0.045;
  double foot_fwd = 0, toe_len = 0, toe_h = 0.008;
  double chest = 0;  // root to top spine joint
  double neck_base = 0, neck_len = 0.06, head_len = 0;
  double clav_up = 0.02, arm_up = 0.03;
  double upper = 0, fore = 0, palm = 0, finger = 0;
  double ca = 1, sa = 0;  // cos and sin of the rest arm angle below horizontal
};

/// Draws the body's proportions and the rest arm angle (into d.arm_pose_deg).
Body draw_body(Rng& rng, Design& d) {
  Body b;
  const double legr = rng.normal(1.0, 0.04, 0.9, 1.1);
  const double torsor = rng.normal(1.0, 0.04, 0.9, 1.1);
  const double armr = rng.normal(1.0, 0.04, 0.9, 1.1);
  b.hipw = 0.052 * rng.normal(1.0, 0.06, 0.85, 1.15);
  b.shw = 0.13 * rng.normal(1.0, 0.05, 0.88, 1.12);
  const double headr = rng.normal(1.0, 0.05, 0.88, 1.12);
  b.footr = rng.normal(1.0, 0.05, 0.88, 1.12);
  b.thigh = 0.245 * legr;
  b.shank = 0.246 * legr;
  b.ankle_h = 0.043 * b.footr;
  b.foot_fwd = 0.08 * b.footr;
  b.toe_len = 0.035 * b.footr;
  b.chest = 0.20 * torsor;
  b.neck_base = 0.065 * torsor;
  b.head_len = 0.11 * headr;
  b.upper = 0.186 * armr;
  b.fore = 0.146 * armr;
  b.palm = 0.055 * armr;
  b.finger = 0.05 * armr;
  d.arm_pose_deg = rng.chance(0.4) ? rng.uniform(20, 45) : 0.0;
  b.ca = std::cos(d.arm_pose_deg * kPi / 180);
  b.sa = std::sin(d.arm_pose_deg * kPi / 180);
  return b;
}

/// How the channels' rotation orders and position channels are drawn.
struct ChannelPlan {
  int rig_order = 0, root_order = 0;
  int order_mode = 0;  // one order / per joint / arms differ
  int arm_order = 0;
  int six_mode = 0;    // none / every joint / some joints
  double six_p = 0;
};

ChannelPlan draw_channels(Rng& rng) {
  ChannelPlan c;
  c.rig_order = draw_order(rng);
  c.root_order = rng.chance(0.3) ? draw_order(rng) : c.rig_order;
  c.order_mode = rng.pick({0.65, 0.2, 0.15});
  c.arm_order = draw_order(rng);
  c.six_mode = rng.pick({0.6, 0.2, 0.2});
  c.six_p = rng.uniform(0.1, 0.4);
  return c;
}

bool is_arm_role(Role r) {
  return r == Role::Clavicle || r == Role::Arm || r == Role::ForeArm || r == Role::Hand || r == Role::Finger;
}

/// Adds the parts of a rig to d.parts in depth-first order, drawing each joint's channels and
/// each limb's left/right asymmetry as it goes.
class RigBuilder {
 public:
  RigBuilder(Rng& rng, Design& d, const Topology& t, const Body& b, const ChannelPlan& c)
      : rng_(rng), d_(d), t_(t), b_(b), c_(c) {}

  void build() {
    add(Role::Root, 0, 0, 0, -1, Vec3::Zero());
    if (t_.legs_first) {
      legs();
      upper_body();
    } else {
      upper_body();
      legs();
    }
  }

 private:
  int add(Role role, int side, int index, int seg, int parent, Vec3 off) {
    Part p;
    p.role = role;
    p.side = side;
    p.index = index;
    p.seg = seg;
    p.parent = parent;
    p.offset = off;
    p.name = part_name(t_.style, role, side, index, seg);
    int order = c_.rig_order;
    if (role == Role::Root) order = c_.root_order;
    else if (c_.order_mode == 1) order = draw_order(rng_);
    else if (c_.order_mode == 2 && is_arm_role(role)) order = c_.arm_order;
    p.axes = order_axes(kOrders[order]);
    if (role != Role::Root) p.six = c_.six_mode == 1 || (c_.six_mode == 2 && rng_.chance(c_.six_p));
    d_.parts.push_back(p);
    return static_cast<int>(d_.parts.size()) - 1;
  }
  void leaf(int j, Vec3 end) {
    d_.parts[j].end = true;
    d_.parts[j].end_offset = end;
  }
  double asym() { return rng_.normal(1.0, 0.002, 0.995, 1.005); }  // a limb's left/right difference

  void legs() {
    leg(t_.left_first_child ? +1 : -1);
    leg(t_.left_first_child ? -1 : +1);
  }
  void arms(int top) {
    arm(t_.left_first_child ? +1 : -1, top);
    arm(t_.left_first_child ? -1 : +1, top);
  }

  void leg(int s) {
    const double k = asym();
    Vec3 hip(s * b_.hipw, -b_.hip_drop, 0.01);
    int parent = 0;
    if (t_.hipjoint) {
      const Vec3 first = t_.cmu_zero ? Vec3::Zero() : Vec3(hip * 0.5);
      parent = add(Role::HipJoint, s, 0, 0, parent, first);
      hip -= first;
    }
    int j = add(Role::UpLeg, s, 0, 0, parent, hip);
    j = add(Role::Leg, s, 0, 0, j, Vec3(0, -b_.thigh * k, 0.004));
    j = add(Role::Foot, s, 0, 0, j, Vec3(0, -b_.shank * k, -0.01));
    if (t_.toes) {
      j = add(Role::Toe, s, 0, 0, j, Vec3(0, -(b_.ankle_h - b_.toe_h), b_.foot_fwd));
      leaf(j, Vec3(0, 0, b_.toe_len));
    } else {
      leaf(j, Vec3(0, -b_.ankle_h, b_.foot_fwd + b_.toe_len));
    }
  }

  void arm(int s, int top) {
    const double k = asym();
    Vec3 shoulder(s * b_.shw, b_.neck_base - b_.arm_up, -0.01);  // from the top spine joint
    int parent = top;
    if (t_.clav) {
      const Vec3 first = t_.cmu_zero ? Vec3::Zero() : Vec3(s * 0.02, b_.clav_up, 0.0);
      parent = add(Role::Clavicle, s, 0, 0, parent, first);
      shoulder -= first;
    }
    const Vec3 dir(s * b_.ca, -b_.sa, 0);
    int j = add(Role::Arm, s, 0, 0, parent, shoulder);
    j = add(Role::ForeArm, s, 0, 0, j, dir * b_.upper * k);
    const int hand = add(Role::Hand, s, 0, 0, j, dir * b_.fore * k);
    if (t_.finger_segs == 0) {
      leaf(hand, dir * (b_.palm + b_.finger));
      return;
    }
    fingers(s, hand, dir);
  }

  void fingers(int s, int hand, const Vec3& dir) {
    static const int sets[6][5] = {{0}, {1}, {0, 1}, {0, 1, 2}, {0, 1, 2, 3}, {0, 1, 2, 3, 4}};
    const Vec3 across(0, 0, 1);  // fingers spread front (thumb, index) to back (pinky)
    for (int f = 0; f < t_.fingers; ++f) {
      const int which = sets[t_.fingers][f];
      Vec3 base, fdir;
      double len;
      if (which == 0) {  // thumb: nearer the wrist, pointing forward and along the arm
        base = dir * (b_.palm * 0.3) + across * 0.02;
        fdir = (dir + across).normalized();
        len = b_.finger * 0.9;
      } else {
        base = dir * b_.palm + across * (0.012 * (2.5 - which));
        fdir = dir;
        len = b_.finger * (which == 2 ? 1.05 : which == 4 ? 0.8 : 1.0);
      }
      int p = add(Role::Finger, s, which, 0, hand, base);
      if (t_.finger_segs == 1) {
        leaf(p, fdir * len);
      } else {
        p = add(Role::Finger, s, which, 1, p, fdir * len * 0.45);
        p = add(Role::Finger, s, which, 2, p, fdir * len * 0.3);
        leaf(p, fdir * len * 0.25);
      }
    }
  }

  /// The spine, neck and head, then the arms from the top spine joint.
  void upper_body() {
    const int spines = t_.spines;
    int j = 0;
    for (int k = 0; k < spines; ++k) {
      Vec3 off(0, b_.chest / spines, k == 0 ? -0.01 : 0.004);
      if (k == 0 && t_.cmu_zero && spines > 1) off = Vec3::Zero();
      if (t_.cmu_zero && spines > 1 && k > 0) off = Vec3(0, b_.chest / (spines - 1), 0.004);
      j = add(Role::Spine, 0, k, 0, j, off);
    }
    const int top = j;
    const int necks = t_.necks;
    int n = top;
    for (int k = 0; k < necks; ++k)
      n = add(Role::Neck, 0, k, 0, n, Vec3(0, k == 0 ? b_.neck_base : b_.neck_len / necks, 0.005));
    const double to_head = necks == 0   ? b_.neck_base + b_.neck_len
                           : necks == 1 ? b_.neck_len
                                        : b_.neck_len / necks;
    if (t_.head) {
      n = add(Role::Head, 0, 0, 0, n, Vec3(0, to_head, 0.01));
      leaf(n, Vec3(0, b_.head_len, 0.0));
    } else {
      leaf(n, Vec3(0, to_head + b_.head_len, 0.01));
    }
    arms(top);
  }

  Rng& rng_;
  Design& d_;
  const Topology& t_;
  const Body& b_;
  const ChannelPlan& c_;
};

/// Scales the parts to a drawn height and units; the heel point, leg length and frame rate.
void scale_rig(Rng& rng, Design& d, const Body& b) {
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
  d.heel = Vec3(0, -b.ankle_h, -0.04 * b.footr) * scale;
  d.leg_m = (b.thigh + b.shank + b.ankle_h) * to_m;
  d.fps = std::array<double, 3>{30.0, 60.0, 120.0}[rng.pick({0.35, 0.35, 0.3})];
}

}  // namespace

void draw_rig(Rng& rng, Design& d) {
  const Topology topology = draw_topology(rng);
  const Body body = draw_body(rng, d);
  const ChannelPlan channels = draw_channels(rng);
  RigBuilder(rng, d, topology, body, channels).build();
  scale_rig(rng, d, body);
}

double quantise(double v) {
  const double r = std::round(v * 1e6) / 1e6;
  return r == 0.0 ? 0.0 : r;  // no "-0"
}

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

}  // namespace anyrig::synth
