#include "rig/reference.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/error.hpp"

namespace anyrig {

namespace {

// Rotation taking the orthonormal pair (up, forward) to (+Y, +Z).
Mat3 frame_to_canonical(const Vec3& up, const Vec3& forward) {
  const Vec3 u = up.normalized();
  Vec3 f = forward - forward.dot(u) * u;
  f.normalize();
  const Vec3 r = u.cross(f);
  Mat3 m;
  m.row(0) = r.transpose();
  m.row(1) = u.transpose();
  m.row(2) = f.transpose();
  return m;
}

// Rotation about +Y taking the ground projection of `forward` to +Z; snapped to a multiple of
// 90 degrees when within 10 degrees of one (rigs modelled facing an axis).
Mat3 yaw_to_forward(const Vec3& forward, bool snap) {
  if (std::hypot(forward.x(), forward.z()) < 1e-9) return Mat3::Identity();
  double deg = std::atan2(forward.x(), forward.z()) * 180.0 / std::numbers::pi;
  if (snap) {
    const double q = 90.0 * std::round(deg / 90.0);
    if (std::abs(deg - q) < 10.0) deg = q;
  }
  return axis_rotation(1, -deg);
}

// Widens [lo, hi] to the height of joint j and its End Site where they are points of the body
// (extras and an End Site beyond an end joint count in no height; RigLayout::height_counts).
void body_extent(const RigLayout& L, int j, const Vec3& joint, const Vec3& end, double& lo, double& hi) {
  if (L.height_counts(j)) lo = std::min(lo, joint.y()), hi = std::max(hi, joint.y());
  if (L.end_site_counts(j)) lo = std::min(lo, end.y()), hi = std::max(hi, end.y());
}

// +1 where the leg (or arm) `first` of the layout is on the body's left in `pose` (left =
// up x forward for a body facing forward), -1 where on the right, 0 if the pose cannot tell.
int pose_side(const Skeleton& s, const RigLayout& L, const Pose& pose, int a, int b) {
  Vec3 up, forward;
  if (!body_axes(s, L, pose.position, pose.end_site, up, forward)) return 0;
  const Vec3 left = up.cross(forward);
  const double d = (pose.position[a] - pose.position[b]).dot(left);
  if (std::abs(d) < 1e-9) return 0;
  return d > 0 ? 1 : -1;
}

// The canonical T-pose (ReferenceMode::canonical) in rig units: joint and End Site positions,
// hub at the origin. `left` is +1 where legs[0]/arms[0] are the left limbs, -1 where right.
// `moving` (frames spread over the rig's motion, or none) tells the segments of one limb bone
// from two bones that happen to lie along one line in the rest pose (straight legs).
void canonical_pose(const Skeleton& s, const RigLayout& L, const Pose& rest, const std::vector<Pose>& moving, int leg_left, int arm_left,
                    std::vector<Vec3>& joints, std::vector<Vec3>& ends) {
  const int n = s.size();
  std::vector<Vec3> dir(n, Vec3::UnitY());   // direction of the bone from the parent to j
  std::vector<Vec3> out(n, Vec3::UnitY());   // direction of the main bone leaving j
  std::vector<Vec3> end_dir(n, Vec3::UnitY());  // direction of j's End Site
  std::vector<char> main(n, 0), placed(n, 0);
  // a bone shorter than a millionth of the rig's bones together has no direction: a zero-length
  // bone whose position channels carry rounding noise (as Blender's exporter writes them)
  double total = 0;
  for (const Joint& j : s.joints) total += j.offset.norm();
  const double eps = 1e-6 * std::max(total, 1e-12);
  auto rest_dir = [&](const Vec3& from, const Vec3& to, Vec3& d) {
    d = to - from;
    if (d.norm() < eps) return false;
    d.normalize();
    return true;
  };
  // The rest body's turn into the canonical frame: its left-right axis (from the right leg's
  // root to the left's, looking past zero-length roots) to +X and its spine to +Y, fitted
  // together; side branches are carried by it before their chain's own swing.
  Mat3 G = Mat3::Identity();
  if (L.legs.size() == 2 && L.spine >= 0) {
    auto root_of = [&](int j) {
      while ((rest.position[j] - rest.position[L.hub]).norm() < eps && !s.joints[j].children.empty())
        j = s.joints[j].children.front();
      return rest.position[j];
    };
    Vec3 lateral, up;
    const int top = L.head >= 0 ? L.head : L.spine;
    if (rest_dir(root_of(L.legs[1]), root_of(L.legs[0]), lateral) && rest_dir(rest.position[L.hub], rest.position[top], up)) {
      const Vec3 want_lateral(leg_left, 0, 0);
      G = nearest_rotation(want_lateral * lateral.transpose() + Vec3::UnitY() * up.transpose());
    }
  }
  // a chain: its main joints (first to tip, then the tip's End Site) and the direction of each
  // of its bones; side branches (twist, helper, toe, finger, face bones) keep their rest
  // shape, turned with the main bone they leave
  auto limb = [&](int first, int tip, auto&& direction_of_bone) {
    std::vector<int> chain;
    for (int j = tip; j >= 0; j = s.joints[j].parent) {
      chain.push_back(j);
      if (j == first) break;
    }
    std::reverse(chain.begin(), chain.end());
    std::vector<double> len;
    for (int j : chain) len.push_back(s.joints[j].offset.norm());
    len.push_back(s.joints[tip].has_end_site ? s.joints[tip].end_site.norm() : 0.0);
    // bones along one line in the rest pose and in the motion (a limb bone cut into segments,
    // as Rigify's .001 bones are) count as one: their lengths add up and they share its direction
    std::vector<int> group(len.size());
    std::vector<double> glen;
    std::vector<Vec3> prev;
    for (std::size_t k = 0; k < len.size(); ++k) {
      bool along = !moving.empty() && k > 0;
      prev.resize(moving.size() + 1, Vec3::Zero());
      for (std::size_t q = 0; q <= moving.size(); ++q) {
        const Pose& pose = q == 0 ? rest : moving[q - 1];
        const int above = s.joints[chain[0]].parent;
        const Vec3& from = k > 0 ? pose.position[chain[k - 1]] : pose.position[above >= 0 ? above : chain[0]];
        const Vec3& to = k < chain.size() ? pose.position[chain[k]] : pose.end_site[tip];
        Vec3 d;
        const bool ok = rest_dir(from, to, d);
        along = along && ok && d.dot(prev[q]) > std::cos(std::numbers::pi / 180);
        prev[q] = ok ? d : Vec3::Zero();
      }
      if (k > 0 && L.segment(chain[k - 1])) along = true;  // the body map's segment (no motion needed)
      if (along) {
        group[k] = group[k - 1];
        glen.back() += len[k];
      } else {
        group[k] = static_cast<int>(glen.size());
        glen.push_back(len[k]);
      }
    }
    std::vector<Mat3> turn(chain.size(), Mat3::Identity());  // rest main bone -> its canonical direction
    for (std::size_t k = 0; k < chain.size(); ++k) {
      main[chain[k]] = 1;
      dir[chain[k]] = direction_of_bone(group[k], glen);
      out[chain[k]] = end_dir[chain[k]] = direction_of_bone(group[k + 1], glen);
      Vec3 r;
      const Vec3& next = k + 1 < chain.size() ? rest.position[chain[k + 1]] : rest.end_site[chain[k]];
      turn[k] = G;
      if (rest_dir(rest.position[chain[k]], next, r)) turn[k] = rotation_between(G * r, out[chain[k]]) * G;
    }
    const int base = s.depth(first);
    for (int j = first + 1; j < n && s.depth(j) > base; ++j) {
      if (main[j]) continue;
      int a = s.joints[j].parent;
      while (!main[a]) a = s.joints[a].parent;
      const Mat3 R = turn[std::find(chain.begin(), chain.end(), a) - chain.begin()];
      Vec3 r;
      dir[j] = rest_dir(rest.position[s.joints[j].parent], rest.position[j], r) ? Vec3(R * r) : out[a];
      out[j] = end_dir[j] = rest_dir(rest.position[j], rest.end_site[j], r) ? Vec3(R * r) : dir[j];
      placed[j] = 1;
    }
  };
  // the spine and head: straight up, following from the spine's first joint the largest branch
  // outside the arms while it keeps rising (within 60 degrees of the spine's rest direction):
  // the head, not a jaw or a tongue
  if (L.spine >= 0) {
    const std::vector<int> size = subtree_sizes(s);
    Vec3 up;
    const bool has_up = rest_dir(rest.position[L.hub], rest.position[L.head >= 0 ? L.head : L.spine], up);
    int tip = L.spine;
    for (;;) {
      int next = -1;
      for (int c : s.joints[tip].children) {
        if (std::find(L.arms.begin(), L.arms.end(), c) != L.arms.end()) continue;
        if (!L.body(c)) continue;
        if (next < 0 || size[c] > size[next]) next = c;
      }
      if (next < 0) break;
      Vec3 d;
      if (has_up && rest_dir(rest.position[tip], rest.position[next], d) && d.dot(up) < 0.5) break;
      tip = next;
    }
    limb(L.spine, tip, [](std::size_t, const std::vector<double>&) { return Vec3::UnitY(); });
  }
  for (std::size_t l = 0; l < L.legs.size(); ++l) {
    const double side = (l == 0 ? 1.0 : -1.0) * leg_left;
    limb(L.legs[l], L.leg_tips[l], [&](std::size_t k, const std::vector<double>& len) -> Vec3 {
      // the two longest consecutive bones are thigh and shin: straight down; the bones before
      // them (hip offsets) go out to the side, the first after them (the foot) forward and
      // down, the rest (toes) forward
      std::size_t thigh = 0;
      double most = -1;
      for (std::size_t i = 0; i + 1 < len.size(); ++i)
        if (len[i] + len[i + 1] > most) most = len[i] + len[i + 1], thigh = i;
      if (k < thigh) return Vec3(side, 0, 0);
      if (k <= thigh + 1) return -Vec3::UnitY();
      if (k == thigh + 2) return Vec3(0, -0.5, std::sqrt(0.75));
      return Vec3::UnitZ();
    });
  }
  for (std::size_t a = 0; a < L.arms.size(); ++a) {
    const double side = (a == 0 ? 1.0 : -1.0) * arm_left;
    limb(L.arms[a], L.arm_tips[a], [&](std::size_t, const std::vector<double>&) { return Vec3(side, 0, 0); });
  }
  // joints of the hub's subtree in no chain (a tail, a helper beside the legs): their rest
  // shape, turned with the body
  const int hub = L.hub;
  const int base = s.depth(hub);
  for (int j = hub + 1; j < n && s.depth(j) > base; ++j) {
    if (main[j] || placed[j]) continue;
    Vec3 r;
    const int p = s.joints[j].parent;
    dir[j] = rest_dir(rest.position[p], rest.position[j], r) ? Vec3(G * r) : out[p];
    out[j] = end_dir[j] = rest_dir(rest.position[j], rest.end_site[j], r) ? Vec3(G * r) : dir[j];
  }
  joints.assign(n, Vec3::Zero());
  ends.assign(n, Vec3::Zero());
  for (int j = hub + 1; j < n && s.depth(j) > base; ++j)
    joints[j] = joints[s.joints[j].parent] + s.joints[j].offset.norm() * dir[j];
  for (int j = hub; j < n && (j == hub || s.depth(j) > base); ++j)
    ends[j] = joints[j] + (s.joints[j].has_end_site ? s.joints[j].end_site.norm() : 0.0) * end_dir[j];
  // joints above the hub (a ground-projected root, a scene node): under the hub, on the
  // ground; found once the ground is known
  double lo = 1e300;
  for (int j = hub; j < n && (j == hub || s.depth(j) > base); ++j) {
    if (L.height_counts(j)) lo = std::min(lo, joints[j].y());
    if (L.end_site_counts(j)) lo = std::min(lo, ends[j].y());
  }
  for (int j = 0; j < n; ++j)
    if (!s.in_subtree(hub, j)) joints[j] = ends[j] = Vec3(0, lo, 0);
}

// The axis-aligned rotation (a signed permutation) nearest to R where within `degrees` of it, else R.
Mat3 snap_to_axes(const Mat3& R, double degrees) {
  Mat3 M = Mat3::Zero();
  for (int r = 0; r < 3; ++r) {
    int c = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(R(r, k)) > std::abs(R(r, c))) c = k;
    M(r, c) = R(r, c) > 0 ? 1.0 : -1.0;
  }
  if (std::abs(M.determinant() - 1.0) > 1e-9 || !(M.transpose() * M).isIdentity(1e-9)) return R;
  const double cos_angle = std::clamp(((M.transpose() * R).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(cos_angle) * 180.0 / std::numbers::pi < degrees ? M : R;
}

// R less its turn about the vertical (the twist about +Y of a swing-twist split).
Mat3 without_heading(const Mat3& R) {
  const Quat q(R);
  const double norm = std::hypot(q.w(), q.y());
  if (norm < 1e-9) return R;  // a half turn about a horizontal axis: no turn about +Y to take off
  const Quat twist(q.w() / norm, 0, q.y() / norm, 0);
  return (twist.conjugate() * q).toRotationMatrix();
}

bool has_position_channels(const Joint& j) {
  return std::any_of(j.channels.begin(), j.channels.end(), [](ChannelType c) { return is_position(c); });
}

}  // namespace

Mat3 upright_turn(const Skeleton& s, const RigLayout& L, const Pose& pose, bool* already) {
  Vec3 up, forward;
  const bool turn = body_axes(s, L, pose.position, pose.end_site, up, forward) && up.dot(Vec3::UnitY()) < kUprightCos;
  if (already) *already = !turn;
  return turn ? rotation_between(up.normalized(), Vec3::UnitY()) : Mat3::Identity();
}

RootHelper find_root_helper(const Skeleton& s, const RigLayout& L, const Motion* motion) {
  RootHelper h;
  if (L.hub <= 0 || L.hub >= s.size()) return h;
  h.present = true;
  const bool moves = motion && motion->frames > 0 && motion->channels == s.channel_count();
  const Pose pose = forward_kinematics(s, moves ? motion->frame(0) : nullptr);
  const Mat3 U = upright_turn(s, L, pose);
  double lo = 1e300, hi = -1e300;
  for (int j = 0; j < s.size(); ++j) {
    lo = std::min({lo, (U * pose.position[j]).y(), (U * pose.end_site[j]).y()});
    hi = std::max({hi, (U * pose.position[j]).y(), (U * pose.end_site[j]).y()});
  }
  h.height = (U * pose.position[0]).y() - lo;
  h.on_ground = std::abs(h.height) <= 0.1 * (hi - lo);
  h.rotation = snap_to_axes(without_heading(U * pose.rotation[0]), 1.0);
  if (moves && motion->frames >= 2) {
    const Pose last = forward_kinematics(s, motion->frame(motion->frames - 1));
    auto ground_travel = [&](int j) {
      Vec3 d = U * (last.position[j] - pose.position[j]);
      d.y() = 0;
      return d.norm();
    };
    const double hub = ground_travel(L.hub);
    if (hub >= 0.1 * (hi - lo)) h.root_travels = ground_travel(0) > 0.5 * hub ? 1 : 0;
  }
  return h;
}

const char* root_motion_name(RootMotion mode) {
  switch (mode) {
    case RootMotion::root: return "root";
    case RootMotion::hips: return "hips";
    case RootMotion::none: return "none";
    default: return "auto";
  }
}

RootMotion parse_root_motion(const std::string& name) {
  if (name == "auto") return RootMotion::automatic;
  if (name == "root") return RootMotion::root;
  if (name == "hips") return RootMotion::hips;
  if (name == "none") return RootMotion::none;
  throw std::invalid_argument("unknown root motion '" + name + "' (auto, root, hips or none)");
}

int travel_joint(const Skeleton& s, const RigLayout& L, const RootHelper& root, RootMotion mode) {
  if (L.hub <= 0) return 0;
  const bool hub_moves = has_position_channels(s.joints[L.hub]);
  if (!has_position_channels(s.joints[0]) && hub_moves) return L.hub;  // a root that cannot move
  if (mode == RootMotion::root) return 0;
  if (mode == RootMotion::hips) {
    if (!hub_moves)
      throw std::invalid_argument("--root-motion hips: the hips (" + s.joints[L.hub].name +
                                  ") have no position channels, so only the root (" + s.joints[0].name +
                                  ") can carry the travel");
    return L.hub;
  }
  if (root.root_travels == 1) return 0;
  if (root.root_travels == 0 && hub_moves) return L.hub;
  if (root.on_ground) return 0;
  return hub_moves ? L.hub : 0;
}

const char* reference_mode_name(ReferenceMode mode) {
  return mode == ReferenceMode::paper ? "paper" : "canonical";
}

ReferenceMode parse_reference_mode(const std::string& name) {
  if (name == "paper") return ReferenceMode::paper;
  if (name == "canonical") return ReferenceMode::canonical;
  throw std::invalid_argument("unknown reference pose mode '" + name + "' (paper or canonical)");
}


std::string units_guess(double height) {
  if (height >= 1.2 && height <= 2.3) return "metres";
  if (height >= 120 && height <= 230) return "centimetres";
  if (height >= 1200 && height <= 2300) return "millimetres";
  if (height >= 47 && height <= 91) return "inches";
  if (height >= 21 && height <= 41) return "CMU units (1 = 0.0564 m)";
  return "unknown";
}

Reference reference_pose(const Skeleton& skeleton, const RigLayout& L, const Motion* motion,
                         const std::string& source, ReferenceMode mode) {
  if (skeleton.size() < 2)
    throw InputError(source, 0, "the rig has " + std::to_string(skeleton.size()) +
                                    " joint(s); anyrig needs a skeleton of at least two");
  Pose rest = forward_kinematics(skeleton, nullptr);
  Reference ref;
  ref.root = find_root_helper(skeleton, L, motion);
  Vec3 up, forward;
  const bool found = body_axes(skeleton, L, rest.position, rest.end_site, up, forward);
  if (mode == ReferenceMode::canonical && L.legs.size() == 2) {
    // left and right: the names (find_layout put a named left limb first), else the rest
    // pose, else the first frame of motion
    auto side = [&](const std::vector<int>& limbs, const std::vector<int>& tips) {
      if (limbs.size() == 1) {  // a lone arm: its name, else where it reaches in the rest pose
        const int named = name_side(skeleton.joints[limbs[0]].name);
        const int sd = named != 0 ? named : pose_side(skeleton, L, rest, tips[0], skeleton.joints[limbs[0]].parent);
        return sd == 0 ? 1 : sd;
      }
      if (limbs.size() < 2) return 1;
      if (name_side(skeleton.joints[limbs[0]].name) != 0 || name_side(skeleton.joints[limbs[1]].name) != 0) return 1;
      int sd = pose_side(skeleton, L, rest, limbs[0], limbs[1]);
      if (sd == 0) ref.wants_motion = true;
      if (sd == 0 && motion && motion->frames > 0)
        sd = pose_side(skeleton, L, forward_kinematics(skeleton, motion->frame(0)), limbs[0], limbs[1]);
      return sd == 0 ? 1 : sd;
    };
    ref.source = "canonical";
    ref.orient = found ? frame_to_canonical(up, forward) : Mat3::Identity();
    // The shapes of side branches (face, fingers, toes) come from the rest pose where it is a
    // real standing pose (upright, the legs hanging below the hub), else from the first frame
    // of motion: a rest pose built from joint-orient frames (Reallusion's legs point up,
    // Bandai Namco's and LaFAN1's bones all run along X) puts them anywhere.
    double lo_rest = 1e300, hi_rest = -1e300;
    for (int k = 0; k < skeleton.size(); ++k)
      if (L.height_counts(k)) lo_rest = std::min(lo_rest, rest.position[k].y()), hi_rest = std::max(hi_rest, rest.position[k].y());
    const double drop = 0.25 * (hi_rest - lo_rest);
    const bool rest_stands = found && up.dot(Vec3::UnitY()) >= kUprightCos &&
                             rest.position[L.leg_tips[0]].y() < rest.position[L.hub].y() - drop &&
                             rest.position[L.leg_tips[1]].y() < rest.position[L.hub].y() - drop;
    if (!rest_stands) ref.wants_motion = true;
    const bool use_first = !rest_stands && motion && motion->frames > 0;
    const Pose shape = use_first ? forward_kinematics(skeleton, motion->frame(0)) : rest;
    std::vector<Pose> moving;  // eight frames spread over the motion
    if (motion && motion->frames > 0 && motion->channels == skeleton.channel_count())
      for (int q = 0; q < 8; ++q) moving.push_back(forward_kinematics(skeleton, motion->frame(q * (motion->frames - 1) / 7)));
    std::vector<Vec3> j, e;
    canonical_pose(skeleton, L, shape, moving, side(L.legs, L.leg_tips), side(L.arms, L.arm_tips), j, e);
    double lo = 1e300, hi = -1e300;
    for (int k = 0; k < skeleton.size(); ++k) body_extent(L, k, j[k], e[k], lo, hi);
    // a body without a head (legs alone, a torso cut at the neck): the height a standing body
    // on these legs would have
    const bool headless = !L.roles.empty() && std::none_of(L.roles.begin(), L.roles.end(), [](const JointRole& r) {
      return r.role == BodyRole::head;
    });
    if (headless) hi = lo + (j[L.hub].y() - lo) / kHubShare;
    ref.height = hi - lo;
    if (!(ref.height > 1e-9) || !std::isfinite(ref.height))
      throw InputError(source, 0, "the rig's reference pose has zero height");
    ref.scale = 1.0 / ref.height;
    ref.shift = Vec3(0, -ref.scale * lo, 0);
    ref.joints.resize(skeleton.size());
    ref.end_sites.resize(skeleton.size());
    for (int k = 0; k < skeleton.size(); ++k) {
      ref.joints[k] = ref.scale * j[k] + ref.shift;
      ref.end_sites[k] = ref.scale * e[k] + ref.shift;
    }
    return ref;
  }
  Pose chosen = rest;
  if (!found || up.dot(Vec3::UnitY()) >= kUprightCos) {
    ref.wants_motion = false;
    ref.source = "rest";
    ref.orient = found ? yaw_to_forward(forward, true) : Mat3::Identity();
  } else {
    ref.wants_motion = true;
    Vec3 up1, forward1;
    Pose first;
    bool first_ok = false;
    if (motion && motion->frames > 0) {
      first = forward_kinematics(skeleton, motion->frame(0));
      first_ok = body_axes(skeleton, L, first.position, first.end_site, up1, forward1) &&
                 up1.dot(Vec3::UnitY()) >= kUprightCos;
    }
    if (first_ok) {
      ref.source = "first-frame";
      const Vec3 root = first.position[0];
      for (auto& p : first.position) p -= root;
      for (auto& p : first.end_site) p -= root;
      chosen = first;
      ref.orient = yaw_to_forward(forward1, false);
    } else {
      ref.source = "rest-reoriented";
      ref.orient = frame_to_canonical(up, forward);
    }
  }
  const int n = skeleton.size();
  ref.joints.resize(n);
  ref.end_sites.resize(n);
  double lo = 1e300, hi = -1e300;
  for (int j = 0; j < n; ++j) {
    ref.joints[j] = ref.orient * chosen.position[j];
    ref.end_sites[j] = ref.orient * chosen.end_site[j];
    body_extent(L, j, ref.joints[j], ref.end_sites[j], lo, hi);
  }
  ref.height = hi - lo;
  if (!(ref.height > 1e-9) || !std::isfinite(ref.height))
    throw InputError(source, 0, "the rig's reference pose has zero height");
  ref.scale = 1.0 / ref.height;
  ref.shift = Vec3(-ref.scale * ref.joints[0].x(), -ref.scale * lo, -ref.scale * ref.joints[0].z());
  for (int j = 0; j < n; ++j) {
    ref.joints[j] = ref.scale * ref.joints[j] + ref.shift;
    ref.end_sites[j] = ref.scale * ref.end_sites[j] + ref.shift;
  }
  return ref;
}


}  // namespace anyrig
