#include "rig/limbs.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace anyrig {

namespace {

// The limb's body joints, tip first, up to `first` (or the root, where `first` is not above).
std::vector<int> limb_chain(const Rig& rig, int first, int tip) {
  std::vector<int> chain;
  for (int j = tip; j >= 0; j = rig.layout.body_parent(rig.skeleton, j)) {
    chain.push_back(j);
    if (j == first) break;
  }
  return chain;
}

}  // namespace

LimbBones long_bones(const Rig& rig, int first, int tip) {
  const std::vector<Vec3>& at = rig.reference.joints;
  if (at.size() != static_cast<std::size_t>(rig.size())) return {};  // no reference pose (a rig built by hand)
  const std::vector<int> chain = limb_chain(rig, first, tip);
  LimbBones best;
  double longest = -1;
  for (std::size_t i = 0; i + 2 < chain.size(); ++i) {
    const int c = chain[i], b = chain[i + 1], a = chain[i + 2];
    const double length = (at[c] - at[b]).norm() + (at[b] - at[a]).norm();
    if (length > longest) {
      longest = length;
      best = {a, b, c};
    }
  }
  return best;
}

FootPoints foot_points(const Rig& rig, int leg) {
  const Skeleton& s = rig.skeleton;
  const RigLayout& L = rig.layout;
  if (leg < 0 || leg >= static_cast<int>(L.leg_tips.size()))
    throw std::invalid_argument("foot_points: the rig has no leg " + std::to_string(leg));
  const int tip = L.leg_tips[leg];
  const int up = s.joints[tip].parent >= 0 ? s.joints[tip].parent : tip;
  const LimbBones b = leg < static_cast<int>(L.legs.size()) ? long_bones(rig, L.legs[leg], tip) : LimbBones{};
  const int ankle = b.found() && b.end != tip && s.in_subtree(b.end, tip) ? b.end : up;
  const bool toe_end_site = s.joints[tip].has_end_site && L.end_site_counts(tip);
  const int ball = toe_end_site || up == ankle || !s.in_subtree(ankle, up) ? tip : up;
  return {FootPoint{ball, false}, FootPoint{tip, toe_end_site}, FootPoint{ankle, false}};
}

std::vector<FootPoints> all_foot_points(const Rig& rig) {
  std::vector<FootPoints> feet;
  for (int l = 0; l < static_cast<int>(rig.layout.leg_tips.size()); ++l) feet.push_back(foot_points(rig, l));
  return feet;
}

LimbBones arm_bones(const Rig& rig, int arm) {
  const RigLayout& L = rig.layout;
  if (arm < 0 || arm >= static_cast<int>(std::min(L.arms.size(), L.arm_tips.size()))) return {};
  if (L.roles.empty()) return long_bones(rig, L.arms[arm], L.arm_tips[arm]);
  const std::vector<Vec3>& at = rig.reference.joints;
  const std::vector<int> chain = limb_chain(rig, L.arms[arm], L.arm_tips[arm]);
  std::size_t i = 0;
  while (i < chain.size() && L.roles[chain[i]].role != BodyRole::arm) ++i;
  if (i == chain.size()) return {};
  int picked[3] = {chain[i], -1, -1};  // hand, elbow, shoulder
  for (int k = 1; k < 3; ++k) {
    // the next joint up, past those that stand where the last one picked stands
    for (++i; i < chain.size() && (at[chain[i]] - at[picked[k - 1]]).norm() <= 1e-9;) ++i;
    if (i == chain.size() || L.roles[chain[i]].role != BodyRole::arm) return {};
    picked[k] = chain[i];
  }
  return {picked[2], picked[1], picked[0]};
}

double limb_length(const Rig& rig, const LimbBones& bones, int tip) {
  if (!bones.found()) return 0;
  const std::vector<Vec3>& at = rig.reference.joints;
  double length = 0;
  for (int j = tip; j != bones.root && j >= 0;) {
    const int up = rig.layout.body_parent(rig.skeleton, j);
    if (up < 0) break;
    length += (at[j] - at[up]).norm();
    j = up;
  }
  return length;
}

double arm_length(const Rig& rig, int arm) {
  const LimbBones bones = arm_bones(rig, arm);
  return bones.found() ? limb_length(rig, bones, rig.layout.arm_tips[arm]) : 0.0;
}

std::vector<LongBone> long_bone_ends(const Rig& rig) {
  const RigLayout& L = rig.layout;
  std::vector<LongBone> out(static_cast<std::size_t>(rig.size()), LongBone::none);
  auto mark = [&](const LimbBones& bones) {
    if (!bones.found()) return;
    out[bones.middle] = LongBone::upper;
    out[bones.end] = LongBone::lower;
  };
  for (std::size_t a = 0; a < std::min(L.arms.size(), L.arm_tips.size()); ++a) mark(arm_bones(rig, static_cast<int>(a)));
  for (std::size_t l = 0; l < std::min(L.legs.size(), L.leg_tips.size()); ++l)
    mark(long_bones(rig, L.legs[l], L.leg_tips[l]));
  return out;
}

}  // namespace anyrig
