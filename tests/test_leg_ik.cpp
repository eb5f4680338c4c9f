// Two-bone leg IK (generation/leg_ik.hpp): the ankle goes where it is asked within the leg's
// reach, the foot keeps its world rotation, nothing outside the leg moves, and a leg asked to
// stretch further stops straight short of it. On procedural rigs, posed by their own motion.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "generation/leg_ik.hpp"
#include "rig/kinematics.hpp"
#include "synthesis/synth.hpp"

using namespace anyrig;

namespace {

std::vector<Mat3> locals_at(const Skeleton& s, const Motion& m, int f) { return forward_kinematics(s, m.frame(f)).local; }

}  // namespace

TEST(LegIk, TheAnkleGoesWhereAskedAndTheFootKeepsItsRotation) {
  for (int index = 0; index < 6; ++index) {
    const SynthClip sc = synth_clip(7, index, 1.0);
    const Rig rig = make_rig(sc.bvh.skeleton, &sc.bvh.motion, "synth");
    const Skeleton& s = rig.skeleton;
    const std::vector<LegBones> legs = leg_bones(rig);
    ASSERT_EQ(legs.size(), 2u);
    for (const LegBones& leg : legs) {
      ASSERT_TRUE(leg.found());
      // thigh and shin: the knee below the hip, the ankle below the knee in the rest pose
      ASSERT_GE(s.joints[leg.knee].parent, 0);
      EXPECT_GT(rig.reference.joints[leg.hip].y(), rig.reference.joints[leg.knee].y());
      EXPECT_GT(rig.reference.joints[leg.knee].y(), rig.reference.joints[leg.ankle].y());
    }
    const double h = rig.reference.height;
    for (int f : {0, sc.bvh.motion.frames / 3}) {
      std::vector<Mat3> local = locals_at(s, sc.bvh.motion, f);
      const LocalPose before = local_pose(s, local);
      const Vec3 delta(0.01 * h, 0.06 * h, -0.02 * h);
      move_ankle(s, legs[0], before, delta, local);
      const LocalPose after = local_pose(s, local);
      EXPECT_LT((after.position[legs[0].ankle] - (before.position[legs[0].ankle] + delta)).norm(), 1e-9 * h)
          << "rig " << index << " frame " << f;
      EXPECT_LT((after.world[legs[0].ankle] - before.world[legs[0].ankle]).norm(), 1e-9);
      // the hip stays; the other leg and the body do not move
      EXPECT_LT((after.position[legs[0].hip] - before.position[legs[0].hip]).norm(), 1e-12 * h);
      for (int j = 0; j < s.size(); ++j)
        if (!s.in_subtree(legs[0].hip, j)) {
          EXPECT_LT((after.position[j] - before.position[j]).norm(), 1e-12 * h) << s.joints[j].name;
        }
      // the knee bends forward of the hip-ankle line, as it did
      const Vec3 A = after.position[legs[0].hip], K = after.position[legs[0].knee], C = after.position[legs[0].ankle];
      const Vec3 u = (C - A).normalized();
      const Vec3 side = (K - A) - (K - A).dot(u) * u;
      const Vec3 side0 = (before.position[legs[0].knee] - A) -
                         (before.position[legs[0].knee] - A).dot(u) * u;
      if (side0.norm() > 1e-3 * h) {
        EXPECT_GT(side.dot(side0), 0);
      }
    }
  }
}

TEST(LegIk, ALegAskedToStretchTooFarStopsStraightJustShort) {
  const SynthClip sc = synth_clip(3, 0, 1.0);
  const Rig rig = make_rig(sc.bvh.skeleton, &sc.bvh.motion, "synth");
  const Skeleton& s = rig.skeleton;
  const LegBones leg = leg_bones(rig)[1];
  std::vector<Mat3> local = locals_at(s, sc.bvh.motion, 0);
  const LocalPose before = local_pose(s, local);
  const double thigh = (before.position[leg.knee] - before.position[leg.hip]).norm();
  const double shin = (before.position[leg.ankle] - before.position[leg.knee]).norm();
  move_ankle(s, leg, before, Vec3(0, -rig.reference.height, 0), local);
  const LocalPose after = local_pose(s, local);
  const Vec3 A = after.position[leg.hip], C = after.position[leg.ankle];
  EXPECT_NEAR((C - A).norm(), 0.999 * (thigh + shin), 1e-9 * (thigh + shin));
  EXPECT_GT((C - A).normalized().dot(-Vec3::UnitY()), 0.999);  // straight down, towards the target
  // bone lengths kept
  EXPECT_NEAR((after.position[leg.knee] - A).norm(), thigh, 1e-9 * thigh);
  EXPECT_NEAR((C - after.position[leg.knee]).norm(), shin, 1e-9 * shin);
}

TEST(LegIk, ALegOfFewerThanThreeBodyJointsIsNotFoundAndLeftAlone) {
  const SynthClip sc = synth_clip(3, 0, 1.0);
  const Rig rig = make_rig(sc.bvh.skeleton, &sc.bvh.motion, "synth");
  std::vector<Mat3> local = locals_at(rig.skeleton, sc.bvh.motion, 0);
  const std::vector<Mat3> kept = local;
  move_ankle(rig.skeleton, LegBones{}, local_pose(rig.skeleton, local), Vec3(0, 1, 0), local);
  for (int j = 0; j < rig.skeleton.size(); ++j) EXPECT_EQ((local[j] - kept[j]).norm(), 0);
}
