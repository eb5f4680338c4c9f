#include "generation/leg_ik.hpp"

#include <algorithm>
#include <cmath>

#include "rig/limbs.hpp"

namespace anyrig {

std::vector<LegBones> leg_bones(const Rig& rig) {
  const RigLayout& L = rig.layout;
  std::vector<LegBones> out;
  for (std::size_t l = 0; l < L.leg_tips.size() && l < L.legs.size(); ++l) {
    const LimbBones b = long_bones(rig, L.legs[l], L.leg_tips[l]);
    out.push_back({b.root, b.middle, b.end});
  }
  return out;
}

Vec3 LocalPose::end_site(const Skeleton& s, int j) const {
  const Joint& joint = s.joints[j];
  return joint.has_end_site ? Vec3(position[j] + world[j] * joint.end_site) : position[j];
}

LocalPose local_pose(const Skeleton& s, const std::vector<Mat3>& local) {
  LocalPose p;
  p.world.resize(s.size());
  p.position.resize(s.size());
  for (int j = 0; j < s.size(); ++j) {
    const int parent = s.joints[j].parent;
    if (parent < 0) {
      p.world[j] = local[j];
      p.position[j] = s.joints[j].offset;
    } else {
      p.world[j] = p.world[parent] * local[j];
      p.position[j] = p.position[parent] + p.world[parent] * s.joints[j].offset;
    }
  }
  return p;
}

void move_ankle(const Skeleton& s, const LegBones& leg, const LocalPose& pose, const Vec3& delta,
                std::vector<Mat3>& local) {
  if (!leg.found() || delta.squaredNorm() == 0) return;
  const Vec3 A = pose.position[leg.hip], B = pose.position[leg.knee], C = pose.position[leg.ankle];
  const double l1 = (B - A).norm(), l2 = (C - B).norm();
  if (!(l1 > 0) || !(l2 > 0)) return;
  Vec3 reach = C + delta - A;
  const double want = reach.norm();
  if (!(want > 0)) return;
  const Vec3 u = reach / want;
  const double d = std::clamp(want, std::abs(l1 - l2) * 1.001 + 1e-9 * (l1 + l2), 0.999 * (l1 + l2));
  // the knee's side of the hip-ankle line: where it is now, else forward
  Vec3 pole = (B - A) - (B - A).dot(u) * u;
  if (pole.norm() < 1e-6 * l1) pole = Vec3::UnitZ() - Vec3::UnitZ().dot(u) * u;
  if (pole.norm() < 1e-9) return;  // a leg pointing straight forward: nothing sensible to bend
  pole.normalize();
  const double a = (l1 * l1 - l2 * l2 + d * d) / (2 * d);
  const double h = std::sqrt(std::max(0.0, l1 * l1 - a * a));
  const Vec3 knee = A + a * u + h * pole, ankle = A + d * u;
  const Mat3 R1 = rotation_between((B - A).normalized(), (knee - A).normalized());
  const Mat3 R2 = rotation_between((R1 * (C - B)).normalized(), (ankle - knee).normalized());
  const int pa = s.joints[leg.hip].parent, pb = s.joints[leg.knee].parent, pc = s.joints[leg.ankle].parent;
  const Mat3 Wpa = pa >= 0 ? pose.world[pa] : Mat3::Identity();
  local[leg.hip] = Wpa.transpose() * R1 * pose.world[leg.hip];
  local[leg.knee] = pose.world[pb].transpose() * R1.transpose() * R2 * R1 * pose.world[leg.knee];
  local[leg.ankle] = pose.world[pc].transpose() * R1.transpose() * R2.transpose() * pose.world[leg.ankle];
}

}  // namespace anyrig
