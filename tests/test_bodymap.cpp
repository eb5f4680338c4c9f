// The body map (rig/body.hpp, docs/BODYMAP.md): every joint's role and why, the overrides of
// `--map FILE.json`, and extras that change nothing: a walk generated for a CMU rig with a
// tail, a prop, wings, helpers or twist bones added moves the body joints by under 0.5 cm
// from the same rig's walk without them. The walks come from a model trained on the CMU walks
// of every subject but 07, generated for 07_01's rig (held out); those tests are skipped
// where the real data is absent.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "compute/compute.hpp"
#include "core/error.hpp"
#include "core/fileio.hpp"
#include "generation/generate.hpp"
#include "learning/features.hpp"
#include "learning/train.hpp"
#include "motion/clip.hpp"
#include "rig/bvh.hpp"
#include "rig/kinematics.hpp"
#include "rig/rig.hpp"
#include "held_out.hpp"
#include "rig_edit.hpp"
#include "test_support.hpp"

using namespace anyrig;
using anyrig::testing::data_dir;
namespace fs = std::filesystem;
namespace edit = anyrig::testing;

namespace {

// A small humanoid: hips, two 3-bone legs, a spine of two, a neck and head, two 3-bone arms.
const char* kHumanoid = R"(HIERARCHY
ROOT Hips
{
 OFFSET 0 100 0
 CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
 JOINT LeftUpLeg
 {
  OFFSET 10 0 0
  CHANNELS 3 Zrotation Xrotation Yrotation
  JOINT LeftLeg
  {
   OFFSET 0 -45 0
   CHANNELS 3 Zrotation Xrotation Yrotation
   JOINT LeftFoot
   {
    OFFSET 0 -45 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
     OFFSET 0 -5 12
    }
   }
  }
 }
 JOINT RightUpLeg
 {
  OFFSET -10 0 0
  CHANNELS 3 Zrotation Xrotation Yrotation
  JOINT RightLeg
  {
   OFFSET 0 -45 0
   CHANNELS 3 Zrotation Xrotation Yrotation
   JOINT RightFoot
   {
    OFFSET 0 -45 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
     OFFSET 0 -5 12
    }
   }
  }
 }
 JOINT Spine
 {
  OFFSET 0 10 0
  CHANNELS 3 Zrotation Xrotation Yrotation
  JOINT Chest
  {
   OFFSET 0 25 0
   CHANNELS 3 Zrotation Xrotation Yrotation
   JOINT Neck
   {
    OFFSET 0 20 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Head
    {
     OFFSET 0 10 0
     CHANNELS 3 Zrotation Xrotation Yrotation
     End Site
     {
      OFFSET 0 15 0
     }
    }
   }
   JOINT LeftArm
   {
    OFFSET 15 15 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT LeftForeArm
    {
     OFFSET 28 0 0
     CHANNELS 3 Zrotation Xrotation Yrotation
     JOINT LeftHand
     {
      OFFSET 25 0 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
       OFFSET 8 0 0
      }
     }
    }
   }
   JOINT RightArm
   {
    OFFSET -15 15 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT RightForeArm
    {
     OFFSET -28 0 0
     CHANNELS 3 Zrotation Xrotation Yrotation
     JOINT RightHand
     {
      OFFSET -25 0 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
       OFFSET -8 0 0
      }
     }
    }
   }
  }
 }
}
MOTION
Frames: 2
Frame Time: 0.0333333
)";

BvhFile humanoid() {
  std::string text = kHumanoid;
  for (int f = 0; f < 2; ++f) {
    for (int c = 0; c < 6 + 3 * 16; ++c) text += (c == 1 ? "100" : "0") + std::string(" ");
    text += "\n";
  }
  return parse_bvh(text, "humanoid.bvh");
}

BodyRole role_of(const Rig& rig, const std::string& name) { return rig.layout.roles.at(rig.skeleton.find(name)).role; }

}  // namespace

TEST(BodyMap, EveryJointOfAHumanoidHasItsRoleSideAndReason) {
  const BvhFile b = humanoid();
  const Rig rig = make_rig(b.skeleton, &b.motion, b.source);
  ASSERT_EQ(rig.layout.roles.size(), static_cast<std::size_t>(rig.size()));
  EXPECT_EQ(role_of(rig, "Hips"), BodyRole::hub);
  EXPECT_EQ(role_of(rig, "LeftFoot"), BodyRole::leg);
  EXPECT_EQ(role_of(rig, "Chest"), BodyRole::spine);
  EXPECT_EQ(role_of(rig, "Head"), BodyRole::head);
  EXPECT_EQ(role_of(rig, "RightHand"), BodyRole::arm);
  EXPECT_EQ(rig.layout.roles[rig.skeleton.find("LeftLeg")].side, 1);
  EXPECT_EQ(rig.layout.roles[rig.skeleton.find("RightForeArm")].side, -1);
  for (const JointRole& r : rig.layout.roles) EXPECT_FALSE(r.reason.empty());
  EXPECT_EQ(rig.layout.missing(), "");
}

TEST(BodyMap, InLineCutsNamedAfterTheirBoneAreSegmentsLookedThrough) {
  const BvhFile plain_file = humanoid();
  BvhFile b = plain_file;
  for (const std::string side : {"Left", "Right"}) {  // both sides: the limbs stay mirror images
    edit::cut_bone(b, side + "ForeArm", side + "Arm.001");         // Rigify: named after the bone it continues
    edit::cut_bone(b, side + "Leg", side + "UpLeg02", 0.3);        // MakeHuman-style numbering
    edit::cut_bone(b, side + "Hand", side + "ForeArmTwist");       // Daz-style: a twist word, in line
  }
  const Rig rig = make_rig(b.skeleton, &b.motion, b.source);
  const Rig plain = make_rig(plain_file.skeleton, &plain_file.motion, plain_file.source);
  const Skeleton& s = rig.skeleton;
  for (const char* name : {"LeftArm.001", "RightUpLeg02", "LeftForeArmTwist"}) {
    const int j = s.find(name);
    EXPECT_EQ(role_of(rig, name), BodyRole::segment) << name << ": " << rig.layout.roles[j].reason;
    EXPECT_FALSE(rig.layout.body(j));
    EXPECT_TRUE(rig.layout.posed(j));
  }
  EXPECT_NE(rig.layout.roles[s.find("LeftArm.001")].reason.find("a cut in the arm bone from 'LeftArm'"),
            std::string::npos);
  EXPECT_EQ(rig.layout.body_parent(s, s.find("LeftForeArm")), s.find("LeftArm"));
  EXPECT_EQ(rig.layout.body_parent(s, s.find("LeftHand")), s.find("LeftForeArm"));
  EXPECT_EQ(rig.layout.segments_above(s, s.find("LeftHand")), 2);
  EXPECT_EQ(body_children(s, rig.layout, s.find("LeftArm")), 1);
  // the body is the plain rig's: the same limbs, height and features, joint by joint
  auto name = [](const Rig& r, int j) { return r.skeleton.joints[j].name; };
  for (int l = 0; l < 2; ++l) {
    EXPECT_EQ(name(rig, rig.layout.arm_tips[l]), name(plain, plain.layout.arm_tips[l]));
    EXPECT_EQ(name(rig, rig.layout.leg_tips[l]), name(plain, plain.layout.leg_tips[l]));
  }
  EXPECT_NEAR(rig.reference.height, plain.reference.height, 1e-9);
  for (int j = 0; j < plain.size(); ++j)
    EXPECT_EQ(role_of(rig, plain.skeleton.joints[j].name), plain.layout.roles[j].role) << plain.skeleton.joints[j].name;
  const FeatureSet all = FeatureSet::parse("all");
  for (ReferenceMode mode : {ReferenceMode::paper, ReferenceMode::canonical}) {
    const Rig r = make_rig(b.skeleton, &b.motion, b.source, mode);
    const Rig p = make_rig(plain_file.skeleton, &plain_file.motion, plain_file.source, mode);
    const RowMatrix f = rig_features(r, all), g = rig_features(p, all);
    for (int j = 0; j < p.size(); ++j)
      EXPECT_LT((f.row(s.find(p.skeleton.joints[j].name)) - g.row(j)).norm(), 1e-9) << p.skeleton.joints[j].name;
  }
}

TEST(BodyMap, AMapFileNamesASegmentTheNamesDoNotTell) {
  const BvhFile plain_file = humanoid();
  BvhFile b = plain_file;
  for (const std::string side : {"Left", "Right"}) edit::cut_bone(b, side + "Leg", side + "MidThigh");
  const Rig found = make_rig(b.skeleton, &b.motion, b.source);
  EXPECT_NE(role_of(found, "LeftMidThigh"), BodyRole::segment);  // its name is not its bone's
  RoleOverrides o;
  o.source = "map.json";
  o.roles = {{"LeftMidThigh", BodyRole::segment}, {"RightMidThigh", BodyRole::segment}};
  const Rig rig = make_rig(b.skeleton, &b.motion, b.source, ReferenceMode::paper, &o);
  const Rig plain = make_rig(plain_file.skeleton, &plain_file.motion, plain_file.source);
  EXPECT_EQ(role_of(rig, "LeftMidThigh"), BodyRole::segment);
  EXPECT_EQ(rig.layout.body_parent(rig.skeleton, rig.skeleton.find("RightLeg")), rig.skeleton.find("RightUpLeg"));
  const RowMatrix f = rig_features(rig, FeatureSet::parse("all")), g = rig_features(plain, FeatureSet::parse("all"));
  for (int j = 0; j < plain.size(); ++j)
    EXPECT_LT((f.row(rig.skeleton.find(plain.skeleton.joints[j].name)) - g.row(j)).norm(), 1e-9)
        << plain.skeleton.joints[j].name;
}

TEST(BodyMap, OneNameEverywhereOrABentCutMakesNoSegment) {
  // Blender's default names: every bone "Bone", "Bone.001", ...; the T-pose arm is straight, but a
  // limb left with fewer than three joints of its own is no limb of segments
  BvhFile b = humanoid();
  for (std::size_t j = 1; j < b.skeleton.joints.size(); ++j) {
    const std::string n = std::to_string(j);
    b.skeleton.joints[j].name = "Bone." + std::string(3 - std::min<std::size_t>(3, n.size()), '0') + n;
  }
  const Rig rig = make_rig(b.skeleton, &b.motion, b.source);
  for (const JointRole& r : rig.layout.roles) EXPECT_NE(r.role, BodyRole::segment) << r.reason;
  // a joint named after its parent but where the limb bends is a joint of its own
  BvhFile k = humanoid();
  edit::cut_bone(k, "LeftLeg", "LeftUpLeg.001");
  k.skeleton.joints[k.skeleton.find("LeftLeg")].offset = Vec3(0, -15, 15);  // 45 degrees off the line
  const Rig bent = make_rig(k.skeleton, &k.motion, k.source);
  EXPECT_NE(role_of(bent, "LeftUpLeg.001"), BodyRole::segment);
}

TEST(BodyMap, ExtrasFoundByTopologyAndNameAndTheirSubtreesTakeNoPart) {
  BvhFile b = humanoid();
  edit::add_chain(b, "Hips", "Tail", 6, Vec3(0, -2, -8));
  edit::add_chain(b, "Hips", "Locator", 1, Vec3(0, -50, 0), 0);         // no channels
  edit::add_chain(b, "Hips", "Marker", 1, Vec3(5, -90, 5), 6);          // a branch of the hub: no leg, no spine
  edit::add_chain(b, "LeftArm", "Bone", 1, Vec3(14, 0, 0));             // side branch above the hand
  edit::add_chain(b, "RightHand", "Sword", 3, Vec3(0, -30, 0));         // a prop deeper than the fingers
  edit::add_chain(b, "Chest", "LeftWing", 4, Vec3(10, 5, -5));
  edit::add_chain(b, "Chest", "RightWing", 4, Vec3(-10, 5, -5));
  const Rig rig = make_rig(b.skeleton, &b.motion, b.source);
  const Rig plain = make_rig(humanoid().skeleton, nullptr, "plain.bvh");
  for (const char* name : {"Tail1", "Tail6", "Locator1", "Marker1", "Bone1", "Sword3", "LeftWing1", "RightWing4"})
    EXPECT_EQ(role_of(rig, name), BodyRole::extra) << name << ": " << rig.layout.roles[rig.skeleton.find(name)].reason;
  // the body found is the one without them
  auto name = [](const Rig& r, int j) { return r.skeleton.joints[j].name; };
  EXPECT_EQ(name(rig, rig.layout.head), "Head");
  EXPECT_EQ(name(rig, rig.layout.arm_tips[1]), "RightHand");
  EXPECT_EQ(name(rig, rig.layout.leg_tips[0]), "LeftFoot");
  EXPECT_DOUBLE_EQ(rig.reference.height, plain.reference.height);
  EXPECT_EQ(rig.layout.roles[rig.skeleton.find("Tail1")].reason, "name 'tail'");
  EXPECT_EQ(rig.layout.roles[rig.skeleton.find("Locator1")].reason, "no channels");
  EXPECT_NE(rig.layout.roles[rig.skeleton.find("Marker1")].reason.find("hub"), std::string::npos);
}

// A bone added to one side of a named mirror (an unnamed prop under the right hand, deeper than
// the fingers) is an extra: without the rule the right arm was unlike the left and the search
// took it for the head. Children left over on both sides (3dsMax's lhand and rhand, names that
// tell no side) stay in the body.
TEST(BodyMap, AnUnnamedBoneOnOneSideOfANamedMirrorIsAnExtra) {
  auto with_fingers = [] {
    BvhFile b = humanoid();
    for (const char* side : {"Left", "Right"}) {
      const std::string hand = std::string(side) + "Hand";
      edit::add_chain(b, hand, std::string(side) + "Index", 3, Vec3(side[0] == 'L' ? 3 : -3, -1, 0));
      edit::add_chain(b, hand, std::string(side) + "Thumb", 2, Vec3(side[0] == 'L' ? 2 : -2, -1, 2));
      edit::add_chain(b, hand, std::string(side) + "Pinky", 3, Vec3(side[0] == 'L' ? 3 : -3, -1, -2));
    }
    return b;
  };
  const Rig plain = make_rig(with_fingers().skeleton, nullptr, "plain.bvh");
  BvhFile b = with_fingers();
  edit::add_chain(b, "RightHand", "Object", 5, Vec3(0, -6, 0));
  const Rig rig = make_rig(b.skeleton, nullptr, "prop.bvh");
  for (const char* name : {"Object1", "Object5"}) EXPECT_EQ(role_of(rig, name), BodyRole::extra) << name;
  EXPECT_NE(rig.layout.roles[rig.skeleton.find("Object1")].reason.find("no counterpart under 'LeftHand'"), std::string::npos)
      << rig.layout.roles[rig.skeleton.find("Object1")].reason;
  auto name = [](const Rig& r, int j) { return r.skeleton.joints[j].name; };
  EXPECT_EQ(name(rig, rig.layout.head), "Head");
  ASSERT_EQ(rig.layout.arm_tips.size(), 2u);
  EXPECT_EQ(name(rig, rig.layout.arm_tips[1]), name(plain, plain.layout.arm_tips[1]));
  EXPECT_EQ(role_of(rig, "RightIndex3"), BodyRole::finger);
  EXPECT_DOUBLE_EQ(rig.reference.height, plain.reference.height);
  // leftovers on both sides: no extra
  BvhFile both = with_fingers();
  edit::add_chain(both, "LeftHand", "lhand", 2, Vec3(0, -3, 0));
  edit::add_chain(both, "RightHand", "rhand", 2, Vec3(0, -3, 0));
  const Rig r2 = make_rig(both.skeleton, nullptr, "both.bvh");
  for (const char* n : {"lhand1", "rhand2"}) EXPECT_NE(role_of(r2, n), BodyRole::extra) << n;
}

TEST(BodyMap, AnEndSiteBeyondAnEndJointCountsInNoHeight) {
  const double plain = make_rig(humanoid().skeleton, nullptr, "plain.bvh").reference.height;
  BvhFile b = humanoid();
  edit::add_chain(b, "Head", "HeadTop_End", 1, Vec3(0, 15, 0));  // where the head's End Site was
  b.skeleton.joints[b.skeleton.find("HeadTop_End1")].name = "HeadTop_End";
  b.skeleton.joints[b.skeleton.find("HeadTop_End")].end_site = Vec3(0, 23, 0);  // Blender's bone tail
  const Rig rig = make_rig(b.skeleton, nullptr, "b.bvh");
  EXPECT_DOUBLE_EQ(rig.reference.height, plain);  // the head top, not its End Site
  EXPECT_FALSE(rig.layout.roles[rig.skeleton.find("HeadTop_End")].end_site_counts);
  EXPECT_TRUE(rig.layout.marks_end(rig.skeleton.find("HeadTop_End")));
}

// A leaf named ..._End or ...Nub marks the end of its parent's bone, with an End Site (a BVH
// file) or without one (a glTF node); a joint so named with a child, or a leaf named otherwise,
// does not.
TEST(BodyMap, AnEndJointMarksTheEndOfItsParentsBone) {
  BvhFile b = humanoid();
  edit::add_chain(b, "Head", "HeadTop_End", 1, Vec3(0, 15, 0));
  b.skeleton.joints[b.skeleton.find("HeadTop_End1")].name = "HeadTop_End";
  b.skeleton.joints[b.skeleton.find("HeadTop_End")].has_end_site = false;
  edit::add_chain(b, "LeftHand", "LeftHandNub", 1, Vec3(0, -3, 0));
  edit::add_chain(b, "RightHand", "RightHand_end_bone", 2, Vec3(0, -3, 0));
  const Rig rig = make_rig(b.skeleton, nullptr, "b.bvh");
  auto marks = [&](const std::string& n) {
    const int j = rig.skeleton.find(n);
    EXPECT_GE(j, 0) << n;
    return j >= 0 && rig.layout.marks_end(j);
  };
  EXPECT_TRUE(marks("HeadTop_End"));
  EXPECT_TRUE(marks("LeftHandNub1"));
  EXPECT_FALSE(marks("RightHand_end_bone1"));  // a child below it
  EXPECT_FALSE(marks("RightHand_end_bone2"));  // ends in "bone2"
  EXPECT_FALSE(marks("Head"));
}

TEST(BodyMap, OverridesSetRolesByNameAndRebuildTheLayout) {
  BvhFile b = humanoid();
  edit::add_chain(b, "Chest", "Antenna", 3, Vec3(0, 20, 0));
  RoleOverrides o;
  o.source = "map.json";
  o.roles["Antenna1"] = BodyRole::extra;
  const Rig rig = make_rig(b.skeleton, nullptr, "a.bvh", ReferenceMode::canonical, &o);
  EXPECT_EQ(role_of(rig, "Antenna3"), BodyRole::extra);
  EXPECT_EQ(rig.skeleton.joints[rig.layout.head].name, "Head");
  // a leg whose names read as an IK helper's: no legs, until the map says they are one
  BvhFile c = humanoid();
  for (const char* j : {"LeftUpLeg", "LeftLeg", "LeftFoot"}) c.skeleton.joints[c.skeleton.find(j)].name += "_IK";
  EXPECT_EQ(make_rig(c.skeleton, nullptr, "c.bvh").layout.roles[c.skeleton.find("LeftLeg_IK")].role, BodyRole::extra);
  RoleOverrides f;
  f.source = "map.json";
  for (const char* j : {"LeftUpLeg_IK", "LeftLeg_IK", "LeftFoot_IK"}) f.roles[j] = BodyRole::leg;
  const Rig r2 = make_rig(c.skeleton, nullptr, "c.bvh", ReferenceMode::canonical, &f);
  EXPECT_EQ(r2.layout.missing(), "");
  EXPECT_EQ(r2.skeleton.joints[r2.layout.leg_tips[0]].name, "LeftFoot_IK");
  // a role the search did not give: the layout is rebuilt from the roles
  f.roles["Neck"] = BodyRole::spine;
  const Rig r3 = make_rig(c.skeleton, nullptr, "c.bvh", ReferenceMode::canonical, &f);
  EXPECT_EQ(r3.layout.roles[r3.skeleton.find("Neck")].reason, "set by --map");
  EXPECT_EQ(r3.skeleton.joints[r3.layout.legs[0]].name, "LeftUpLeg_IK");
  EXPECT_EQ(r3.skeleton.joints[r3.layout.leg_tips[1]].name, "RightFoot");
  EXPECT_EQ(r3.skeleton.joints[r3.layout.arm_tips[0]].name, "LeftHand");
  EXPECT_EQ(r3.skeleton.joints[r3.layout.head].name, "Head");
  EXPECT_EQ(r3.layout.hub, r2.layout.hub);
  EXPECT_EQ(r3.layout.spine, r2.layout.spine);
  RoleOverrides bad;
  bad.source = "bad.json";
  bad.roles["Nope"] = BodyRole::leg;
  try {
    make_rig(c.skeleton, nullptr, "c.bvh", ReferenceMode::canonical, &bad);
    FAIL() << "a joint the rig does not have";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Nope"), std::string::npos) << e.what();
  }
}

TEST(BodyMap, ReadsAMapFileAndRefusesABadOneNamingIt) {
  const fs::path d = anyrig::testing::temp_dir("bodymap");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(d / name) << text;
    return (d / name).string();
  };
  const RoleOverrides o = read_role_overrides(write("ok.json", R"({"roles": {"Tail1": "extra", "LeftUpLeg": "leg"}})"));
  EXPECT_EQ(o.roles.at("Tail1"), BodyRole::extra);
  EXPECT_EQ(o.roles.at("LeftUpLeg"), BodyRole::leg);
  for (const std::string& text : {std::string("{\"roles\": {\"Tail1\": \"wing\"}}"), std::string("[1, 2]"),
                                  std::string("{\"roles\": "), std::string("{\"roles\": {\"A\": 3}}")}) {
    const std::string p = write("bad.json", text);
    try {
      read_role_overrides(p);
      FAIL() << text;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(p, 0), 0u) << e.what();
    }
  }
  EXPECT_THROW(read_role_overrides((d / "absent.json").string()), InputError);
}

TEST(BodyMap, AChainWithoutLegsSaysWhatIsMissing) {
  BvhFile b = humanoid();
  for (const char* j : {"LeftUpLeg", "RightUpLeg", "LeftArm", "RightArm"}) edit::remove_subtree(b, j);
  const Rig rig = make_rig(b.skeleton, nullptr, "a.bvh");  // Hips, Spine, Chest, Neck, Head
  EXPECT_NE(rig.layout.missing().find("no pair of legs"), std::string::npos);
}

TEST(RigEdit, EditsKeepTheBodyMovingAsBefore) {
  BvhFile b = humanoid();
  b.motion.frame(1)[6] = 30;  // LeftUpLeg swings on frame 1
  BvhFile e = b;
  edit::add_chain(e, "Hips", "Tail", 3, Vec3(0, 0, -5), 6);
  edit::add_chain(e, "LeftHand", "Prop", 2, Vec3(3, 0, 0), 0);
  edit::rename_with_prefix(e, "mixamorig:");
  edit::set_channels(e, 6);
  edit::remove_subtree(e, "mixamorig:RightArm");
  EXPECT_EQ(e.skeleton.joints[e.skeleton.find("mixamorig:LeftUpLeg")].channels.size(), 6u);
  EXPECT_EQ(e.motion.channels, e.skeleton.channel_count());
  const BvhFile again = parse_bvh(format_bvh(e.skeleton, e.motion), "again.bvh");  // a BVH file still
  ASSERT_EQ(again.skeleton.size(), e.skeleton.size());
  for (int f = 0; f < 2; ++f) {
    const Pose p0 = forward_kinematics(b.skeleton, b.motion.frame(f));
    const Pose p1 = forward_kinematics(again.skeleton, again.motion.frame(f));
    for (int j = 0; j < b.skeleton.size(); ++j) {
      const int k = again.skeleton.find("mixamorig:" + b.skeleton.joints[j].name);
      if (k < 0) continue;
      EXPECT_LT((p0.position[j] - p1.position[k]).norm(), 1e-9) << b.skeleton.joints[j].name;
    }
  }
  EXPECT_LT(again.skeleton.find("mixamorig:RightHand"), 0);
}

// ---------------------------------------------------------------------------------------------
// Extras change nothing, on the real CMU walks

namespace {

class CmuExtras : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (const edit::HeldOutCmu* held = edit::cmu_without_07()) model_ = &held->model, rig_ = &held->clip;
  }
  void SetUp() override {
    if (!model_) GTEST_SKIP() << "no real data at " << (data_dir() / "cmu-walk") << " (set ANYRIG_DATA)";
  }

  // The world positions of every joint over one generated cycle (frames x joints, rig units).
  struct Walk {
    Skeleton skeleton;
    std::vector<Pose> poses;
    double height = 0;
  };
  static Walk walk(const BvhFile& file) {
    Walk w;
    const Rig rig = make_rig(file.skeleton, &file.motion, file.source, model_->clip.reference);
    const Motion m = generate_walk(*model_, rig, walk_options_for(*model_, WalkOptions{}));
    w.skeleton = rig.skeleton;
    w.height = rig.reference.height;
    for (int f = 0; f < m.frames; ++f) w.poses.push_back(forward_kinematics(rig.skeleton, m.frame(f)));
    return w;
  }
  // Mean distance (cm, on a 170 cm body) of the joints of `base` named in `names` (all when
  // empty) between the walk of `base` and that of `other`, matched by name (with `prefix`).
  static double distance_cm(const Walk& base, const Walk& other, const std::vector<std::string>& names = {},
                            const std::string& prefix = "") {
    EXPECT_EQ(base.poses.size(), other.poses.size());
    double sum = 0;
    int n = 0;
    for (int j = 0; j < base.skeleton.size(); ++j) {
      const std::string& name = base.skeleton.joints[j].name;
      if (!names.empty() && std::find(names.begin(), names.end(), name) == names.end()) continue;
      const int k = other.skeleton.find(prefix + name);
      EXPECT_GE(k, 0) << name;
      if (k < 0) continue;
      for (std::size_t f = 0; f < std::min(base.poses.size(), other.poses.size()); ++f) {
        sum += (base.poses[f].position[j] - other.poses[f].position[k]).norm();
        ++n;
      }
    }
    return n > 0 ? 170.0 * sum / n / base.height : 1e9;
  }

  static const Model* model_;
  static const BvhFile* rig_;
};

const Model* CmuExtras::model_ = nullptr;
const BvhFile* CmuExtras::rig_ = nullptr;

}  // namespace

TEST_F(CmuExtras, BodyJointsMoveUnderHalfACentimetreWithExtrasAdded) {
  const Walk plain = walk(*rig_);
  // the walk walks: the feet move far more than the limit over the cycle
  ASSERT_GT(plain.poses.size(), 10u);
  const int foot = plain.skeleton.find("LeftFoot");
  const Vec3 a = plain.poses[0].position[foot] - plain.poses[0].position[0];
  const Vec3 b = plain.poses[plain.poses.size() / 2].position[foot] - plain.poses[plain.poses.size() / 2].position[0];
  EXPECT_GT(170.0 * (a - b).norm() / plain.height, 10.0);
  struct Case {
    const char* what;
    std::function<void(BvhFile&)> edit;
  };
  const double u = rig_->skeleton.joints[rig_->skeleton.find("LeftUpLeg")].offset.norm() / 6;  // ~1/40 of the body
  const std::vector<Case> cases = {
      {"6-joint tail under the hips", [&](BvhFile& b) { edit::add_chain(b, "Hips", "Tail", 6, Vec3(0, -0.3, -1) * u); }},
      {"10-joint tail under the hips", [&](BvhFile& b) { edit::add_chain(b, "Hips", "Tail", 10, Vec3(0, -0.3, -1) * u); }},
      {"sword under the right hand", [&](BvhFile& b) { edit::add_chain(b, "RightHand", "Sword", 3, Vec3(0, -2, 0) * u); }},
      {"an unnamed 4-joint prop under the right hand", [&](BvhFile& b) { edit::add_chain(b, "RightHand", "Bone", 4, Vec3(0, -2, 0) * u); }},
      {"an unnamed 3-joint helper under the left foot", [&](BvhFile& b) { edit::add_chain(b, "LeftFoot", "Object", 3, Vec3(0, -1, 1) * u); }},
      {"two 4-joint wings on the chest", [&](BvhFile& b) {
         edit::add_chain(b, "Spine1", "LeftWing", 4, Vec3(1.5, 0.5, -1) * u);
         edit::add_chain(b, "Spine1", "RightWing", 4, Vec3(-1.5, 0.5, -1) * u);
       }},
      {"helpers with 0, 3 and 6 channels under the root", [&](BvhFile& b) {
         edit::add_chain(b, "Hips", "Locator", 1, Vec3(0, -8, 2) * u, 0);
         edit::add_chain(b, "Hips", "Marker", 1, Vec3(1, -4, 1) * u, 3);
         edit::add_chain(b, "Hips", "Pivot", 1, Vec3(-1, -6, 0) * u, 6);
       }},
      {"twist bones on the arms and thighs", [&](BvhFile& b) {
         for (const char* j : {"LeftArm", "RightArm", "LeftUpLeg", "RightUpLeg"}) {
           const int c = b.skeleton.joints[b.skeleton.find(j)].children[0];
           edit::add_chain(b, j, std::string(j) + "Twist", 1, 0.5 * b.skeleton.joints[c].offset);
         }
       }},
      {"a 10-joint tail, wings and a prop at once", [&](BvhFile& b) {
         edit::add_chain(b, "Hips", "Tail", 10, Vec3(0, -0.3, -1) * u);
         edit::add_chain(b, "Spine1", "LeftWing", 4, Vec3(1.5, 0.5, -1) * u);
         edit::add_chain(b, "Spine1", "RightWing", 4, Vec3(-1.5, 0.5, -1) * u);
         edit::add_chain(b, "LeftHand", "Prop", 2, Vec3(0, -2, 0) * u, 6);
       }},
  };
  for (const Case& c : cases) {
    BvhFile b = *rig_;
    c.edit(b);
    const double d = distance_cm(plain, walk(b));
    std::printf("[bodymap] %-48s body joints %.4f cm (mean, 170 cm body)\n", c.what, d);
    EXPECT_LT(d, 0.5) << c.what;
  }
}

TEST_F(CmuExtras, ExtrasKeepTheirRestRelationToTheirParent) {
  BvhFile b = *rig_;
  edit::add_chain(b, "Hips", "Tail", 6, Vec3(0, -0.3, -1));
  const Rig rig = make_rig(b.skeleton, &b.motion, b.source, model_->clip.reference);
  const Motion m = generate_walk(*model_, rig, walk_options_for(*model_, WalkOptions{}));
  for (int j = rig.skeleton.find("Tail1"); j <= rig.skeleton.find("Tail6"); ++j) {
    const Joint& t = rig.skeleton.joints[j];
    for (int f = 0; f < m.frames; ++f)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(m.frame(f)[t.first_channel + c], 0.0, 1e-9) << t.name;
  }
}

TEST_F(CmuExtras, AMixamoHeadTopEndSiteDoesNotMoveTheBody) {
  // Blender's exporter: mixamorig: names, 6 channels on every joint, HeadTop_End's End Site at
  // its bone tail far above the head
  BvhFile a = *rig_;
  edit::rename_with_prefix(a, "mixamorig:");
  edit::set_channels(a, 6);
  BvhFile b = a;
  const Vec3 top = b.skeleton.joints[b.skeleton.find("mixamorig:Head")].end_site;
  edit::add_chain(a, "mixamorig:Head", "mixamorig:HeadTop_End", 1, top, 6);
  edit::add_chain(b, "mixamorig:Head", "mixamorig:HeadTop_End", 1, top, 6);
  b.skeleton.joints[b.skeleton.find("mixamorig:HeadTop_End1")].end_site = 2.5 * top;
  for (BvhFile* f : {&a, &b}) f->skeleton.joints[f->skeleton.find("mixamorig:HeadTop_End1")].name = "mixamorig:HeadTop_End";
  const Walk wa = walk(a), wb = walk(b);
  EXPECT_NEAR(wa.height, wb.height, 1e-9);
  const double d = distance_cm(wa, wb);
  std::printf("[bodymap] Mixamo-style head top End Site 2.5x: body joints %.4f cm\n", d);
  EXPECT_LT(d, 0.5);
}

TEST_F(CmuExtras, SegmentsCuttingTheLimbBonesChangeNothing) {
  // Rigify's deform bones: thigh, shin, upper arm and forearm each cut in two in line
  BvhFile b = *rig_;
  for (const char* side : {"Left", "Right"}) {
    const std::string s = side;
    edit::cut_bone(b, s + "Leg", s + "UpLeg.001");
    edit::cut_bone(b, s + "Foot", s + "Leg.001");
    edit::cut_bone(b, s + "ForeArm", s + "Arm.001", 0.4);
    edit::cut_bone(b, s + "Hand", s + "ForeArm.001");
  }
  const Rig rig = make_rig(b.skeleton, &b.motion, b.source, model_->clip.reference);
  for (const char* name : {"LeftUpLeg.001", "RightLeg.001", "LeftArm.001", "RightForeArm.001"})
    EXPECT_EQ(rig.layout.roles[b.skeleton.find(name)].role, BodyRole::segment) << name;
  const Walk plain = walk(*rig_), cut = walk(b);
  EXPECT_NEAR(plain.height, cut.height, 1e-9);
  const double d = distance_cm(plain, cut);
  std::printf("[bodymap] limb bones cut by segments: body joints %.4f cm from the plain rig's walk\n", d);
  EXPECT_LT(d, 0.5);
  // and the segments lie on the bones they cut, frame by frame
  double off_line = 0;
  for (const Pose& p : cut.poses)
    for (const char* side : {"Left", "Right"}) {
      const std::string s = side;
      const Vec3 a = p.position[cut.skeleton.find(s + "Arm")], e = p.position[cut.skeleton.find(s + "ForeArm")];
      const Vec3 m = p.position[cut.skeleton.find(s + "Arm.001")];
      off_line = std::max(off_line, ((m - a).cross(e - a)).norm() / (e - a).squaredNorm());
    }
  EXPECT_LT(off_line, 1e-6);
}

TEST_F(CmuExtras, PartialBodiesWalkTheirPartsAsTheFullRig) {
  const Walk full = walk(*rig_);
  const std::vector<std::string> legs = {"LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
                                         "RHipJoint", "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"};
  struct Case {
    const char* what;
    std::vector<const char*> removed;
  };
  for (const Case& c : std::vector<Case>{{"legs only", {"LowerBack"}},
                                         {"no arms", {"LeftShoulder", "RightShoulder"}},
                                         {"no head", {"Neck"}},
                                         {"left arm only", {"RightShoulder"}},
                                         {"right arm only", {"LeftShoulder"}}}) {
    BvhFile b = *rig_;
    for (const char* j : c.removed) edit::remove_subtree(b, j);
    const Walk part = walk(b);
    const double d = distance_cm(full, part, legs);
    std::printf("[bodymap] %-14s legs %.3f cm from the full rig's (mean, 170 cm body)\n", c.what, d);
    EXPECT_LT(d, 1.0) << c.what;
  }
  // one arm: found as the arm (not taken for the head), on its own side, walking as on the full rig
  for (const std::string side : {"Left", "Right"}) {
    BvhFile b = *rig_;
    edit::remove_subtree(b, side == "Left" ? "RightShoulder" : "LeftShoulder");
    const Rig rig = make_rig(b.skeleton, &b.motion, b.source, model_->clip.reference);
    ASSERT_EQ(rig.layout.arms.size(), 1u) << side;
    EXPECT_EQ(rig.skeleton.joints[rig.layout.head].name, "Head") << side;
    const JointRole& hand = rig.layout.roles[b.skeleton.find(side + "Hand")];
    EXPECT_EQ(hand.role, BodyRole::arm) << side << ": " << hand.reason;
    EXPECT_EQ(hand.side, side == "Left" ? 1 : -1);
    const std::vector<std::string> arm = {side + "Shoulder", side + "Arm", side + "ForeArm", side + "Hand"};
    const Walk part = walk(b);
    const double d = distance_cm(full, part, arm);
    std::printf("[bodymap] %-14s arm %.3f cm from the full rig's\n", (side + " arm only").c_str(), d);
    EXPECT_LT(d, 1.0) << side;
  }
}

// ---------------------------------------------------------------------------------------------
// The command line: info --map, a bad --map file, a rig without legs

namespace {

using anyrig::testing::run_anyrig;

// A folder with procedural walks, a walk model trained on them (CPU) and one of the rigs.
const fs::path& cli_dir() {
  static const fs::path d = anyrig::testing::trained_cli_dir("bodymap-cli", 6, 3);
  return d;
}

fs::path cli_rig() { return cli_dir() / "walks" / "synth_s3_000.bvh"; }

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

}  // namespace

TEST(BodyMapCli, InfoMapPrintsEveryJointsRoleSideAndReason) {
  const fs::path dir = cli_dir();
  const BvhFile b = read_bvh(cli_rig());
  const RigLayout layout = find_layout(b.skeleton);
  const auto r = run_anyrig("info " + cli_rig().string() + " --map --json " + (dir / "map.json").string(), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  // the table: one row per joint, its name, role, side and reason
  for (int j = 0; j < b.skeleton.size(); ++j) {
    const std::string& name = b.skeleton.joints[j].name;
    const std::size_t at = r.out.find(" " + name + " ");
    ASSERT_NE(at, std::string::npos) << name << "\n" << r.out;
    const std::string row = r.out.substr(at, r.out.find('\n', at) - at);
    EXPECT_NE(row.find(std::string(" ") + role_name(layout.roles[j].role) + " "), std::string::npos) << row;
    EXPECT_NE(row.find(layout.roles[j].reason), std::string::npos) << row;
  }
  // the JSON: the same map, joint by joint, and nothing missing
  std::ifstream f(dir / "map.json");
  const nlohmann::json doc = nlohmann::json::parse(f);
  ASSERT_EQ(doc["body_map"].size(), static_cast<std::size_t>(b.skeleton.size()));
  for (int j = 0; j < b.skeleton.size(); ++j) {
    const nlohmann::json& e = doc["body_map"][j];
    EXPECT_EQ(e["name"], b.skeleton.joints[j].name);
    EXPECT_EQ(e["role"], role_name(layout.roles[j].role));
    EXPECT_EQ(e["reason"], layout.roles[j].reason);
    EXPECT_EQ(e["side"], layout.roles[j].side > 0 ? "left" : layout.roles[j].side < 0 ? "right" : "centre");
  }
  EXPECT_EQ(doc["missing"], "");
  EXPECT_EQ(doc["body_map"][b.skeleton.find("LeftUpLeg")]["role"], "leg");
  EXPECT_EQ(doc["body_map"][b.skeleton.find("LeftUpLeg")]["side"], "left");
}

TEST(BodyMapCli, GenerateReportsItsMapAndAMapFileChangesIt) {
  const fs::path dir = cli_dir();
  const std::string common = "generate --backend cpu --model " + (dir / "model.json").string() + " --rig " +
                             cli_rig().string() + " -o ";
  auto r = run_anyrig(common + (dir / "plain.bvh").string(), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("body map: hub Hips; legs LeftUpLeg..LeftToeBase, RightUpLeg..RightToeBase"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("0 extra(s)"), std::string::npos) << r.err;
  // the head made an extra by hand: reported, and it keeps its rest relation to the neck
  write_text(dir / "head.json", R"({"roles": {"Head": "extra"}})");
  r = run_anyrig(common + (dir / "mapped.bvh").string() + " --map " + (dir / "head.json").string(), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("1 extra(s)"), std::string::npos) << r.err;
  const BvhFile mapped = read_bvh(dir / "mapped.bvh");
  const int head = mapped.skeleton.find("Head");
  ASSERT_GE(head, 0);
  const Joint& hj = mapped.skeleton.joints[head];
  for (int c = hj.first_channel; c < hj.first_channel + static_cast<int>(hj.channels.size()); ++c) {
    double low = 1e300, high = -1e300;
    for (int f = 0; f < mapped.motion.frames; ++f) {
      low = std::min(low, mapped.motion.frame(f)[c]);
      high = std::max(high, mapped.motion.frame(f)[c]);
    }
    EXPECT_NEAR(high - low, 0.0, 1e-6) << "the head's channel " << c << " moves";
  }
}

TEST(BodyMapCli, BadMapFilesAreOneLineNamingTheFileWithExitOneAndNoOutput) {
  const fs::path dir = cli_dir();
  struct Case {
    const char* file;
    const char* text;
    const char* says;
  };
  for (const Case& c : {Case{"role.json", R"({"roles": {"Spine": "wing"}})", "unknown body role 'wing'"},
                        Case{"cut.json", R"({"roles": )", "not a body map"},
                        Case{"joint.json", R"({"roles": {"Nope": "extra"}})", "names joint 'Nope'"}}) {
    write_text(dir / c.file, c.text);
    const fs::path out = dir / (std::string("out-") + c.file + ".bvh");
    const auto r = run_anyrig("generate --backend cpu --model " + (dir / "model.json").string() + " --rig " +
                                  cli_rig().string() + " -o " + out.string() + " --map " + (dir / c.file).string(),
                              dir);
    EXPECT_EQ(r.code, 1) << c.file << ": " << r.err;
    const std::string line = anyrig::testing::last_line(r.err);
    EXPECT_NE(line.find(c.file), std::string::npos) << line;
    EXPECT_NE(line.find(c.says), std::string::npos) << line;
    EXPECT_FALSE(fs::exists(out)) << c.file;
  }
}

TEST(BodyMapCli, ARigWithoutLegsSaysWhatIsMissingAndExitsOne) {
  const fs::path dir = cli_dir();
  // hips, a spine and a head: no pair of legs anywhere
  write_text(dir / "nolegs.bvh",
             "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
             "Yrotation\n JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  JOINT Head\n"
             "  {\n   OFFSET 0 10 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n   End Site\n   {\n    OFFSET 0 8 0\n"
             "   }\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n0 90 0 0 0 0 0 0 0 0 0 0\n");
  const fs::path out = dir / "nolegs-walk.bvh";
  const auto r = run_anyrig("generate --backend cpu --model " + (dir / "model.json").string() + " --rig " +
                                (dir / "nolegs.bvh").string() + " -o " + out.string(),
                            dir);
  EXPECT_EQ(r.code, 1) << r.err;
  const std::string line = anyrig::testing::last_line(r.err);
  EXPECT_EQ(line.rfind("anyrig: " + (dir / "nolegs.bvh").string() + ": ", 0), 0u) << line;
  EXPECT_NE(line.find("no pair of legs"), std::string::npos) << line;
  EXPECT_NE(line.find("--map"), std::string::npos) << line;
  EXPECT_FALSE(fs::exists(out));
  const auto info = run_anyrig("info " + (dir / "nolegs.bvh").string() + " --map", dir);
  EXPECT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("legs none"), std::string::npos) << info.out;
}
