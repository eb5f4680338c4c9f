#include "rig_classes.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>

#include "rig/kinematics.hpp"

namespace anyrig::testing {

namespace {

// What a joint of the rewritten rig stands for.
enum class Kind {
  body,     ///< a source joint: its place and its rotation
  end,      ///< the End Site of a source joint, as a joint (HeadTop_End): its place, the parent's rotation
  segment,  ///< a point along a source bone (a twist or segment bone): the parent's rotation
  extra,    ///< a bone the source lacks (fingers, a pelvis side bone): its rest place, the parent's rotation
  ground,   ///< a root on the ground under the hips, travelling with them
  still,    ///< a root that stays at the origin
  follow,   ///< an IK helper: the place of a source joint, the parent's rotation
};

struct Spec {
  std::string name, parent;  ///< parent "" for the root
  Kind kind = Kind::body;
  std::string a, b;          ///< source joints: the one it stands for; segment: from a to b
  double t = 0.5;            ///< segment: share of the way from a to b
  Vec3 delta = Vec3::Zero(); ///< extra: rest place relative to a's (source units, the source's rest frame)
  bool six = false;          ///< position channels
};

// The rest place of a finger joint relative to the hand (source units, CMU rest frame: the
// left hand points +X, up +Y, forward +Z); `side` +1 left, -1 right.
Vec3 finger_place(int finger, int segment, int side) {
  const double along = finger == 0 ? 0.25 + 0.3 * segment : 0.8 + 0.3 * segment;
  const double forward = finger == 0 ? 0.35 + 0.1 * segment : 0.25 - 0.17 * (finger - 1);
  const double down = finger == 0 ? -0.1 - 0.05 * segment : 0.0;
  return Vec3(side * along, down, forward);
}

class Builder {
 public:
  void add(Spec s) { specs_.push_back(std::move(s)); }
  void body(const std::string& name, const std::string& parent, const std::string& src, bool six = false) {
    add({name, parent, Kind::body, src, "", 0.5, Vec3::Zero(), six});
  }
  // Five fingers of `joints` joints each under `hand` (extras at their rest places beside the
  // source hand `src_hand`), joint k of finger f named `name(f, k)` with k from 0.
  void fingers(const std::string& hand, const std::string& src_hand, int side, int joints,
               const std::function<std::string(int, int)>& name, bool six = false) {
    for (int f = 0; f < 5; ++f)
      for (int k = 0; k < joints; ++k)
        add({name(f, k), k == 0 ? hand : name(f, k - 1), Kind::extra, src_hand, "", 0.5, finger_place(f, k, side), six});
  }
  std::vector<Spec> specs_;
};

// Both sides of a limb spec: `f` called with side +1 (names "Left...") and -1.
void both_sides(const std::function<void(int, const std::string& cmu_side, const std::string& cmu_short)>& f) {
  f(1, "Left", "L");
  f(-1, "Right", "R");
}

const char* const kFingers[] = {"Thumb", "Index", "Middle", "Ring", "Pinky"};

std::vector<Spec> mixamo_specs() {
  Builder b;
  const std::string p = "mixamorig:";
  b.add({p + "Hips", "", Kind::body, "Hips", "", 0.5, Vec3::Zero(), true});
  b.body(p + "Spine", p + "Hips", "LowerBack", true);
  b.body(p + "Spine1", p + "Spine", "Spine", true);
  b.body(p + "Spine2", p + "Spine1", "Spine1", true);
  b.body(p + "Neck", p + "Spine2", "Neck", true);
  b.body(p + "Head", p + "Neck", "Head", true);
  b.add({p + "HeadTop_End", p + "Head", Kind::end, "Head", "", 0.5, Vec3::Zero(), true});
  both_sides([&](int side, const std::string& s, const std::string&) {
    b.body(p + s + "Shoulder", p + "Spine2", s + "Shoulder", true);
    b.body(p + s + "Arm", p + s + "Shoulder", s + "Arm", true);
    b.body(p + s + "ForeArm", p + s + "Arm", s + "ForeArm", true);
    b.body(p + s + "Hand", p + s + "ForeArm", s + "Hand", true);
    b.fingers(p + s + "Hand", s + "Hand", side, 4,
              [&](int f, int k) { return p + s + "Hand" + kFingers[f] + std::to_string(k + 1); }, true);
  });
  both_sides([&](int, const std::string& s, const std::string&) {
    b.body(p + s + "UpLeg", p + "Hips", s + "UpLeg", true);
    b.body(p + s + "Leg", p + s + "UpLeg", s + "Leg", true);
    b.body(p + s + "Foot", p + s + "Leg", s + "Foot", true);
    b.body(p + s + "ToeBase", p + s + "Foot", s + "ToeBase", true);
    b.add({p + s + "Toe_End", p + s + "ToeBase", Kind::end, s + "ToeBase", "", 0.5, Vec3::Zero(), true});
  });
  return b.specs_;
}

std::vector<Spec> unreal_specs() {
  Builder b;
  b.add({"root", "", Kind::ground, "Hips", "", 0.5, Vec3::Zero(), true});
  b.add({"pelvis", "root", Kind::body, "Hips", "", 0.5, Vec3::Zero(), true});
  b.body("spine_01", "pelvis", "LowerBack");
  b.body("spine_02", "spine_01", "Spine");
  b.body("spine_03", "spine_02", "Spine1");
  both_sides([&](int side, const std::string& s, const std::string&) {
    const std::string l = side > 0 ? "_l" : "_r";
    b.body("clavicle" + l, "spine_03", s + "Shoulder");
    b.body("upperarm" + l, "clavicle" + l, s + "Arm");
    b.body("lowerarm" + l, "upperarm" + l, s + "ForeArm");
    b.body("hand" + l, "lowerarm" + l, s + "Hand");
    const char* fingers[] = {"thumb", "index", "middle", "ring", "pinky"};
    b.fingers("hand" + l, s + "Hand", side, 3,
              [&](int f, int k) { return std::string(fingers[f]) + "_0" + std::to_string(k + 1) + l; });
    b.add({"lowerarm_twist_01" + l, "lowerarm" + l, Kind::segment, s + "ForeArm", s + "Hand", 0.5});
    b.add({"upperarm_twist_01" + l, "upperarm" + l, Kind::segment, s + "Arm", s + "ForeArm", 0.5});
  });
  b.body("neck_01", "spine_03", "Neck");
  b.body("head", "neck_01", "Head");
  both_sides([&](int side, const std::string& s, const std::string&) {
    const std::string l = side > 0 ? "_l" : "_r";
    b.body("thigh" + l, "pelvis", s + "UpLeg");
    b.body("calf" + l, "thigh" + l, s + "Leg");
    b.body("foot" + l, "calf" + l, s + "Foot");
    b.body("ball" + l, "foot" + l, s + "ToeBase");
    b.add({"calf_twist_01" + l, "calf" + l, Kind::segment, s + "Leg", s + "Foot", 0.5});
    b.add({"thigh_twist_01" + l, "thigh" + l, Kind::segment, s + "UpLeg", s + "Leg", 0.5});
  });
  b.add({"ik_foot_root", "root", Kind::extra, "Hips", "", 0.5, Vec3::Zero()});
  b.add({"ik_foot_l", "ik_foot_root", Kind::follow, "LeftFoot", "", 0.5, Vec3::Zero(), true});
  b.add({"ik_foot_r", "ik_foot_root", Kind::follow, "RightFoot", "", 0.5, Vec3::Zero(), true});
  b.add({"ik_hand_root", "root", Kind::extra, "Hips", "", 0.5, Vec3::Zero()});
  b.add({"ik_hand_gun", "ik_hand_root", Kind::follow, "RightHand", "", 0.5, Vec3::Zero(), true});
  b.add({"ik_hand_l", "ik_hand_gun", Kind::follow, "LeftHand", "", 0.5, Vec3::Zero(), true});
  b.add({"ik_hand_r", "ik_hand_gun", Kind::follow, "RightHand", "", 0.5, Vec3::Zero(), true});
  return b.specs_;
}

std::vector<Spec> rigify_specs() {
  Builder b;
  b.add({"DEF-spine", "", Kind::body, "Hips", "", 0.5, Vec3::Zero(), true});
  b.body("DEF-spine.001", "DEF-spine", "LowerBack", true);
  b.body("DEF-spine.002", "DEF-spine.001", "Spine", true);
  b.body("DEF-spine.003", "DEF-spine.002", "Spine1", true);
  b.body("DEF-spine.004", "DEF-spine.003", "Neck", true);
  b.body("DEF-spine.005", "DEF-spine.004", "Neck1", true);
  b.body("DEF-spine.006", "DEF-spine.005", "Head", true);
  both_sides([&](int side, const std::string& s, const std::string& c) {
    const std::string l = "." + c;
    b.body("DEF-shoulder" + l, "DEF-spine.003", s + "Shoulder", true);
    b.body("DEF-upper_arm" + l, "DEF-shoulder" + l, s + "Arm", true);
    b.add({"DEF-upper_arm" + l + ".001", "DEF-upper_arm" + l, Kind::segment, s + "Arm", s + "ForeArm", 0.5, Vec3::Zero(), true});
    b.body("DEF-forearm" + l, "DEF-upper_arm" + l + ".001", s + "ForeArm", true);
    b.add({"DEF-forearm" + l + ".001", "DEF-forearm" + l, Kind::segment, s + "ForeArm", s + "Hand", 0.5, Vec3::Zero(), true});
    b.body("DEF-hand" + l, "DEF-forearm" + l + ".001", s + "Hand", true);
    const char* fingers[] = {"DEF-thumb", "DEF-f_index", "DEF-f_middle", "DEF-f_ring", "DEF-f_pinky"};
    b.fingers("DEF-hand" + l, s + "Hand", side, 3,
              [&](int f, int k) { return std::string(fingers[f]) + ".0" + std::to_string(k + 1) + l; }, true);
  });
  both_sides([&](int side, const std::string& s, const std::string& c) {
    const std::string l = "." + c;
    b.add({"DEF-pelvis" + l, "DEF-spine", Kind::extra, "Hips", "", 0.5, Vec3(side * 1.2, 0.6, 0.4), true});
    b.body("DEF-thigh" + l, "DEF-spine", s + "UpLeg", true);
    b.add({"DEF-thigh" + l + ".001", "DEF-thigh" + l, Kind::segment, s + "UpLeg", s + "Leg", 0.5, Vec3::Zero(), true});
    b.body("DEF-shin" + l, "DEF-thigh" + l + ".001", s + "Leg", true);
    b.add({"DEF-shin" + l + ".001", "DEF-shin" + l, Kind::segment, s + "Leg", s + "Foot", 0.5, Vec3::Zero(), true});
    b.body("DEF-foot" + l, "DEF-shin" + l + ".001", s + "Foot", true);
    b.body("DEF-toe" + l, "DEF-foot" + l, s + "ToeBase", true);
  });
  return b.specs_;
}

std::vector<Spec> vroid_specs() {
  Builder b;
  b.add({"Root", "", Kind::still, "Hips", "", 0.5, Vec3::Zero(), true});
  b.add({"J_Bip_C_Hips", "Root", Kind::body, "Hips", "", 0.5, Vec3::Zero(), true});
  b.body("J_Bip_C_Spine", "J_Bip_C_Hips", "LowerBack");
  b.body("J_Bip_C_Chest", "J_Bip_C_Spine", "Spine");
  b.body("J_Bip_C_UpperChest", "J_Bip_C_Chest", "Spine1");
  b.body("J_Bip_C_Neck", "J_Bip_C_UpperChest", "Neck");
  b.body("J_Bip_C_Head", "J_Bip_C_Neck", "Head");
  const char* fingers[] = {"Thumb", "Index", "Middle", "Ring", "Little"};
  both_sides([&](int side, const std::string& s, const std::string& c) {
    const std::string l = "J_Bip_" + c + "_";
    b.body(l + "Shoulder", "J_Bip_C_UpperChest", s + "Shoulder");
    b.body(l + "UpperArm", l + "Shoulder", s + "Arm");
    b.body(l + "LowerArm", l + "UpperArm", s + "ForeArm");
    b.body(l + "Hand", l + "LowerArm", s + "Hand");
    b.fingers(l + "Hand", s + "Hand", side, 3, [&](int f, int k) { return l + fingers[f] + std::to_string(k + 1); });
  });
  both_sides([&](int, const std::string& s, const std::string& c) {
    const std::string l = "J_Bip_" + c + "_";
    b.body(l + "UpperLeg", "J_Bip_C_Hips", s + "UpLeg");
    b.body(l + "LowerLeg", l + "UpperLeg", s + "Leg");
    b.body(l + "Foot", l + "LowerLeg", s + "Foot");
    b.body(l + "ToeBase", l + "Foot", s + "ToeBase");
  });
  return b.specs_;
}

// The source hierarchy as it is, every joint with position channels.
std::vector<Spec> blender_specs(const Skeleton& s) {
  Builder b;
  for (const Joint& j : s.joints) b.body(j.name, j.parent >= 0 ? s.joints[j.parent].name : "", j.name, true);
  return b.specs_;
}

std::vector<Spec> specs_of(RigClass c, const Skeleton& source) {
  switch (c) {
    case RigClass::mixamo: return mixamo_specs();
    case RigClass::unreal: return unreal_specs();
    case RigClass::rigify: return rigify_specs();
    case RigClass::vroid: return vroid_specs();
    case RigClass::blender: return blender_specs(source);
  }
  throw std::invalid_argument("unknown rig class");
}

std::vector<ChannelType> rotation_channels(RigClass c, const Joint& source_joint) {
  using C = ChannelType;
  switch (c) {
    case RigClass::mixamo:
    case RigClass::rigify: return {C::Xrotation, C::Yrotation, C::Zrotation};
    case RigClass::unreal:
    case RigClass::vroid: return {C::Zrotation, C::Xrotation, C::Yrotation};
    case RigClass::blender: break;
  }
  std::vector<C> out;
  for (C ch : source_joint.channels)
    if (is_rotation(ch)) out.push_back(ch);
  return out.empty() ? std::vector<C>{C::Zrotation, C::Yrotation, C::Xrotation} : out;
}

// The rewrite of one rig: its skeleton, and for each of its joints what it stands for.
struct Plan {
  Skeleton skeleton;
  std::vector<Spec> specs;
  std::vector<int> a, b;       ///< source joints of each spec (-1 where none)
  std::vector<Mat3> change;    ///< C: the rest change at each joint (up axis, A-pose)
  std::vector<char> placed;    ///< whether the joint's place comes from the source each frame
  Mat3 up = Mat3::Identity();  ///< the world turn (Z-up)
  double scale = 1;
  double floor = 0;  ///< RigClassOptions::floor
};

int source_joint(const Skeleton& s, const std::string& name) {
  if (name.empty()) return -1;
  const int j = s.find(name);
  if (j < 0) throw std::invalid_argument("rewrite_as: the source has no joint " + name);
  return j;
}

// Where a spec's joint is in a source pose (source units, source world).
Vec3 source_place(const Plan& p, std::size_t k, const Pose& pose, const std::vector<Vec3>& rest_places) {
  const Spec& s = p.specs[k];
  switch (s.kind) {
    case Kind::end: return pose.end_site[p.a[k]];
    case Kind::segment: return pose.position[p.a[k]] + s.t * (pose.position[p.b[k]] - pose.position[p.a[k]]);
    case Kind::ground: return Vec3(pose.position[p.a[k]].x(), -p.floor, pose.position[p.a[k]].z());
    case Kind::still: return Vec3(0, -p.floor, 0);
    case Kind::extra: return rest_places[k];
    default: return pose.position[p.a[k]];
  }
}

Plan make_plan(const Skeleton& src, RigClass c, const RigClassOptions& o) {
  Plan p;
  p.specs = specs_of(c, src);
  p.scale = o.scale;
  p.floor = o.floor;
  if (o.z_up) p.up = axis_rotation(0, 90);
  const int n = static_cast<int>(p.specs.size());
  std::map<std::string, int> index;
  for (int k = 0; k < n; ++k) {
    const Spec& s = p.specs[k];
    Joint j;
    j.name = s.name;
    j.parent = s.parent.empty() ? -1 : index.at(s.parent);
    p.a.push_back(source_joint(src, s.a));
    p.b.push_back(source_joint(src, s.b));
    const Joint& sj = src.joints[p.a.back() >= 0 ? p.a.back() : 0];
    if (s.six || j.parent < 0)
      j.channels = {ChannelType::Xposition, ChannelType::Yposition, ChannelType::Zposition};
    for (ChannelType ch : rotation_channels(c, sj)) j.channels.push_back(ch);
    p.placed.push_back(j.parent < 0 || s.kind == Kind::follow ||
                       (s.kind == Kind::body && p.specs[j.parent].kind == Kind::ground) ||
                       (s.kind == Kind::body && p.specs[j.parent].kind == Kind::still));
    index[s.name] = k;
    p.skeleton.joints.push_back(std::move(j));
  }
  int first = 0;
  for (Joint& j : p.skeleton.joints) {
    j.first_channel = first;
    first += static_cast<int>(j.channels.size());
  }
  for (int k = 1; k < n; ++k) p.skeleton.joints[p.skeleton.joints[k].parent].children.push_back(k);
  // the rest change: the up axis everywhere, the A-pose below each upper arm
  p.change.assign(n, p.up);
  if (o.a_pose) {
    for (int k = 0; k < n; ++k) {
      const std::string& a = p.specs[k].a;
      const int side = a == "LeftArm" ? 1 : (a == "RightArm" ? -1 : 0);
      if (side == 0 || p.specs[k].kind != Kind::body) continue;
      for (int j = k; j < n && (j == k || p.skeleton.in_subtree(k, j)); ++j) p.change[j] = p.up * axis_rotation(2, -45.0 * side);
    }
  }
  return p;
}

// End Sites: the source's where the joint stands for a source leaf, else at the bone's tail
// (HeadTop_End's `head_tail` of the body's height above the head where asked).
void set_end_sites(Plan& p, const Skeleton& src, const Pose& rest, const RigClassOptions& o) {
  Skeleton& t = p.skeleton;
  double lo = 1e300, hi = -1e300;
  for (const Vec3& q : rest.end_site) lo = std::min(lo, q.y()), hi = std::max(hi, q.y());
  for (const Vec3& q : rest.position) lo = std::min(lo, q.y()), hi = std::max(hi, q.y());
  const double height = hi - lo;
  for (int k = 0; k < t.size(); ++k) {
    Joint& j = t.joints[k];
    if (!j.children.empty()) continue;
    j.has_end_site = true;
    const Joint& sj = src.joints[p.a[k]];
    if (p.specs[k].kind == Kind::body && sj.has_end_site && sj.children.empty()) {
      j.end_site = o.scale * (p.change[k] * sj.end_site);
    } else if (p.specs[k].kind == Kind::follow) {
      j.end_site = Vec3::Zero();  // a target, not a bone
    } else {
      const Vec3 bone = j.offset.norm() > 1e-9 ? j.offset.normalized() : Vec3(p.up * Vec3::UnitY());
      const double length = p.specs[k].kind == Kind::end && o.head_tail > 0 && p.specs[k].a == "Head"
                                ? o.head_tail * height * o.scale
                                : 0.5 * j.offset.norm();
      j.end_site = length * bone;
    }
  }
}

}  // namespace

const char* rig_class_name(RigClass c) {
  switch (c) {
    case RigClass::mixamo: return "mixamo";
    case RigClass::unreal: return "unreal";
    case RigClass::rigify: return "rigify";
    case RigClass::vroid: return "vroid";
    case RigClass::blender: return "blender";
  }
  return "?";
}

std::string class_joint(RigClass c, const std::string& cmu) {
  if (c == RigClass::blender) return cmu;  // the source's own hierarchy
  for (const Spec& s : specs_of(c, Skeleton{}))
    if (s.a == cmu && s.kind == Kind::body) return s.name;
  return "";
}

BvhFile rewrite_as(const BvhFile& source, RigClass c, const RigClassOptions& o) {
  const Skeleton& src = source.skeleton;
  Plan p = make_plan(src, c, o);
  Skeleton& t = p.skeleton;
  const int n = t.size();
  const Pose rest = forward_kinematics(src, nullptr);
  // rest places (source units, the source's rest frame), then the target's rest world places
  std::vector<Vec3> rest_src(n), rest_world(n);
  for (int k = 0; k < n; ++k) {
    const Spec& s = p.specs[k];
    rest_src[k] = s.kind == Kind::extra ? Vec3(rest.position[p.a[k]] + s.delta) : source_place(p, k, rest, rest_src);
  }
  for (int k = 0; k < n; ++k) {
    const int par = t.joints[k].parent;
    // an A-pose turns the arm about its upper arm joint: C relative to the parent's change
    Vec3 local = par >= 0 ? Vec3(rest_src[k] - rest_src[par]) : rest_src[k];
    const Mat3 Cp = par >= 0 ? p.change[par] : p.up;
    rest_world[k] = (par >= 0 ? rest_world[par] : Vec3::Zero()) + o.scale * (Cp * local);
    t.joints[k].offset = par >= 0 ? Vec3(rest_world[k] - rest_world[par]) : Vec3::Zero();
  }
  set_end_sites(p, src, rest, o);
  t.index_topology();
  // the motion: world rotations from the source joints (turned by the rest change), the bone to
  // a single child swung onto the source's, places from the parents'
  Motion m;
  m.frames = source.motion.frames;
  m.frame_time = source.motion.frame_time;
  m.channels = t.channel_count();
  m.values.assign(static_cast<std::size_t>(m.frames) * m.channels, 0.0);
  Pose pose;
  std::vector<Mat3> W(n);
  std::vector<Vec3> P(n);
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(src, source.motion.frame(f), pose);
    for (int k = 0; k < n; ++k) {
      const Spec& s = p.specs[k];
      const int par = t.joints[k].parent;
      const Vec3 at = o.scale * (p.up * source_place(p, k, pose, rest_src));
      P[k] = p.placed[k] ? at : Vec3(P[par] + W[par] * t.joints[k].offset);
      // a bone's rest vector is C times the source's, so U R C^T carries it where the source's goes
      if (s.kind == Kind::body)
        W[k] = p.up * pose.rotation[p.a[k]] * p.change[k].transpose();
      else
        W[k] = par >= 0 ? W[par] : Mat3::Identity();
      int only = -1, count = 0;
      for (int ch : t.joints[k].children)
        if (p.specs[ch].kind != Kind::extra && p.specs[ch].kind != Kind::follow) only = ch, ++count;
      if (count == 1 && s.kind == Kind::body) {
        const Vec3 want = o.scale * (p.up * source_place(p, only, pose, rest_src)) - P[k];
        const Vec3 have = W[k] * t.joints[only].offset;
        if (want.norm() > 1e-9 && have.norm() > 1e-9) W[k] = rotation_between(have.normalized(), want.normalized()) * W[k];
      }
      const Mat3 local = par >= 0 ? Mat3(W[par].transpose() * W[k]) : W[k];
      double* out = m.frame(f);
      set_local_rotation(t.joints[k], local, out, f > 0 ? m.frame(f - 1) : nullptr);
      const Vec3 trans = par >= 0 ? Vec3(W[par].transpose() * (P[k] - P[par])) : P[k];
      for (std::size_t q = 0; q < t.joints[k].channels.size(); ++q)
        if (is_position(t.joints[k].channels[q])) out[t.joints[k].first_channel + q] = trans[channel_axis(t.joints[k].channels[q])];
    }
  }
  const std::string text = format_bvh(t, m);
  return parse_bvh(text, source.source + "#" + rig_class_name(c));
}

double rewrite_error(const BvhFile& source, const BvhFile& rewritten, RigClass c, const RigClassOptions& o) {
  const Plan p = make_plan(source.skeleton, c, o);
  double worst = 0;
  for (int f = 0; f < source.motion.frames; ++f) {
    const Pose a = forward_kinematics(source.skeleton, source.motion.frame(f));
    const Pose b = forward_kinematics(rewritten.skeleton, rewritten.motion.frame(f));
    for (int k = 0; k < rewritten.skeleton.size(); ++k) {
      if (p.specs[k].kind != Kind::body) continue;
      const Vec3 back = p.up.transpose() * b.position[k] / o.scale;
      worst = std::max(worst, (back - a.position[p.a[k]]).norm());
    }
  }
  return worst;
}

}  // namespace anyrig::testing
