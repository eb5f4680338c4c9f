#include "generation/arm_swing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "core/percentile.hpp"
#include "generation/leg_ik.hpp"
#include "rig/limbs.hpp"

namespace anyrig {

namespace {

// The mean of rotations (the normalised sum of their quaternions, each on the first's side):
// close to the least-squares mean for rotations that spread as little as a joint's over a walk.
Mat3 mean_rotation(const std::vector<std::vector<Mat3>>& locals, int j) {
  const Eigen::Quaterniond first(locals.front()[j]);
  Eigen::Vector4d sum = Eigen::Vector4d::Zero();
  for (const std::vector<Mat3>& frame : locals) {
    Eigen::Vector4d q = Eigen::Quaterniond(frame[j]).coeffs();
    if (q.dot(first.coeffs()) < 0) q = -q;
    sum += q;
  }
  Eigen::Quaterniond mean;
  mean.coeffs() = sum.normalized();
  return mean.toRotationMatrix();
}

// `rotation` turned `gain` times as far from `mean`.
Mat3 scaled_from(const Mat3& mean, const Mat3& rotation, double gain) {
  const Eigen::AngleAxisd d(Mat3(mean.transpose() * rotation));
  return mean * Eigen::AngleAxisd(gain * d.angle(), d.axis()).toRotationMatrix();
}

constexpr int kArmSteps = 4;  ///< gains tried at most per arm

}  // namespace

double solved_arm_swing(const Rig& rig, const std::vector<std::vector<Mat3>>& locals, int arm) {
  const RigLayout& L = rig.layout;
  if (arm < 0 || arm >= static_cast<int>(L.arm_tips.size()))
    throw std::invalid_argument("solved_arm_swing: the rig has " + std::to_string(L.arm_tips.size()) + " arms, no arm " +
                                std::to_string(arm));
  std::vector<double> z;
  z.reserve(locals.size());
  for (const std::vector<Mat3>& local : locals) {
    const LocalPose pose = local_pose(rig.skeleton, local);
    z.push_back((pose.position[L.arm_tips[arm]].z() - pose.position[L.hub].z()) * rig.reference.scale);
  }
  return z.empty() ? 0.0 : range_98_2(std::move(z));
}

void swing_arms(const Rig& rig, double arm_swing, std::vector<std::vector<Mat3>>& locals) {
  const RigLayout& L = rig.layout;
  if (!(arm_swing > 0) || locals.size() < 2) return;
  for (int a = 0; a < static_cast<int>(std::min(L.arms.size(), L.arm_tips.size())); ++a) {
    const LimbBones bones = arm_bones(rig, a);
    if (!bones.found()) continue;
    const double want = arm_swing * limb_length(rig, bones, L.arm_tips[a]);
    const double solved = solved_arm_swing(rig, locals, a);
    if (!(solved > 0) || !(want > 0)) continue;
    const int joints[2] = {bones.root, bones.middle};
    const Mat3 mean[2] = {mean_rotation(locals, joints[0]), mean_rotation(locals, joints[1])};
    std::vector<std::array<Mat3, 2>> as_solved(locals.size());
    for (std::size_t i = 0; i < locals.size(); ++i) as_solved[i] = {locals[i][joints[0]], locals[i][joints[1]]};
    auto apply = [&](double gain) {
      for (std::size_t i = 0; i < locals.size(); ++i)
        for (int b = 0; b < 2; ++b) locals[i][joints[b]] = scaled_from(mean[b], as_solved[i][b], gain);
    };
    // secant steps on the gain from (1, solved): the hand's travel is nearly proportional to
    // the gain, not quite (the torso's turn adds to it unscaled)
    double g0 = 1, s0 = solved, g1 = std::clamp(want / solved, 1 / kMaxArmGain, kMaxArmGain);
    for (int step = 0; step < kArmSteps; ++step) {
      apply(g1);
      const double s1 = solved_arm_swing(rig, locals, a);
      if (std::abs(s1 - want) <= 1e-3 * want || s1 == s0) break;
      const double g2 = std::clamp(g1 + (want - s1) * (g1 - g0) / (s1 - s0), 1 / kMaxArmGain, kMaxArmGain);
      if (g2 == g1) break;  // at a limit
      g0 = g1, s0 = s1, g1 = g2;
      if (step + 1 == kArmSteps) apply(g1);
    }
  }
}

}  // namespace anyrig
