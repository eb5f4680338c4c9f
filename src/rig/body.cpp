#include "rig/body.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/fileio.hpp"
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
  for (;;) {
    int only = -1, count = 0;
    for (int c : s.joints[chest].children)
      if (L.body(c)) only = c, ++count;
    if (count != 1) break;
    chest = only;
  }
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

namespace {

// The words of a joint name, lower case: split at non-letters and at lower-to-upper case
// changes ("CC_Base_L_ThighTwist01" -> cc, base, l, thigh, twist).
std::vector<std::string> name_tokens(const std::string& raw) {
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
  return tokens;
}

}  // namespace

int name_side(const std::string& raw) {
  const std::vector<std::string> tokens = name_tokens(raw);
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
// depth-first, so the subtree of j is the range [j, end(j)) and each parent comes before its
// children), so that the searches below look each answer up instead of walking. Joints marked
// `out` (extras known before the search) and their subtrees take no part: they add to no
// size or height and are no joint's child.
struct Shape {
  std::vector<int> size;     ///< body joints in the subtree, itself included
  std::vector<int> depth;    ///< root = 0
  std::vector<int> height;   ///< depth of its deepest body joint below it (0 for a leaf)
  std::vector<int> deepest;  ///< that deepest joint; the first in depth-first order on a tie
  std::vector<int> last;     ///< one past the subtree's last joint, extras included
  std::vector<std::vector<int>> kids;  ///< children outside `out`
  const std::vector<char>& out;

  Shape(const Skeleton& s, const std::vector<char>& excluded)
      : size(s.size(), 1), depth(s.size(), 0), height(s.size(), 0), deepest(s.size()), last(s.size()),
        kids(s.size()), out(excluded) {
    const int n = s.size();
    for (int j = 1; j < n; ++j) depth[j] = depth[s.joints[j].parent] + 1;
    for (int j = 0; j < n; ++j) deepest[j] = j, last[j] = j + 1;
    for (int j = 0; j < n; ++j)
      for (int c : s.joints[j].children)
        if (!out[c]) kids[j].push_back(c);
    // From the last joint back, a child's height reaches its parent; of equal heights the
    // child met last (the first in storage order) wins, as a depth-first scan finds it first.
    for (int j = n - 1; j > 0; --j) {
      const int p = s.joints[j].parent;
      last[p] = std::max(last[p], last[j]);
      if (out[j]) continue;
      size[p] += size[j];
      if (height[j] + 1 >= height[p]) {
        height[p] = height[j] + 1;
        deepest[p] = deepest[j];
      }
    }
  }
  int end(int j) const { return last[j]; }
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

// The main chain's bones (as chain_lengths) with each run of bones along one line in the rest
// pose counted as one bone, their lengths added (a zero-length bone joins the one before it):
// a limb bone cut in two by a twist or segment joint is still one bone.
std::vector<double> merged_chain_lengths(const Skeleton& s, const Shape& sh, int top) {
  std::vector<Vec3> bones;
  for (int j = sh.deepest[top]; j != top && j > 0; j = s.joints[j].parent) bones.push_back(s.joints[j].offset);
  std::reverse(bones.begin(), bones.end());
  std::vector<double> out;
  Vec3 last = Vec3::Zero();
  for (const Vec3& b : bones) {
    const double n = b.norm();
    const bool along = !out.empty() && (n == 0 || (last.norm() > 0 && b.dot(last) > std::cos(std::numbers::pi / 180) * n * last.norm()));
    if (along) {
      out.back() += n;
    } else {
      out.push_back(n);
      last = b;
    }
  }
  return out;
}

// Two sibling branches whose main chains differ in length by a joint or two that cut a bone in
// line (merged_chain_lengths): one arm with a twist joint the other lacks. Their merged chains
// are of one length, two bones or more, their subtree sizes within 0.6 of each other.
bool cut_mirror_candidates(const Skeleton& s, const Shape& sh, int a, int b, std::vector<double>& la,
                           std::vector<double>& lb) {
  if (sh.height[a] == sh.height[b] || std::abs(sh.height[a] - sh.height[b]) > 2 || std::min(sh.height[a], sh.height[b]) < 2)
    return false;
  if (std::min(sh.size[a], sh.size[b]) < 0.6 * std::max(sh.size[a], sh.size[b])) return false;
  la = merged_chain_lengths(s, sh, a);
  lb = merged_chain_lengths(s, sh, b);
  return la.size() == lb.size() && la.size() >= 2;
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
    if (sh.depth[p] > best_depth || sh.out[p]) continue;
    cand.clear();
    for (int c : sh.kids[p])
      if (sh.height[c] >= 2 && static_cast<int>(cand.size()) < limits::kMaxMirrorCandidates) cand.push_back(c);
    if (cand.size() < 2) continue;
    lengths.assign(cand.size(), {});
    for (std::size_t i = 0; i < cand.size(); ++i)
      for (std::size_t k = i + 1; k < cand.size(); ++k) {
        double m = 0;
        std::vector<double> la, lb;
        if (mirror_candidates(sh, cand[i], cand[k])) {
          if (lengths[i].empty()) lengths[i] = chain_lengths(s, sh, cand[i]);
          if (lengths[k].empty()) lengths[k] = chain_lengths(s, sh, cand[k]);
          m = mirror_mismatch(s, lengths[i], lengths[k], cand[i], cand[k]);
        } else if (cut_mirror_candidates(s, sh, cand[i], cand[k], la, lb)) {
          m = mirror_mismatch(s, la, lb, cand[i], cand[k]);
        } else {
          continue;
        }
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
  while (tip != top && sh.kids[s.joints[tip].parent].size() >= 3) tip = s.joints[tip].parent;
  return tip;
}

// Rest positions from the OFFSETs alone (BVH's rest: no rotation), in one pass whatever the
// order the joints are stored in.
std::vector<Vec3> offset_positions(const Skeleton& s) {
  std::vector<Vec3> p(s.size(), Vec3::Zero());
  std::vector<char> done(s.size(), 0);
  std::vector<int> up;
  for (int j = 0; j < s.size(); ++j) {
    for (int a = j; a >= 0 && !done[a]; a = s.joints[a].parent) up.push_back(a);
    for (; !up.empty(); up.pop_back()) {
      const int a = up.back(), q = s.joints[a].parent;
      p[a] = (q >= 0 ? p[q] : Vec3::Zero()) + s.joints[a].offset;
      done[a] = 1;
    }
  }
  return p;
}

// +1 where the chain from `from` to `tip` reaches out to the side of legs[0], -1 to the other,
// 0 where it reaches neither way (over 60 degrees from the legs' left-right line, at rest
// positions `p`).
int side_of_legs0(const RigLayout& L, const std::vector<Vec3>& p, int from, int tip) {
  if (L.legs.size() < 2) return 0;
  const Vec3 lateral = p[L.leg_tips[0]] - p[L.leg_tips[1]] + p[L.legs[0]] - p[L.legs[1]];
  const Vec3 d = p[tip] - p[from];
  if (lateral.norm() <= 0 || d.norm() <= 0) return 0;
  const double c = d.dot(lateral) / (d.norm() * lateral.norm());
  return c > 0.5 ? 1 : c < -0.5 ? -1 : 0;
}

// One arm, where the spine branch has no mirror pair (a rig with one arm): the shallowest
// branch in the spine branch that is a chain of three joints or more off a joint with other
// branches and reaches out to the side (side_of_legs0); -1 where none does. A side branch off
// the spine going up (the head), down or back (a tail) is no arm.
int lone_arm(const Skeleton& s, const Shape& sh, const RigLayout& L) {
  if (L.spine < 0 || L.legs.size() < 2) return -1;
  const std::vector<Vec3> p = offset_positions(s);
  int best = -1;
  for (int j = L.spine; j < sh.end(L.spine); ++j) {
    if (sh.out[j] || sh.kids[j].size() < 2) continue;
    for (int c : sh.kids[j])
      if (sh.height[c] >= 2 && side_of_legs0(L, p, j, sh.deepest[c]) != 0 && (best < 0 || sh.depth[c] < sh.depth[best]))
        best = c;
  }
  return best;
}

// The topology search of find_layout (hub, legs, spine, arms, head) on the joints outside
// `sh.out`; `mirrored` tells whether the legs were a mirror pair.
RigLayout search_layout(const Skeleton& s, const Shape& sh, bool& mirrored) {
  RigLayout L;
  const std::vector<int>& size = sh.size;
  // The legs: the pair of sibling branches, each a chain of three joints or more, that are
  // most nearly mirror images, at the shallowest joint that has such a pair (arms branch
  // off further up the spine; a tail or a twist bone is no mirror image of a leg).
  int leg_parent = -1, leg_a = -1, leg_b = -1;
  mirrored = mirror_pair(s, sh, 0, leg_parent, leg_a, leg_b);
  if (mirrored) {
    // The hub: where the legs and the spine meet: the legs' parent if it has another
    // branch (the spine: the largest), else the nearest ancestor with one (a pelvis joint
    // between the hips and the legs, as on Reallusion's CC rig).
    int hub = leg_parent, from = -1;
    for (int j = leg_parent; j >= 0; from = j, j = s.joints[j].parent) {
      int spine = -1;
      for (int c : sh.kids[j])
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
      const auto& ch = sh.kids[j];
      if (ch.size() > sh.kids[most].size()) most = j;
      if (ch.size() >= 3) { hub = j; break; }
      if (ch.empty()) { hub = most; break; }
      j = *std::max_element(ch.begin(), ch.end(), [&](int a, int b) { return size[a] < size[b]; });
    }
    L.hub = hub;
    std::vector<int> ch = sh.kids[hub];
    if (ch.empty()) return L;
    std::stable_sort(ch.begin(), ch.end(), [&](int a, int b) { return size[a] > size[b]; });
    L.spine = ch[0];
    std::vector<int> rest(ch.begin() + 1, ch.end());
    if (rest.size() == 1 && sh.kids[rest[0]].size() >= 2) rest = sh.kids[rest[0]];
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
  } else if (const int arm = lone_arm(s, sh, L); arm >= 0) {
    L.arms = {arm};
    L.arm_tips = {limb_tip(s, sh, arm)};
  }
  if (L.spine >= 0) {
    int best_depth = -1;
    for (int j = L.spine; j < sh.end(L.spine); ++j) {
      if (sh.out[j]) continue;
      if (std::any_of(L.arms.begin(), L.arms.end(), [&](int a) { return sh.contains(a, j); })) continue;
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

// Words in a joint's name that say it is no part of the humanoid body.
const std::set<std::string>& extra_words() {
  static const std::set<std::string> words = {
      "tail", "wing", "wings", "feather", "prop", "weapon", "sword", "shield", "gun", "twist", "roll", "ik",
      "helper", "target", "pole", "camera", "cam", "ctrl", "control", "jaw", "eye", "eyes", "eyelid", "tongue",
      "teeth", "tooth", "lip", "lips", "brow", "cheek", "face", "facial", "breast", "share", "hair", "cape",
      "skirt", "attach", "socket", "ribbon", "accessory", "dummy", "weapon", "holster", "bag"};
  return words;
}

// The word of a name that marks it an extra ("" if none).
std::string extra_word(const std::string& name) {
  for (const std::string& t : name_tokens(name))
    if (extra_words().count(t)) return t;
  return "";
}

// A joint's name with its side left out, as words joined by '_' (digits kept: "LeftHandIndex1"
// and "RightHandIndex1" -> "hand_index_1", "LThumb" -> "thumb", "UpperLeg_L" -> "upper_leg"), and
// the side the name tells (name_side()).
std::string mirror_key(const std::string& raw, int* side) {
  *side = name_side(raw);
  std::string name = raw;
  if (name.size() > 1 && (name[0] == 'L' || name[0] == 'R') && std::isupper(static_cast<unsigned char>(name[1])))
    name = name.substr(1);
  std::string key, cur;
  auto flush = [&] {
    if (!cur.empty() && cur != "left" && cur != "right" && cur != "l" && cur != "r") key += (key.empty() ? "" : "_") + cur;
    cur.clear();
  };
  for (std::size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = name[i];
    const unsigned char prev = i > 0 ? name[i - 1] : 0;
    const bool boundary = !std::isalnum(c) || (std::isupper(c) && std::islower(prev)) ||
                          (std::isdigit(c) != 0) != (std::isdigit(prev) != 0);
    if (boundary) flush();
    if (std::isalnum(c)) cur += static_cast<char>(std::tolower(c));
  }
  flush();
  return key;
}

// Branches that break a named mirror. Where two siblings are named as each other's mirror
// (LeftShoulder and RightShoulder, UpperLeg_L and UpperLeg_R), their subtrees are walked side
// by side, children paired by their names less the side; below a pair that shares at least one
// child, where only one side has children with no counterpart on the other, those of them with
// no side in their name are extras, with their subtrees: a prop or a helper added to one hand
// or foot, which would otherwise make the limbs unlike and the search take the arm for the head.
void unmirrored_branches(const Skeleton& s, std::vector<char>& out, std::vector<std::string>& why) {
  std::vector<std::string> key(s.size());
  std::vector<int> side(s.size());
  for (int j = 0; j < s.size(); ++j) key[j] = mirror_key(s.joints[j].name, &side[j]);
  auto mark = [&](int j, int mirror_of) {
    for (int k = j; k < s.subtree_end(j); ++k)
      if (!out[k])
        out[k] = 1, why[k] = k == j ? "no counterpart under '" + s.joints[mirror_of].name + "', the other side's mirror of '" +
                                          s.joints[s.joints[j].parent].name + "'"
                                    : "under the extra '" + s.joints[j].name + "'";
  };
  // Children of a and b paired one to one by key (each child at most once, so the work is
  // linear in the children however many share a name); `sided` asks for opposite sides.
  std::unordered_map<std::string, std::vector<int>> by_key;
  auto pair_children = [&](int a, int b, bool sided, std::vector<std::pair<int, int>>& pairs, std::vector<char>& used) {
    by_key.clear();
    for (int y : s.joints[b].children)
      if (!out[y]) by_key[key[y]].push_back(y);
    for (int x : s.joints[a].children) {
      if (out[x] || (sided && (side[x] == 0 || key[x].empty()))) continue;
      auto it = by_key.find(key[x]);
      if (it == by_key.end()) continue;
      for (int& y : it->second)
        if (y >= 0 && y != x && !used[y] && (sided ? side[x] * side[y] < 0 : side[x] * side[y] <= 0)) {
          pairs.emplace_back(x, y);
          used[x] = used[y] = 1;
          y = -1;
          break;
        }
    }
  };
  std::vector<char> used(s.size(), 0);
  std::vector<std::pair<int, int>> pairs;
  for (int p = 0; p < s.size(); ++p) pair_children(p, p, true, pairs, used);
  while (!pairs.empty()) {
    const auto [a, b] = pairs.back();
    pairs.pop_back();
    std::vector<std::pair<int, int>> below;
    pair_children(a, b, false, below, used);
    if (below.empty()) continue;
    auto leftover = [&](int j) {
      std::vector<int> u;
      for (int c : s.joints[j].children)
        if (!out[c] && !used[c]) u.push_back(c);
      return u;
    };
    const std::vector<int> ua = leftover(a), ub = leftover(b);
    // one side only: where both sides have children left over, they may be each other's
    // mirror under names that do not tell (3dsMax's lhand and rhand)
    if (ua.empty() != ub.empty())
      for (int c : ua.empty() ? ub : ua)
        if (side[c] == 0) mark(c, ua.empty() ? a : b);
    pairs.insert(pairs.end(), below.begin(), below.end());
  }
}

// Joints known to be extras before the topology search: whole subtrees whose every joint is
// named as an extra or has no channels (in a rig whose joints mostly have them), bones on one
// side of a named mirror (unmirrored_branches), and what the overrides make extras (with their
// subtrees); a joint the overrides give a body role (and the joints above it) is never out.
std::vector<char> known_extras(const Skeleton& s, const RoleOverrides* overrides, std::vector<std::string>& why) {
  const int n = s.size();
  std::vector<char> out(n, 0), all_below(n, 1);
  why.assign(n, "");
  // a joint without channels in a rig whose joints mostly have them (a skeleton built in
  // memory without any, or a file animating only its root, has no such helpers)
  int still = 0;
  for (const Joint& j : s.joints) still += j.channels.empty();
  const bool animated = 2 * still < n;
  for (int j = n - 1; j > 0; --j) {
    const std::string word = extra_word(s.joints[j].name);
    const bool candidate = !word.empty() || (animated && s.joints[j].channels.empty());
    if (!candidate) all_below[j] = 0;
    if (!all_below[j]) all_below[s.joints[j].parent] = 0;
    why[j] = !word.empty() ? "name '" + word + "'" : "no channels";
  }
  for (int j = 1; j < n; ++j) {
    if (out[s.joints[j].parent]) {
      out[j] = 1;
      why[j] = "under the extra '" + s.joints[s.joints[j].parent].name + "'";
    } else if (all_below[j]) {
      out[j] = 1;
    }
  }
  unmirrored_branches(s, out, why);
  if (!overrides) return out;
  for (const auto& [name, role] : overrides->roles) {
    const int j = s.find(name);
    if (role == BodyRole::extra) {
      for (int k = j; k < s.subtree_end(j); ++k)
        if (!out[k] || k == j) out[k] = 1, why[k] = k == j ? "set by --map" : "under the extra '" + name + "'";
    } else {
      for (int k = j; k >= 0; k = s.joints[k].parent) out[k] = 0;
    }
  }
  return out;
}

// The main chain of a limb, first joint to tip.
std::vector<int> limb_chain(const Skeleton& s, int first, int tip) {
  std::vector<int> chain;
  for (int j = tip; j >= 0; j = s.joints[j].parent) {
    chain.push_back(j);
    if (j == first) break;
  }
  std::reverse(chain.begin(), chain.end());
  return chain;
}

// Whether two joint names name one bone: the same words once digits and the words of a cut
// (twist, bend, roll) are dropped ("DEF-upper_arm.L.001" and "DEF-upper_arm.L", "upperarm02.L"
// and "upperarm01.L", "lShldrTwist" and "lShldrBend").
bool same_bone_name(const std::string& a, const std::string& b) {
  auto stem = [](const std::string& name) {
    std::vector<std::string> words;
    for (std::string& w : name_tokens(name))
      if (w != "twist" && w != "bend" && w != "roll") words.push_back(std::move(w));
    return words;
  };
  const std::vector<std::string> sa = stem(a);
  return !sa.empty() && sa == stem(b);
}

// Which joints of a limb's main chain are segments: strictly inside the chain, named as the
// bone they continue (same_bone_name with the joint above) and in line with it at rest (within
// 5 degrees). None where the limb would keep fewer than three joints of its own.
std::vector<char> limb_segments(const Skeleton& s, const std::vector<int>& chain) {
  std::vector<char> seg(chain.size(), 0);
  int kept = static_cast<int>(chain.size());
  for (std::size_t k = 1; k + 1 < chain.size(); ++k) {
    const Vec3& in = s.joints[chain[k]].offset;
    const Vec3& on = s.joints[chain[k + 1]].offset;
    const bool in_line =
        in.norm() > 0 && on.norm() > 0 && in.normalized().dot(on.normalized()) > std::cos(5.0 / 180 * std::numbers::pi);
    if (in_line && same_bone_name(s.joints[chain[k]].name, s.joints[chain[k - 1]].name)) seg[k] = 1, --kept;
  }
  if (kept < 3) std::fill(seg.begin(), seg.end(), 0);
  return seg;
}

// Index in `chain` of the joint that ends the limb's two longest consecutive bones (thigh and
// shin, upper arm and forearm): the ankle or the wrist. A bone cut by segments (`seg`) counts
// as one.
std::size_t limb_end(const Skeleton& s, const std::vector<int>& chain, const std::vector<char>& seg) {
  std::vector<double> len;
  std::vector<std::size_t> ends;  // chain index of the joint ending each bone (chain.size(): the End Site)
  for (std::size_t k = 0; k <= chain.size(); ++k) {
    const Joint& j = s.joints[chain[std::min(k, chain.size() - 1)]];
    const double l = k < chain.size() ? j.offset.norm() : j.has_end_site ? j.end_site.norm() : 0.0;
    if (k > 0 && seg[k - 1]) {
      len.back() += l, ends.back() = k;
    } else {
      len.push_back(l), ends.push_back(k);
    }
  }
  // of pairs within 15% of the longest the last: a clavicle as long as a forearm (Rigify's shoulder
  // bone starts at the sternum) does not make the elbow the wrist, nor does a short forearm (CMU
  // subject 05's: its clavicle and upper arm 13% longer than its upper arm and forearm); the
  // pairs past the wrist and the ankle, with a hand or a foot bone, are shorter still
  double most = 0;
  for (std::size_t i = 0; i + 1 < len.size(); ++i) most = std::max(most, len[i] + len[i + 1]);
  std::size_t thigh = 0;
  for (std::size_t i = 0; i + 1 < len.size(); ++i)
    if (len[i] + len[i + 1] >= 0.85 * most) thigh = i;
  return std::min(ends[thigh + 1], chain.size() - 1);
}

// The roles of a limb's subtree: its chain to the ankle or wrist `role`, beyond it (toes,
// fingers) `beyond`; side branches above it are extras (twist or helper bones).
void limb_roles(const Skeleton& s, const RigLayout& L, std::vector<JointRole>& R, int first, int tip, int side,
                BodyRole role, BodyRole beyond, const std::string& found) {
  const std::vector<int> chain = limb_chain(s, first, tip);
  const std::vector<char> seg = limb_segments(s, chain);
  const std::size_t end = limb_end(s, chain, seg);
  const char* part = role == BodyRole::leg ? "leg" : "arm";
  const char* end_name = role == BodyRole::leg ? "foot" : "hand";
  std::vector<int> index(s.size(), -1);
  for (std::size_t k = 0; k < chain.size(); ++k) index[chain[k]] = static_cast<int>(k);
  for (int j = first; j < s.subtree_end(first); ++j) {
    if (R[j].role == BodyRole::extra && !R[j].reason.empty()) continue;  // known before the search
    int a = j;
    while (a >= 0 && index[a] < 0) a = s.joints[a].parent;
    if (a < 0) continue;  // not below the chain (a skeleton not stored depth-first)
    const auto k = static_cast<std::size_t>(index[a]);
    if (a == j && k < end && seg[k]) {
      R[j] = {BodyRole::segment, side, std::string("a cut in the ") + part + " bone from '" +
                                           s.joints[chain[k - 1]].name + "' (named after it, in line with it)"};
    } else if (a == j) {
      R[j] = {k <= end ? role : beyond, side, k <= end ? std::string(part) + " chain: " + found
                                                       : std::string("on the ") + part + " chain beyond the " + end_name};
    } else if (k >= end) {
      R[j] = {beyond, side, std::string("under the ") + end_name};
    } else {
      R[j] = {BodyRole::extra, name_side(s.joints[j].name),
              std::string("side branch off the ") + part + " above the " + end_name + " (twist or helper)"};
    }
  }
}

// Every joint's role from a layout found by search_layout (extras known before it carry their
// reason in `why`).
std::vector<JointRole> assign_roles(const Skeleton& s, const RigLayout& L, const std::vector<char>& out,
                                    const std::vector<std::string>& why, bool mirrored) {
  const int n = s.size();
  std::vector<JointRole> R(n);
  for (int j = 0; j < n; ++j)
    R[j] = out[j] ? JointRole{BodyRole::extra, name_side(s.joints[j].name), why[j]}
                  : JointRole{BodyRole::extra, name_side(s.joints[j].name), ""};
  for (int j = s.joints[L.hub].parent; j >= 0; j = s.joints[j].parent)
    R[j] = {BodyRole::root, 0, "above the hub (ground or root helper)"};
  R[L.hub] = {BodyRole::hub, 0, L.legs.size() < 2 ? "no legs found: the first joint with three or more children"
                                : L.spine >= 0 ? "where the legs and the spine meet" : "where the legs meet"};
  for (std::size_t l = 0; l < L.legs.size(); ++l) {
    for (int j = s.joints[L.legs[l]].parent; j != L.hub && j >= 0; j = s.joints[j].parent)
      R[j] = {BodyRole::hub, 0, "between the hub and the legs (pelvis)"};
    limb_roles(s, L, R, L.legs[l], L.leg_tips[l], l == 0 ? 1 : -1, BodyRole::leg, BodyRole::leg,
               mirrored ? "deepest mirrored chain below the hub" : "one of the hub's two deepest branches");
  }
  if (L.arms.size() == 1) {  // a lone arm: its side from its name, else from where it reaches at rest
    const int named = name_side(s.joints[L.arms[0]].name);
    const int reach = side_of_legs0(L, offset_positions(s), L.arms[0], L.arm_tips[0]);
    limb_roles(s, L, R, L.arms[0], L.arm_tips[0], named != 0 ? named : reach,
               BodyRole::arm, BodyRole::finger, "the one chain inside the spine branch reaching out to the side");
  }
  for (std::size_t a = 0; a < L.arms.size() && L.arms.size() == 2; ++a)
    limb_roles(s, L, R, L.arms[a], L.arm_tips[a], a == 0 ? 1 : -1, BodyRole::arm, BodyRole::finger,
               "mirrored chain inside the spine branch");
  if (L.spine >= 0 && L.head >= 0) {
    const std::vector<int> path = limb_chain(s, L.spine, L.head);
    const int chest = L.arms.empty() ? -1 : s.joints[L.arms[0]].parent;
    const int chest_depth = chest >= 0 ? s.depth(chest) : s.depth(path[path.size() > 3 ? path.size() - 3 : path.size() - 1]);
    for (int j : path)
      R[j] = s.depth(j) <= chest_depth ? JointRole{BodyRole::spine, 0, "from the hub up to the chest"}
                                       : JointRole{BodyRole::head, 0, "above the chest, outside the arms"};
  }
  for (int j = 0; j < n; ++j) {
    if (!R[j].reason.empty()) continue;
    const int p = s.joints[j].parent;
    if (!s.in_subtree(L.hub, j)) R[j].reason = "beside the body, outside the hub's subtree (helper)";
    else if (p == L.hub || R[p].role == BodyRole::hub) R[j].reason = "a branch of the hub that is no leg and no spine (tail or helper)";
    else if (R[p].role == BodyRole::extra) R[j].reason = "under the extra '" + s.joints[p].name + "'";
    else R[j] = {BodyRole::spine, name_side(s.joints[j].name), "a branch of the spine outside the arms and the head"};
  }
  // a head with no End Site and no body joint below it shows its extent by its face bones
  int head_top = -1;
  if (L.head >= 0 && R[L.head].role == BodyRole::head && !s.joints[L.head].has_end_site) {
    head_top = L.head;
    for (int c : s.joints[L.head].children)
      if (R[c].role != BodyRole::extra) head_top = -1;
  }
  for (int j = 0; j < n; ++j) {
    if (R[j].role == BodyRole::extra) {
      R[j].end_site_counts = false;
      R[j].height_counts = head_top >= 0 && j != head_top && s.in_subtree(head_top, j);
      if (R[j].height_counts) R[j].reason += "; counts in the height (the head's extent)";
    } else if (R[j].role == BodyRole::segment) {
      R[j].end_site_counts = R[j].height_counts = false;  // a point along a bone
    } else if (s.joints[j].children.empty()) {
      const std::vector<std::string> t = name_tokens(s.joints[j].name);
      if (!t.empty() && (t.back() == "end" || t.back() == "nub")) {
        R[j].marks_end = true;
        R[j].end_site_counts = false;
        R[j].reason += s.joints[j].has_end_site ? "; marks the end of its parent's bone (its End Site does not count)"
                                                : "; marks the end of its parent's bone";
      }
    }
  }
  return R;
}

// The deepest joint with role `role` below `top` (on a tie the first), stepping up from one of
// three or more toes or fingers to the joint that carries them, as limb_tip.
int role_tip(const Skeleton& s, const std::vector<JointRole>& R, int top, BodyRole role, BodyRole beyond) {
  int tip = top;
  for (int j = top; j < s.subtree_end(top); ++j)
    if ((R[j].role == role || R[j].role == beyond) && s.depth(j) > s.depth(tip)) tip = j;
  auto count = [&](int j) {
    int c = 0;
    for (int k : s.joints[j].children) c += R[k].role == role || R[k].role == beyond;
    return c;
  };
  while (tip != top && count(s.joints[tip].parent) >= 3) tip = s.joints[tip].parent;
  return tip;
}

// The layout of a body map given by hand: the hub the shallowest hub joint, the spine the
// shallowest spine joint, each limb a leg (or arm) joint whose parent is none, left first.
RigLayout layout_from_roles(const Skeleton& s, std::vector<JointRole> R) {
  RigLayout L;
  const int n = s.size();
  auto shallowest = [&](BodyRole role) {
    int best = -1;
    for (int j = 0; j < n; ++j)
      if (R[j].role == role && (best < 0 || s.depth(j) < s.depth(best))) best = j;
    return best;
  };
  L.hub = std::max(shallowest(BodyRole::hub), 0);
  L.spine = shallowest(BodyRole::spine);
  auto limbs = [&](BodyRole role, BodyRole beyond, std::vector<int>& first, std::vector<int>& tips) {
    for (int j = 0; j < n; ++j) {
      int p = s.joints[j].parent;
      while (p >= 0 && R[p].role == BodyRole::segment) p = s.joints[p].parent;
      if (R[j].role == role && (p < 0 || R[p].role != role)) first.push_back(j);
    }
    first.resize(std::min<std::size_t>(first.size(), 2));
    if (first.size() == 2 && R[first[0]].side < R[first[1]].side) std::swap(first[0], first[1]);
    for (int f : first) tips.push_back(role_tip(s, R, f, role, beyond));
    for (std::size_t k = 0; k < first.size(); ++k)
      for (int j = first[k]; j < s.subtree_end(first[k]); ++j)
        if (R[j].role == role || R[j].role == beyond) R[j].side = k == 0 ? 1 : -1;
  };
  limbs(BodyRole::leg, BodyRole::leg, L.legs, L.leg_tips);
  limbs(BodyRole::arm, BodyRole::finger, L.arms, L.arm_tips);
  int best = -1;
  for (int j = 0; j < n; ++j)
    if ((R[j].role == BodyRole::head || R[j].role == BodyRole::spine) && (best < 0 || s.depth(j) > s.depth(best) ||
                                                                         (R[j].role == BodyRole::head && R[best].role != BodyRole::head)))
      best = j;
  L.head = best;
  L.roles = std::move(R);
  return L;
}

}  // namespace

const char* role_name(BodyRole role) {
  switch (role) {
    case BodyRole::root: return "root";
    case BodyRole::hub: return "hub";
    case BodyRole::leg: return "leg";
    case BodyRole::spine: return "spine";
    case BodyRole::head: return "head";
    case BodyRole::arm: return "arm";
    case BodyRole::finger: return "finger";
    case BodyRole::segment: return "segment";
    case BodyRole::extra: break;
  }
  return "extra";
}

BodyRole parse_role(const std::string& word) {
  for (BodyRole r : {BodyRole::root, BodyRole::hub, BodyRole::leg, BodyRole::spine, BodyRole::head, BodyRole::arm,
                     BodyRole::finger, BodyRole::segment, BodyRole::extra})
    if (word == role_name(r)) return r;
  throw std::invalid_argument("unknown body role '" + word +
                              "' (root, hub, leg, spine, head, arm, finger, segment or extra)");
}

std::string RigLayout::missing() const {
  if (legs.size() < 2)
    return "no pair of legs (two mirror-image chains of three joints or more below one joint); "
           "name them with --map (docs/BODYMAP.md)";
  return "";
}

int body_children(const Skeleton& s, const RigLayout& L, int j) {
  int c = 0;
  for (int k : s.joints[j].children) c += L.segment(k) ? body_children(s, L, k) : L.body(k);
  return c;
}

int RigLayout::body_parent(const Skeleton& s, int j) const {
  int p = s.joints[j].parent;
  while (p >= 0 && segment(p)) p = s.joints[p].parent;
  return p;
}

int RigLayout::segments_above(const Skeleton& s, int j) const {
  int count = 0;
  for (int p = s.joints[j].parent; p >= 0; p = s.joints[p].parent) count += segment(p);
  return count;
}

// IK helpers named after a body joint follow it (JointRole::follows): an extra named "ik_" and
// a body joint's name, in any case (Unreal's ik_foot_l and ik_foot_r, ik_hand_l and ik_hand_r),
// and Unreal's ik_hand_gun, which follows the right hand (hand_r).
void mark_followers(const Skeleton& s, RigLayout& L) {
  if (L.roles.empty()) return;
  auto lower = [](std::string t) {
    for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return t;
  };
  std::unordered_map<std::string, int> body;
  for (int j = 0; j < s.size(); ++j)
    if (L.body(j)) body.emplace(lower(s.joints[j].name), j);
  for (int j = 0; j < s.size(); ++j) {
    JointRole& r = L.roles[j];
    r.follows = -1;
    if (r.role != BodyRole::extra) continue;
    const std::string name = lower(s.joints[j].name);
    if (name.rfind("ik_", 0) != 0) continue;
    const auto it = body.find(name == "ik_hand_gun" ? std::string("hand_r") : name.substr(3));
    if (it == body.end()) continue;
    r.follows = it->second;
    r.reason = "IK helper named after '" + s.joints[it->second].name + "': follows it";
  }
}

RigLayout find_layout(const Skeleton& s, const RoleOverrides* overrides) {
  if (s.size() == 0) return {};
  if (overrides)
    for (const auto& [name, role] : overrides->roles)
      if (s.find(name) < 0)
        throw std::invalid_argument("the body map " + overrides->source + " names joint '" + name +
                                    "', which the rig does not have");
  std::vector<std::string> why;
  const std::vector<char> out = known_extras(s, overrides, why);
  const Shape sh(s, out);
  bool mirrored = false;
  RigLayout L = search_layout(s, sh, mirrored);
  L.roles = assign_roles(s, L, out, why, mirrored);
  if (!overrides) {
    mark_followers(s, L);
    return L;
  }
  bool changed = false;
  for (const auto& [name, role] : overrides->roles) {
    JointRole& r = L.roles[s.find(name)];
    if (r.role == role) continue;
    changed = true;
    r.role = role;
    r.reason = "set by --map";
    r.end_site_counts = role != BodyRole::extra;
  }
  if (changed) L = layout_from_roles(s, L.roles);
  mark_followers(s, L);
  return L;
}

RoleOverrides read_role_overrides(const std::string& path) {
  const std::string text = read_file(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, 0, std::string("not a body map (JSON error: ") + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("roles") || !j["roles"].is_object())
    throw InputError(path, 0, "not a body map: expected {\"roles\": {\"JointName\": \"role\", ...}}");
  RoleOverrides out;
  out.source = path;
  for (const auto& [name, role] : j["roles"].items()) {
    if (!role.is_string()) throw InputError(path, 0, "the role of joint '" + name + "' is not a string");
    try {
      out.roles[name] = parse_role(role.get<std::string>());
    } catch (const std::invalid_argument& e) {
      throw InputError(path, 0, std::string(e.what()) + " for joint '" + name + "'");
    }
  }
  return out;
}

}  // namespace anyrig
