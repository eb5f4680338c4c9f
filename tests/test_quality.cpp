// Walk-quality metrics on hand-built walks whose answers are known, and on a real CMU pair.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "rig/bvh.hpp"
#include "evaluation/quality.hpp"
#include "test_support.hpp"

using namespace anyrig;
using anyrig::testing::data_dir;
namespace fs = std::filesystem;

namespace {

// Root (ground helper) -> Hips (hub) -> spine of three, and two legs of three (tip: the ankle).
Skeleton walker() {
  Skeleton s;
  auto add = [&](const std::string& name, int parent) {
    Joint j;
    j.name = name;
    j.parent = parent;
    s.joints.push_back(j);
    const int id = s.size() - 1;
    if (parent >= 0) s.joints[parent].children.push_back(id);
  };
  add("Root", -1);
  add("Hips", 0);
  add("Spine", 1);
  add("Chest", 2);
  add("Head", 3);
  add("LeftUpLeg", 1);
  add("LeftLeg", 5);
  add("LeftFoot", 6);
  add("RightUpLeg", 1);
  add("RightLeg", 8);
  add("RightFoot", 9);
  return s;
}
constexpr int kJoints = 11, kHub = 1, kLeftKnee = 6, kLeftAnkle = 7, kRightKnee = 9, kRightAnkle = 10;
constexpr int kPeriod = 30, kStance = 18;
constexpr double kFps = 30, kStride = 0.8, kLift = 0.15;

// A straight walk at 30 fps, one cycle a second, a stride of 0.8 heights: each foot stands at
// y = 0 for 18 frames (sliding forward at `slide` heights/s) and swings 0.15 above ground for
// 12, the feet half a cycle apart. Hub-relative motion repeats every 30 frames.
Clip walk(int frames, double slide = 0) {
  Clip c;
  c.source = "synthetic";
  c.rig.skeleton = walker();
  c.rig.layout = find_layout(c.rig.skeleton);  // topology only: no offsets, no reference pose
  c.fps = kFps;
  c.frames = frames;
  c.position.resize(static_cast<std::size_t>(frames) * kJoints);
  for (int f = 0; f < frames; ++f) {
    auto at = [&](int j) -> Vec3& { return c.position[static_cast<std::size_t>(f) * kJoints + j]; };
    const double z = kStride * f / kPeriod;
    at(0) = Vec3(0, 0, z);
    at(kHub) = Vec3(0, 0.5, z);
    at(2) = Vec3(0, 0.6, z);
    at(3) = Vec3(0, 0.75, z);
    at(4) = Vec3(0, 0.9, z);
    for (int foot = 0; foot < 2; ++foot) {
      const int g = f + foot * kPeriod / 2, cycle = g / kPeriod, q = g % kPeriod;
      const double x = foot == 0 ? 0.1 : -0.1;
      const double plant = cycle * kStride + 0.24;  // where this cycle's stance begins
      Vec3 ankle;
      if (q < kStance) {
        ankle = Vec3(x, 0, plant + slide / kFps * q);
      } else {
        const double a = plant + slide / kFps * (kStance - 1), b = plant + kStride;
        ankle = Vec3(x, kLift, a + (b - a) * (q - kStance + 1) / (kPeriod - kStance + 1));
      }
      const int first = foot == 0 ? 5 : 8;
      at(first) = at(kHub) + Vec3(x, -0.05, 0);
      at(first + 1) = ankle + Vec3(0, 0.25, 0.03);
      at(first + 2) = ankle;
    }
  }
  return c;
}

Vec3& pos(Clip& c, int f, int j) { return c.position[static_cast<std::size_t>(f) * c.rig.skeleton.size() + j]; }

// Mean hub-relative joint distance frame by frame (no time alignment), in cm.
double unaligned_error_cm(const Clip& a, const Clip& b) {
  double s = 0;
  for (int f = 0; f < a.frames; ++f)
    for (int j = 0; j < kJoints; ++j) s += ((a.pos(f, j) - a.pos(f, kHub)) - (b.pos(f, j) - b.pos(f, kHub))).norm();
  return s / (a.frames * kJoints) * 170;
}

}  // namespace

TEST(Quality, TheTestRigHasTheExpectedLayout) {
  const RigLayout L = find_layout(walker());
  EXPECT_EQ(L.hub, kHub);
  ASSERT_EQ(L.leg_tips.size(), 2u);
  EXPECT_EQ(L.leg_tips[0], kLeftAnkle);
  EXPECT_EQ(L.leg_tips[1], kRightAnkle);
}

TEST(Quality, PoseErrorOfAWalkAgainstItselfIsZero) {
  const Clip w = walk(90);
  EXPECT_DOUBLE_EQ(pose_error_cm(w, w, QualityOptions{}), 0.0);
}

TEST(Quality, PoseErrorAlignsAWalkShiftedInTime) {
  const Clip truth = walk(90);
  Clip pred = truth;  // the same motion three frames later, cyclic over the 90 frames
  for (int f = 0; f < pred.frames; ++f)
    for (int j = 0; j < kJoints; ++j) pos(pred, f, j) = truth.pos((f + 3) % truth.frames, j);
  const double aligned = pose_error_cm(pred, truth, QualityOptions{});
  const double unaligned = unaligned_error_cm(pred, truth);
  std::cout << "shifted 3 frames: DTW " << aligned << " cm, frame by frame " << unaligned << " cm\n";
  EXPECT_GT(unaligned, 3.0);
  EXPECT_LT(aligned, 0.1 * unaligned);
}

TEST(Quality, PoseErrorAlignsWalksOfDifferentFrameCounts) {
  const Clip truth = walk(60);
  Clip slow = truth;  // every frame shown twice
  slow.frames = 2 * truth.frames;
  slow.position.clear();
  for (int f = 0; f < slow.frames; ++f)
    for (int j = 0; j < kJoints; ++j) slow.position.push_back(truth.pos(f / 2, j));
  EXPECT_NEAR(pose_error_cm(slow, truth, QualityOptions{}), 0.0, 1e-12);
  EXPECT_NEAR(pose_error_cm(truth, slow, QualityOptions{}), 0.0, 1e-12);
}

TEST(Quality, PoseErrorIsTheMeanCostAlongTheWarpingPath) {
  // three poses: X, Y (head 0.3 off X) and Z (head 0.03 further). pred = X Y Y against
  // truth = X X Z: the cheapest path (0,0) (0,1) (1,2) (2,2) costs 0, 0, e, e with
  // e = 0.03 / J, so the mean over its 4 cells is e / 2 (not 2e over 3 frames, nor over 6)
  const Clip base = walk(1);
  auto clip_of = [&](std::initializer_list<double> head_offsets) {
    Clip c = base;
    c.frames = static_cast<int>(head_offsets.size());
    c.position.clear();
    for (double dx : head_offsets)
      for (int j = 0; j < kJoints; ++j) c.position.push_back(base.pos(0, j) + (j == 4 ? Vec3(dx, 0, 0) : Vec3::Zero()));
    return c;
  };
  const Clip pred = clip_of({0, 0.3, 0.3}), truth = clip_of({0, 0, 0.33});
  EXPECT_NEAR(pose_error_cm(pred, truth, QualityOptions{}), 0.03 / (kJoints - 1) / 2 * 170, 1e-9);
}

TEST(Quality, PoseErrorOfOneDisplacedJointIsItsShareOfTheJoints) {
  const Clip truth = walk(90);
  Clip pred = truth;
  const double d = 0.02;
  for (int f = 0; f < pred.frames; ++f) pos(pred, f, kLeftAnkle).x() += d;
  // the body is the hub and the joints below it: every joint but the ground helper
  const int body = kJoints - 1;
  const double expected = d * 170 / body;
  EXPECT_NEAR(pose_error_cm(pred, truth, QualityOptions{}), expected, 1e-9);
  QualityOptions tall;
  tall.body_cm = 200;
  EXPECT_NEAR(pose_error_cm(pred, truth, tall), d * 200 / body, 1e-9);

  // moving the whole body (root, hub and all) about does not change it
  Clip moved = pred;
  for (int f = 0; f < moved.frames; ++f)
    for (int j = 0; j < kJoints; ++j) pos(moved, f, j) += Vec3(0.3 * std::sin(0.2 * f), 0.1, 0.05 * f);
  EXPECT_NEAR(pose_error_cm(moved, truth, QualityOptions{}), expected, 1e-9);

  // and the ground helper above the hub is no part of the pose (Bandai Namco's joint_Root
  // stays at the origin while the body walks away from it)
  Clip helper = truth;
  for (int f = 0; f < helper.frames; ++f) pos(helper, f, 0) += Vec3(0.5, -d, 3.0);
  EXPECT_NEAR(pose_error_cm(helper, truth, QualityOptions{}), 0.0, 1e-12);
}

TEST(Quality, StrideRatioOfAHalvedSwingIsAHalf) {
  const Clip truth = walk(90);
  EXPECT_NEAR(stride_ratio(truth, truth), 1.0, 1e-12);
  // the foot passes under the body in stance: 17 frames of 0.8/30 heights, 0.45 at most
  EXPECT_GT(foot_swing(truth, 0), 0.35);
  EXPECT_LT(foot_swing(truth, 0), 0.46);
  Clip pred = truth;
  for (int f = 0; f < pred.frames; ++f)
    for (int tip : {kLeftAnkle, kRightAnkle}) {
      const double hub = truth.pos(f, kHub).z();
      pos(pred, f, tip).z() = hub + 0.5 * (truth.pos(f, tip).z() - hub);
    }
  EXPECT_NEAR(stride_ratio(pred, truth), 0.5, 1e-12);
  EXPECT_NEAR(stride_ratio(truth, pred), 2.0, 1e-12);
}

// walk() with two arms of three joints on the chest, each hand swinging `swing` heights fore
// and aft of the hub (a sine, one period a cycle, the arms in opposite phase).
Clip walk_with_arms(int frames, double swing) {
  const Clip legs = walk(frames);
  Clip c = legs;
  auto add = [&](const std::string& name, int parent) {
    Joint j;
    j.name = name;
    j.parent = parent;
    c.rig.skeleton.joints.push_back(j);
    c.rig.skeleton.joints[parent].children.push_back(c.rig.skeleton.size() - 1);
  };
  add("LeftArm", 3), add("LeftForeArm", kJoints), add("LeftHand", kJoints + 1);
  add("RightArm", 3), add("RightForeArm", kJoints + 3), add("RightHand", kJoints + 4);
  c.rig.layout = find_layout(c.rig.skeleton);
  const int n = c.rig.skeleton.size();
  c.position.resize(static_cast<std::size_t>(frames) * n);
  for (int f = 0; f < frames; ++f) {
    for (int j = 0; j < kJoints; ++j) pos(c, f, j) = legs.pos(f, j);
    const Vec3 hub = legs.pos(f, kHub);
    for (int arm = 0; arm < 2; ++arm) {
      const double x = arm == 0 ? 0.2 : -0.2, sign = arm == 0 ? 1 : -1;
      const double z = sign * swing * std::sin(2 * M_PI * f / kPeriod);
      pos(c, f, kJoints + 3 * arm) = hub + Vec3(x, 0.3, 0);
      pos(c, f, kJoints + 3 * arm + 1) = hub + Vec3(x, 0.15, 0.5 * z);
      pos(c, f, kJoints + 3 * arm + 2) = hub + Vec3(x, 0.0, z);
    }
  }
  return c;
}

TEST(Quality, FootLiftIsTheSwingFootsRiseAboveItsStance) {
  const Clip truth = walk(90);
  // each foot stands at y = 0 for 18 frames of 30 and swings kLift above it for 12
  EXPECT_NEAR(foot_lift(truth, 0), kLift, 1e-12);
  EXPECT_NEAR(foot_lift(truth, 1), kLift, 1e-12);
  EXPECT_NEAR(foot_lift_ratio(truth, truth), 1.0, 1e-12);
  Clip low = truth;  // the left foot swings a third as high
  for (int f = 0; f < low.frames; ++f) pos(low, f, kLeftAnkle).y() /= 3;
  EXPECT_NEAR(foot_lift(low, 0), kLift / 3, 1e-12);
  EXPECT_NEAR(foot_lift_ratio(low, truth), (1.0 / 3 + 1.0) / 2, 1e-12);
  EXPECT_THROW(foot_lift(truth, 2), std::invalid_argument);
  // no arms: no arm swing to compare
  EXPECT_TRUE(std::isnan(arm_swing_ratio(truth, truth)));
  EXPECT_THROW(arm_swing(truth, 0), std::invalid_argument);
}

TEST(Quality, ArmSwingIsTheHandsTravelAlongTheWalk) {
  const double swing = 0.12;
  const Clip truth = walk_with_arms(90, swing);
  ASSERT_EQ(truth.rig.layout.arm_tips.size(), 2u);
  // peak to peak of a sampled sine: just under twice its amplitude (the hub's 2.4 heights of
  // travel over the clip are no part of it)
  for (int arm = 0; arm < 2; ++arm) {
    EXPECT_GT(arm_swing(truth, arm), 1.9 * swing);
    EXPECT_LE(arm_swing(truth, arm), 2 * swing);
  }
  const Clip half = walk_with_arms(90, swing / 2);
  EXPECT_NEAR(arm_swing_ratio(half, truth), 0.5, 1e-12);
  EXPECT_NEAR(arm_swing_ratio(truth, half), 2.0, 1e-12);
  const WalkQuality q = walk_quality(half, truth, QualityOptions{});
  EXPECT_DOUBLE_EQ(q.arm_swing_ratio, arm_swing_ratio(half, truth));
  EXPECT_DOUBLE_EQ(q.foot_lift_ratio, foot_lift_ratio(half, truth));
  // the measures themselves, in cm of a 170 cm body, and the ratio of their means
  EXPECT_NEAR(q.arm_swing_cm, 170 * 0.5 * (arm_swing(half, 0) + arm_swing(half, 1)), 1e-9);
  EXPECT_NEAR(q.true_arm_swing_cm, 170 * 0.5 * (arm_swing(truth, 0) + arm_swing(truth, 1)), 1e-9);
  EXPECT_NEAR(q.arm_swing_ratio_of_means, 0.5, 1e-12);
  EXPECT_NEAR(q.foot_lift_cm, q.true_foot_lift_cm, 1e-12);
  EXPECT_NEAR(q.foot_lift_ratio_of_means, 1.0, 1e-12);
  // two walks, one of whose true hands barely swing: the mean of the ratios is led by it, the
  // ratio of the means is not
  WalkQuality still = q;
  still.arm_swing_ratio = 20, still.arm_swing_cm = q.arm_swing_cm, still.true_arm_swing_cm = q.arm_swing_cm / 20;
  const double mean_of_ratios = 0.5 * (q.arm_swing_ratio + still.arm_swing_ratio);
  WalkQuality row;
  row.arm_swing_cm = q.arm_swing_cm, row.true_arm_swing_cm = 0.5 * (q.true_arm_swing_cm + still.true_arm_swing_cm);
  set_ratios_of_means(row);
  EXPECT_GT(mean_of_ratios, 10);
  EXPECT_NEAR(row.arm_swing_ratio_of_means, 1 / (0.5 * (2 + 0.05)), 1e-12);
  EXPECT_TRUE(std::isnan(row.foot_lift_ratio_of_means));  // no lift given
}

TEST(Quality, FootSkateOfPlantedAndSlidingFeet) {
  EXPECT_DOUBLE_EQ(foot_skate_cm_per_s(walk(90), QualityOptions{}), 0.0);
  const double slide = 0.2;  // heights per second, below the contact speed threshold
  EXPECT_NEAR(foot_skate_cm_per_s(walk(90, slide), QualityOptions{}), slide * 170, 1e-9);
  // feet that never stop (a further 1 height/s forward, above the contact speed) are never
  // planted: there is no skating to measure
  Clip restless = walk(90);
  for (int f = 0; f < restless.frames; ++f)
    for (int j : {kLeftKnee, kLeftAnkle, kRightKnee, kRightAnkle}) pos(restless, f, j).z() += 1.0 * f / kFps;
  EXPECT_TRUE(std::isnan(foot_skate_cm_per_s(restless, QualityOptions{})));
}

TEST(Quality, PenetrationIsTheDeepestFootBelowGround) {
  Clip w = walk(90);
  EXPECT_EQ(penetration_cm(w, QualityOptions{}), 0.0);
  pos(w, 0, 0).y() = -0.1;  // the ground helper is not a foot
  EXPECT_EQ(penetration_cm(w, QualityOptions{}), 0.0);
  pos(w, 40, kLeftAnkle).y() = -0.02;
  EXPECT_NEAR(penetration_cm(w, QualityOptions{}), 0.02 * 170, 1e-9);
  pos(w, 50, kRightKnee).y() = -0.03;  // the tip's parent counts when it is the lower
  EXPECT_NEAR(penetration_cm(w, QualityOptions{}), 0.03 * 170, 1e-9);
  pos(w, 60, kLeftKnee).y() = -0.01;  // a shallower dip does not lower the maximum
  EXPECT_NEAR(penetration_cm(w, QualityOptions{}), 0.03 * 170, 1e-9);
}

TEST(Quality, WalkQualityGathersTheMeasures) {
  const Clip truth = walk(90);
  Clip pred = walk(90, 0.2);
  const WalkQuality q = walk_quality(pred, truth, QualityOptions{});
  EXPECT_DOUBLE_EQ(q.pose_error_cm, pose_error_cm(pred, truth, QualityOptions{}));
  EXPECT_GT(q.pose_error_cm, 0.0);
  EXPECT_DOUBLE_EQ(q.stride_ratio, stride_ratio(pred, truth));
  EXPECT_NEAR(q.foot_skate_cm_per_s, 0.2 * 170, 1e-9);
  EXPECT_EQ(q.penetration_cm, 0.0);
  EXPECT_DOUBLE_EQ(q.true_foot_skate_cm_per_s, 0.0);
}

TEST(Quality, MismatchedSkeletonsAndBadOptionsThrow) {
  const Clip truth = walk(30);
  Clip other = truth;
  other.rig.skeleton.joints.pop_back();  // drop RightFoot: ten joints
  other.rig.skeleton.joints[9].children.clear();
  other.position.clear();
  for (int f = 0; f < truth.frames; ++f)
    for (int j = 0; j < 10; ++j) other.position.push_back(truth.pos(f, j));
  EXPECT_THROW(pose_error_cm(other, truth, QualityOptions{}), std::invalid_argument);
  EXPECT_THROW(stride_ratio(truth, other), std::invalid_argument);
  EXPECT_THROW(walk_quality(other, truth, QualityOptions{}), std::invalid_argument);
  Clip empty = truth;
  empty.frames = 0;
  empty.position.clear();
  EXPECT_THROW(pose_error_cm(empty, truth, QualityOptions{}), std::invalid_argument);
  EXPECT_THROW(foot_swing(truth, 2), std::invalid_argument);
  QualityOptions bad;
  bad.body_cm = 0;
  EXPECT_THROW(pose_error_cm(truth, truth, bad), std::invalid_argument);
  EXPECT_THROW(bad.check(), std::invalid_argument);
}

TEST(Quality, RealCmuWalksOfOneSubjectAreClose) {
  const fs::path dir = data_dir() / "cmu-walk";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "no real data at " << dir << " (set ANYRIG_DATA)";
  const Clip a = prepare_clip(read_bvh(dir / "07_01.bvh"), ClipOptions{});
  const Clip b = prepare_clip(read_bvh(dir / "07_02.bvh"), ClipOptions{});
  const WalkQuality q = walk_quality(a, b, QualityOptions{});
  std::cout << "07_01 vs 07_02 (" << a.frames << " and " << b.frames << " frames): pose error " << q.pose_error_cm
            << " cm, stride ratio " << q.stride_ratio << ", foot skate " << q.foot_skate_cm_per_s << " / "
            << q.true_foot_skate_cm_per_s << " cm/s, penetration " << q.penetration_cm << " cm\n";
  EXPECT_GT(q.pose_error_cm, 2.0);
  EXPECT_LT(q.pose_error_cm, 25.0);
  EXPECT_GT(q.stride_ratio, 0.7);
  EXPECT_LT(q.stride_ratio, 1.4);
  EXPECT_LT(q.foot_skate_cm_per_s, 40.0);
  EXPECT_LT(q.true_foot_skate_cm_per_s, 40.0);
}
