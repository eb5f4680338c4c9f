#include "rig/body.hpp"

#include <algorithm>
#include <cctype>

#include "core/limits.hpp"

namespace anyrig {

namespace {

Vec3 subtree_centroid(const Skeleton& s, int top, const std::vector<Vec3>& p) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  // depth-first storage: the subtree of `top` is the contiguous run from it
  for (int j = top, end = s.subtree_end(top); j < end; ++j) {
    sum += p[j];
    ++n;
  }
  return sum / std::max(n, 1);
}

}  // namespace

std::vector<int> subtree_sizes(const Skeleton& s) {
  std::vector<int> size(s.size(), 1);
  for (int j = s.size() - 1; j > 0; --j) size[s.joints[j].parent] += size[j];
  return size;
}

// Up and forward directions of a pose from the rig's layout; false if they cannot be found.
bool body_axes(const Skeleton& s, const RigLayout& L, const std::vector<Vec3>& joints, const std::vector<Vec3>& ends,
               Vec3& up, Vec3& forward) {
  if (L.spine < 0 || L.leg_tips.empty()) return false;
  // Up: from the hub (the pelvis) up the spine to the chest, the first joint where the spine
  // branches (or its top). Neither the feet (toes reach forward) nor a centroid of the upper
  // body (hanging arms with many finger joints pull it down) will do.
  int chest = L.spine;
  while (s.joints[chest].children.size() == 1) chest = s.joints[chest].children[0];
  up = joints[chest] - joints[L.hub];
  if (up.norm() < 1e-9) up = subtree_centroid(s, L.spine, joints) - joints[L.hub];
  if (up.norm() < 1e-9) return false;
  up.normalize();
  Vec3 lateral = Vec3::Zero();
  if (L.leg_tips.size() >= 2) lateral = ends[L.leg_tips[0]] - ends[L.leg_tips[1]];
  lateral -= lateral.dot(up) * up;
  if (lateral.norm() > 1e-9) lateral.normalize();
  Vec3 f = Vec3::Zero();
  for (std::size_t l = 0; l < L.legs.size(); ++l) {
    const Vec3 hip = joints[L.legs[l]];
    for (int j = L.leg_tips[l]; j >= 0; j = s.joints[j].parent) {
      f += joints[j] - hip;
      if (j == L.legs[l]) break;
    }
    f += ends[L.leg_tips[l]] - hip;
  }
  f -= f.dot(up) * up;
  f -= f.dot(lateral) * lateral;
  if (f.norm() < 1e-9) return false;
  forward = f.normalized();
  return true;
}

// Rotation taking the orthonormal pair (up, forward) to (+Y, +Z).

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

// The shape of every subtree, found in one pass from the leaves up (joints are stored
// depth-first, so the subtree of j is the range [j, j + size[j]) and each parent comes before
// its children), so that the searches below look each answer up instead of walking.
struct Shape {
  std::vector<int> size;     ///< joints in the subtree, itself included
  std::vector<int> depth;    ///< root = 0
  std::vector<int> height;   ///< depth of its deepest joint below it (0 for a leaf)
  std::vector<int> deepest;  ///< that deepest joint; the first in depth-first order on a tie

  explicit Shape(const Skeleton& s) : size(subtree_sizes(s)), depth(s.size(), 0), height(s.size(), 0), deepest(s.size()) {
    const int n = s.size();
    for (int j = 1; j < n; ++j) depth[j] = depth[s.joints[j].parent] + 1;
    for (int j = 0; j < n; ++j) deepest[j] = j;
    // From the last joint back, a child's height reaches its parent; of equal heights the
    // child met last (the first in storage order) wins, as a depth-first scan finds it first.
    for (int j = n - 1; j > 0; --j) {
      const int p = s.joints[j].parent;
      if (height[j] + 1 >= height[p]) {
        height[p] = height[j] + 1;
        deepest[p] = deepest[j];
      }
    }
  }
  int end(int j) const { return j + size[j]; }
  bool contains(int top, int j) const { return top <= j && j < end(top); }
};

// Bone lengths down the main chain of the subtree at `top` (its deepest path).
std::vector<double> chain_lengths(const Skeleton& s, const Shape& sh, int top) {
  std::vector<double> out;
  for (int j = sh.deepest[top]; j != top && j > 0; j = s.joints[j].parent) out.push_back(s.joints[j].offset.norm());
  std::reverse(out.begin(), out.end());
  return out;
}

// Whether two sibling branches can be mirror images at all: main chains of equal length, two
// bones or more, and subtree sizes within 0.6 of each other.
bool mirror_candidates(const Shape& sh, int a, int b) {
  if (sh.height[a] != sh.height[b] || sh.height[a] < 2) return false;
  return !(std::min(sh.size[a], sh.size[b]) < 0.6 * std::max(sh.size[a], sh.size[b]));
}

// How far two sibling branches (mirror_candidates) are from mirror images: 0 for equal chains,
// more for unlike ones (bone lengths down the main chains and the first bones compared).
double mirror_mismatch(const Skeleton& s, const std::vector<double>& la, const std::vector<double>& lb, int a, int b) {
  double diff = 0, total = 0;
  for (std::size_t k = 0; k < la.size(); ++k) diff += std::abs(la[k] - lb[k]), total += la[k] + lb[k];
  const double oa = s.joints[a].offset.norm(), ob = s.joints[b].offset.norm();
  diff += std::abs(oa - ob), total += oa + ob;
  return total > 0 ? diff / total : 0.0;
}

// The mirror pair of sibling branches at the shallowest joint of the subtree of `top` that
// has one (see find_layout); false if none. Of each joint's children, the first
// limits::kMaxMirrorCandidates with a chain of three joints or more are compared pairwise.
bool mirror_pair(const Skeleton& s, const Shape& sh, int top, int& parent, int& a, int& b) {
  double best = 1e300;
  int best_depth = 1 << 30;
  parent = -1;
  std::vector<int> cand;
  std::vector<std::vector<double>> lengths;
  for (int p = top; p < sh.end(top); ++p) {
    if (sh.depth[p] > best_depth) continue;
    cand.clear();
    for (int c : s.joints[p].children)
      if (sh.height[c] >= 2 && static_cast<int>(cand.size()) < limits::kMaxMirrorCandidates) cand.push_back(c);
    if (cand.size() < 2) continue;
    lengths.assign(cand.size(), {});
    for (std::size_t i = 0; i < cand.size(); ++i)
      for (std::size_t k = i + 1; k < cand.size(); ++k) {
        if (!mirror_candidates(sh, cand[i], cand[k])) continue;
        if (lengths[i].empty()) lengths[i] = chain_lengths(s, sh, cand[i]);
        if (lengths[k].empty()) lengths[k] = chain_lengths(s, sh, cand[k]);
        double m = mirror_mismatch(s, lengths[i], lengths[k], cand[i], cand[k]);
        if (m > 0.25) continue;
        // a pair named left and right beats any unnamed pair at the same depth
        if (name_side(s.joints[cand[i]].name) * name_side(s.joints[cand[k]].name) < 0) m -= 1;
        if (sh.depth[p] < best_depth || m < best) {
          best_depth = sh.depth[p], best = m;
          parent = p, a = cand[i], b = cand[k];
        }
      }
  }
  return parent >= 0;
}

// The end of a limb: its deepest joint, or where that is one of three or more toes or fingers
// on one joint, that joint (the ball of the foot, the hand).
int limb_tip(const Skeleton& s, const Shape& sh, int top) {
  int tip = sh.deepest[top];
  while (tip != top && s.joints[s.joints[tip].parent].children.size() >= 3) tip = s.joints[tip].parent;
  return tip;
}

}  // namespace

RigLayout find_layout(const Skeleton& s) {
  RigLayout L;
  if (s.size() == 0) return L;
  const Shape sh(s);
  const std::vector<int>& size = sh.size;
  // The legs: the pair of sibling branches, each a chain of three joints or more, that are
  // most nearly mirror images, at the shallowest joint that has such a pair (arms branch
  // off further up the spine; a tail or a twist bone is no mirror image of a leg).
  int leg_parent = -1, leg_a = -1, leg_b = -1;
  mirror_pair(s, sh, 0, leg_parent, leg_a, leg_b);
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
    L.leg_tips = {limb_tip(s, sh, leg_a), limb_tip(s, sh, leg_b)};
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
      return sh.depth[sh.deepest[a]] > sh.depth[sh.deepest[b]];
    });
    for (std::size_t i = 0; i < rest.size() && i < 2; ++i) {
      L.legs.push_back(rest[i]);
      L.leg_tips.push_back(limb_tip(s, sh, rest[i]));
    }
  }
  // the arms: the mirror pair inside the spine branch; the head: the deepest joint of the
  // spine branch outside them
  int arm_parent = -1, arm_a = -1, arm_b = -1;
  if (L.spine >= 0 && mirror_pair(s, sh, L.spine, arm_parent, arm_a, arm_b)) {
    L.arms = {arm_a, arm_b};
    L.arm_tips = {limb_tip(s, sh, arm_a), limb_tip(s, sh, arm_b)};
  }
  if (L.spine >= 0) {
    int best_depth = -1;
    for (int j = L.spine; j < sh.end(L.spine); ++j) {
      if (!L.arms.empty() && (sh.contains(L.arms[0], j) || sh.contains(L.arms[1], j))) continue;
      if (sh.depth[j] > best_depth) best_depth = sh.depth[j], L.head = j;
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

}  // namespace anyrig
