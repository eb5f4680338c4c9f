#include "motion/clip.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <stdexcept>

#include "rig/bvh.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"

namespace anyrig {

namespace {

constexpr double kUprightCos = 0.866;  // within 30 degrees of +Y counts as upright

std::vector<int> subtree_sizes(const Skeleton& s) {
  std::vector<int> size(s.size(), 1);
  for (int j = s.size() - 1; j > 0; --j) size[s.joints[j].parent] += size[j];
  return size;
}

int deepest_in_subtree(const Skeleton& s, int top) {
  int best = top, best_depth = -1;
  // depth-first storage: the subtree of `top` is the contiguous run after it
  const int base = s.depth(top);
  for (int j = top; j < s.size(); ++j) {
    if (j != top && s.depth(j) <= base) break;
    const int d = s.depth(j);
    if (d > best_depth) best_depth = d, best = j;
  }
  return best;
}

struct PoseView {
  const std::vector<Vec3>& joints;
  const std::vector<Vec3>& ends;
};

Vec3 subtree_centroid(const Skeleton& s, int top, const std::vector<Vec3>& p) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  const int base = s.depth(top);
  for (int j = top; j < s.size(); ++j) {
    if (j != top && s.depth(j) <= base) break;
    sum += p[j];
    ++n;
  }
  return sum / std::max(n, 1);
}

// Up and forward directions of a pose from the rig's layout; false if they cannot be found.
bool body_axes(const Skeleton& s, const RigLayout& L, const PoseView& pose, Vec3& up, Vec3& forward) {
  if (L.spine < 0 || L.leg_tips.empty()) return false;
  // Up: from the hub (the pelvis) up the spine to the chest, the first joint where the spine
  // branches (or its top). Neither the feet (toes reach forward) nor a centroid of the upper
  // body (hanging arms with many finger joints pull it down) will do.
  int chest = L.spine;
  while (s.joints[chest].children.size() == 1) chest = s.joints[chest].children[0];
  up = pose.joints[chest] - pose.joints[L.hub];
  if (up.norm() < 1e-9) up = subtree_centroid(s, L.spine, pose.joints) - pose.joints[L.hub];
  if (up.norm() < 1e-9) return false;
  up.normalize();
  Vec3 lateral = Vec3::Zero();
  if (L.leg_tips.size() >= 2) lateral = pose.ends[L.leg_tips[0]] - pose.ends[L.leg_tips[1]];
  lateral -= lateral.dot(up) * up;
  if (lateral.norm() > 1e-9) lateral.normalize();
  Vec3 f = Vec3::Zero();
  for (std::size_t l = 0; l < L.legs.size(); ++l) {
    const Vec3 hip = pose.joints[L.legs[l]];
    for (int j = L.leg_tips[l]; j >= 0; j = s.joints[j].parent) {
      f += pose.joints[j] - hip;
      if (j == L.legs[l]) break;
    }
    f += pose.ends[L.leg_tips[l]] - hip;
  }
  f -= f.dot(up) * up;
  f -= f.dot(lateral) * lateral;
  if (f.norm() < 1e-9) return false;
  forward = f.normalized();
  return true;
}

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

// The minimal rotation taking unit vector a to unit vector b.
Mat3 rotation_between(const Vec3& a, const Vec3& b) {
  return Quat::FromTwoVectors(a, b).toRotationMatrix();
}

}  // namespace

void ClipOptions::check() const {
  if (!(fps > 0)) throw std::invalid_argument("fps must be positive");
  if (!(heading_seconds > 0)) throw std::invalid_argument("heading window must be positive");
}

int resample_step(double frame_time, double fps) {
  Motion m;
  m.frame_time = frame_time;
  const double ratio = m.fps() / fps;
  const double step = std::round(ratio);
  return step >= 1 && std::abs(ratio - step) < 1e-3 * ratio ? static_cast<int>(step) : 0;
}

Motion resample(const Skeleton& skeleton, const Motion& motion, double fps) {
  Motion out;
  out.channels = motion.channels;
  out.frame_time = 1.0 / fps;
  if (motion.frames == 0) return out;
  const double src = motion.fps();
  if (const int s = resample_step(motion.frame_time, fps); s > 0) {
    out.frames = (motion.frames + s - 1) / s;
    out.values.resize(static_cast<std::size_t>(out.frames) * out.channels);
    for (int f = 0; f < out.frames; ++f)
      std::copy_n(motion.frame(f * s), out.channels, out.frame(f));
    return out;
  }
  const double duration = (motion.frames - 1) / src;
  out.frames = static_cast<int>(std::floor(duration * fps + 1e-9)) + 1;
  out.values.resize(static_cast<std::size_t>(out.frames) * out.channels);
  for (int f = 0; f < out.frames; ++f) {
    const double s = f * src / fps;
    const int i0 = std::min(static_cast<int>(std::floor(s)), motion.frames - 1);
    const int i1 = std::min(i0 + 1, motion.frames - 1);
    const double t = s - i0;
    const double* a = motion.frame(i0);
    const double* b = motion.frame(i1);
    double* o = out.frame(f);
    for (int c = 0; c < out.channels; ++c) o[c] = a[c] + t * (b[c] - a[c]);  // positions; rotations overwritten
    for (const Joint& joint : skeleton.joints) {
      if (joint.rotation_channel_count() == 0) continue;
      const Mat3 r = slerp(local_rotation(joint, a), local_rotation(joint, b), t);
      set_local_rotation(joint, r, o, o);  // nearest to the linear blend written above
    }
  }
  return out;
}

int name_side(const std::string& raw) {
  std::vector<std::string> tokens;
  std::string cur;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const unsigned char c = raw[i];
    const bool boundary = !std::isalpha(c) ||
                          (i > 0 && std::isupper(c) && std::islower(static_cast<unsigned char>(raw[i - 1])));
    if (boundary && !cur.empty()) tokens.push_back(cur), cur.clear();
    if (std::isalpha(c)) cur += static_cast<char>(std::tolower(c));
  }
  if (!cur.empty()) tokens.push_back(cur);
  for (const std::string& t : tokens) {
    if (t == "left" || t == "l") return 1;
    if (t == "right" || t == "r") return -1;
  }
  if (raw.size() > 1 && std::isupper(static_cast<unsigned char>(raw[1]))) {
    if (raw[0] == 'L') return 1;
    if (raw[0] == 'R') return -1;
  }
  return 0;
}

namespace {

// Bone lengths down the main chain of the subtree at `top` (its deepest path).
std::vector<double> chain_lengths(const Skeleton& s, int top) {
  std::vector<double> out;
  for (int j = deepest_in_subtree(s, top); j != top && j > 0; j = s.joints[j].parent)
    out.push_back(s.joints[j].offset.norm());
  std::reverse(out.begin(), out.end());
  return out;
}

// How far two sibling branches are from mirror images: 0 for equal chains, 1 or more for
// unlike ones (chain length, subtree size and bone lengths compared).
double mirror_mismatch(const Skeleton& s, const std::vector<int>& size, int a, int b) {
  const std::vector<double> la = chain_lengths(s, a), lb = chain_lengths(s, b);
  if (la.size() != lb.size() || la.size() < 2) return 1e9;
  if (std::min(size[a], size[b]) < 0.6 * std::max(size[a], size[b])) return 1e9;
  double diff = 0, total = 0;
  for (std::size_t k = 0; k < la.size(); ++k) diff += std::abs(la[k] - lb[k]), total += la[k] + lb[k];
  const double oa = s.joints[a].offset.norm(), ob = s.joints[b].offset.norm();
  diff += std::abs(oa - ob), total += oa + ob;
  return total > 0 ? diff / total : 0.0;
}


// The mirror pair of sibling branches at the shallowest joint of the subtree of `top` that
// has one (see find_layout); false if none.
bool mirror_pair(const Skeleton& s, const std::vector<int>& size, int top, int& parent, int& a, int& b) {
  double best = 1e300;
  int best_depth = 1 << 30;
  parent = -1;
  const int base = s.depth(top);
  for (int p = top; p < s.size(); ++p) {
    if (p != top && s.depth(p) <= base) break;
    const auto& ch = s.joints[p].children;
    if (s.depth(p) > best_depth) continue;
    for (std::size_t i = 0; i < ch.size(); ++i)
      for (std::size_t k = i + 1; k < ch.size(); ++k) {
        double m = mirror_mismatch(s, size, ch[i], ch[k]);
        if (m > 0.25) continue;
        // a pair named left and right beats any unnamed pair at the same depth
        if (name_side(s.joints[ch[i]].name) * name_side(s.joints[ch[k]].name) < 0) m -= 1;
        if (s.depth(p) < best_depth || m < best) {
          best_depth = s.depth(p), best = m;
          parent = p, a = ch[i], b = ch[k];
        }
      }
  }
  return parent >= 0;
}

// The end of a limb: its deepest joint, or where that is one of three or more toes or fingers
// on one joint, that joint (the ball of the foot, the hand).
int limb_tip(const Skeleton& s, int top) {
  int tip = deepest_in_subtree(s, top);
  while (tip != top && s.joints[s.joints[tip].parent].children.size() >= 3) tip = s.joints[tip].parent;
  return tip;
}

}  // namespace

RigLayout find_layout(const Skeleton& s) {
  RigLayout L;
  if (s.size() == 0) return L;
  const std::vector<int> size = subtree_sizes(s);
  // The legs: the pair of sibling branches, each a chain of three joints or more, that are
  // most nearly mirror images, at the shallowest joint that has such a pair (arms branch
  // off further up the spine; a tail or a twist bone is no mirror image of a leg).
  int leg_parent = -1, leg_a = -1, leg_b = -1;
  mirror_pair(s, size, 0, leg_parent, leg_a, leg_b);
  if (leg_parent >= 0) {
    // The hub: where the legs and the spine meet: the legs' parent if it has another
    // branch (the spine: the largest), else the nearest ancestor with one (a pelvis joint
    // between the hips and the legs, as on Reallusion's CC rig).
    int hub = leg_parent, from = -1;
    for (int j = leg_parent; j >= 0; from = j, j = s.joints[j].parent) {
      int spine = -1;
      for (int c : s.joints[j].children)
        if (c != leg_a && c != leg_b && c != from && (spine < 0 || size[c] > size[spine])) spine = c;
      if (spine >= 0 && size[spine] >= 3) {
        hub = j;
        L.spine = spine;
        break;
      }
    }
    L.hub = L.spine >= 0 ? hub : leg_parent;
    L.legs = {leg_a, leg_b};
    L.leg_tips = {limb_tip(s, leg_a), limb_tip(s, leg_b)};
  } else {
    // No mirror pair: the first joint from the root with three or more children, its
    // largest branch the spine and the two deepest others the legs.
    int hub = 0;
    int most = 0;
    for (int j = 0;;) {
      const auto& ch = s.joints[j].children;
      if (ch.size() > s.joints[most].children.size()) most = j;
      if (ch.size() >= 3) { hub = j; break; }
      if (ch.empty()) { hub = most; break; }
      j = *std::max_element(ch.begin(), ch.end(), [&](int a, int b) { return size[a] < size[b]; });
    }
    L.hub = hub;
    std::vector<int> ch = s.joints[hub].children;
    if (ch.empty()) return L;
    std::stable_sort(ch.begin(), ch.end(), [&](int a, int b) { return size[a] > size[b]; });
    L.spine = ch[0];
    std::vector<int> rest(ch.begin() + 1, ch.end());
    if (rest.size() == 1 && s.joints[rest[0]].children.size() >= 2) rest = s.joints[rest[0]].children;
    std::stable_sort(rest.begin(), rest.end(), [&](int a, int b) {
      return s.depth(deepest_in_subtree(s, a)) > s.depth(deepest_in_subtree(s, b));
    });
    for (std::size_t i = 0; i < rest.size() && i < 2; ++i) {
      L.legs.push_back(rest[i]);
      L.leg_tips.push_back(limb_tip(s, rest[i]));
    }
  }
  // the arms: the mirror pair inside the spine branch; the head: the deepest joint of the
  // spine branch outside them
  int arm_parent = -1, arm_a = -1, arm_b = -1;
  if (L.spine >= 0 && mirror_pair(s, size, L.spine, arm_parent, arm_a, arm_b)) {
    L.arms = {arm_a, arm_b};
    L.arm_tips = {limb_tip(s, arm_a), limb_tip(s, arm_b)};
  }
  if (L.spine >= 0) {
    int best_depth = -1;
    const int base = s.depth(L.spine);
    for (int j = L.spine; j < s.size(); ++j) {
      if (j != L.spine && s.depth(j) <= base) break;
      if (!L.arms.empty() && (s.in_subtree(L.arms[0], j) || s.in_subtree(L.arms[1], j))) continue;
      if (s.depth(j) > best_depth) best_depth = s.depth(j), L.head = j;
    }
  }
  // the left limb first where the names tell (sibling order otherwise)
  auto left_first = [&](std::vector<int>& first, std::vector<int>& tips) {
    if (first.size() == 2 && name_side(s.joints[first[0]].name) < name_side(s.joints[first[1]].name)) {
      std::swap(first[0], first[1]);
      std::swap(tips[0], tips[1]);
    }
  };
  left_first(L.legs, L.leg_tips);
  left_first(L.arms, L.arm_tips);
  return L;
}

const char* reference_mode_name(ReferenceMode mode) {
  return mode == ReferenceMode::paper ? "paper" : "canonical";
}

ReferenceMode parse_reference_mode(const std::string& name) {
  if (name == "paper") return ReferenceMode::paper;
  if (name == "canonical") return ReferenceMode::canonical;
  throw std::invalid_argument("unknown reference pose mode '" + name + "' (paper or canonical)");
}

namespace {

// +1 where the leg (or arm) `first` of the layout is on the body's left in `pose` (left =
// up x forward for a body facing forward), -1 where on the right, 0 if the pose cannot tell.
int pose_side(const Skeleton& s, const RigLayout& L, const Pose& pose, int a, int b) {
  Vec3 up, forward;
  if (!body_axes(s, L, {pose.position, pose.end_site}, up, forward)) return 0;
  const Vec3 left = up.cross(forward);
  const double d = (pose.position[a] - pose.position[b]).dot(left);
  if (std::abs(d) < 1e-9) return 0;
  return d > 0 ? 1 : -1;
}

// The canonical T-pose (ReferenceMode::canonical) in rig units: joint and End Site positions,
// hub at the origin. `left` is +1 where legs[0]/arms[0] are the left limbs, -1 where right.
void canonical_pose(const Skeleton& s, const RigLayout& L, const Pose& rest, int leg_left, int arm_left,
                    std::vector<Vec3>& joints, std::vector<Vec3>& ends) {
  const int n = s.size();
  std::vector<Vec3> dir(n, Vec3::UnitY());   // direction of the bone from the parent to j
  std::vector<Vec3> out(n, Vec3::UnitY());   // direction of the main bone leaving j
  std::vector<Vec3> end_dir(n, Vec3::UnitY());  // direction of j's End Site
  std::vector<char> main(n, 0);
  auto rest_dir = [&](const Vec3& from, const Vec3& to, Vec3& d) {
    d = to - from;
    if (d.norm() < 1e-12) return false;
    d.normalize();
    return true;
  };
  // The rest body's turn into the canonical frame: its left-right axis (from the right leg's
  // root to the left's, looking past zero-length roots) to +X and its spine to +Y, fitted
  // together; side branches are carried by it before their chain's own swing.
  Mat3 G = Mat3::Identity();
  if (L.legs.size() == 2 && L.spine >= 0) {
    auto root_of = [&](int j) {
      while (rest.position[j].isApprox(rest.position[L.hub], 1e-12) && !s.joints[j].children.empty())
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
    std::vector<Mat3> turn(chain.size(), Mat3::Identity());  // rest main bone -> its canonical direction
    for (std::size_t k = 0; k < chain.size(); ++k) {
      main[chain[k]] = 1;
      dir[chain[k]] = direction_of_bone(k, len);
      out[chain[k]] = end_dir[chain[k]] = direction_of_bone(k + 1, len);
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
        if (!L.arms.empty() && (c == L.arms[0] || c == L.arms[1])) continue;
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
  joints.assign(n, Vec3::Zero());
  ends.assign(n, Vec3::Zero());
  const int hub = L.hub;
  const int base = s.depth(hub);
  for (int j = hub + 1; j < n && s.depth(j) > base; ++j)
    joints[j] = joints[s.joints[j].parent] + s.joints[j].offset.norm() * dir[j];
  for (int j = hub; j < n && (j == hub || s.depth(j) > base); ++j)
    ends[j] = joints[j] + (s.joints[j].has_end_site ? s.joints[j].end_site.norm() : 0.0) * end_dir[j];
  // joints above the hub (a ground-projected root, a scene node): under the hub, on the
  // ground; found once the ground is known
  double lo = 1e300;
  for (int j = hub; j < n && (j == hub || s.depth(j) > base); ++j) lo = std::min({lo, joints[j].y(), ends[j].y()});
  for (int j = 0; j < n; ++j)
    if (!s.in_subtree(hub, j)) joints[j] = ends[j] = Vec3(0, lo, 0);
}

}  // namespace

Reference reference_pose(const Skeleton& skeleton, const Motion* motion, const std::string& source,
                         ReferenceMode mode) {
  if (skeleton.size() < 2)
    throw InputError(source, 0, "the rig has " + std::to_string(skeleton.size()) +
                                    " joint(s); anyrig needs a skeleton of at least two");
  const RigLayout L = find_layout(skeleton);
  Pose rest = forward_kinematics(skeleton, nullptr);
  Reference ref;
  Vec3 up, forward;
  const bool found = body_axes(skeleton, L, {rest.position, rest.end_site}, up, forward);
  if (mode == ReferenceMode::canonical && L.legs.size() == 2) {
    // left and right: the names (find_layout put a named left limb first), else the rest
    // pose, else the first frame of motion
    auto side = [&](const std::vector<int>& limbs) {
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
    for (const Vec3& p : rest.position) lo_rest = std::min(lo_rest, p.y()), hi_rest = std::max(hi_rest, p.y());
    const double drop = 0.25 * (hi_rest - lo_rest);
    const bool rest_stands = found && up.dot(Vec3::UnitY()) >= kUprightCos &&
                             rest.position[L.leg_tips[0]].y() < rest.position[L.hub].y() - drop &&
                             rest.position[L.leg_tips[1]].y() < rest.position[L.hub].y() - drop;
    if (!rest_stands) ref.wants_motion = true;
    const bool use_first = !rest_stands && motion && motion->frames > 0;
    const Pose shape = use_first ? forward_kinematics(skeleton, motion->frame(0)) : rest;
    std::vector<Vec3> j, e;
    canonical_pose(skeleton, L, shape, side(L.legs), side(L.arms), j, e);
    double lo = 1e300, hi = -1e300;
    for (int k = 0; k < skeleton.size(); ++k) {
      lo = std::min({lo, j[k].y(), e[k].y()});
      hi = std::max({hi, j[k].y(), e[k].y()});
    }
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
      first_ok = body_axes(skeleton, L, {first.position, first.end_site}, up1, forward1) &&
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
    lo = std::min({lo, ref.joints[j].y(), ref.end_sites[j].y()});
    hi = std::max({hi, ref.joints[j].y(), ref.end_sites[j].y()});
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

std::string subject_of(const std::string& path) {
  const std::string stem = std::filesystem::path(path).stem().string();
  const auto us = stem.find('_');
  if (us != std::string::npos && us > 0 &&
      std::all_of(stem.begin(), stem.begin() + us, [](unsigned char c) { return std::isdigit(c); }))
    return stem.substr(0, us);
  return stem;
}

namespace {

// prepare_clip's normalisation, after the poses: `clip` has its skeleton, reference, frames,
// raw world positions and every non-root joint's rotation target; `ends` the raw End Sites,
// `root_rot` the root's world rotation, frame by frame.
void normalise_clip(Clip& clip, std::vector<Vec3>& ends, const std::vector<Mat3>& root_rot,
                    const RigLayout& L, const ClipOptions& options) {
  const Skeleton& s = clip.skeleton;
  const int n = s.size();
  const int frames = clip.frames;
  // The body's up, every 10th frame (in frame order).
  Vec3 up_sum = Vec3::Zero();
  {
    std::vector<Vec3> pj(n), pe(n);
    for (int f = 0; f < frames; f += 10) {
      const std::size_t at = static_cast<std::size_t>(f) * n;
      std::copy_n(clip.position.begin() + at, n, pj.begin());
      std::copy_n(ends.begin() + at, n, pe.begin());
      Vec3 up, fw;
      if (body_axes(s, L, {pj, pe}, up, fw)) up_sum += up;
    }
  }
  // The world frame of the motion: Y up, unless the body's own up says otherwise.
  Mat3 M = Mat3::Identity();
  if (up_sum.norm() > 1e-9 && up_sum.normalized().dot(Vec3::UnitY()) < kUprightCos)
    M = rotation_between(up_sum.normalized(), Vec3::UnitY());
  const double sc = clip.reference.scale;
  for (auto& p : clip.position) p = sc * (M * p);
  for (auto& p : ends) p = sc * (M * p);
  // Canonical heading: the root's ground displacement over the first cycle points +Z.
  Mat3 H = Mat3::Identity();
  clip.heading_degrees = 0.0;
  if (options.heading) {
    const int fh = std::min(frames - 1, std::max(1, static_cast<int>(std::lround(options.heading_seconds * options.fps))));
    Vec3 d = clip.position[static_cast<std::size_t>(fh) * n + L.hub] - clip.position[L.hub];
    d.y() = 0;
    if (d.norm() < 0.05) {  // barely moving: face the body's own forward instead
      Vec3 up, fw;
      std::vector<Vec3> j0(clip.position.begin(), clip.position.begin() + n), e0(ends.begin(), ends.begin() + n);
      if (body_axes(s, L, {j0, e0}, up, fw)) d = fw;
    }
    if (std::hypot(d.x(), d.z()) > 1e-12) {
      clip.heading_degrees = -std::atan2(d.x(), d.z()) * 180.0 / std::numbers::pi;
      H = axis_rotation(1, clip.heading_degrees);
    }
    for (auto& p : clip.position) p = H * p;
    for (auto& p : ends) p = H * p;
  }
  double lo = 1e300;
  for (const auto& p : clip.position) lo = std::min(lo, p.y());
  for (const auto& p : ends) lo = std::min(lo, p.y());
  const Vec3 shift(-clip.position[L.hub].x(), -lo, -clip.position[L.hub].z());
  for (auto& p : clip.position) p += shift;
  // The root's rotation target, in the canonical order, unwrapped over time: relative to the
  // upright reference, the body in normalised space is (H M R_root orient^T) applied to the
  // reference pose (orient * rest).
  const Mat3 HM = H * M;
  for (int f = 0; f < frames; ++f) {
    const Mat3 r = HM * root_rot[f] * clip.reference.orient.transpose();
    Vec3& out = clip.rotation[static_cast<std::size_t>(f) * n];
    const Vec3* prev = f > 0 ? &clip.rotation[static_cast<std::size_t>(f - 1) * n] : nullptr;
    matrix_to_euler(r, canonical_order(), out.data(), prev ? prev->data() : nullptr);
  }
}

}  // namespace

void check_clip_frames(const std::string& source, int frames) {
  if (frames < 2)
    throw InputError(source, 0, "the clip has " + std::to_string(frames) + " frame(s) of motion; training needs a walk");
}

Clip prepare_clip(const BvhFile& file, const ClipOptions& options) {
  options.check();
  Clip clip;
  clip.source = file.source;
  clip.subject = subject_of(file.source);
  clip.skeleton = file.skeleton;
  clip.fps = options.fps;
  clip.reference = reference_pose(file.skeleton, &file.motion, file.source, options.reference);
  check_clip_frames(file.source, file.motion.frames);
  const Motion m = resample(file.skeleton, file.motion, options.fps);
  const Skeleton& s = clip.skeleton;
  const int n = s.size();
  clip.frames = m.frames;
  clip.position.resize(static_cast<std::size_t>(m.frames) * n);
  clip.rotation.resize(static_cast<std::size_t>(m.frames) * n);
  std::vector<Vec3> ends(static_cast<std::size_t>(m.frames) * n);
  std::vector<Mat3> root_rot(m.frames);
  Pose pose;
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(s, m.frame(f), pose);
    std::copy(pose.position.begin(), pose.position.end(), clip.position.begin() + static_cast<std::size_t>(f) * n);
    std::copy(pose.end_site.begin(), pose.end_site.end(), ends.begin() + static_cast<std::size_t>(f) * n);
    root_rot[f] = pose.rotation[0];
    // every joint's rotation relative to its parent is a target as it stands (the root's
    // waits for the normalisation)
    for (int j = 1; j < n; ++j) {
      Vec3& out = clip.rotation[static_cast<std::size_t>(f) * n + j];
      const Vec3* prev = f > 0 ? &clip.rotation[static_cast<std::size_t>(f - 1) * n + j] : nullptr;
      matrix_to_euler(pose.local[j], canonical_order(), out.data(), prev ? prev->data() : nullptr);
    }
  }
  normalise_clip(clip, ends, root_rot, find_layout(s), options);
  return clip;
}

void prepare_posed_clip(Clip& clip, std::vector<Vec3>& ends, const std::vector<Mat3>& root_rot,
                        const ClipOptions& options) {
  normalise_clip(clip, ends, root_rot, find_layout(clip.skeleton), options);
}

std::vector<Clip> load_clips(const std::vector<std::string>& paths, const ClipOptions& options,
                             const std::function<void(const std::string&)>& progress) {
  options.check();
  std::vector<Clip> clips(paths.size());
  parallel_for(static_cast<std::int64_t>(paths.size()), thread_count(),
               [&](std::int64_t i, int) { clips[i] = prepare_clip(read_bvh(paths[i]), options); });
  if (progress)
    progress("read " + std::to_string(paths.size()) + " clip(s)");
  return clips;
}

}  // namespace anyrig
