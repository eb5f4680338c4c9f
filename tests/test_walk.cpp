// The walk method on real rigs (issue 5): the layouts find_layout finds, the canonical
// reference pose, the quality targets of walks transferred from the CMU walks to rigs of other
// families, the learned stance schedule and the cross-validated choice of solver and ridge.
// Real data comes from the shared data folder (ANYRIG_DATA, else ANYRIG_DEFAULT_DATA); tests
// that need it are skipped with a message when it is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rig/bvh.hpp"
#include "rig/limbs.hpp"
#include "motion/clip.hpp"
#include "compute/compute.hpp"
#include "evaluation/evaluate_walk.hpp"
#include "core/error.hpp"
#include "core/fileio.hpp"
#include "motion/gait.hpp"
#include "learning/model.hpp"
#include "learning/select.hpp"
#include "synthesis/synth.hpp"
#include "test_support.hpp"
#include "learning/train.hpp"
#include "learning/walk_targets.hpp"
#include "generation/generate.hpp"

using namespace anyrig;
using anyrig::testing::data_dir;
namespace fs = std::filesystem;

namespace {

std::vector<fs::path> family_files(const std::string& family) {
  return list_bvh_files({(data_dir() / family).string()});
}

std::vector<Clip> load_family(const std::string& family, ReferenceMode mode) {
  std::vector<std::string> paths;
  for (const fs::path& p : family_files(family)) paths.push_back(p.string());
  ClipOptions o;
  o.reference = mode;
  return load_clips(paths, o);
}

std::string name_of(const Skeleton& s, int j) { return j >= 0 && j < s.size() ? s.joints[j].name : "(none)"; }

}  // namespace

// ---------------------------------------------------------------------------------------------
// 4. find_layout on the real rigs and on procedural ones

TEST(WalkLayout, NameSideReadsEachNamingStyle) {
  for (const char* left : {"LeftUpLeg", "mixamorig:LeftHand", "l_thigh", "thigh_l", "CC_Base_L_Thigh", "UpperLeg_L",
                           "LHipJoint", "hand_l"})
    EXPECT_EQ(name_side(left), 1) << left;
  for (const char* right : {"RightUpLeg", "r_thigh", "CC_Base_R_Thigh", "UpperLeg_R", "RHipJoint", "calf_r"})
    EXPECT_EQ(name_side(right), -1) << right;
  for (const char* neither : {"Hips", "Spine1", "LowerBack", "Root", "Lhip", ""})
    EXPECT_EQ(name_side(neither), 0) << neither;
}

TEST(WalkLayout, ReallusionHubIsTheHipWithThighLegsToeBaseTipsAndClavicleArms) {
  const std::string fam = "other-rigs/reallusion-cc-dragonforged";
  SKIP_WITHOUT(data_dir() / fam);
  for (const fs::path& f : family_files(fam)) {
    const Skeleton s = read_bvh(f).skeleton;
    const RigLayout L = find_layout(s);
    // the hub is where the legs (below the pelvis) and the spine meet, not the pelvis
    EXPECT_EQ(name_of(s, L.hub), "CC_Base_Hip") << f;
    ASSERT_EQ(L.legs.size(), 2u) << f;
    ASSERT_EQ(L.leg_tips.size(), 2u) << f;
    EXPECT_EQ(name_of(s, L.legs[0]), "CC_Base_L_Thigh") << f;
    EXPECT_EQ(name_of(s, L.legs[1]), "CC_Base_R_Thigh") << f;
    // the tip is the joint carrying the toes, not a toe or a twist bone
    EXPECT_EQ(name_of(s, L.leg_tips[0]), "CC_Base_L_ToeBase") << f;
    EXPECT_EQ(name_of(s, L.leg_tips[1]), "CC_Base_R_ToeBase") << f;
    ASSERT_EQ(L.arms.size(), 2u) << f;
    EXPECT_EQ(name_of(s, L.arms[0]), "CC_Base_L_Clavicle") << f;
    EXPECT_EQ(name_of(s, L.arms[1]), "CC_Base_R_Clavicle") << f;
    EXPECT_TRUE(s.in_subtree(L.hub, L.legs[0]) && s.in_subtree(L.hub, L.arms[0])) << f;
  }
}

TEST(WalkLayout, BandaiNamcoLegsAndArmsLeftFirst) {
  const std::string fam = "other-rigs/bandai-namco";
  SKIP_WITHOUT(data_dir() / fam);
  for (const fs::path& f : family_files(fam)) {
    const Skeleton s = read_bvh(f).skeleton;
    const RigLayout L = find_layout(s);
    EXPECT_EQ(name_of(s, L.hub), "Hips") << f;  // not joint_Root, the ground helper above it
    ASSERT_EQ(L.legs.size(), 2u) << f;
    EXPECT_EQ(name_of(s, L.legs[0]), "UpperLeg_L") << f;
    EXPECT_EQ(name_of(s, L.legs[1]), "UpperLeg_R") << f;
    ASSERT_EQ(L.arms.size(), 2u) << f;
    EXPECT_EQ(name_of(s, L.arms[0]), "Shoulder_L") << f;
    EXPECT_EQ(name_of(s, L.arms[1]), "Shoulder_R") << f;
  }
}

TEST(WalkLayout, Lafan1HubIsHipsNotTheSimulationBone) {
  const std::string fam = "other-rigs/lafan1-karstm";
  SKIP_WITHOUT(data_dir() / fam);
  for (const fs::path& f : family_files(fam)) {
    const Skeleton s = read_bvh(f).skeleton;
    ASSERT_EQ(s.joints[0].name, "SimulationBone") << f;
    const RigLayout L = find_layout(s);
    EXPECT_EQ(name_of(s, L.hub), "Hips") << f;
    ASSERT_EQ(L.legs.size(), 2u) << f;
    EXPECT_EQ(name_of(s, L.legs[0]), "LeftUpLeg") << f;
    EXPECT_EQ(name_of(s, L.legs[1]), "RightUpLeg") << f;
  }
}

TEST(WalkLayout, CmuHubIsHipsWithTheLeftLegFirst) {
  const std::string fam = "cmu-walk";
  SKIP_WITHOUT(data_dir() / fam);
  for (const fs::path& f : family_files(fam)) {
    const Skeleton s = read_bvh(f).skeleton;
    const RigLayout L = find_layout(s);
    EXPECT_EQ(name_of(s, L.hub), "Hips") << f;
    ASSERT_EQ(L.legs.size(), 2u) << f;
    // the legs start at the zero-length LHipJoint / RHipJoint: the LeftUpLeg side first
    EXPECT_TRUE(s.in_subtree(L.legs[0], s.find("LeftUpLeg"))) << f << ": " << name_of(s, L.legs[0]);
    EXPECT_TRUE(s.in_subtree(L.legs[1], s.find("RightUpLeg"))) << f << ": " << name_of(s, L.legs[1]);
    ASSERT_EQ(L.arms.size(), 2u) << f;
    EXPECT_TRUE(s.in_subtree(L.arms[0], s.find("LeftHand"))) << f;
  }
}

TEST(WalkLayout, TwoHundredProceduralRigsHaveTwoLegsLeftFirst) {
  int named = 0;
  for (int i = 0; i < 200; ++i) {
    const SynthClip c = synth_clip(1, i, 4);
    const Skeleton& s = c.bvh.skeleton;
    const RigLayout L = find_layout(s);
    ASSERT_EQ(L.legs.size(), 2u) << c.name;
    ASSERT_EQ(L.leg_tips.size(), 2u) << c.name;
    for (int l = 0; l < 2; ++l) {
      EXPECT_TRUE(s.in_subtree(L.legs[l], L.leg_tips[l])) << c.name;  // each tip on its own leg
      EXPECT_TRUE(s.in_subtree(L.hub, L.legs[l])) << c.name;
    }
    // the procedural rigs name their sides (Left/Right, l_/r_, _l/_r, LHip...): left first
    const int a = name_side(s.joints[L.legs[0]].name), b = name_side(s.joints[L.legs[1]].name);
    EXPECT_EQ(a, 1) << c.name << ": " << s.joints[L.legs[0]].name << " / " << s.joints[L.legs[1]].name;
    EXPECT_EQ(b, -1) << c.name << ": " << s.joints[L.legs[0]].name << " / " << s.joints[L.legs[1]].name;
    named += a == 1 && b == -1;
  }
  EXPECT_EQ(named, 200);
}

// ---------------------------------------------------------------------------------------------
// 5. The canonical reference pose stands upright on every family

namespace {

// The checks of one canonical reference, in normalised units (height 1, feet on y = 0).
void expect_upright(const Skeleton& s, const Reference& r, const std::string& what) {
  const RigLayout L = find_layout(s);
  EXPECT_EQ(r.source, "canonical") << what;
  ASSERT_EQ(L.legs.size(), 2u) << what;
  ASSERT_EQ(L.arm_tips.size(), 2u) << what;
  ASSERT_GE(L.head, 0) << what;
  const Vec3& hub = r.joints[L.hub];
  EXPECT_NEAR(hub.x(), 0, 1e-12) << what;
  EXPECT_NEAR(hub.z(), 0, 1e-12) << what;
  // hips at 0.5 to 0.7 of the height (legs straight down; a human's hip joint is at about 0.53
  // of the stature, and the height here runs to the highest joint or End Site, often the head
  // joint rather than the crown, which makes it a little more)
  EXPECT_GT(hub.y(), 0.5) << what;
  EXPECT_LT(hub.y(), 0.7) << what;
  // the feet on the ground (within 5% of the height: the tip joint sits above its toe's End
  // Site on some rigs), the left foot on +X (left = up x forward with the body facing +Z)
  const Vec3 &lf = r.joints[L.leg_tips[0]], &rf = r.joints[L.leg_tips[1]];
  EXPECT_LT(lf.y(), 0.05) << what << ": " << name_of(s, L.leg_tips[0]);
  EXPECT_LT(rf.y(), 0.05) << what << ": " << name_of(s, L.leg_tips[1]);
  EXPECT_GT(lf.x(), 0) << what;
  EXPECT_LT(rf.x(), 0) << what;
  // arms out to the sides (T-pose: the hands a third of the height or more from the middle)
  const Vec3 &la = r.joints[L.arm_tips[0]], &ra = r.joints[L.arm_tips[1]];
  EXPECT_GT(la.x(), 0.3) << what << ": " << name_of(s, L.arm_tips[0]);
  EXPECT_LT(ra.x(), -0.3) << what << ": " << name_of(s, L.arm_tips[1]);
  // the head at the top
  EXPECT_GT(r.joints[L.head].y(), 0.85) << what << ": " << name_of(s, L.head);
  // and the body (extras left out, rig/body.hpp) spans y = 0 to 1
  double lo = 1e300, hi = -1e300;
  for (int j = 0; j < s.size(); ++j) {
    if (L.height_counts(j)) lo = std::min(lo, r.joints[j].y()), hi = std::max(hi, r.joints[j].y());
    if (L.end_site_counts(j)) lo = std::min(lo, r.end_sites[j].y()), hi = std::max(hi, r.end_sites[j].y());
  }
  EXPECT_NEAR(lo, 0, 1e-12) << what;
  EXPECT_NEAR(hi, 1, 1e-12) << what;
  std::printf("[reference] %-48s hub y %.3f, feet y %.4f %.4f x %+.3f %+.3f, hands x %+.3f %+.3f, head y %.3f\n",
              what.c_str(), hub.y(), lf.y(), rf.y(), lf.x(), rf.x(), la.x(), ra.x(), r.joints[L.head].y());
}

}  // namespace

TEST(CanonicalReference, StandsUprightOnOneFileOfEachFamily) {
  int done = 0;
  for (const char* fam : {"cmu-walk", "other-rigs/bandai-namco", "other-rigs/lafan1-karstm",
                          "other-rigs/reallusion-cc-dragonforged", "other-rigs/cmu-3dsmax-friendly"}) {
    if (!fs::is_directory(data_dir() / fam)) continue;
    const fs::path f = family_files(fam).front();
    const BvhFile b = read_bvh(f);
    expect_upright(b.skeleton, make_rig(b.skeleton, &b.motion, f.string(), ReferenceMode::canonical).reference,
                   f.filename().string() + " (" + fam + ")");
    ++done;
  }
  if (done < 5) GTEST_SKIP() << "checked " << done << " of 5 families; the others are missing under " << data_dir();
}

TEST(CanonicalReference, StandsUprightWithoutMotionWhereTheRestPoseLiesOnItsSide) {
  int done = 0;
  for (const char* fam : {"other-rigs/bandai-namco", "other-rigs/lafan1-karstm"}) {
    if (!fs::is_directory(data_dir() / fam)) continue;
    const fs::path f = family_files(fam).front();
    const BvhFile b = read_bvh(f);
    // the premise: the paper's reference finds no upright rest pose on these rigs
    EXPECT_NE(make_rig(b.skeleton, nullptr, f.string(), ReferenceMode::paper).reference.source, "rest") << f;
    const Rig without_rig = make_rig(b.skeleton, nullptr, f.string(), ReferenceMode::canonical);
  const Reference& without = without_rig.reference;
    expect_upright(b.skeleton, without, f.filename().string() + " without motion");
    // the names tell left from right, but a rest pose that does not stand would take the
    // shapes of side branches (face, fingers) from the first frame: these rigs have none, so
    // the motion changes nothing
    EXPECT_TRUE(without.wants_motion) << f;
    const Rig with_rig = make_rig(b.skeleton, &b.motion, f.string(), ReferenceMode::canonical);
  const Reference& with = with_rig.reference;
    for (int j = 0; j < b.skeleton.size(); ++j) EXPECT_LT((with.joints[j] - without.joints[j]).norm(), 1e-12) << f;
    ++done;
  }
  if (done == 0) GTEST_SKIP() << "no real data at " << data_dir() << " (set ANYRIG_DATA)";
}

// ---------------------------------------------------------------------------------------------
// The CMU walks, read once for the tests below (canonical reference and the paper's)

class CmuWalks : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::is_directory(data_dir() / "cmu-walk")) return;
    canonical_ = new std::vector<Clip>(load_family("cmu-walk", ReferenceMode::canonical));
    paper_ = new std::vector<Clip>(load_family("cmu-walk", ReferenceMode::paper));
    compute_ = make_compute("cpu").release();
  }
  static void TearDownTestSuite() {
    delete canonical_;
    delete paper_;
    delete compute_;
    canonical_ = paper_ = nullptr;
    compute_ = nullptr;
  }
  void SetUp() override {
    if (!canonical_) GTEST_SKIP() << "no real data at " << (data_dir() / "cmu-walk") << " (set ANYRIG_DATA)";
  }

  // The options `anyrig evaluate` uses by default (default_train_options, as TrainArgs::options): the walk
  // method with position,offset features and the exact solve (ridge kWalkRidge where
  // cross-validation does not choose), and the paper's method for the "paper" row.
  static TrainOptions walk_options() { return default_train_options(Method::walk); }
  static TrainOptions paper_options() { return default_train_options(Method::paper); }
  // cmd_evaluate_walk's: split 0.8 by subject, seed 1, and (neither --solver nor --ridge given)
  // solver and ridge chosen by cross-validation on the training side
  static WalkEvaluateOptions evaluate_options(std::uint64_t seed = 1) {
    WalkEvaluateOptions w;
    w.split.split = 0.8;
    w.split.seed = seed;
    w.by_subject = true;
    w.select = true;
    w.check();
    return w;
  }

  static std::vector<Clip>* canonical_;
  static std::vector<Clip>* paper_;
  static Compute* compute_;
};

std::vector<Clip>* CmuWalks::canonical_ = nullptr;
std::vector<Clip>* CmuWalks::paper_ = nullptr;
Compute* CmuWalks::compute_ = nullptr;

namespace {

void print_rows(const std::string& title, const WalkEvaluation& ev) {
  std::printf("[quality] %s: %d train clips, %d test clips (%d cycles), solver %s ridge %g\n", title.c_str(),
              ev.train_clips, ev.test_clips, ev.test_cycles, solver_name(ev.solver), ev.ridge);
  for (const auto& [row, q] : ev.rows)
    std::printf("[quality]   %-24s pose %8.3f cm  stride %6.3f  skate %7.3f cm/s  penetration %7.3f cm  (%d clips)\n",
                row.c_str(), q.pose_error_cm, q.stride_ratio, q.foot_skate_cm_per_s, q.penetration_cm,
                ev.scored.count(row) ? ev.scored.at(row) : 0);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// 6. Quality targets (issue 5): trained on every CMU walk, tested on each other family

class TransferQuality : public CmuWalks, public ::testing::WithParamInterface<const char*> {};

TEST_P(TransferQuality, MethodMeetsTheIssueTargets) {
  const std::string fam = GetParam();
  SKIP_WITHOUT(data_dir() / fam);
  const std::vector<Clip> test = load_family(fam, ReferenceMode::canonical);
  const std::vector<Clip> paper_test = load_family(fam, ReferenceMode::paper);
  const WalkEvaluation ev = evaluate_walk_transfer(*canonical_, *paper_, test, paper_test, walk_options(),
                                                   paper_options(), evaluate_options(), *compute_);
  print_rows(fam + " (trained on every CMU walk)", ev);
  ASSERT_TRUE(ev.rows.count("method") && ev.rows.count("real_walk") && ev.rows.count("nearest_joint")) << fam;
  EXPECT_GT(ev.scored.at("method"), 0) << fam;
  const WalkQuality& m = ev.rows.at("method");
  const WalkQuality& real = ev.rows.at("real_walk");
  const WalkQuality& nearest = ev.rows.at("nearest_joint");
  RecordProperty("pose_error_cm", std::to_string(m.pose_error_cm));
  RecordProperty("stride_ratio", std::to_string(m.stride_ratio));
  RecordProperty("foot_skate_cm_per_s", std::to_string(m.foot_skate_cm_per_s));
  RecordProperty("penetration_cm", std::to_string(m.penetration_cm));
  std::printf(
      "[quality] %s targets: pose %.2f <= 18 and <= 0.6 x nearest joint %.2f = %.2f; stride %.3f in [0.8, 1.2]; "
      "penetration %.3f <= 1; skate %.2f <= 1.5 x real walk %.2f = %.2f\n",
      fam.c_str(), m.pose_error_cm, nearest.pose_error_cm, 0.6 * nearest.pose_error_cm, m.stride_ratio,
      m.penetration_cm, m.foot_skate_cm_per_s, real.foot_skate_cm_per_s, 1.5 * real.foot_skate_cm_per_s);
  // NaN fails every comparison below, so a row that was not computed fails too
  EXPECT_LE(m.pose_error_cm, 18.0) << fam;
  EXPECT_GE(m.stride_ratio, 0.8) << fam;
  EXPECT_LE(m.stride_ratio, 1.2) << fam;
  EXPECT_LE(m.penetration_cm, 1.0) << fam;
  EXPECT_LE(m.foot_skate_cm_per_s, 1.5 * real.foot_skate_cm_per_s) << fam;
  EXPECT_LE(m.pose_error_cm, 0.6 * nearest.pose_error_cm) << fam;
}

INSTANTIATE_TEST_SUITE_P(OtherRigs, TransferQuality,
                         ::testing::Values("other-rigs/bandai-namco", "other-rigs/lafan1-karstm",
                                           "other-rigs/reallusion-cc-dragonforged"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string n = fs::path(info.param).filename().string();
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST_F(CmuWalks, SplitBySubjectMeanPoseErrorOverFiveSeeds) {
  double sum = 0;
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const WalkEvaluation ev =
        evaluate_walk_split(*canonical_, *paper_, walk_options(), paper_options(), evaluate_options(seed), *compute_);
    print_rows("cmu-walk split by subject, seed " + std::to_string(seed), ev);
    ASSERT_TRUE(ev.rows.count("method")) << "seed " << seed;
    const double e = ev.rows.at("method").pose_error_cm;
    EXPECT_TRUE(std::isfinite(e)) << "seed " << seed;
    sum += e, ++n;
  }
  const double mean = sum / n;
  RecordProperty("mean_pose_error_cm", std::to_string(mean));
  std::printf("[quality] cmu-walk split by subject, seeds 1-5: mean method pose error %.3f cm (target <= 12)\n", mean);
  EXPECT_LE(mean, 12.0);
}

// ---------------------------------------------------------------------------------------------
// 7. The stance schedule of the CMU walks

TEST_F(CmuWalks, StanceScheduleHasTheLeftFootDownFirstAndTheRightHalfACycleLater) {
  const int T = kWalkFrames;
  const std::vector<double> s = stance_schedule(*canonical_, T, GaitOptions{});
  ASSERT_EQ(s.size(), 2u * T);
  auto left = [&](int t) { return s[((t % T) + T) % T]; };
  auto right = [&](int t) { return s[T + ((t % T) + T) % T]; };
  for (double v : s) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 1.0);
  }
  // phase 0 is the left foot's contact: planted through the first quarter of the cycle, in the
  // air around three quarters
  for (int t = 0; t <= T / 4; ++t) EXPECT_GT(left(t), 0.9) << "left, phase " << t;
  for (int t = 7 * T / 10; t <= 8 * T / 10; ++t) EXPECT_LT(left(t), 0.2) << "left, phase " << t;
  // the right foot the reverse, half a cycle later: in the air around a quarter, planted from
  // its contact near T/2 to three quarters. Its contact is not exactly at T/2 in every cycle (the
  // left's defines phase 0 and is exact), so its share rises over a few frames: planted in more
  // than 90% of the cycles from T/2 + T/10 on, and over 90% on average from T/2.
  for (int t = 2 * T / 10; t <= 3 * T / 10; ++t) EXPECT_LT(right(t), 0.2) << "right, phase " << t;
  double mean = 0;
  for (int t = T / 2; t <= 3 * T / 4; ++t) mean += right(t) / (3 * T / 4 - T / 2 + 1);
  EXPECT_GT(mean, 0.9);
  for (int t = T / 2 + T / 10; t <= 3 * T / 4; ++t) EXPECT_GT(right(t), 0.9) << "right, phase " << t;
  // the right foot comes down within a tenth of a cycle of T/2 (its share crosses one half)
  int rise = -1;
  for (int t = T / 4; t < T && rise < 0; ++t)
    if (right(t) >= 0.5) rise = t;
  EXPECT_NEAR(rise, T / 2, T / 10);
  // walking, not running: in nearly every cycle some foot is down at every phase
  for (int t = 0; t < T; ++t) EXPECT_GT(left(t) + right(t), 0.95) << "phase " << t;
  std::printf(
      "[stance] T = %d: left at 0, T/4, T/2, 3T/4: %.2f %.2f %.2f %.2f; right: %.2f %.2f %.2f %.2f; right "
      "crosses 0.5 at %d\n",
      T, left(0), left(T / 4), left(T / 2), left(3 * T / 4), right(0), right(T / 4), right(T / 2), right(3 * T / 4),
      rise);
}

TEST_F(CmuWalks, PhaseAlignedCyclesPutEveryContactAtTheSamePhase) {
  const int T = kWalkFrames;
  std::vector<double> phases;
  const std::vector<Clip> cycles = phase_aligned_cycles(*canonical_, T, GaitOptions{}, &phases);
  ASSERT_EQ(phases.size(), static_cast<std::size_t>(kCycleEvents));
  EXPECT_LT(phases[0], phases[1]);
  EXPECT_LT(phases[1], phases[2]);
  EXPECT_NEAR(phases[1], 0.5, 0.1);  // the right foot strikes about half a cycle in
  // the stance schedule on the warped phases: the share of cycles with the right foot down
  // goes from below a tenth to above nine tenths within a few frames of its common strike
  // (unwarped, the strike spreads over a tenth of a cycle or more)
  auto spread = [&](const std::vector<double>& s) {
    int first = -1, last = -1;
    for (int t = T / 4; t < 3 * T / 4; ++t) {
      if (first < 0 && s[T + t] > 0.1) first = t;
      if (last < 0 && s[T + t] > 0.9) last = t;
    }
    return last - first;
  };
  const std::vector<double> warped = stance_schedule(*canonical_, T, GaitOptions{}, &phases);
  const std::vector<double> plain = stance_schedule(*canonical_, T, GaitOptions{});
  EXPECT_LE(spread(warped), 3);
  EXPECT_LT(spread(warped), spread(plain));
  std::printf("[phases] right off %.3f, right strike %.3f, left off %.3f; right strike spread %d frames warped, %d not\n",
              phases[0], phases[1], phases[2], spread(warped), spread(plain));
  EXPECT_EQ(cycles.size(), walking_cycles(*canonical_, T, GaitOptions{}).size());
}

TEST_F(CmuWalks, PeakGainsGiveTheAveragedSwingBackAndOldModelsLoadWithout) {
  const Model m = train_model(*canonical_, walk_options(), *compute_);
  ASSERT_EQ(m.peak_gain.size(), 3u * m.k());
  double most = 0;
  for (double g : m.peak_gain) {
    EXPECT_GE(g, 1.0);
    EXPECT_LE(g, kMaxPeakGain);
    most = std::max(most, g);
  }
  EXPECT_GT(most, 1.05);  // some cluster's average swings noticeably less than its cycles
  // the gained prediction swings more: the arm swing of the generated walk, as solved (the
  // learned arm swing, which would bring both to the same share of the arm, left out)
  Model gained = m;
  gained.arm_swing = 0;
  Model plain = gained;
  plain.peak_gain.clear();
  const Clip& c = canonical_->front();
  const Clip with = motion_as_clip(c.rig, generate_walk(gained, c.rig, WalkOptions{}), c.source);
  const Clip without = motion_as_clip(c.rig, generate_walk(plain, c.rig, WalkOptions{}), c.source);
  EXPECT_GT(arm_swing_ratio(with, without), 1.0);
  // a model file without peak_gain (written before it) loads and predicts without it
  const fs::path file = fs::temp_directory_path() / "anyrig_peak_gain_model.json";
  save_model(file, plain);
  EXPECT_TRUE(load_model(file).peak_gain.empty());
  save_model(file, m);
  EXPECT_EQ(load_model(file).peak_gain, m.peak_gain);
  fs::remove(file);
}

// The feet on the ground (retarget.cpp ground_feet): the model keeps its training cycles' mean
// foot clearance; in the generated walk a foot in stance stays on the ground (its lowest joint
// within 3.5 cm of its stance level wherever the learned schedule has it down, from a tenth of
// the cycle after the contact; the heel rising late in stance: 2.2 cm; before the leg IK the
// stance foot of this walk rose 6.5 cm while the other foot's toe, swinging through, was the
// lowest point; at the heel strike itself, the toes up and the heel down, the ankle is its
// standing height over the ground, 4.1 cm over the flat foot's lowest joint, where the clip's
// real cycles rise 5.7) and
// the swing rises to the learned clearance (within 10%; without it, it rises less).
TEST_F(CmuWalks, StanceFeetStayFlatAndTheSwingRisesToTheLearnedClearance) {
  const Model m = train_model(*canonical_, walk_options(), *compute_);
  std::vector<double> phases;
  const std::vector<Clip> cycles = phase_aligned_cycles(*canonical_, m.frames, GaitOptions{}, &phases);
  // a mean over the subjects of each one's mean over its cycles (not over the cycles: subject
  // 16 walks 44 of them, 08 one)
  std::map<std::string, std::pair<double, int>> by_subject;
  double sum = 0;
  for (const Clip& c : cycles) {
    by_subject[c.subject].first += 0.5 * (foot_lift(c, 0) + foot_lift(c, 1));
    ++by_subject[c.subject].second;
    sum += 0.5 * (foot_lift(c, 0) + foot_lift(c, 1));
  }
  double of_subjects = 0;
  for (const auto& [subject, v] : by_subject) of_subjects += v.first / v.second / by_subject.size();
  EXPECT_NEAR(m.foot_clearance, of_subjects, 1e-12);
  EXPECT_GT(std::abs(of_subjects - sum / cycles.size()), 1e-6);
  EXPECT_GT(m.foot_clearance, 0.03);  // heights: 5 cm and more of a 170 cm body
  EXPECT_LT(m.foot_clearance, 0.2);
  Model unlifted = m;
  unlifted.foot_clearance = 0;
  const Clip& c = canonical_->front();
  const Clip walk = motion_as_clip(c.rig, generate_walk(m, c.rig, WalkOptions{}), c.source);
  const Clip low = motion_as_clip(c.rig, generate_walk(unlifted, c.rig, WalkOptions{}), c.source);
  const double lift = 0.5 * (foot_lift(walk, 0) + foot_lift(walk, 1));
  const double unlifted_lift = 0.5 * (foot_lift(low, 0) + foot_lift(low, 1));
  EXPECT_NEAR(lift, m.foot_clearance, 0.1 * m.foot_clearance);
  EXPECT_LT(unlifted_lift, lift);
  const int T = m.frames;
  // phases since leg l's contact (where its stance share rises through a half)
  auto since_contact = [&](int l, int t) {
    const double* share = m.stance.data() + static_cast<std::size_t>(l) * T;
    for (int d = 0; d < T; ++d) {
      const int p = ((t - d) % T + T) % T;
      if (share[p] >= 0.5 && share[(p - 1 + T) % T] < 0.5) return d;
    }
    return T;
  };
  // the most a foot's lowest joint stands over its level wherever the schedule has it down,
  // from `after` phases past the contact on
  auto stance_rise = [&](const Clip& k, int after) {
    double most = 0;
    for (int l = 0; l < 2; ++l) {
      std::vector<double> h(k.frames);
      const FootPoints points = foot_points(k.rig, l);
      for (int f = 0; f < k.frames; ++f) h[f] = k.pos(f, lowest_foot_joint(k, points, f)).y();
      const double level = *std::min_element(h.begin(), h.end());
      for (int f = 0; f < k.frames; ++f) {
        const int t = static_cast<int>(std::lround(static_cast<double>(f) * T / k.frames)) % T;
        if (m.stance[static_cast<std::size_t>(l) * T + t] >= 0.95 && since_contact(l, t) >= after)
          most = std::max(most, h[f] - level);
      }
    }
    return most;
  };
  const double worst = stance_rise(walk, 0), settled = stance_rise(walk, T / 10);
  double real_worst = 0;  // the same over the clip's real cycles
  for (const Clip& t : true_cycles(c, GaitOptions{})) real_worst = std::max(real_worst, stance_rise(t, 0));
  // flat once the heel is down; at the heel strike, the toes up, the heel on the ground (the
  // ankle at its standing height: retarget.cpp foot_sole), no higher than the real walk's
  EXPECT_LT(settled * 170, 3.5);
  EXPECT_LT(worst, real_worst);
  std::printf("[feet] stance foot at most %.2f cm over its level after the heel strike, %.2f at it (real cycles: %.2f)\n",
              170 * settled, 170 * worst, 170 * real_worst);
  std::printf("[feet] clearance learned %.1f cm, generated %.1f cm (%.1f cm without the lift)\n", 170 * m.foot_clearance,
              170 * lift, 170 * unlifted_lift);
}

// The arms swung to the learned share of the arm (generation/arm_swing.hpp): the model keeps
// its training cycles' hand travel over arm length (a mean over subjects); the generated walk's
// hands travel that share of this rig's arm (within 3%), further than as solved without it
// (where the prediction, a mean of cycles, swings 0.56 of this rig's arm against the 0.65 of
// the cycles),
// and nothing but the shoulders and elbows differs in the file.
TEST_F(CmuWalks, TheHandsSwingTheLearnedShareOfTheArm) {
  const Model m = train_model(*canonical_, walk_options(), *compute_);
  std::vector<double> phases;
  const std::vector<Clip> cycles = phase_aligned_cycles(*canonical_, m.frames, GaitOptions{}, &phases);
  std::map<std::string, std::pair<double, int>> by_subject;
  for (const Clip& c : cycles)
    for (int a = 0; a < 2; ++a) {
      by_subject[c.subject].first += arm_swing(c, a) / arm_length(c.rig, a);
      ++by_subject[c.subject].second;
    }
  double of_subjects = 0;
  for (const auto& [subject, v] : by_subject) of_subjects += v.first / v.second / by_subject.size();
  EXPECT_NEAR(m.arm_swing, of_subjects, 1e-12);
  EXPECT_GT(m.arm_swing, 0.3);
  EXPECT_LT(m.arm_swing, 1.2);
  Model plain = m;
  plain.arm_swing = 0;
  const Clip& c = canonical_->front();
  const Motion swung = generate_walk(m, c.rig, WalkOptions{}), solved = generate_walk(plain, c.rig, WalkOptions{});
  const Clip walk = motion_as_clip(c.rig, swung, c.source), still = motion_as_clip(c.rig, solved, c.source);
  double share = 0, plain_share = 0;
  for (int a = 0; a < 2; ++a) {
    share += 0.5 * arm_swing(walk, a) / arm_length(c.rig, a);
    plain_share += 0.5 * arm_swing(still, a) / arm_length(c.rig, a);
  }
  EXPECT_NEAR(share, m.arm_swing, 0.03 * m.arm_swing);
  EXPECT_LT(plain_share, 0.9 * share);
  std::vector<bool> turned(c.rig.size(), false);
  for (int a = 0; a < 2; ++a) turned[arm_bones(c.rig, a).root] = turned[arm_bones(c.rig, a).middle] = true;
  double kept = 0, moved = 0;
  for (const Joint& j : c.rig.skeleton.joints) {
    const int index = static_cast<int>(&j - c.rig.skeleton.joints.data());
    for (std::size_t ch = 0; ch < j.channels.size(); ++ch)
      for (int f = 0; f < swung.frames; ++f) {
        const double d = std::abs(swung.frame(f)[j.first_channel + ch] - solved.frame(f)[j.first_channel + ch]);
        (turned[index] ? moved : kept) = std::max(turned[index] ? moved : kept, d);
      }
  }
  EXPECT_EQ(kept, 0.0);
  EXPECT_GT(moved, 1.0);  // degrees
  // the model file keeps it; one written before it (no key) loads with none
  const fs::path file = fs::temp_directory_path() / "anyrig_arm_swing_model.json";
  save_model(file, m);
  EXPECT_EQ(load_model(file).arm_swing, m.arm_swing);
  save_model(file, plain);
  EXPECT_EQ(load_model(file).arm_swing, 0.0);
  fs::remove(file);
  std::printf("[arms] learned %.2f of the arm, generated %.2f (%.2f as solved)\n", m.arm_swing, share, plain_share);
}

// A joint of a new rig takes a cluster of its own body part (Model::cluster_parts): on the
// Reallusion rig the upper arm's joint (CC_Base_L_Upperarm, 0.2 heights out from the spine,
// where no CMU joint stands) was nearest to the cluster of CMU's LeftUpLeg, and walked with a
// hip's bone, pointing down: the clavicle hung 55 degrees. Now every body joint of every family
// is in a cluster that holds its part (where any cluster does: no CMU joint stands above the
// hips, so a root helper has none), and the shoulder end of the clavicle is nearer the real
// walk's height above the hub: 6 cm high (CMU's clavicle rises, and it now walks with it)
// where it was 9.5 cm low. And a joint at the end of a limb's long bone walks with a cluster
// of that bone (rig/limbs.hpp long_bone_ends): Reallusion's elbow (CC_Base_L_Forearm, its upper
// arm 0.145 heights long, where CMU's is 0.204) was nearer to the cluster of CMU's wrists, and
// its upper arm walked as CMU's forearm, tilted forward as an elbow bends; with CMU's elbows
// the generated walk's joints are nearer the real walk's.
TEST_F(CmuWalks, EveryJointWalksWithAClusterOfItsOwnBodyPartAndLongBone) {
  const Model m = train_model(*canonical_, walk_options(), *compute_);
  ASSERT_EQ(m.cluster_parts.size(), static_cast<std::size_t>(m.k()));
  int any = 0;
  for (int c = 0; c < m.k(); ++c) {
    EXPECT_EQ(m.cluster_parts[c] != 0, m.sizes[c] > 0) << c;  // an empty cluster holds no part
    any |= m.cluster_parts[c];
  }
  Model anywhere = m;
  anywhere.cluster_parts.clear();
  Model parts_only = m;  // as a model written before the long bones
  for (int& bits : parts_only.cluster_parts) bits &= (1 << kBodyRoles) - 1;
  int rigs = 0, bones = 0;
  for (const char* fam : {"other-rigs/bandai-namco", "other-rigs/lafan1-karstm", "other-rigs/reallusion-cc-dragonforged",
                          "other-rigs/cmu-3dsmax-friendly"}) {
    const std::vector<fs::path> files = family_files(fam);
    if (files.empty()) continue;
    const BvhFile b = read_bvh(files.front());
    const Rig rig = make_rig(b.skeleton, &b.motion, b.source, ReferenceMode::canonical);
    std::vector<int> labels;
    predict_curves(m, rig, &labels);
    const std::vector<LongBone> ends = long_bone_ends(rig);
    for (int j = 0; j < rig.size(); ++j) {
      if (!rig.layout.body(j) || !(any & (1 << static_cast<int>(rig.layout.roles[j].role)))) continue;
      const int bits = part_bits(rig.layout.roles[j].role, ends[j]);
      EXPECT_EQ(m.cluster_parts[labels[j]] & bits, bits) << fam << " " << rig.skeleton.joints[j].name;
      bones += ends[j] != LongBone::none;
    }
    ++rigs;
  }
  ASSERT_EQ(rigs, 4);
  EXPECT_EQ(bones, 4 * 8);  // elbows, wrists, knees and ankles of every family
  const std::vector<fs::path> files = family_files("other-rigs/reallusion-cc-dragonforged");
  const fs::path file = files.front().parent_path() / "007_01.bvh";
  const std::vector<Clip> real = load_clips({file.string()}, m.clip);
  const Clip& c = real.front();
  const int upper = c.rig.skeleton.find("CC_Base_L_Upperarm");
  ASSERT_GE(upper, 0);
  std::vector<int> was, now;
  predict_curves(anywhere, c.rig, &was);
  predict_curves(m, c.rig, &now);
  EXPECT_FALSE(m.cluster_parts[was[upper]] & (1 << static_cast<int>(BodyRole::arm)));  // the premise
  EXPECT_TRUE(m.cluster_parts[now[upper]] & (1 << static_cast<int>(BodyRole::arm)));
  // the shoulder's height above the hub, generated and real (cycle means, cm)
  auto height = [&](const Clip& k) {
    double y = 0;
    for (int f = 0; f < k.frames; ++f) y += (k.pos(f, upper) - k.pos(f, k.rig.layout.hub)).y() / k.frames;
    return 170 * y;
  };
  const std::vector<Clip> truths = true_cycles(c, GaitOptions{});
  ASSERT_FALSE(truths.empty());
  double real_y = 0;
  for (const Clip& t : truths) real_y += height(t) / truths.size();
  const double gen_y = height(motion_as_clip(c.rig, generate_walk(m, c.rig, WalkOptions{}), c.source));
  const double old_y = height(motion_as_clip(c.rig, generate_walk(anywhere, c.rig, WalkOptions{}), c.source));
  EXPECT_LT(std::abs(gen_y - real_y), 7.0);
  EXPECT_LT(std::abs(gen_y - real_y), std::abs(old_y - real_y));
  std::printf("[parts] Reallusion shoulder %.1f cm above the hub (real %.1f; with any cluster %.1f)\n", gen_y, real_y, old_y);
  // the elbow: with the parts alone, a cluster of CMU's wrists; with the long bones, its elbows
  const int elbow = c.rig.skeleton.find("CC_Base_L_Forearm");
  ASSERT_GE(elbow, 0);
  std::vector<int> parts_labels;
  predict_curves(parts_only, c.rig, &parts_labels);
  const int upper_bit = long_bone_bit(BodyRole::arm, LongBone::upper);
  const int lower_bit = long_bone_bit(BodyRole::arm, LongBone::lower);
  EXPECT_TRUE(m.cluster_parts[parts_labels[elbow]] & lower_bit);  // the premise
  EXPECT_FALSE(m.cluster_parts[parts_labels[elbow]] & upper_bit);
  EXPECT_TRUE(m.cluster_parts[now[elbow]] & upper_bit);
  // the walk's pose error against the clip's real cycles (evaluate's measure, cm): lower with the elbows
  auto distance = [&](const Model& model) {
    const Clip g = motion_as_clip(c.rig, generate_walk(model, c.rig, WalkOptions{}), c.source);
    return mean_quality(g, truths, QualityOptions{}).pose_error_cm;
  };
  const double with_bones = distance(m), parts_alone = distance(parts_only);
  EXPECT_LT(with_bones, parts_alone - 1.0);
  std::printf("[parts] Reallusion pose error %.2f cm (with the parts alone %.2f)\n", with_bones,
              parts_alone);
}

namespace {

// Pearson's correlation of two series of one length (0 where either is constant).
double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i] / a.size(), mb += b[i] / b.size();
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ab += (a[i] - ma) * (b[i] - mb), aa += (a[i] - ma) * (a[i] - ma), bb += (b[i] - mb) * (b[i] - mb);
  return aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0.0;
}

}  // namespace

// Walks held out by speed (every fifth clip in order of speed, from slow to brisk, none at
// either end of the range), the model trained on the others: generated at each held-out walk's
// speed, the stride is the held-out walk's within 10% on the mean and for two in three walks
// (some subjects take longer strides than others at the same speed: CMU 07 and 08 by a fifth
// and more), and nearer than the mean walk's. The feet lift and the arms swing as the held-out
// walks do on the mean (ratio of means within 0.85-1.15); a brisk walk's feet higher than a slow
// one's, as in the real walks, each nearer its own than with the mean pace's clearance; and at
// five speeds the walk reaches the peaks asked of it, each hand swinging with the other side's
// foot.
TEST_F(CmuWalks, GeneratingAtAHeldOutWalksSpeedGivesItsStrideLiftAndSwing) {
  struct Walk {
    double speed = 0, stride = 0;  // heights per second, heights
    double lift = 0, swing = 0;    // foot_lift (heights), arm swing over the arm's length
    std::size_t clip = 0;
  };
  auto peaks = [](const Clip& k, double& lift, double& swing) {
    lift = 0.5 * (foot_lift(k, 0) + foot_lift(k, 1));
    swing = 0.5 * (arm_swing(k, 0) / arm_length(k.rig, 0) + arm_swing(k, 1) / arm_length(k.rig, 1));
  };
  std::vector<Walk> walks;
  for (std::size_t i = 0; i < canonical_->size(); ++i) {
    const std::vector<GaitCycle> cycles = find_cycles((*canonical_)[i], GaitOptions{});
    if (cycles.empty()) continue;
    Walk w;
    w.clip = i;
    for (const GaitCycle& g : cycles)
      w.speed += g.stride / g.seconds / cycles.size(), w.stride += g.stride / cycles.size();
    const std::vector<Clip> truths = true_cycles((*canonical_)[i], GaitOptions{});
    for (const Clip& t : truths) {
      double lift = 0, swing = 0;
      peaks(t, lift, swing);
      w.lift += lift / truths.size(), w.swing += swing / truths.size();
    }
    walks.push_back(w);
  }
  std::sort(walks.begin(), walks.end(), [](const Walk& a, const Walk& b) { return a.speed < b.speed; });
  ASSERT_GE(walks.size(), 20u);
  std::vector<Clip> train;
  std::vector<Walk> held;
  for (std::size_t r = 0; r < walks.size(); ++r)
    if (r % 5 == 2 && r + 2 < walks.size())
      held.push_back(walks[r]);
    else
      train.push_back((*canonical_)[walks[r].clip]);
  const Model m = train_model(train, walk_options(), *compute_);
  ASSERT_TRUE(m.pace.known());
  ASSERT_GT(m.pace.arm_swing_slope, 0.0);  // within a walker, a brisker walk swings further
  ASSERT_GT(m.pace.foot_clearance_slope, 0.0);
  Model flat = m;  // the mean pace's peaks at every speed
  flat.pace.foot_clearance_slope = flat.pace.arm_swing_slope = 0;
  double worst = 0, sum = 0, mean_walk = 0;
  std::size_t within = 0;
  // sums of real and generated peaks, over the held-out walks and the slow and brisk halves
  double real_lift = 0, real_swing = 0, gen_lift = 0, gen_swing = 0, flat_lift_err = 0, flat_swing_err = 0;
  double lift_err = 0, swing_err = 0;  // mean absolute errors, generated and with the mean pace's peaks
  double half[2][4] = {};  // slow, brisk: real lift, generated lift, real swing, generated swing
  for (std::size_t h = 0; h < held.size(); ++h) {
    const Walk& w = held[h];
    const Clip& c = (*canonical_)[w.clip];
    Pace pace;
    pace.speed = w.speed * kBodyMetres;
    PaceResult got, plain;
    const Motion walk = generate_walk(m, c.rig, WalkOptions{}, pace, &got);
    generate_walk(m, c.rig, WalkOptions{}, Pace{}, &plain);
    double lift = 0, swing = 0, flat_lift = 0, flat_swing = 0;
    peaks(motion_as_clip(c.rig, walk, c.source), lift, swing);
    peaks(motion_as_clip(c.rig, generate_walk(flat, c.rig, WalkOptions{}, pace), c.source), flat_lift, flat_swing);
    std::printf("[pace] %-12s %.2f m/s: foot lift %.1f cm (true %.1f, mean pace's %.1f), arm swing %.2f (true %.2f, "
                "mean pace's %.2f)\n",
                c.source.substr(c.source.find_last_of('/') + 1).c_str(), pace.speed, 170 * lift, 170 * w.lift,
                170 * flat_lift, swing, w.swing, flat_swing);
    real_lift += w.lift, real_swing += w.swing, gen_lift += lift, gen_swing += swing;
    lift_err += std::abs(lift - w.lift), swing_err += std::abs(swing - w.swing);
    flat_lift_err += std::abs(flat_lift - w.lift), flat_swing_err += std::abs(flat_swing - w.swing);
    double* q = half[2 * h >= held.size()];
    q[0] += w.lift, q[1] += lift, q[2] += w.swing, q[3] += swing;
    const double err = std::abs(got.stride / w.stride - 1), plain_err = std::abs(plain.stride / w.stride - 1);
    std::printf("[pace] %-12s %.2f m/s: stride %.3f (true %.3f, %+.1f%%), mean walk %.3f (%+.1f%%), cadence %.1f\n",
                c.source.substr(c.source.find_last_of('/') + 1).c_str(), pace.speed, got.stride, w.stride,
                100 * (got.stride / w.stride - 1), plain.stride, 100 * (plain.stride / w.stride - 1), got.cadence);
    EXPECT_NEAR(got.speed, pace.speed, 1e-9 * pace.speed) << c.source;  // the walk goes at the speed asked
    worst = std::max(worst, err), sum += err, mean_walk += plain_err;
    within += err < 0.10;
  }
  sum /= held.size(), mean_walk /= held.size();
  std::printf("[pace] %zu walks held out by speed: stride error mean %.1f%%, worst %.1f%%; mean walk %.1f%%\n",
              held.size(), 100 * sum, 100 * worst, 100 * mean_walk);
  EXPECT_LT(sum, 0.10);
  EXPECT_GE(3 * within, 2 * held.size());
  EXPECT_LT(sum, mean_walk);
  std::printf("[pace] foot lift ratio of means %.3f, arm swing %.3f; mean error %.2f cm and %.3f (mean pace's peaks "
              "%.2f cm and %.3f); slow and brisk halves: real lift %.1f %.1f cm, generated %.1f %.1f; real swing "
              "%.2f %.2f, generated %.2f %.2f\n",
              gen_lift / real_lift, gen_swing / real_swing, 170 * lift_err / held.size(), swing_err / held.size(),
              170 * flat_lift_err / held.size(), flat_swing_err / held.size(), 170 * half[0][0] / ((held.size() + 1) / 2),
              170 * half[1][0] / (held.size() / 2), 170 * half[0][1] / ((held.size() + 1) / 2),
              170 * half[1][1] / (held.size() / 2), half[0][2] / ((held.size() + 1) / 2), half[1][2] / (held.size() / 2),
              half[0][3] / ((held.size() + 1) / 2), half[1][3] / (held.size() / 2));
  EXPECT_NEAR(gen_lift / real_lift, 1.0, 0.15);
  EXPECT_NEAR(gen_swing / real_swing, 1.0, 0.15);
  // the brisk half lifts its feet higher than the slow half, in the real walks and generated,
  // nearer each walk than the mean pace's clearance; the arms swing further in the brisk half
  // generated (the within-walker slope), which across these performers the real walks do not
  // show (their swings differ more from one person to the next: 0.37 to 1.06 of the arm)
  const double slow = static_cast<double>((held.size() + 1) / 2), brisk = static_cast<double>(held.size() / 2);
  ASSERT_GT(half[1][0] / brisk, half[0][0] / slow);  // the premise: the real walks do
  EXPECT_GT(half[1][1] / brisk, half[0][1] / slow);
  EXPECT_LT(lift_err, flat_lift_err);
  EXPECT_GT(half[1][3] / brisk, half[0][3] / slow);
  // at every speed of the training walks' range the walk reaches the peaks asked of it, where a
  // slow walk's pose (its legs predicted for its speed) lifts its feet least
  const Clip& c = (*canonical_)[held.front().clip];
  for (int s = 0; s <= 4; ++s) {
    const double v = m.pace.min + (0.1 + 0.2 * s) * (m.pace.max - m.pace.min);
    Pace pace;
    pace.speed = v * kBodyMetres;
    PaceResult got;
    const Motion walk = generate_walk(m, c.rig, WalkOptions{}, pace, &got);
    double lift = 0, swing = 0;
    const Clip g = motion_as_clip(c.rig, walk, c.source);
    peaks(g, lift, swing);
    const double want_lift = foot_clearance_at(m, got.speed / kBodyMetres), want_swing = arm_swing_at(m, got.speed / kBodyMetres);
    // each hand swings with the other side's foot: its travel along the walk, relative to the
    // hub, correlates with that foot's (a pose whose arms followed a line in speed turned their
    // swing through zero below 0.7 m/s, the hands then going with their own side's foot)
    const RigLayout& L = g.rig.layout;
    for (int a = 0; a < 2; ++a) {
      std::vector<double> hand, foot;
      for (int f = 0; f < g.frames; ++f) {
        hand.push_back((g.pos(f, L.arm_tips[a]) - g.pos(f, L.hub)).z());
        foot.push_back((g.pos(f, L.leg_tips[1 - a]) - g.pos(f, L.hub)).z());
      }
      EXPECT_GT(correlation(hand, foot), 0.5) << got.speed << " m/s, arm " << a;
    }
    std::printf("[pace] %.2f m/s: foot lift %.1f cm (asked %.1f), arm swing %.3f (asked %.3f)\n", got.speed,
                170 * lift, 170 * want_lift, swing, want_swing);
    EXPECT_NEAR(lift / want_lift, 1.0, 0.05) << got.speed;
    EXPECT_NEAR(swing / want_swing, 1.0, 0.05) << got.speed;
  }
  EXPECT_LT(foot_clearance_at(m, m.pace.min), m.foot_clearance);
  EXPECT_GT(arm_swing_at(m, m.pace.max), m.arm_swing);
  EXPECT_EQ(arm_swing_at(m, m.pace.mean), m.arm_swing);
  EXPECT_EQ(foot_clearance_at(m, 10 * m.pace.max), foot_clearance_at(m, m.pace.max));  // held to the range
  // a speed outside the training walks' is refused with their range
  Pace fast;
  fast.speed = 2 * m.pace.max * kBodyMetres;
  EXPECT_THROW(generate_walk(m, (*canonical_)[0].rig, WalkOptions{}, fast), InputError);
}

// ---------------------------------------------------------------------------------------------
// 8. Cross-validated solver and ridge on the CMU walks

TEST_F(CmuWalks, SelectSolverReturnsTheBestOfWhatItTried) {
  for (bool try_gd : {true, false}) {
    SelectionOptions so;
    so.try_gd = try_gd;
    Selection sel;
    const TrainOptions out = select_solver(*canonical_, walk_options(), so, *compute_, &sel);
    std::printf("[select] try_gd %d: %d %s folds, gradient descent %.6g ->", try_gd, sel.folds, sel.split.c_str(),
                sel.gd_error);
    for (std::size_t r = 0; r < sel.ridges.size(); ++r) std::printf(" %g:%.6g", sel.ridges[r], sel.cv_error[r]);
    std::printf(" -> %s (ridge %g)\n", solver_name(sel.solver), sel.ridge);
    EXPECT_EQ(sel.ridges, so.ridges);
    ASSERT_EQ(sel.cv_error.size(), so.ridges.size());
    for (double e : sel.cv_error) {
      EXPECT_TRUE(std::isfinite(e));
      EXPECT_GT(e, 0.0);
    }
    EXPECT_EQ(sel.split, "subject");  // eight subjects
    EXPECT_EQ(sel.folds, 5);
    const double best = *std::min_element(sel.cv_error.begin(), sel.cv_error.end());
    ASSERT_TRUE(sel.solver == Solver::exact || sel.solver == Solver::gd);
    EXPECT_EQ(out.regression.solver, sel.solver);
    EXPECT_EQ(out.method, Method::walk);
    if (!try_gd) {
      EXPECT_TRUE(std::isnan(sel.gd_error));
    }
    if (sel.solver == Solver::gd) {
      // gradient descent won: it was tried and beat every ridge
      EXPECT_TRUE(try_gd);
      EXPECT_TRUE(std::isfinite(sel.gd_error));
      EXPECT_LE(sel.gd_error, best);
    } else {
      // the exact solve with the ridge of the least error, ahead of gradient descent
      ASSERT_NE(std::find(so.ridges.begin(), so.ridges.end(), sel.ridge), so.ridges.end()) << sel.ridge;
      const std::size_t k = std::find(so.ridges.begin(), so.ridges.end(), sel.ridge) - so.ridges.begin();
      EXPECT_EQ(sel.cv_error[k], best);
      EXPECT_EQ(out.regression.ridge, sel.ridge);
      if (std::isfinite(sel.gd_error)) {
        EXPECT_GE(sel.gd_error, best);
      }
    }
  }
}
