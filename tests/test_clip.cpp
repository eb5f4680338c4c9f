// Resampling, the upright reference pose and normalisation (SPEC steps 2 and 4).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "motion/clip.hpp"
#include "motion/resample.hpp"
#include "core/error.hpp"

using namespace anyrig;

namespace {

Joint joint(const char* name, int parent, Vec3 offset, bool six = false) {
  Joint j;
  j.name = name;
  j.parent = parent;
  j.offset = offset;
  if (six) j.channels = {ChannelType::Xposition, ChannelType::Yposition, ChannelType::Zposition};
  for (auto c : {ChannelType::Zrotation, ChannelType::Xrotation, ChannelType::Yrotation}) j.channels.push_back(c);
  return j;
}

// A small humanoid, upright, facing +Z, left at +X, in metres (height 1.8), transformed by
// `M` (to lie it on its side or turn it) and scaled by `units`.
Skeleton humanoid(const Mat3& M = Mat3::Identity(), double units = 1.0) {
  Skeleton s;
  auto add = [&](const char* n, int parent, Vec3 off, bool six = false) {
    s.joints.push_back(joint(n, parent, units * (M * off), six));
    if (parent >= 0) s.joints[parent].children.push_back(s.size() - 1);
    return s.size() - 1;
  };
  const int hips = add("Hips", -1, Vec3(0, 0, 0), true);
  for (double side : {1.0, -1.0}) {
    const int up = add(side > 0 ? "LeftUpLeg" : "RightUpLeg", hips, Vec3(0.1 * side, -0.05, 0));
    const int leg = add(side > 0 ? "LeftLeg" : "RightLeg", up, Vec3(0, -0.42, 0));
    const int foot = add(side > 0 ? "LeftFoot" : "RightFoot", leg, Vec3(0, -0.42, 0));
    s.joints[foot].has_end_site = true;
    s.joints[foot].end_site = units * (M * Vec3(0, -0.06, 0.16));
  }
  const int spine = add("Spine", hips, Vec3(0, 0.1, 0));
  const int chest = add("Chest", spine, Vec3(0, 0.3, 0));
  for (double side : {1.0, -1.0}) {
    const int arm = add(side > 0 ? "LeftArm" : "RightArm", chest, Vec3(0.18 * side, 0.2, 0));
    const int fore = add(side > 0 ? "LeftForeArm" : "RightForeArm", arm, Vec3(0.28 * side, 0, 0));
    s.joints[fore].has_end_site = true;
    s.joints[fore].end_site = units * (M * Vec3(0.25 * side, 0, 0));
  }
  const int head = add("Head", chest, Vec3(0, 0.25, 0));
  s.joints[head].has_end_site = true;
  s.joints[head].end_site = units * (M * Vec3(0, 0.15, 0));
  int ch = 0;
  for (auto& j : s.joints) j.first_channel = ch, ch += static_cast<int>(j.channels.size());
  return s;
}

// A walk heading `heading_deg` (0 = +Z) at 1.2 m/s, body facing the walk, legs swinging.
BvhFile walk(double heading_deg, double fps = 60, int frames = 120, double units = 1.0) {
  BvhFile f;
  f.source = "walk.bvh";
  f.skeleton = humanoid(Mat3::Identity(), units);
  f.motion.frames = frames;
  f.motion.channels = f.skeleton.channel_count();
  f.motion.frame_time = 1.0 / fps;
  f.motion.values.assign(static_cast<std::size_t>(frames) * f.motion.channels, 0.0);
  const double h = heading_deg * std::numbers::pi / 180;
  for (int t = 0; t < frames; ++t) {
    double* v = f.motion.frame(t);
    const double d = 1.2 * t / fps;
    v[0] = units * (3.0 + d * std::sin(h));
    v[1] = units * (0.95 + 0.02 * std::sin(4 * std::numbers::pi * t / fps));
    v[2] = units * (-1.0 + d * std::cos(h));
    v[5] = heading_deg;  // root Yrotation (order Z X Y)
    const double swing = 25 * std::sin(2 * std::numbers::pi * t / fps);
    v[f.skeleton.joints[1].first_channel + 1] = swing;   // LeftUpLeg Xrotation
    v[f.skeleton.joints[4].first_channel + 1] = -swing;  // RightUpLeg Xrotation
  }
  return f;
}

double height_of(const Reference& r) {
  double lo = 1e9, hi = -1e9;
  for (std::size_t j = 0; j < r.joints.size(); ++j) {
    lo = std::min({lo, r.joints[j].y(), r.end_sites[j].y()});
    hi = std::max({hi, r.joints[j].y(), r.end_sites[j].y()});
  }
  return hi - lo;
}

}  // namespace

TEST(Reference, UprightRestPoseIsScaledToHeightOneAndCentred) {
  const Skeleton s = humanoid();
  const Rig r_rig = make_rig(s, nullptr, "rig.bvh");
  const Reference& r = r_rig.reference;
  EXPECT_EQ(r.source, "rest");
  EXPECT_NEAR(r.height, 0.05 + 0.84 + 0.06 + 0.1 + 0.3 + 0.25 + 0.15, 1e-12);
  EXPECT_NEAR(height_of(r), 1.0, 1e-12);
  EXPECT_NEAR(r.joints[0].x(), 0, 1e-12);
  EXPECT_NEAR(r.joints[0].z(), 0, 1e-12);
  double lo = 1e9;
  for (std::size_t j = 0; j < r.joints.size(); ++j) lo = std::min({lo, r.joints[j].y(), r.end_sites[j].y()});
  EXPECT_NEAR(lo, 0, 1e-12);
}

TEST(Reference, UnitsDoNotChangeTheNormalisedPose) {
  const Rig m_rig = make_rig(humanoid(), nullptr, "m.bvh");
  const Reference& m = m_rig.reference;
  const Rig cm_rig = make_rig(humanoid(Mat3::Identity(), 100), nullptr, "cm.bvh");
  const Reference& cm = cm_rig.reference;
  for (std::size_t j = 0; j < m.joints.size(); ++j) EXPECT_TRUE(m.joints[j].isApprox(cm.joints[j], 1e-12) || m.joints[j].norm() < 1e-12);
}

TEST(Reference, RigLyingOnItsSideIsStoodUp) {
  const Rig up_rig = make_rig(humanoid(), nullptr, "up.bvh");
  const Reference& up = up_rig.reference;
  const Mat3 side = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitZ()).toRotationMatrix();
  const Rig r_rig = make_rig(humanoid(side), nullptr, "side.bvh");
  const Reference& r = r_rig.reference;
  EXPECT_EQ(r.source, "rest-reoriented");
  for (std::size_t j = 0; j < up.joints.size(); ++j)
    EXPECT_LT((up.joints[j] - r.joints[j]).norm(), 1e-9) << up.joints[j].transpose() << " vs " << r.joints[j].transpose();
}

TEST(Reference, RigFacingBackwardsIsTurnedToFacePlusZ) {
  const Rig up_rig = make_rig(humanoid(), nullptr, "up.bvh");
  const Reference& up = up_rig.reference;
  const Mat3 back = Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitY()).toRotationMatrix();
  const Rig r_rig = make_rig(humanoid(back), nullptr, "back.bvh");
  const Reference& r = r_rig.reference;
  EXPECT_EQ(r.source, "rest");
  for (std::size_t j = 0; j < up.joints.size(); ++j) EXPECT_LT((up.joints[j] - r.joints[j]).norm(), 1e-9);
}

TEST(Reference, OneJointRigIsRefusedNamingTheFile) {
  Skeleton s;
  s.joints.push_back(joint("only", -1, Vec3::Zero(), true));
  try {
    make_rig(s, nullptr, "one.bvh").reference;
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("one.bvh"), std::string::npos);
  }
}

TEST(Normalise, KnownHeadingsEndUpWalkingPlusZFromTheOrigin) {
  for (double heading : {0.0, 37.0, 90.0, 180.0, -120.0}) {
    ClipOptions o;
    const Clip c = prepare_clip(walk(heading), o);
    ASSERT_EQ(c.frames, 60);  // 120 frames at 60 fps -> 30 fps: every 2nd
    EXPECT_NEAR(c.pos(0, 0).x(), 0, 1e-9);
    EXPECT_NEAR(c.pos(0, 0).z(), 0, 1e-9);
    const Vec3 end = c.pos(c.frames - 1, 0);
    EXPECT_NEAR(end.x(), 0, 1e-6) << heading;
    EXPECT_NEAR(end.z(), 1.2 * 59.0 / 30 / 1.75, 1e-6) << heading;  // metres over the rig's height
    // the body faces the walk, so the root's yaw after the heading step is about zero
    EXPECT_NEAR(c.rot(10, 0).y(), 0, 1e-6) << heading;
    double lo = 1e9;
    for (const auto& p : c.position) lo = std::min(lo, p.y());
    EXPECT_GE(lo, -1e-9);
  }
}

TEST(Normalise, NoHeadingKeepsTheWalkingDirection) {
  ClipOptions o;
  o.heading = false;
  const Clip c = prepare_clip(walk(90), o);
  const Vec3 end = c.pos(c.frames - 1, 0);
  EXPECT_GT(end.x(), 0.5);
  EXPECT_NEAR(end.z(), 0, 1e-6);
}

TEST(Normalise, UnitsDoNotChangeTheCurves) {
  ClipOptions o;
  const Clip m = prepare_clip(walk(30, 60, 120, 1.0), o);
  const Clip cm = prepare_clip(walk(30, 60, 120, 100.0), o);
  ASSERT_EQ(m.position.size(), cm.position.size());
  for (std::size_t i = 0; i < m.position.size(); ++i) EXPECT_LT((m.position[i] - cm.position[i]).norm(), 1e-9);
  for (std::size_t i = 0; i < m.rotation.size(); ++i) EXPECT_LT((m.rotation[i] - cm.rotation[i]).norm(), 1e-9);
}

TEST(Resample, IntegerRatiosDropFrames) {
  const BvhFile f = walk(0, 120, 9);
  const Motion m = resample(f.skeleton, f.motion, 30);
  ASSERT_EQ(m.frames, 3);
  for (int t = 0; t < 3; ++t)
    for (int c = 0; c < m.channels; ++c) EXPECT_EQ(m.frame(t)[c], f.motion.frame(4 * t)[c]);
  EXPECT_NEAR(m.fps(), 30, 1e-12);
}

TEST(Resample, OtherRatiosInterpolatePositionsAndSlerpRotations) {
  BvhFile f = walk(0, 50, 11);
  for (int t = 0; t < 11; ++t) f.motion.frame(t)[5] = 4.0 * t;  // root yaw ramps 4 degrees per frame
  const Motion m = resample(f.skeleton, f.motion, 30);
  ASSERT_EQ(m.frames, 7);  // 0.2 s at 30 fps
  for (int t = 0; t < m.frames; ++t) {
    const double src = t * 50.0 / 30.0;
    EXPECT_NEAR(m.frame(t)[2], -1.0 + 1.2 * src / 50, 1e-9);  // z: linear in time
    EXPECT_NEAR(m.frame(t)[5], 4.0 * src, 1e-9);                // yaw: slerp of a single-axis ramp
  }
}

TEST(Layout, FindsLegsAndSpineWithTheLeftLegFirst) {
  const Skeleton s = humanoid();
  const RigLayout L = find_layout(s);
  EXPECT_EQ(L.hub, 0);
  ASSERT_EQ(L.legs.size(), 2u);
  EXPECT_EQ(s.joints[L.legs[0]].name, "LeftUpLeg");
  EXPECT_EQ(s.joints[L.leg_tips[1]].name, "RightFoot");
  EXPECT_EQ(s.joints[L.spine].name, "Spine");
}

TEST(Subject, CmuNamesGiveTheSubject) {
  EXPECT_EQ(subject_of("/x/cmu-walk/02_01.bvh"), "02");
  EXPECT_EQ(subject_of("131_14.bvh"), "131");
  EXPECT_EQ(subject_of("dataset-1_walk_active_001.bvh"), "dataset-1_walk_active_001");
}
