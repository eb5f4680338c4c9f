// The rigs people have (tests/rig_classes.hpp builds each from a real CMU walk), root helpers
// on the real rigs that have one (Bandai Namco's joint_Root, Reallusion's RL_BoneRoot), and the
// clips of the Blender round trip, each walked by a model trained on the CMU walks of the other
// subjects: the upper arms hang (5-35 degrees from vertical; real walks hold 10-22), the feet
// stay planted, a root helper stays where the source keeps it, and the pose error against the
// rig's own walk is the plain CMU rig's. Needs the real data; skipped with a message without it.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "compute/compute.hpp"
#include "evaluation/evaluate_walk.hpp"
#include "evaluation/quality.hpp"
#include "generation/generate.hpp"
#include "learning/model.hpp"
#include "learning/train.hpp"
#include "rig/bvh.hpp"
#include "rig/kinematics.hpp"
#include "rig/limbs.hpp"
#include "held_out.hpp"
#include "rig_classes.hpp"
#include "test_support.hpp"

using namespace anyrig;
using anyrig::testing::data_dir;
using anyrig::testing::RigClass;
using anyrig::testing::RigClassOptions;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr double kBodyCm = 170.0;  // the quality measures' body height

// What a generated walk of a rig is measured by.
struct Measured {
  double arm_low = 1e300, arm_high = -1e300;  ///< upper arm from hanging straight down, degrees, both arms, every frame
  double arm_mean[2] = {0, 0};                ///< each arm's mean over the walk, degrees
  double skate = 0;                           ///< foot skate, cm/s
  double pose_error = 0;                      ///< against the rig's own walking cycles, cm (NaN where it has none)
  double root_low = 1e300, root_high = -1e300;  ///< joint 0's height, rig units
};

class RigWalks : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (const anyrig::testing::HeldOutCmu* held = anyrig::testing::cmu_without_07())
      model_ = &held->model, source_ = &held->clip;
  }
  void SetUp() override {
    if (!model_) GTEST_SKIP() << "no real data at " << (data_dir() / "cmu-walk") << " (set ANYRIG_DATA)";
  }

  static Rig rig_of(const BvhFile& b) { return make_rig(b.skeleton, &b.motion, b.source, model_->clip.reference); }

  // Two cycles of the walk generated for `b`, measured; `arm` and `fore` name each side's upper
  // arm and forearm joints (left, right).
  static Measured measure(const BvhFile& b, const std::vector<std::string>& arm, const std::vector<std::string>& fore,
                          RootMotion mode = RootMotion::automatic) {
    const Rig rig = rig_of(b);
    WalkOptions w;
    w.cycles = 2;
    w.root_motion = mode;
    const Motion m = generate_walk(*model_, rig, w);
    Measured out;
    Pose p;
    for (int f = 0; f < m.frames; ++f) {
      forward_kinematics(b.skeleton, m.frame(f), p);
      for (std::size_t s = 0; s < arm.size(); ++s) {
        const Vec3 bone = p.position[b.skeleton.find(fore[s])] - p.position[b.skeleton.find(arm[s])];
        const double deg = std::acos(std::clamp(-bone.normalized().y(), -1.0, 1.0)) * kDeg;
        out.arm_low = std::min(out.arm_low, deg), out.arm_high = std::max(out.arm_high, deg);
        out.arm_mean[s] += deg / m.frames;
      }
      out.root_low = std::min(out.root_low, p.position[0].y()), out.root_high = std::max(out.root_high, p.position[0].y());
    }
    const QualityOptions q;
    out.skate = foot_skate_cm_per_s(motion_as_clip(rig, m, b.source), q);
    w.cycles = 1;
    const Clip one = motion_as_clip(rig, generate_walk(*model_, rig, w), b.source);
    const std::vector<Clip> own = true_cycles(prepare_clip(rig, b.motion, b.source, model_->clip), GaitOptions{});
    out.pose_error = own.empty() ? std::nan("") : mean_quality(one, own, q).pose_error_cm;
    return out;
  }
  static Measured measure_class(RigClass c, const RigClassOptions& o, const BvhFile& b) {
    using anyrig::testing::class_joint;
    return measure(b, {class_joint(c, "LeftArm"), class_joint(c, "RightArm")},
                   {class_joint(c, "LeftForeArm"), class_joint(c, "RightForeArm")});
  }
  static const Measured& plain() {
    static const Measured m = measure(*source_, {"LeftArm", "RightArm"}, {"LeftForeArm", "RightForeArm"});
    return m;
  }
  static void report(const std::string& name, const Measured& m, double cm_per_unit, double body = std::nan("")) {
    std::printf("[rigs] %-22s upper arm %4.1f-%4.1f deg (means %4.1f, %4.1f), foot skate %5.2f cm/s, pose error %5.2f cm, "
                "root %6.1f to %6.1f cm, body joints %5.2f cm from the plain rig's walk\n",
                name.c_str(), m.arm_low, m.arm_high, m.arm_mean[0], m.arm_mean[1], m.skate, m.pose_error,
                m.root_low * cm_per_unit, m.root_high * cm_per_unit, body);
  }
  // Both arms hang as in real walks: each arm's mean over the walk 5-35 degrees from vertical
  // (real walks: 10-22), never raised past 45.
  static void expect_arms_hang(const Measured& m, const std::string& name) {
    for (double mean : m.arm_mean) {
      EXPECT_GE(mean, 5.0) << name;
      EXPECT_LE(mean, 35.0) << name;
    }
    EXPECT_LE(m.arm_high, 45.0) << name;
  }
  // Mean distance (cm of a 170 cm body) of the body joints of class `c`'s walk from the plain
  // CMU rig's, hub-relative, frame by frame (both walks come from the same model and phase).
  static double body_distance_cm(const BvhFile& b, RigClass c, double scale) {
    WalkOptions w;
    w.cycles = 1;
    const Motion mine = generate_walk(*model_, rig_of(b), w), theirs = generate_walk(*model_, rig_of(*source_), w);
    const int hub = b.skeleton.find(anyrig::testing::class_joint(c, "Hips"));
    double sum = 0;
    int count = 0;
    Pose p, q;
    for (int f = 0; f < std::min(mine.frames, theirs.frames); ++f) {
      forward_kinematics(b.skeleton, mine.frame(f), p);
      forward_kinematics(source_->skeleton, theirs.frame(f), q);
      for (int j = 0; j < source_->skeleton.size(); ++j) {
        const int k = b.skeleton.find(anyrig::testing::class_joint(c, source_->skeleton.joints[j].name));
        if (k < 0) continue;
        sum += ((p.position[k] - p.position[hub]) / scale - (q.position[j] - q.position[0])).norm(), ++count;
      }
    }
    return sum / count * kBodyCm / rig_of(*source_).reference.height;
  }

  // Builds the class, checks the rewrite keeps the motion, and walks it: arms hanging, feet
  // planted, the pose error of the same motion on the plain CMU rig.
  static void walks_like_the_cmu_rig(RigClass c, const RigClassOptions& o) {
    const BvhFile b = anyrig::testing::rewrite_as(*source_, c, o);
    // the rewrite is the same motion (source units): twist and segment bones do not bend a limb
    EXPECT_LT(anyrig::testing::rewrite_error(*source_, b, c, o), 0.1) << rig_class_name(c);
    const Measured m = measure_class(c, o, b);
    const std::string name = std::string(rig_class_name(c)) + (o.a_pose ? " A-pose" : "") + (o.z_up ? " Z-up" : "") +
                             (o.head_tail > 0 ? " head tail" : "");
    const double body = body_distance_cm(b, c, o.scale);
    report(name, m, kBodyCm / rig_of(b).reference.height, body);
    expect_arms_hang(m, name);
    EXPECT_LT(m.skate, 10.0) << name;  // real walks skate 11.8 cm/s by this measure
    EXPECT_LT(body, 2.0) << name;      // the same walk as the plain rig's
  }

  static const Model* model_;
  static const BvhFile* source_;
};

const Model* RigWalks::model_ = nullptr;
const BvhFile* RigWalks::source_ = nullptr;

}  // namespace

// ---------------------------------------------------------------------------------------------
// the rig classes

TEST_F(RigWalks, ThePlainCmuRigHangsItsArmsAndPlantsItsFeet) {
  const Measured& m = plain();
  report("cmu 07_01", m, kBodyCm / rig_of(*source_).reference.height);
  expect_arms_hang(m, "cmu 07_01");
  EXPECT_LT(m.skate, 10.0);
  EXPECT_LT(m.pose_error, 10.0);
}

// The End Site Blender writes at HeadTop_End's bone tail (23 cm above the head) counts in no
// height: the body map leaves an End Site past a ..._End joint out of the body's height and scale.
TEST_F(RigWalks, MixamoAsBlenderExportsItWithTheHeadTopTail) {
  walks_like_the_cmu_rig(RigClass::mixamo, {.head_tail = 0.125, .scale = 5.64});
}

TEST_F(RigWalks, Mixamo) { walks_like_the_cmu_rig(RigClass::mixamo, {.scale = 5.64}); }

TEST_F(RigWalks, UnrealWithTwistAndIkHelperBones) { walks_like_the_cmu_rig(RigClass::unreal, {.scale = 5.64}); }

// Rigify's .001 bones cut the thigh, shin, upper arm and forearm in two: the body map makes them
// segments (named after the bone above, in line with it), posed along the bone they cut.
TEST_F(RigWalks, RigifyDeformBonesZUp) {
  walks_like_the_cmu_rig(RigClass::rigify, {.z_up = true, .scale = 0.0564});
}

TEST_F(RigWalks, VroidHumanoid) { walks_like_the_cmu_rig(RigClass::vroid, {.scale = 0.0564}); }

TEST_F(RigWalks, APoseRests) {
  walks_like_the_cmu_rig(RigClass::vroid, {.a_pose = true, .scale = 0.0564});
  walks_like_the_cmu_rig(RigClass::mixamo, {.a_pose = true, .scale = 5.64});
}

TEST_F(RigWalks, BlenderExporterStyleYUpAndZUp) {
  walks_like_the_cmu_rig(RigClass::blender, {});
  walks_like_the_cmu_rig(RigClass::blender, {.z_up = true});
}

// Unreal's IK bones are copies of the feet and hands for the engine's IK and retargeting: in the
// generated walk ik_foot_l/r, ik_hand_l/r and ik_hand_gun (the right hand) stand where those
// joints stand and turn as they turn, every frame (extras otherwise keep their rest relation:
// without the rule they kept their rest relation to the root, 52 to 88 cm from the feet and
// hands they stand for). ik_foot_root and ik_hand_root stay extras at the root.
TEST_F(RigWalks, UnrealIkBonesFollowTheFeetAndHands) {
  const BvhFile b = anyrig::testing::rewrite_as(*source_, RigClass::unreal, {.scale = 5.64});
  const Rig rig = rig_of(b);
  const Skeleton& s = rig.skeleton;
  const std::vector<std::pair<const char*, const char*>> follow = {
      {"ik_foot_l", "foot_l"}, {"ik_foot_r", "foot_r"}, {"ik_hand_l", "hand_l"}, {"ik_hand_r", "hand_r"}, {"ik_hand_gun", "hand_r"}};
  for (const auto& [ik, joint] : follow) {
    ASSERT_GE(s.find(ik), 0) << ik;
    const JointRole& r = rig.layout.roles[s.find(ik)];
    EXPECT_EQ(r.role, BodyRole::extra) << ik;
    EXPECT_EQ(r.follows, s.find(joint)) << ik << ": " << r.reason;
  }
  for (const char* root : {"ik_foot_root", "ik_hand_root"}) EXPECT_EQ(rig.layout.roles[s.find(root)].follows, -1);
  WalkOptions w;
  w.cycles = 2;
  const Motion m = generate_walk(*model_, rig, w);
  const double cm = kBodyCm / rig.reference.height;
  double worst_cm = 0, worst_turn = 0, foot_travel = 0;
  Pose p, first;
  forward_kinematics(s, m.frame(0), first);
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(s, m.frame(f), p);
    for (const auto& [ik, joint] : follow) {
      const int a = s.find(ik), t = s.find(joint);
      worst_cm = std::max(worst_cm, (p.position[a] - p.position[t]).norm() * cm);
      worst_turn = std::max(worst_turn, (p.rotation[a] - p.rotation[t]).norm());
    }
    foot_travel = std::max(foot_travel, (p.position[s.find("foot_l")] - first.position[s.find("foot_l")]).norm() * cm);
  }
  EXPECT_LT(worst_cm, 1e-6);
  EXPECT_LT(worst_turn, 1e-9);
  EXPECT_GT(foot_travel, 100.0);  // the feet walk: the helpers follow something that moves
  std::printf("[rigs] unreal IK bones: at most %.2g cm and %.2g from their joints over %d frames\n", worst_cm, worst_turn,
              m.frames);
}

// ---------------------------------------------------------------------------------------------
// root helpers

TEST_F(RigWalks, UnrealRootStaysOnTheGroundUnderThePelvisAndCarriesTheTravel) {
  const BvhFile b = anyrig::testing::rewrite_as(*source_, RigClass::unreal, {.scale = 5.64});
  const Rig rig = rig_of(b);
  ASSERT_TRUE(rig.reference.root.present);
  EXPECT_TRUE(rig.reference.root.on_ground);
  EXPECT_EQ(rig.reference.root.root_travels, 1);  // as in its own motion
  const int pelvis = b.skeleton.find("pelvis");
  EXPECT_EQ(travel_joint(rig.skeleton, rig.layout, rig.reference.root, RootMotion::automatic), 0);
  for (RootMotion mode : {RootMotion::automatic, RootMotion::root, RootMotion::hips, RootMotion::none}) {
    WalkOptions w;
    w.cycles = 2;
    w.root_motion = mode;
    const Motion m = generate_walk(*model_, rig, w);
    double root_high = 0, off_hub = 0, root_travel = 0, hub_travel = 0;
    Pose first, p;
    forward_kinematics(b.skeleton, m.frame(0), first);
    for (int f = 0; f < m.frames; ++f) {
      forward_kinematics(b.skeleton, m.frame(f), p);
      root_high = std::max(root_high, std::abs(p.position[0].y()));
      off_hub = std::max(off_hub, std::hypot(p.position[0].x() - p.position[pelvis].x(), p.position[0].z() - p.position[pelvis].z()));
      root_travel = std::max(root_travel, (p.position[0] - first.position[0]).norm());
      hub_travel = std::max(hub_travel, std::abs(p.position[pelvis].z() - first.position[pelvis].z()));
    }
    const double cm = kBodyCm / rig.reference.height;
    EXPECT_LT(root_high * cm, 1e-6) << root_motion_name(mode);  // on the ground in every mode
    if (mode == RootMotion::hips) {
      EXPECT_LT(root_travel * cm, 1e-6);  // stays where it stands
      EXPECT_GT(hub_travel * cm, 100.0);
    } else if (mode == RootMotion::none) {
      EXPECT_LT(hub_travel * cm, 1e-6);
      EXPECT_LT(root_travel * cm, 1e-6);
    } else {
      EXPECT_LT(off_hub * cm, 1e-6) << root_motion_name(mode);  // under the pelvis
      EXPECT_GT(root_travel * cm, 100.0) << root_motion_name(mode);
    }
  }
}

namespace {

// joint 0's world height and rotation in the frames of `m` (rig units)
struct RootTrack {
  double low = 1e300, high = -1e300, mean = 0;
  Mat3 rotation = Mat3::Identity();  // first frame
};
RootTrack root_track(const Skeleton& s, const Motion& m) {
  RootTrack r;
  Pose p;
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(s, m.frame(f), p);
    r.low = std::min(r.low, p.position[0].y()), r.high = std::max(r.high, p.position[0].y());
    r.mean += p.position[0].y() / m.frames;
    if (f == 0) r.rotation = p.rotation[0];
  }
  return r;
}

double angle_deg(const Mat3& a, const Mat3& b) {
  return std::acos(std::clamp(((a.transpose() * b).trace() - 1) / 2, -1.0, 1.0)) * kDeg;
}

}  // namespace

// The root helpers of the real rigs: over the generated walk the root's height is the source
// clips' (within 3 cm: a root under hips without position channels carries the hips' bob), and
// its rotation is the source's less the heading (Reallusion's -90 degrees about X).
TEST_F(RigWalks, RealRootHelpersStayWhereTheSourceKeepsThem) {
  int checked = 0;
  for (const char* family : {"other-rigs/bandai-namco", "other-rigs/reallusion-cc-dragonforged"}) {
    if (!fs::is_directory(data_dir() / family)) continue;
    for (const fs::path& f : list_bvh_files({(data_dir() / family).string()})) {
      const BvhFile b = read_bvh(f);
      const Rig rig = rig_of(b);
      if (!rig.reference.root.present) continue;  // some Reallusion files have the hips as root
      ++checked;
      const RootTrack src = root_track(b.skeleton, b.motion);
      for (RootMotion mode : {RootMotion::automatic, RootMotion::root, RootMotion::hips}) {
        const bool hub_moves = b.skeleton.joints[rig.layout.hub].has_position_channels();
        if (mode == RootMotion::hips && !hub_moves) {
          EXPECT_THROW(travel_joint(rig.skeleton, rig.layout, rig.reference.root, mode), std::invalid_argument) << f;
          continue;
        }
        WalkOptions w;
        w.cycles = 2;
        w.root_motion = mode;
        const RootTrack gen = root_track(b.skeleton, generate_walk(*model_, rig, w));
        const std::string what = f.filename().string() + " " + root_motion_name(mode);
        std::printf("[rigs] %-34s root height: source %6.2f to %6.2f, generated %6.2f to %6.2f (file units)\n", what.c_str(),
                    src.low, src.high, gen.low, gen.high);
        if (hub_moves) {  // the hips carry the bob: the root stays level, where the source keeps it
          EXPECT_NEAR(gen.mean, src.mean, 3.0) << what;  // both rigs are in centimetres
          EXPECT_GT(gen.low, src.low - 0.5) << what;
          EXPECT_LT(gen.high, src.high + 0.5) << what;
        } else {
          // The root carries the hips' bob (a walk's is under 15 cm), as far under the hips as
          // their rest offset: the source's (Reallusion's 105 cm, its hips never bob) held its
          // toe joints 5 to 7 cm above the root on more bent legs; the walk stands its toes as
          // high (the rig's sole) on its own legs, so the root bobs above the floor, not at hip height.
          EXPECT_LT(gen.high - gen.low, 15.0) << what;
          EXPECT_GT(gen.low, src.low - 3.0) << what;
          EXPECT_LT(gen.mean, src.mean + rig.sole.depth + 3.0) << what;
        }
        EXPECT_LT(angle_deg(gen.rotation, rig.reference.root.rotation), 1e-6) << what;
      }
      // the source's rotation less its heading (a turn about the vertical): the same local up
      const Vec3 up_then = src.rotation.transpose() * Vec3::UnitY(), up_now = rig.reference.root.rotation.transpose() * Vec3::UnitY();
      EXPECT_GT(up_then.dot(up_now), std::cos(1.0 / kDeg)) << f;
      if (family == std::string("other-rigs/reallusion-cc-dragonforged")) {  // a Z-up root: -90 degrees about X
        EXPECT_LT(angle_deg(rig.reference.root.rotation, axis_rotation(0, -90)), 1e-6) << f;
      }
    }
  }
  if (checked == 0) GTEST_SKIP() << "no rig with a root helper under " << data_dir() / "other-rigs";
}

TEST_F(RigWalks, BandaiKeepsJointRootAtTheOriginAsItsClipsDo) {
  const fs::path f = data_dir() / "other-rigs/bandai-namco/dataset-2_walk_normal_001.bvh";
  SKIP_WITHOUT(f);
  const BvhFile b = read_bvh(f);
  const Rig rig = rig_of(b);
  EXPECT_EQ(rig.reference.root.root_travels, 0);
  EXPECT_EQ(travel_joint(rig.skeleton, rig.layout, rig.reference.root, RootMotion::automatic), rig.layout.hub);
  WalkOptions w;
  w.cycles = 2;
  const Motion m = generate_walk(*model_, rig, w);
  Pose p;
  for (int fr = 0; fr < m.frames; ++fr) {
    forward_kinematics(b.skeleton, m.frame(fr), p);
    EXPECT_LT(p.position[0].norm(), 1e-9) << fr;
  }
  EXPECT_GT(p.position[rig.layout.hub].z(), 100.0);  // the hips walked on
  // Its toe joints stand 4 cm above joint_Root, the floor, in its clips (inside the feet, the
  // soles under them): the walk stands them as high (the 5th percentile of each frame's lowest
  // foot point over joint_Root, the rule of find_sole), not on the floor.
  EXPECT_EQ(rig.sole.from, "ground root");
  auto low_feet = [&](const Motion& motion) {
    std::vector<double> low;
    for (int fr = 0; fr < motion.frames; ++fr) {
      forward_kinematics(b.skeleton, motion.frame(fr), p);
      low.push_back(anyrig::testing::lowest_foot_point(rig, p) - p.position[0].y());
    }
    std::sort(low.begin(), low.end());
    return low[low.size() / 20];
  };
  const double own = low_feet(b.motion), walk = low_feet(m);
  std::printf("[rigs] Bandai Namco toe joints over joint_Root: its clip %.2f cm, the walk %.2f cm\n", own, walk);
  EXPECT_GT(own, 3.0);
  EXPECT_NEAR(walk, own, 0.5);
}

// A leg that ends in a joint marking the end of the toe (Mixamo's LeftToe_End, where CMU's
// LeftToeBase ends in an End Site: the class puts the joint where the End Site is): the joint
// is posed as the End Site is (its parent not aimed at its prediction, which no training rig
// has), and the foot is measured and stood on at the same points, ball and ankle, so the walk
// is the plain rig's at every pace. Before, the toe was aimed at the joint's prediction, pitched
// down, and the foot stood on the End Site past it: at 0.8 m/s the ankle's low over the walk
// was 7.1 cm (the plain rig's 4.3) and the feet skated 16.1 cm/s (5.2), with the model of
// every CMU walk.
TEST_F(RigWalks, AToeEndJointStandsWhereTheToesEndSiteWouldAtEveryPace) {
  const BvhFile b = anyrig::testing::rewrite_as(*source_, RigClass::mixamo, {.scale = 5.64});
  const Rig mine = rig_of(b), theirs = rig_of(*source_);
  for (const char* side : {"Left", "Right"}) {
    const int end = b.skeleton.find("mixamorig:" + std::string(side) + "Toe_End");
    ASSERT_GE(end, 0);
    EXPECT_TRUE(mine.layout.marks_end(end)) << side;
  }
  // the ankle's low over the walk (5th percentile of both ankles' heights over the frames) in
  // cm, and the foot skate
  auto measure = [&](const BvhFile& file, const Rig& rig, double speed) {
    Pace pace;
    pace.speed = speed;
    WalkOptions w;
    w.cycles = 2;
    const Motion m = generate_walk(*model_, rig, w, pace);
    const double cm = kBodyCm / rig.reference.height;
    std::vector<double> y;
    Pose p;
    for (int f = 0; f < m.frames; ++f) {
      forward_kinematics(file.skeleton, m.frame(f), p);
      for (int l = 0; l < 2; ++l) y.push_back(p.position[foot_points(rig, l)[2].joint].y() * cm);
    }
    std::sort(y.begin(), y.end());
    return std::pair{y[y.size() / 20], foot_skate_cm_per_s(motion_as_clip(rig, m, file.source), QualityOptions{})};
  };
  for (double speed : {0.6, 0.8, 0.0}) {
    const auto [my_ankle, my_skate] = measure(b, mine, speed);
    const auto [their_ankle, their_skate] = measure(*source_, theirs, speed);
    std::printf("[rigs] mixamo at %s: the ankle's low %.2f cm (the plain rig's %.2f), foot skate %.2f cm/s (%.2f)\n",
                speed > 0 ? (std::to_string(speed).substr(0, 3) + " m/s").c_str() : "the mean pace", my_ankle, their_ankle,
                my_skate, their_skate);
    EXPECT_NEAR(my_ankle, their_ankle, 0.5) << speed;
    EXPECT_NEAR(my_skate, their_skate, 1.0) << speed;
  }
}

// A slow walk's stance foot stands flat, as at the mean pace: the pose of a pace below the
// mean keeps each foot's shape in its stance (predict_at_speed), where the line of every joint
// over speed stood a 0.6 m/s walk on its toes (CMU 07_01's rig: the ankle never below 17.6 cm,
// 7.1 at the mean pace, the foot spinning about its toe tip). On the CMU rig and a rig class,
// the ankle's lowest height over the walk (5th percentile, above the rig's sole) at 0.6 m/s is
// within 2 cm of the mean pace's, and the walk goes at the speed asked.
TEST_F(RigWalks, ASlowWalksStanceFootStandsFlatAsAtTheMeanPace) {
  ASSERT_TRUE(model_->pace.known());
  for (const BvhFile& b : {*source_, anyrig::testing::rewrite_as(*source_, RigClass::vroid, {.scale = 0.0564})}) {
    const Rig rig = rig_of(b);
    const double cm = kBodyCm / rig.reference.height;
    auto ankle_low = [&](const Pace& pace) {
      WalkOptions w;
      w.cycles = 2;
      PaceResult got;
      const Motion m = generate_walk(*model_, rig, w, pace, &got);
      if (pace.speed > 0) {
        EXPECT_NEAR(got.speed, pace.speed, 0.05 * pace.speed) << b.source;
      }
      std::vector<double> y;
      Pose p;
      for (int f = 0; f < m.frames; ++f) {
        forward_kinematics(b.skeleton, m.frame(f), p);
        for (int l = 0; l < 2; ++l) {
          const LimbBones leg = long_bones(rig, rig.layout.legs[l], rig.layout.leg_tips[l]);
          y.push_back((p.position[leg.end].y() - rig.sole.depth) * cm);
        }
      }
      std::sort(y.begin(), y.end());
      return y[y.size() / 20];
    };
    Pace slow;
    slow.speed = 0.6;
    const double at_mean = ankle_low(Pace{}), at_slow = ankle_low(slow);
    std::printf("[rigs] %-28s the ankle's low over the walk: %.1f cm at the mean pace, %.1f cm at 0.6 m/s\n",
                fs::path(b.source).filename().string().c_str(), at_mean, at_slow);
    EXPECT_NEAR(at_slow, at_mean, 2.0) << b.source;
  }
}

// A ground root below the feet (rig_classes' floor option): the rig's own walk keeps its foot
// joints 1 CMU unit (7 cm of a 170 cm body) higher above its root than the source's floor. The
// rig's sole (find_sole) is that much deeper, and the walk is the same walk lifted by it: the
// root stays on the floor, the hips and feet stand that much higher, frame by frame.
TEST_F(RigWalks, AGroundRootBelowTheFeetLiftsTheWalkByTheSole) {
  for (RigClass c : {RigClass::unreal, RigClass::vroid}) {
    const BvhFile flat = anyrig::testing::rewrite_as(*source_, c, {.scale = 5.64});
    const BvhFile raised = anyrig::testing::rewrite_as(*source_, c, {.scale = 5.64, .floor = 1.0});
    const Rig r0 = rig_of(flat), r1 = rig_of(raised);
    EXPECT_EQ(r1.sole.from, "ground root") << rig_class_name(c);
    EXPECT_NEAR(r1.sole.depth - r0.sole.depth, 5.64, 0.05) << rig_class_name(c);
    WalkOptions w;
    w.cycles = 2;
    const Motion m0 = generate_walk(*model_, r0, w), m1 = generate_walk(*model_, r1, w);
    ASSERT_EQ(m0.frames, m1.frames);
    const int hub = r1.layout.hub;
    Pose p0, p1;
    int touching = 0;
    double deepest = 1e300;
    for (int f = 0; f < m1.frames; ++f) {
      forward_kinematics(flat.skeleton, m0.frame(f), p0);
      forward_kinematics(raised.skeleton, m1.frame(f), p1);
      EXPECT_NEAR(p1.position[0].y(), 0.0, 1e-9) << rig_class_name(c) << " frame " << f;  // the root on the floor
      EXPECT_NEAR(p1.position[hub].y() - p0.position[hub].y(), r1.sole.depth - r0.sole.depth, 1e-6) << f;
      const double low = anyrig::testing::lowest_foot_point(r1, p1);
      deepest = std::min(deepest, low);
      touching += std::abs(low - r1.sole.depth) < 1e-6;
    }
    EXPECT_GT(deepest, r1.sole.depth - 1e-6) << rig_class_name(c);
    EXPECT_GT(touching, m1.frames / 2) << rig_class_name(c);
  }
}

// ---------------------------------------------------------------------------------------------
// the Blender round trip

TEST_F(RigWalks, BlenderRoundTripWalksAsItsSource) {
  const fs::path rt = data_dir() / "blender-roundtrip";
  SKIP_WITHOUT(rt);
  for (const char* name : {"07_01.bvh", "02_01.bvh"}) {
    const BvhFile a = read_bvh(data_dir() / "cmu-walk" / name);
    const BvhFile b = read_bvh(rt / name);
    const Rig ra = rig_of(a), rb = rig_of(b);
    EXPECT_NEAR(rb.reference.height, ra.reference.height, 1e-3 * ra.reference.height) << name;
    const std::vector<Clip> own_a = true_cycles(prepare_clip(ra, a.motion, a.source, model_->clip), GaitOptions{});
    const std::vector<Clip> own_b = true_cycles(prepare_clip(rb, b.motion, b.source, model_->clip), GaitOptions{});
    EXPECT_EQ(own_b.size(), own_a.size()) << name;  // its own walking cycles are found
    const Measured ma = measure(a, {"LeftArm", "RightArm"}, {"LeftForeArm", "RightForeArm"});
    const Measured mb = measure(b, {"LeftArm", "RightArm"}, {"LeftForeArm", "RightForeArm"});
    report(std::string("blender round trip ") + name, mb, kBodyCm / rb.reference.height);
    EXPECT_NEAR(mb.pose_error, ma.pose_error, 0.1) << name;
    EXPECT_NEAR(mb.arm_low, ma.arm_low, 0.5) << name;
    EXPECT_NEAR(mb.arm_high, ma.arm_high, 0.5) << name;
    // the neck and head stand up over the chest (the generated walk is Y-up whatever the file)
    WalkOptions w;
    const Motion m = generate_walk(*model_, rb, w);
    Pose p;
    double worst = 0;
    for (int f = 0; f < m.frames; ++f) {
      forward_kinematics(b.skeleton, m.frame(f), p);
      const Vec3 neck = p.position[b.skeleton.find("Head")] - p.position[b.skeleton.find("Spine1")];
      worst = std::max(worst, std::acos(std::clamp(neck.normalized().y(), -1.0, 1.0)) * kDeg);
    }
    EXPECT_LT(worst, 25.0) << name;
  }
}

// ---------------------------------------------------------------------------------------------
// the command line

namespace {

using Ran = anyrig::testing::CliRun;
using anyrig::testing::run_anyrig;

}  // namespace

TEST_F(RigWalks, GenerateNamesTheTravelJointAndRefusesHipsThatCannotMove) {
  const fs::path bandai = data_dir() / "other-rigs/bandai-namco/dataset-2_walk_normal_001.bvh";
  const fs::path reallusion = data_dir() / "other-rigs/reallusion-cc-dragonforged/002_01.bvh";
  SKIP_WITHOUT(bandai);
  SKIP_WITHOUT(reallusion);
  const fs::path dir = anyrig::testing::temp_dir("rigs-cli");
  const fs::path model = dir / "cmu.json";
  save_model(model, *model_);
  const std::string common = " --model " + model.string() + " --backend cpu -o " + (dir / "walk.bvh").string();
  for (const auto& [mode, joint] : {std::pair{"auto", "Hips"}, {"root", "joint_Root"}, {"hips", "Hips"}, {"none", "Hips"}}) {
    const Ran r = run_anyrig("generate --rig " + bandai.string() + common + " --root-motion " + mode + " --json " +
                                 (dir / "g.json").string(), dir);
    ASSERT_EQ(r.code, 0) << mode << ": " << r.err;
    std::ifstream f(dir / "g.json");
    const std::string json((std::istreambuf_iterator<char>(f)), {});
    EXPECT_NE(json.find(std::string("\"travel_joint\": \"") + joint + "\""), std::string::npos) << mode << ": " << json;
    EXPECT_NE(json.find(std::string("\"root_motion\": \"") + mode + "\""), std::string::npos) << mode << ": " << json;
  }
  const Ran refused = run_anyrig("generate --rig " + reallusion.string() + common + " --root-motion hips", dir);
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("no position channels"), std::string::npos) << refused.err;
  EXPECT_EQ(run_anyrig("generate --rig " + bandai.string() + common + " --root-motion feet", dir).code, 2);
}
