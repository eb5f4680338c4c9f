#include "rig/floor.hpp"

#include <algorithm>
#include <cmath>

#include "rig/limbs.hpp"
#include "rig/rig.hpp"

namespace anyrig {

namespace {

// The lowest of a pose's foot points (`feet`: all_foot_points()) along the direction `U` stands up as +Y.
double lowest_foot_point(const std::vector<FootPoints>& feet, const Pose& pose, const Mat3& U) {
  double low = 1e300;
  for (const FootPoints& foot : feet)
    for (const FootPoint& q : foot)
      low = std::min(low, (U * foot_point_at(pose, q)).y());
  return low;
}

Sole from_mesh(const Rig& rig, const std::vector<Vec3>& lows) {
  const Skeleton& s = rig.skeleton;
  if (lows.size() != static_cast<std::size_t>(s.size())) return {};
  const Pose rest = forward_kinematics(s, nullptr);
  bool upright = false;
  upright_turn(s, rig.layout, rest, &upright);
  if (!upright) return {};
  const std::vector<FootPoints> feet = all_foot_points(rig);
  double vertex = 1e300;
  for (const FootPoints& foot : feet) {
    const int ankle = foot[2].joint;
    for (int j = 0; j < s.size(); ++j)
      if (s.in_subtree(ankle, j) && !std::isnan(lows[j].y())) vertex = std::min(vertex, lows[j].y());
  }
  if (vertex > 1e299) return {};
  return {lowest_foot_point(feet, rest, Mat3::Identity()) - vertex, "mesh"};
}

Sole from_ground_root(const Rig& rig, const Motion& motion) {
  const Skeleton& s = rig.skeleton;
  const RootHelper& root = rig.reference.root;
  if (!root.present || !root.on_ground || motion.frames <= 0 || motion.channels != s.channel_count()) return {};
  const Mat3 U = upright_turn(s, rig.layout, forward_kinematics(s, motion.frame(0)));
  const std::vector<FootPoints> feet = all_foot_points(rig);
  std::vector<double> above;
  above.reserve(static_cast<std::size_t>(motion.frames));
  for (int f = 0; f < motion.frames; ++f) {
    const Pose p = forward_kinematics(s, motion.frame(f));
    above.push_back(lowest_foot_point(feet, p, U) - (U * p.position[0]).y());
  }
  const std::size_t k = above.size() / 20;
  std::nth_element(above.begin(), above.begin() + static_cast<std::ptrdiff_t>(k), above.end());
  return {above[k], "ground root"};
}

}  // namespace

void end_sites_from_mesh(Skeleton& skeleton, const RigLayout& layout, const MeshPoints& mesh) {
  if (mesh.tips.size() != static_cast<std::size_t>(skeleton.size())) return;
  const Pose rest = forward_kinematics(skeleton, nullptr);
  std::vector<int> ends = layout.leg_tips;
  if (layout.head >= 0) ends.push_back(layout.head);
  for (const int tip : ends) {
    Joint& jt = skeleton.joints[tip];
    const Vec3& far = mesh.tips[tip];
    if (jt.has_end_site || !jt.children.empty() || !far.allFinite()) continue;
    const Vec3 offset = rest.rotation[tip].transpose() * (far - rest.position[tip]);
    if (offset.norm() <= 0) continue;
    jt.has_end_site = true;
    jt.end_site = offset;
  }
}

Sole find_sole(const Rig& rig, const Motion* motion, const MeshPoints* mesh) {
  if (rig.layout.leg_tips.empty()) return {};
  Sole sole = mesh ? from_mesh(rig, mesh->lows) : Sole{};
  if (sole.from.empty() && motion) sole = from_ground_root(rig, *motion);
  if (sole.from.empty() || !std::isfinite(sole.depth)) return {};
  if (sole.depth > 0.1 * rig.reference.height) return {};
  sole.depth = std::max(sole.depth, 0.0);
  return sole;
}

}  // namespace anyrig
