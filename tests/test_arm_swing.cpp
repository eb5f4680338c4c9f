// The arms' long bones (rig/limbs.hpp) and the arm swing brought to a share of the arm
// (generation/arm_swing.hpp): the hand is the deepest joint of the arm, the elbow and the
// shoulder the joints above it whatever their lengths; a swing asked for is the swing made
// (within 2%), more or less than solved, within the gain's limits, and nothing but the
// shoulders and elbows turns. On procedural rigs posed by their own motion, and on CMU's rig,
// whose clavicle is as long as its forearm, and 3dsMax's.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "generation/arm_swing.hpp"
#include "rig/bvh.hpp"
#include "rig/kinematics.hpp"
#include "rig/limbs.hpp"
#include "rig_edit.hpp"
#include "synthesis/synth.hpp"
#include "test_support.hpp"

using namespace anyrig;
using anyrig::testing::data_dir;

namespace {

// One gait cycle's local rotations of a procedural walk (its first `frames` frames).
std::vector<std::vector<Mat3>> cycle_locals(const Skeleton& s, const Motion& m, int frames) {
  std::vector<std::vector<Mat3>> out;
  for (int f = 0; f < frames && f < m.frames; ++f) out.push_back(forward_kinematics(s, m.frame(f)).local);
  return out;
}

// The swing of arm a as a share of its length.
double share(const Rig& rig, const std::vector<std::vector<Mat3>>& locals, int a) {
  return solved_arm_swing(rig, locals, a) / arm_length(rig, a);
}

}  // namespace

TEST(ArmBones, TheHandIsTheArmsDeepestJointWithTheElbowAndShoulderAboveIt) {
  for (int index = 0; index < 6; ++index) {
    const SynthClip sc = synth_clip(7, index, 1.0);
    const Rig rig = make_rig(sc.bvh.skeleton, &sc.bvh.motion, "synth", ReferenceMode::canonical);
    const RigLayout& L = rig.layout;
    ASSERT_EQ(L.arm_tips.size(), 2u) << sc.name;
    for (int a = 0; a < 2; ++a) {
      const LimbBones b = arm_bones(rig, a);
      ASSERT_TRUE(b.found()) << sc.name << " arm " << a;
      for (int j : {b.root, b.middle, b.end}) EXPECT_EQ(L.roles[j].role, BodyRole::arm) << sc.name;
      // nothing below the hand on the way to the tip is an arm joint
      for (int j = L.arm_tips[a]; j != b.end; j = L.body_parent(rig.skeleton, j)) {
        ASSERT_GE(j, 0);
        EXPECT_NE(L.roles[j].role, BodyRole::arm) << sc.name << " " << rig.skeleton.joints[j].name;
      }
      EXPECT_EQ(L.body_parent(rig.skeleton, b.end), b.middle) << sc.name;
      EXPECT_EQ(L.body_parent(rig.skeleton, b.middle), b.root) << sc.name;
      const std::vector<Vec3>& at = rig.reference.joints;
      const double upper = (at[b.middle] - at[b.root]).norm(), fore = (at[b.end] - at[b.middle]).norm();
      EXPECT_GT(upper, 0.05) << sc.name;  // heights
      EXPECT_GT(fore, 0.05) << sc.name;
      EXPECT_GE(arm_length(rig, a), upper + fore - 1e-12) << sc.name;
      EXPECT_LT(arm_length(rig, a), 0.6) << sc.name;
    }
  }
  // no roles, no arm: not found, length 0
  const SynthClip sc = synth_clip(7, 0, 1.0);
  const Rig rig = make_rig(sc.bvh.skeleton, &sc.bvh.motion, "synth", ReferenceMode::canonical);
  EXPECT_FALSE(arm_bones(rig, 2).found());
  EXPECT_EQ(arm_length(rig, -1), 0.0);
}

// CMU's clavicle (LeftShoulder to LeftArm, 0.140 heights) is longer than its forearm (0.138):
// the two longest consecutive bones would be the clavicle and the upper arm.
TEST(ArmBones, ByRolesNotLengthsOnCmusAnd3dsMaxsRigs) {
  const std::filesystem::path file = data_dir() / "cmu-walk" / "07_01.bvh";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "no real data at " << file << " (set ANYRIG_DATA)";
  BvhFile bvh = read_bvh(file);
  const Rig rig = make_rig(bvh.skeleton, &bvh.motion, bvh.source, ReferenceMode::canonical);
  const Skeleton& s = rig.skeleton;
  const LimbBones b = arm_bones(rig, 0);
  ASSERT_TRUE(b.found());
  EXPECT_EQ(s.joints[b.root].name, "LeftArm");
  EXPECT_EQ(s.joints[b.middle].name, "LeftForeArm");
  EXPECT_EQ(s.joints[b.end].name, "LeftHand");
  EXPECT_EQ(s.joints[long_bones(rig, rig.layout.arms[0], rig.layout.arm_tips[0]).root].name, "LeftShoulder");
  // a twist segment cut into one upper arm only: still two arms (the mirror search merges
  // bones along one line; it had found one arm and taken the other for the head, the height
  // 27.0 CMU units against 24.3), the same height, the same arm
  anyrig::testing::cut_bone(bvh, "LeftForeArm", "LeftArmTwist", 0.5);
  const Rig one = make_rig(bvh.skeleton, &bvh.motion, bvh.source, ReferenceMode::canonical);
  ASSERT_EQ(one.layout.arms.size(), 2u);
  ASSERT_GE(one.layout.head, 0);
  EXPECT_EQ(one.skeleton.joints[one.layout.head].name, "Head");
  EXPECT_EQ(one.layout.roles[one.skeleton.find("LeftArmTwist")].role, BodyRole::segment);
  EXPECT_NEAR(one.reference.height, rig.reference.height, 1e-9 * rig.reference.height);
  EXPECT_NEAR(arm_length(one, 0), arm_length(rig, 0), 1e-9);
  EXPECT_NEAR(arm_length(one, 1), arm_length(rig, 1), 1e-9);
  // the same with one thigh cut: still two legs, the same hub and height
  BvhFile thigh = read_bvh(file);
  anyrig::testing::cut_bone(thigh, "LeftLeg", "LeftUpLegTwist", 0.5);
  const Rig legs = make_rig(thigh.skeleton, &thigh.motion, thigh.source, ReferenceMode::canonical);
  ASSERT_EQ(legs.layout.legs.size(), 2u);
  EXPECT_EQ(legs.skeleton.joints[legs.layout.hub].name, "Hips");
  EXPECT_EQ(legs.layout.roles[legs.skeleton.find("LeftUpLegTwist")].role, BodyRole::segment);
  EXPECT_NEAR(legs.reference.height, rig.reference.height, 1e-9 * rig.reference.height);
  // and in both (Rigify's .001 bones): looked through, the same arm, the same length
  anyrig::testing::cut_bone(bvh, "RightForeArm", "RightArmTwist", 0.5);
  const Rig cut = make_rig(bvh.skeleton, &bvh.motion, bvh.source, ReferenceMode::canonical);
  const LimbBones c = arm_bones(cut, 0);
  ASSERT_TRUE(c.found());
  EXPECT_EQ(cut.skeleton.joints[c.root].name, "LeftArm");
  EXPECT_EQ(cut.skeleton.joints[c.middle].name, "LeftForeArm");
  EXPECT_EQ(cut.skeleton.joints[c.end].name, "LeftHand");
  EXPECT_NEAR(arm_length(cut, 0), arm_length(rig, 0), 1e-9);
  // 3dsMax's Biped names, a zero-length "lhand" under the wrist: the wrist is the hand on both
  // sides (the lengths alone pick the collar on the left and the wrist on the right)
  const std::filesystem::path max = data_dir() / "other-rigs" / "cmu-3dsmax-friendly" / "131_01.bvh";
  const BvhFile m = read_bvh(max);
  const Rig biped = make_rig(m.skeleton, &m.motion, m.source, ReferenceMode::canonical);
  for (int a = 0; a < 2; ++a) {
    const LimbBones d = arm_bones(biped, a);
    ASSERT_TRUE(d.found());
    const std::string side = a == 0 ? "Left" : "Right";
    EXPECT_EQ(biped.skeleton.joints[d.root].name, side + "Shoulder");
    EXPECT_EQ(biped.skeleton.joints[d.middle].name, side + "Elbow");
    EXPECT_EQ(biped.skeleton.joints[d.end].name, side + "Wrist");
  }
}

// CMU subject 05's forearm is short (LeftForeArm to LeftHand 2.44 units, against a 3.45
// clavicle and a 5.42 upper arm): the clavicle and the upper arm are longest together by 13%,
// and the body map had taken the elbow for the wrist and the hand for a finger (so the arm
// swing was measured at the wrong joint, and the model's clusters mixed wrists with hands).
// The last pair within 15% of the longest ends the limb: the hand again, on 05_01 and on
// 07_01 with its forearms shortened to 05's proportion; the legs as before. long_bone_ends()
// names the joints the two long bones end at (elbow, wrist, knee, ankle) and no other.
TEST(ArmBones, AShortForearmStillEndsAtTheHand) {
  const std::filesystem::path dir = data_dir() / "cmu-walk";
  if (!std::filesystem::exists(dir / "05_01.bvh")) GTEST_SKIP() << "no real data at " << dir << " (set ANYRIG_DATA)";
  BvhFile short_arms = read_bvh(dir / "07_01.bvh");
  for (const char* hand : {"LeftHand", "RightHand"}) {
    const int j = short_arms.skeleton.find(hand);
    ASSERT_GE(j, 0);
    short_arms.skeleton.joints[j].offset *= 2.44373 / 3.35751;
  }
  for (BvhFile b : {read_bvh(dir / "05_01.bvh"), short_arms}) {
    const Rig rig = make_rig(b.skeleton, &b.motion, b.source, ReferenceMode::canonical);
    const Skeleton& s = rig.skeleton;
    const std::vector<LongBone> ends = long_bone_ends(rig);
    ASSERT_EQ(ends.size(), static_cast<std::size_t>(s.size()));
    for (int a = 0; a < 2; ++a) {
      const std::string side = a == 0 ? "Left" : "Right";
      EXPECT_EQ(rig.layout.roles[s.find(side + "Hand")].role, BodyRole::arm) << b.source;
      EXPECT_EQ(rig.layout.roles[s.find(side + "FingerBase")].role, BodyRole::finger) << b.source;
      const LimbBones arm = arm_bones(rig, a);
      ASSERT_TRUE(arm.found()) << b.source;
      EXPECT_EQ(s.joints[arm.end].name, side + "Hand") << b.source;
      EXPECT_EQ(s.joints[arm.middle].name, side + "ForeArm") << b.source;
      const LimbBones leg = long_bones(rig, rig.layout.legs[a], rig.layout.leg_tips[a]);
      ASSERT_TRUE(leg.found()) << b.source;
      EXPECT_EQ(s.joints[leg.middle].name, side + "Leg") << b.source;
      EXPECT_EQ(s.joints[leg.end].name, side + "Foot") << b.source;
      EXPECT_EQ(ends[s.find(side + "ForeArm")], LongBone::upper) << b.source;
      EXPECT_EQ(ends[s.find(side + "Hand")], LongBone::lower) << b.source;
      EXPECT_EQ(ends[s.find(side + "Leg")], LongBone::upper) << b.source;
      EXPECT_EQ(ends[s.find(side + "Foot")], LongBone::lower) << b.source;
    }
    int named = 0;
    for (LongBone e : ends) named += e != LongBone::none;
    EXPECT_EQ(named, 8) << b.source;
  }
}

TEST(SwingArms, TheSwingAskedForIsTheSwingMadeAndOnlyShouldersAndElbowsTurn) {
  for (int index = 0; index < 4; ++index) {
    const SynthClip sc = synth_clip(11, index, 2.0);
    const Rig rig = make_rig(sc.bvh.skeleton, &sc.bvh.motion, "synth", ReferenceMode::canonical);
    const Skeleton& s = rig.skeleton;
    const int frames = static_cast<int>(std::lround(1.0 / sc.info.cadence_hz / sc.bvh.motion.frame_time));
    const std::vector<std::vector<Mat3>> solved = cycle_locals(s, sc.bvh.motion, frames);
    ASSERT_GT(solved.size(), 10u);
    for (double k : {1.4, 0.7}) {
      const double before = 0.5 * (share(rig, solved, 0) + share(rig, solved, 1));
      ASSERT_GT(before, 0.01) << sc.name;
      std::vector<std::vector<Mat3>> swung = solved;
      swing_arms(rig, k * before, swung);
      for (int a = 0; a < 2; ++a)
        EXPECT_NEAR(share(rig, swung, a), k * before, 0.02 * k * before) << sc.name << " arm " << a << " x" << k;
      std::vector<bool> turned(s.size(), false);
      for (int a = 0; a < 2; ++a) turned[arm_bones(rig, a).root] = turned[arm_bones(rig, a).middle] = true;
      double moved = 0, kept = 0;
      for (std::size_t f = 0; f < solved.size(); ++f)
        for (int j = 0; j < s.size(); ++j) {
          const double d = (swung[f][j] - solved[f][j]).norm();
          (turned[j] ? moved : kept) = std::max(turned[j] ? moved : kept, d);
        }
      EXPECT_EQ(kept, 0.0) << sc.name;
      EXPECT_GT(moved, 1e-3) << sc.name;
    }
    // a swing far beyond the solved one: the gain stops at kMaxArmGain
    std::vector<std::vector<Mat3>> far = solved;
    const double before = share(rig, solved, 0);
    swing_arms(rig, 10 * before, far);
    EXPECT_GT(share(rig, far, 0), 1.5 * before) << sc.name;
    EXPECT_LT(share(rig, far, 0), 2.5 * before) << sc.name;
    // no swing asked for: as solved
    std::vector<std::vector<Mat3>> same = solved;
    swing_arms(rig, 0, same);
    for (std::size_t f = 0; f < solved.size(); ++f)
      for (int j = 0; j < s.size(); ++j) EXPECT_EQ(same[f][j], solved[f][j]);
  }
}
