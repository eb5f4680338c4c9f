// Retargeting (retarget.hpp): solve_rotations recovers poses the rig can make, the walk
// method's parent-relative targets round-trip, and solve_walk / generate_walk write walks that
// loop, stay in place on request, stand on the ground, travel forward and survive a BVH round
// trip. Real rigs come from the shared data folder (ANYRIG_DATA, else ANYRIG_DEFAULT_DATA);
// tests that need it are skipped with a message when it is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "rig/bvh.hpp"
#include "rig/limbs.hpp"
#include "motion/clip.hpp"
#include "compute/compute.hpp"
#include "core/fileio.hpp"
#include "evaluation/evaluate_walk.hpp"
#include "evaluation/quality.hpp"
#include "generation/generate.hpp"
#include "rig/kinematics.hpp"
#include "learning/model.hpp"
#include "generation/retarget.hpp"
#include "synthesis/synth.hpp"
#include "test_support.hpp"
#include "learning/train.hpp"
#include "learning/walk_targets.hpp"

using namespace anyrig;
using anyrig::testing::data_dir;
namespace fs = std::filesystem;

namespace {

const char* kBandai = "other-rigs/bandai-namco/dataset-1_walk_active_001.bvh";
const char* kReallusionA = "other-rigs/reallusion-cc-dragonforged/002_01.bvh";
const char* kReallusionB = "other-rigs/reallusion-cc-dragonforged/005_01.bvh";
const char* kLafan = "other-rigs/lafan1-karstm/walk2_subject1_walk2.bvh";
const char* kCmu = "cmu-walk/07_01.bvh";

double angle_between(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

// solve_rotations' zero-length threshold (1e-6 of the summed OFFSET lengths): bones shorter
// than this are looked through to the bones below them.
double zero_length(const Skeleton& s) {
  double total = 0;
  for (const Joint& j : s.joints) total += j.offset.norm();
  return 1e-6 * std::max(total, 1e-12);
}

// The bones a joint is solved from: (rest vector in the joint's frame, joint it points at),
// zero-length children looked through, as retarget.hpp documents.
std::vector<std::pair<Vec3, int>> bones_of(const Skeleton& s, int j) {
  const double eps = zero_length(s);
  std::vector<std::pair<Vec3, int>> out;
  for (int c : s.joints[j].children) {
    const Vec3& o = s.joints[c].offset;
    if (o.norm() >= eps) {
      out.push_back({o, c});
    } else {
      for (int g : s.joints[c].children) out.push_back({o + s.joints[g].offset, g});
    }
  }
  return out;
}

// The single bone that decides joint j's rotation exactly, or -1: j has one bone, or several
// lying within 5 degrees of its longest (a limb bone with its twist bones: "count as one, the
// longest"; 5 degrees is well inside solve_rotations' own collinearity test, an eigenvalue
// ratio of 0.03, which such a set passes: that ratio is at most tan^2(5 deg) = 0.0077).
int deciding_bone(const Skeleton& s, int j) {
  const auto b = bones_of(s, j);
  if (b.empty()) return -1;
  std::size_t longest = 0;
  for (std::size_t i = 1; i < b.size(); ++i)
    if (b[i].first.norm() > b[longest].first.norm()) longest = i;
  for (const auto& [o, t] : b)
    if (angle_between(o, b[longest].first) > 5.0 * M_PI / 180.0) return -1;
  return b[longest].second;
}

// One frame's channels with every position channel below the hub set to its joint's OFFSET:
// solve_rotations works with the rig's OFFSETs, and Bandai Namco's position channels repeat
// them only to the file's 6 digits (up to 1e-5 cm off, 2e-6 rad on a 5 cm bone). The hub's own
// translation (Bandai Namco, LaFAN1) is kept.
std::vector<double> frame_on_offsets(const Skeleton& s, const Motion& m, int f) {
  const int hub = find_layout(s).hub;
  std::vector<double> fr(m.frame(f), m.frame(f) + m.channels);
  for (int j = 0; j < s.size(); ++j) {
    if (j == hub || !s.in_subtree(hub, j)) continue;
    const Joint& J = s.joints[j];
    for (std::size_t c = 0; c < J.channels.size(); ++c)
      if (is_position(J.channels[c])) fr[J.first_channel + c] = J.offset[channel_axis(J.channels[c])];
  }
  return fr;
}

// What solve_rotations returned, put back together: world rotations composed from the local
// ones (world = parent world * local), joint positions from the hub's target down by the
// parent's world rotation times the OFFSET.
struct Rebuilt {
  std::vector<Mat3> world;
  std::vector<Vec3> position;
  double world_mismatch = 0;  // max |composed world - the world rotations solve_rotations reported|
};

Rebuilt solve_and_rebuild(const Skeleton& s, const std::vector<Vec3>& X, const std::vector<Vec3>* canonical) {
  const RigLayout L = find_layout(s);
  std::vector<Mat3> reported;
  const std::vector<Mat3> local = solve_rotations(s, L, X, canonical, &reported);
  const int n = s.size();
  Rebuilt r;
  r.world.resize(n);
  r.position.assign(n, Vec3::Zero());
  for (int j = 0; j < n; ++j) {
    const int p = s.joints[j].parent;
    r.world[j] = p >= 0 ? Mat3(r.world[p] * local[j]) : local[j];
    r.world_mismatch = std::max(r.world_mismatch, (r.world[j] - reported[j]).cwiseAbs().maxCoeff());
  }
  r.position[L.hub] = X[L.hub];
  for (int j = L.hub + 1; j < n; ++j)
    if (s.in_subtree(L.hub, j))
      r.position[j] = r.position[s.joints[j].parent] + r.world[s.joints[j].parent] * s.joints[j].offset;
  return r;
}

struct SolveCase {
  std::string name;
  BvhFile bvh;
};

// Procedural rigs of several shapes and the real rigs named above (those present).
std::vector<SolveCase> rigs_for_solving(bool* real_present) {
  std::vector<SolveCase> out;
  for (int i = 0; i < 8; ++i) {
    SynthClip c = synth_clip(1, i, 4);
    out.push_back({c.name, std::move(c.bvh)});
  }
  *real_present = true;
  for (const char* f : {kBandai, kReallusionA, kReallusionB, kLafan, kCmu}) {
    const fs::path p = data_dir() / f;
    if (!fs::exists(p)) {
      *real_present = false;
      continue;
    }
    out.push_back({f, read_bvh(p)});
  }
  return out;
}

// A pose of the rig through forward kinematics of three frames of its own motion.
std::vector<std::vector<Vec3>> fk_targets(const SolveCase& r) {
  std::vector<std::vector<Vec3>> out;
  const Motion& m = r.bvh.motion;
  for (int f : {m.frames / 5, m.frames / 2, 4 * m.frames / 5}) {
    const std::vector<double> fr = frame_on_offsets(r.bvh.skeleton, m, f);
    out.push_back(forward_kinematics(r.bvh.skeleton, fr.data()).position);
  }
  return out;
}

// A length scale for tolerances, whatever the rig's units or rest orientation: the height of
// its canonical reference pose, in rig units.
double rig_height(const SolveCase& r) {
  return make_rig(r.bvh.skeleton, &r.bvh.motion, r.name, ReferenceMode::canonical).reference.height;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// 1. solve_rotations recovers a pose

TEST(SolveRotations, EveryBoneDecidedByOneBonePointsAtItsTargetExactly) {
  bool real = false;
  const std::vector<SolveCase> rigs = rigs_for_solving(&real);
  int checked = 0;
  for (const SolveCase& r : rigs) {
    const Skeleton& s = r.bvh.skeleton;
    const RigLayout L = find_layout(s);
    const Rig target = make_rig(s, &r.bvh.motion, r.name, ReferenceMode::canonical);
    for (const auto& X : fk_targets(r)) {
      for (const std::vector<Vec3>* canonical : {static_cast<const std::vector<Vec3>*>(nullptr), &target.reference.joints}) {
        const Rebuilt b = solve_and_rebuild(s, X, canonical);
        // the local rotations compose to the world rotations reported (round-off only)
        EXPECT_LT(b.world_mismatch, 1e-12) << r.name;
        double worst = 0;
        std::string where;
        for (int j = 0; j < s.size(); ++j) {
          if (!s.in_subtree(L.hub, j)) continue;
          const int t = deciding_bone(s, j);
          if (t < 0 || !L.body(j) || !L.body(t)) continue;  // extras keep their rest relation
          // the bone from j to t: a joint with one bone turns by the smallest rotation onto it
          const double a = angle_between(b.position[t] - b.position[j], X[t] - X[j]);
          if (a > worst) worst = a, where = s.joints[j].name + "->" + s.joints[t].name;
          ++checked;
        }
        // 1e-6 rad: exact up to round-off (measured ~1e-14)
        EXPECT_LT(worst, 1e-6) << r.name << (canonical ? " (canonical prior)" : " (no prior)") << ": " << where;
      }
    }
  }
  EXPECT_GT(checked, 500);
  if (!real) GTEST_SKIP() << "procedural rigs checked; some real rigs missing under " << data_dir();
}

TEST(SolveRotations, CmuRigIsRecoveredExactlyWithOrWithoutThePrior) {
  // Every branching joint of the CMU rig branches into zero-length joints of one bone each
  // (Hips: LHipJoint, RHipJoint, LowerBack; Spine1: Neck, LeftShoulder, RightShoulder; the
  // hands: FingerBase, Thumb), which turn by the smallest rotation onto it: no joint is fitted
  // over several bones, so the whole pose comes back exactly, prior or not.
  const fs::path p = data_dir() / kCmu;
  SKIP_WITHOUT(p);
  const SolveCase r{kCmu, read_bvh(p)};
  const Skeleton& s = r.bvh.skeleton;
  const Rig target = make_rig(s, &r.bvh.motion, r.name, ReferenceMode::canonical);
  for (const auto& X : fk_targets(r))
    for (const std::vector<Vec3>* canonical : {static_cast<const std::vector<Vec3>*>(nullptr), &target.reference.joints}) {
      const Rebuilt b = solve_and_rebuild(s, X, canonical);
      double worst = 0;
      for (int j = 0; j < s.size(); ++j) worst = std::max(worst, (b.position[j] - X[j]).norm());
      EXPECT_LT(worst, 1e-9 * target.reference.height) << (canonical ? "canonical prior" : "no prior");  // round-off only
    }
}

TEST(SolveRotations, BranchingJointsWithoutThePriorStayNearTheirTargets) {
  // A joint of several bones takes the best fit over them with a weak pull (5% of the bones'
  // weight) to the frame its parent carries it in, so even a pose the rig can make comes back
  // only nearly: the pull wins where the bones barely fix a rotation (Bandai Namco's chest,
  // whose neck and shoulder bones nearly lie along one line; a hand's fingers). Measured on
  // these rigs and frames: at most 0.043 of the rig's height (Bandai Namco's right shoulder),
  // mean over joints at most 0.02. Asserted: every joint within 0.06 heights (10 cm on a
  // 1.7 m body), the mean within 0.03.
  bool real = false;
  const std::vector<SolveCase> rigs = rigs_for_solving(&real);
  for (const SolveCase& r : rigs) {
    const Skeleton& s = r.bvh.skeleton;
    const RigLayout L = find_layout(s);
    const double h = rig_height(r);
    double rig_worst = 0;
    for (const auto& X : fk_targets(r)) {
      const Rebuilt b = solve_and_rebuild(s, X, nullptr);
      double worst = 0, sum = 0;
      int n = 0;
      std::string where;
      for (int j = 0; j < s.size(); ++j) {
        if (!s.in_subtree(L.hub, j) || !L.body(j)) continue;  // extras keep their rest relation
        const double e = (b.position[j] - X[j]).norm() / h;
        if (e > worst) worst = e, where = s.joints[j].name;
        sum += e, ++n;
      }
      EXPECT_LT(worst, 0.06) << r.name << ": " << where;
      EXPECT_LT(sum / n, 0.03) << r.name;
      rig_worst = std::max(rig_worst, worst);
    }
    std::printf("[solve] %-52s no prior: worst joint %.4f heights\n", r.name.c_str(), rig_worst);
  }
  if (!real) GTEST_SKIP() << "procedural rigs checked; some real rigs missing under " << data_dir();
}

namespace {

// Normalised positions of a prepared clip's frame (canonical reference, upright) turned about
// +Y so the body faces +Z (the left hip at +X), in rig units: the situation solve_walk is in,
// where the canonical prior agrees with the pose.
std::vector<Vec3> facing_forward(const Clip& c, int f) {
  const Skeleton& s = c.rig.skeleton;
  const RigLayout L = find_layout(s);
  std::vector<Vec3> X(s.size());
  for (int j = 0; j < s.size(); ++j) X[j] = c.pos(f, j) / c.rig.reference.scale;
  const Vec3 left = X[L.legs[0]] - X[L.legs[1]];
  // the rotation about +Y by atan2(z, x) of the hips' left-right line takes it to +X
  const Mat3 R = Eigen::AngleAxisd(std::atan2(left.z(), left.x()), Vec3::UnitY()).toRotationMatrix();
  for (Vec3& x : X) x = R * x;
  return X;
}

// The joints of the torso and legs: on the paths from the hub to each leg tip and to each arm's
// first joint (clavicle or shoulder), which the hub, pelvis and chest fits place.
std::vector<char> torso_and_legs(const Skeleton& s, const RigLayout& L) {
  std::vector<char> mask(s.size(), 0);
  std::vector<int> ends = L.leg_tips;
  ends.insert(ends.end(), L.arms.begin(), L.arms.end());
  for (int e : ends)
    for (int j = e; j >= 0 && s.in_subtree(L.hub, j); j = s.joints[j].parent) mask[j] = 1;
  return mask;
}

}  // namespace

TEST(SolveRotations, CanonicalPriorKeepsTorsoAndLegsOnAForwardFacingPose) {
  // With the canonical prior (weight 0.5 of the bones') the hub, pelvis and chest lean on the
  // rotation that takes their rest bones to the canonical T-pose's, which is right only where
  // the pose is upright and faces +Z, as solve_walk's targets do. On such poses (real frames
  // turned to face +Z) the torso and legs land near the targets, though not exactly: the T-pose
  // lays every clavicle out to the side, and Reallusion's rise steeply from the chest (5.6 cm
  // out, 21 cm up), so its chest prior disagrees with any real pose. Measured: at most 0.036
  // heights (Reallusion's clavicles), 0.028 on LaFAN1, mostly below 0.015 elsewhere. Asserted:
  // within 0.05 heights (8.5 cm on a 1.7 m body). The hip joints (the legs' first joints),
  // which only the hub and pelvis fits place, within 0.015 heights (measured at most 0.009, on
  // LaFAN1) except on Reallusion, whose pelvis the prior turns upside down (0.026: see the
  // disabled test below, which also covers hands and faces, left out here).
  bool real = false;
  const std::vector<SolveCase> rigs = rigs_for_solving(&real);
  for (const SolveCase& r : rigs) {
    const Clip c = prepare_clip(r.bvh, ClipOptions{.reference = ReferenceMode::canonical, .body_map = nullptr});
    const Skeleton& s = c.rig.skeleton;
    const RigLayout L = find_layout(s);
    ASSERT_EQ(L.legs.size(), 2u) << r.name;
    const std::vector<char> mask = torso_and_legs(s, L);
    double rig_worst = 0;
    for (int f : {c.frames / 5, c.frames / 2, 4 * c.frames / 5}) {
      const std::vector<Vec3> X = facing_forward(c, f);
      const Rebuilt b = solve_and_rebuild(s, X, &c.rig.reference.joints);
      double worst = 0;
      std::string where;
      for (int j = 0; j < s.size(); ++j) {
        if (!mask[j]) continue;
        const double e = (b.position[j] - X[j]).norm() * c.rig.reference.scale;  // heights
        if (e > worst) worst = e, where = s.joints[j].name;
      }
      EXPECT_LT(worst, 0.05) << r.name << " frame " << f << ": " << where;
      rig_worst = std::max(rig_worst, worst);
      if (r.name.find("reallusion") == std::string::npos) {
        for (int leg : L.legs)
          EXPECT_LT((b.position[leg] - X[leg]).norm() * c.rig.reference.scale, 0.015)
              << r.name << " frame " << f << ": " << s.joints[leg].name;
      }
    }
    std::printf("[solve] %-52s torso and legs with the prior: worst %.4f heights\n", r.name.c_str(), rig_worst);
  }
  if (!real) GTEST_SKIP() << "procedural rigs checked; some real rigs missing under " << data_dir();
}

TEST(SolveRotations, CanonicalPriorKeepsReallusionsPelvisTheRightWayUp) {
  // Reallusion's pelvis has two bones (to the thighs), canonically opposite each other along
  // X: a prior fitted to them alone would leave its turn about X arbitrary (it once came out
  // upside down on some frames, the hip joints 4.4 cm, 0.026 heights, off). Carried from its
  // canonical local rotation it stays put. Asserted: the hip joints within 0.015 heights on a
  // forward-facing pose, as on the other rigs.
  const fs::path p = data_dir() / kReallusionA;
  SKIP_WITHOUT(p);
  const Clip c = prepare_clip(read_bvh(p), ClipOptions{.reference = ReferenceMode::canonical, .body_map = nullptr});
  const Skeleton& s = c.rig.skeleton;
  for (int f = 0; f < c.frames; f += 10) {
    const std::vector<Vec3> X = facing_forward(c, f);
    const Rebuilt b = solve_and_rebuild(s, X, &c.rig.reference.joints);
    for (int leg : find_layout(s).legs)
      EXPECT_LT((b.position[leg] - X[leg]).norm() * c.rig.reference.scale, 0.015) << s.joints[leg].name << " frame " << f;
  }
}

TEST(SolveRotations, CanonicalPriorKeepsFaceAndHandsOnAForwardFacingPose) {
  // A hand is pulled lightly (0.05 of its bones' weight, as on the rest relation) towards its
  // canonical local rotation, which faces the T-pose. At 0.15 this failed: on a real
  // forward-facing Reallusion 002_01 pose the index-pinky axis came out up to 0.49 rad off
  // (before the canonical carried frame: 2.6 rad). Asserted: within 0.35 rad (20 deg).
  const fs::path p = data_dir() / kReallusionA;
  SKIP_WITHOUT(p);
  const Clip c = prepare_clip(read_bvh(p), ClipOptions{.reference = ReferenceMode::canonical, .body_map = nullptr});
  const Skeleton& s = c.rig.skeleton;
  // (the eyes, face bones, are extras since the body map: they keep their rest relation to the
  // head and point none of its bones, so only the hand's axis is asserted)
  const std::vector<std::pair<std::string, std::string>> axes = {{"CC_Base_L_Index1", "CC_Base_L_Pinky1"}};
  double worst[1] = {0};
  for (int f = 0; f < c.frames; f += 10) {
    const std::vector<Vec3> X = facing_forward(c, f);
    const Rebuilt b = solve_and_rebuild(s, X, &c.rig.reference.joints);
    for (std::size_t k = 0; k < axes.size(); ++k) {
      const auto& [a, z] = axes[k];
      const int ia = s.find(a), iz = s.find(z);
      ASSERT_GE(ia, 0);
      ASSERT_GE(iz, 0);
      const double angle = angle_between(b.position[ia] - b.position[iz], X[ia] - X[iz]);
      worst[k] = std::max(worst[k], angle);
      EXPECT_LT(angle, 0.35) << a << "-" << z << " frame " << f;
    }
  }
  std::printf("[solve] reallusion 002_01: index-pinky axis within %.3f rad\n", worst[0]);
}

TEST(SolveRotations, RejectsATargetCountThatIsNotTheJointCount) {
  const Skeleton s = synth_clip(1, 0, 1).bvh.skeleton;
  const std::vector<Vec3> X(s.size() - 1, Vec3::Zero());
  EXPECT_THROW(solve_rotations(s, find_layout(s), X), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// 2. to_parent_relative / from_parent_relative

TEST(ParentRelative, RoundTripsARealClipAndZeroesTheHub) {
  // LaFAN1 (hub Hips below a SimulationBone root) and Reallusion (hub CC_Base_Hip below
  // RL_BoneRoot): both kinds of joint, below the hub (relative to the parent) and above it
  // (relative to the hub).
  int done = 0;
  for (const char* f : {kLafan, kReallusionA}) {
    const fs::path p = data_dir() / f;
    if (!fs::exists(p)) continue;
    const Clip c = prepare_clip(read_bvh(p), ClipOptions{.reference = ReferenceMode::canonical, .body_map = nullptr});
    const Skeleton& s = c.rig.skeleton;
    const int n = s.size();
    const int hub = c.rig.layout.hub;
    ASSERT_GT(hub, 0) << f << ": the hub is not the root on this rig";
    std::vector<Vec3> P = c.position;
    std::vector<Vec3> hub_path;
    to_parent_relative(c.rig, P, c.frames, &hub_path);
    ASSERT_EQ(hub_path.size(), static_cast<std::size_t>(c.frames));
    const int leaf = c.rig.layout.leg_tips[0];
    for (int t = 0; t < c.frames; ++t) {
      const auto at = [&](const std::vector<Vec3>& v, int j) { return v[static_cast<std::size_t>(t) * n + j]; };
      EXPECT_EQ(at(P, hub).norm(), 0.0) << f << " frame " << t;                     // the hub row is zero
      EXPECT_EQ((hub_path[t] - c.pos(t, hub)).norm(), 0.0) << f << " frame " << t;  // its path kept apart
      // below the hub: the bone vector from the parent; above it: the offset from the hub
      EXPECT_LT((at(P, leaf) - (c.pos(t, leaf) - c.pos(t, s.joints[leaf].parent))).norm(), 1e-12);
      EXPECT_LT((at(P, 0) - (c.pos(t, 0) - c.pos(t, hub))).norm(), 1e-12);
    }
    from_parent_relative(c.rig, P, c.frames, hub_path);
    double worst = 0;
    for (std::size_t i = 0; i < P.size(); ++i) worst = std::max(worst, (P[i] - c.position[i]).cwiseAbs().maxCoeff());
    EXPECT_LT(worst, 1e-12) << f;  // normalised units (height 1): round-off only
    ++done;
  }
  if (done == 0) GTEST_SKIP() << "no real data at " << data_dir() << " (set ANYRIG_DATA)";
}

TEST(ParentRelative, RejectsMismatchedSizes) {
  const SynthClip sc = synth_clip(1, 0, 1);
  const Rig s = make_rig(sc.bvh.skeleton, &sc.bvh.motion, sc.name);
  std::vector<Vec3> P(3 * s.size() - 1, Vec3::Zero());
  EXPECT_THROW(to_parent_relative(s, P, 3), std::invalid_argument);
  P.resize(3 * s.size());
  EXPECT_THROW(from_parent_relative(s, P, 3, std::vector<Vec3>(2)), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// 3. solve_walk through generate_walk, on a walk model trained once on the CMU walks

namespace {

struct WalkRig {
  std::string name;
  BvhFile bvh;
  Rig rig;
};

}  // namespace

class GeneratedWalk : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const fs::path cmu = data_dir() / "cmu-walk";
    if (!fs::is_directory(cmu)) return;
    std::vector<std::string> paths;
    for (const fs::path& p : list_bvh_files({cmu.string()})) paths.push_back(p.string());
    const std::vector<Clip> clips = load_clips(paths, ClipOptions{.reference = ReferenceMode::canonical, .body_map = nullptr});
    const TrainOptions o = default_train_options(Method::walk);  // ridge kWalkRidge = 0.1
    auto compute = make_compute("cpu");
    model_ = new Model(train_model(clips, o, *compute));
    rigs_ = new std::vector<WalkRig>();
    auto add = [](const std::string& name, BvhFile b) {
      Rig r = make_rig(b.skeleton, &b.motion, name, ReferenceMode::canonical);
      rigs_->push_back({name, std::move(b), std::move(r)});
    };
    add("cmu 07_01", read_bvh(cmu / "07_01.bvh"));
    if (fs::exists(data_dir() / kLafan)) add("lafan1", read_bvh(data_dir() / kLafan));
    if (fs::exists(data_dir() / kBandai)) add("bandai-namco", read_bvh(data_dir() / kBandai));
    if (fs::exists(data_dir() / kReallusionA)) add("reallusion", read_bvh(data_dir() / kReallusionA));
    for (int i : {3, 1}) {  // synth_s1_003 has no fingers, synth_s1_001 has
      SynthClip sc = synth_clip(1, i, 4);
      add(sc.name, std::move(sc.bvh));
    }
  }
  static void TearDownTestSuite() {
    delete model_;
    delete rigs_;
    model_ = nullptr;
    rigs_ = nullptr;
  }
  void SetUp() override {
    if (!model_) GTEST_SKIP() << "no real data at " << (data_dir() / "cmu-walk") << " (set ANYRIG_DATA)";
  }
  static int per_cycle() { return static_cast<int>(std::lround(model_->cycle_seconds * model_->clip.fps)); }
  static Motion walk(const WalkRig& r, int cycles, bool in_place = false, bool plant = true) {
    WalkOptions w;
    w.cycles = cycles;
    w.in_place = in_place;
    w.plant_feet = plant;
    return generate_walk(*model_, r.rig, w);
  }
  static std::vector<Pose> poses(const Skeleton& s, const Motion& m) {
    std::vector<Pose> p(m.frames);
    for (int f = 0; f < m.frames; ++f) forward_kinematics(s, m.frame(f), p[f]);
    return p;
  }
  static Model* model_;
  static std::vector<WalkRig>* rigs_;
};

Model* GeneratedWalk::model_ = nullptr;
std::vector<WalkRig>* GeneratedWalk::rigs_ = nullptr;

TEST_F(GeneratedWalk, HasCyclesTimesTheCycleDurationInFrames) {
  const int per = per_cycle();
  // a human cycle lasts about a second: at the model's 30 fps, 20 to 50 frames
  EXPECT_GE(per, 20);
  EXPECT_LE(per, 50);
  for (const WalkRig& r : *rigs_)
    for (int cycles : {1, 3}) {
      const Motion m = walk(r, cycles);
      EXPECT_EQ(m.frames, cycles * per) << r.name;
      EXPECT_EQ(m.channels, r.bvh.skeleton.channel_count()) << r.name;
      EXPECT_EQ(m.values.size(), static_cast<std::size_t>(m.frames) * m.channels) << r.name;
      EXPECT_NEAR(m.frame_time, 1.0 / model_->clip.fps, 1e-12) << r.name;
    }
}

TEST_F(GeneratedWalk, LoopsFromTheLastFrameOfACycleIntoTheNext) {
  const int per = per_cycle();
  int checked = 0;
  for (const WalkRig& r : *rigs_) {
    ++checked;
    const Skeleton& s = r.bvh.skeleton;
    const int hub = find_layout(s).hub;
    const Motion m = walk(r, 2);
    ASSERT_EQ(m.frames, 2 * per);
    const std::vector<Pose> P = poses(s, m);
    // Changes between frames: the mean over the joints of the torso and legs (hub to the leg
    // tips and to the arms' first joints) of the distance between hub-relative positions (a
    // seam that does not loop moves every joint).
    const std::vector<char> body = torso_and_legs(s, find_layout(s));
    auto rel = [&](int f, int j) { return Vec3(P[f].position[j] - P[f].position[hub]); };
    auto median = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      return v[v.size() / 2];
    };
    auto mean_over_body = [&](auto&& per_joint) {
      double d = 0;
      int n = 0;
      for (int j = 0; j < s.size(); ++j)
        if (body[j]) d += per_joint(j), ++n;
      return d / n;
    };
    auto change = [&](int a, int b) { return mean_over_body([&](int j) { return (rel(a, j) - rel(b, j)).norm(); }); };
    // frame `per` (the first of cycle 2) repeats frame 0: round-off of the Euler round trip only
    EXPECT_LT(change(0, per), 1e-9 * r.rig.reference.height) << r.name;
    // the step from the last frame of cycle 1 into cycle 2 is an ordinary step: at most 3 times
    // the median frame-to-frame change within the cycle (measured 0.6 to 0.7 on these rigs;
    // 1.1 to 1.2 even with solve_walk's closing ramp left out, hence the check after this one)
    std::vector<double> steps;
    for (int f = 0; f + 1 < per; ++f) steps.push_back(change(f, f + 1));
    const double typical = median(steps);
    ASSERT_GT(typical, 0) << r.name << ": the walk does not move";
    const double jump = change(per - 1, per);
    EXPECT_LT(jump / typical, 3.0) << r.name;
    // A jump of a step's size could still be a kink: the seam must also keep the motion's
    // velocity, so the change of velocity across it (mean over joints of the second difference
    // of hub-relative positions, at frames per - 1 and per) is at most 3 times the median within
    // the cycle. Measured with the loop closed: 1.2 to 1.4 times; with solve_walk's closing ramp
    // left out, 4.4 to 5.9 times on these rigs.
    auto bend = [&](int f) {
      return mean_over_body([&](int j) { return ((rel(f + 1, j) - rel(f, j)) - (rel(f, j) - rel(f - 1, j))).norm(); });
    };
    std::vector<double> bends;
    for (int f = 1; f + 1 < per; ++f) bends.push_back(bend(f));
    const double typical_bend = median(bends);
    const double seam_bend = std::max(bend(per - 1), bend(per));
    std::printf(
        "[walk] %-14s loop jump %.4g, median step %.4g (ratio %.2f); velocity change at the seam %.4g, median "
        "%.4g (ratio %.2f)\n",
        r.name.c_str(), jump, typical, jump / typical, seam_bend, typical_bend, seam_bend / typical_bend);
    EXPECT_LT(seam_bend, 3.0 * typical_bend) << r.name;
  }
  EXPECT_GE(checked, 2);  // the CMU rig and a procedural one at least
}

TEST_F(GeneratedWalk, InPlaceKeepsTheHubOverTheOrigin) {
  for (const WalkRig& r : *rigs_) {
    const int hub = find_layout(r.bvh.skeleton).hub;
    const Motion m = walk(r, 2, /*in_place=*/true);
    double worst = 0;
    for (const Pose& p : poses(r.bvh.skeleton, m))
      worst = std::max({worst, std::abs(p.position[hub].x()), std::abs(p.position[hub].z())});
    EXPECT_LT(worst, 1e-9) << r.name;  // rig units: round-off only
    // and without in_place the same walk does travel (so the check above could fail)
    const Motion moving = walk(r, 2);
    const std::vector<Pose> q = poses(r.bvh.skeleton, moving);
    EXPECT_GT(std::abs(q.back().position[hub].z() - q.front().position[hub].z()), 0.1 * r.rig.reference.height) << r.name;
  }
}

TEST_F(GeneratedWalk, PlantedFeetNeverGoBelowTheGroundAndOneTouchesItEveryFrame) {
  for (const WalkRig& r : *rigs_) {
    const Skeleton& s = r.bvh.skeleton;
    const RigLayout L = find_layout(s);
    ASSERT_EQ(L.leg_tips.size(), 2u) << r.name;
    for (bool in_place : {false, true}) {
      const Motion m = walk(r, 2, in_place);
      const std::vector<Pose> P = poses(s, m);
      double deepest = 0, farthest_low = 0;
      int touching = 0;
      // the floor is y = 0; the foot joints' ground is the rig's sole depth above it (Bandai
      // Namco's and Reallusion's toe joints stand 4 to 7 cm above their ground roots)
      const double ground = r.rig.sole.depth;
      for (const Pose& p : P) {
        const double low = anyrig::testing::lowest_foot_point(r.rig, p) - ground;  // foot_points()
        deepest = std::min(deepest, low);
        farthest_low = std::max(farthest_low, std::abs(low));
        touching += std::abs(low) < 1e-9;
      }
      EXPECT_GT(deepest, -1e-9) << r.name;  // rig units: no foot point below its ground
      // the lowest foot point, less its height above the sole in a flat stance, on the ground on
      // every frame: a point on the ground on most, and at a heel strike, the toes up, the
      // ankle no higher than a foot point stands (under 0.1 of the body)
      EXPECT_GT(touching, static_cast<int>(P.size()) / 2) << r.name;
      EXPECT_LT(farthest_low, 0.1 * r.rig.reference.height) << r.name;
    }
    // without planting nothing holds the body to the ground: the lowest foot point moves
    const std::vector<Pose> free = poses(s, walk(r, 1, false, /*plant=*/false));
    double lo = 1e300, hi = -1e300;
    for (const Pose& p : free) {
      const double low = anyrig::testing::lowest_foot_point(r.rig, p);
      lo = std::min(lo, low), hi = std::max(hi, low);
    }
    EXPECT_GT(hi - lo, 1e-6 * r.rig.reference.height) << r.name;
  }
}

// The stance feet held where they stand (WalkOptions::lock_feet): the root follows the stance
// feet's mean push, and where the two feet of a double support, or a foot's points, do not move
// alike relative to the body, a planted foot slid. On every rig, the foot skate (evaluate's
// measure: the lowest foot joint's speed while it is down) is at most 0.7 of what it is without
// the lock (LaFAN1's and Bandai Namco's near 0), and under 5 cm/s, where real walks skate 7 to
// 12 cm/s by this measure (the heel and the toe roll).
TEST_F(GeneratedWalk, StanceFeetHoldTheirPlace) {
  for (const WalkRig& r : *rigs_) {
    WalkOptions w;
    w.cycles = 2;
    const double held = foot_skate_cm_per_s(motion_as_clip(r.rig, generate_walk(*model_, r.rig, w), r.name), QualityOptions{});
    w.lock_feet = false;
    const double free = foot_skate_cm_per_s(motion_as_clip(r.rig, generate_walk(*model_, r.rig, w), r.name), QualityOptions{});
    std::printf("[lock] %-14s foot skate %.2f cm/s (%.2f without the lock)\n", r.name.c_str(), held, free);
    EXPECT_LE(held, 0.7 * free) << r.name;
    EXPECT_LT(held, 5.0) << r.name;
  }
}

// A procedural rig's foot is one bone from the ankle to the toe tip (its End Site): no heel
// joint. At a heel strike, the toes up, the ankle was the lowest foot point and was put on the
// ground, the heel its height through it: the main job's walk dipped its ankles from 7.5 cm to
// 1.5 cm at every step (and its foot lift ratio read 1.51). Each foot point now counts less its
// height above the sole in the foot's fullest stance (retarget.cpp foot_sole): the ankle stays
// at its standing height, within a fifth, through the whole walk.
TEST_F(GeneratedWalk, AFootWithoutAHeelJointKeepsItsAnkleAboveTheGroundAtAHeelStrike) {
  SynthClip sc = synth_clip(777, 0, 4);  // the main job's new rig: legs of hip, knee and ankle
  WalkRig r{sc.name, sc.bvh, make_rig(sc.bvh.skeleton, &sc.bvh.motion, sc.name, ReferenceMode::canonical)};
  const Skeleton& s = r.bvh.skeleton;
  const RigLayout& L = r.rig.layout;
  ASSERT_EQ(L.leg_tips.size(), 2u);
  const std::vector<Pose> P = poses(s, walk(r, 2));
  for (std::size_t l = 0; l < L.leg_tips.size(); ++l) {
    const int tip = L.leg_tips[l];
    // the premise: the tip is the ankle, its End Site the toes, no joint below it
    ASSERT_TRUE(s.joints[tip].has_end_site && s.joints[tip].children.empty()) << s.joints[tip].name;
    ASSERT_EQ(long_bones(r.rig, L.legs[l], tip).end, tip) << s.joints[tip].name;
    std::vector<double> y;
    for (const Pose& p : P) y.push_back(p.position[tip].y());
    std::sort(y.begin(), y.end());
    const double standing = y[y.size() / 5];  // the ankle over a flat stance
    EXPECT_GT(standing, 0.02 * r.rig.reference.height) << s.joints[tip].name;
    EXPECT_GT(y.front(), 0.8 * standing) << s.joints[tip].name;
    std::printf("[sole] %s %s: the ankle %.3f at the least, %.3f standing (rig units, height %.3f)\n", r.name.c_str(),
                s.joints[tip].name.c_str(), y.front(), standing, r.rig.reference.height);
  }
}

TEST_F(GeneratedWalk, RootTravelsForwardByAPlausibleStrideEachCycle) {
  const int per = per_cycle();
  for (const WalkRig& r : *rigs_) {
    const Skeleton& s = r.bvh.skeleton;
    const int hub = find_layout(s).hub;
    const Motion m = walk(r, 3);
    const std::vector<Pose> P = poses(s, m);
    // leg length: hub height in the canonical pose (legs straight down), rig units
    const double leg = r.rig.reference.joints[hub].y() / r.rig.reference.scale;
    ASSERT_GT(leg, 0) << r.name;
    // the joint that carries the travel: the root, or the hips where a root helper stays (Bandai Namco's)
    const int mover = travel_joint(s, r.rig.layout, r.rig.reference.root, RootMotion::automatic);
    for (int c = 0; c + 1 < 3; ++c) {
      const Vec3 d = P[(c + 1) * per].position[mover] - P[c * per].position[mover];
      if (c == 0)
        std::printf("[walk] %-14s root travel per cycle (%.3f, %.3f, %.3f), %.2f leg lengths\n", r.name.c_str(), d.x(),
                    d.y(), d.z(), d.z() / leg);
      // a walking stride (two steps) is about 1.2 to 1.6 leg lengths; 0.8 to 2.2 allows slow and
      // brisk walks (measured 1.2 to 1.4 on these rigs)
      EXPECT_GT(d.z(), 0.8 * leg) << r.name;
      EXPECT_LT(d.z(), 2.2 * leg) << r.name;
      EXPECT_LT(std::abs(d.x()), 0.1 * d.z()) << r.name;  // straight ahead: under 6 degrees of drift
      EXPECT_LT(std::abs(d.y()), 1e-9) << r.name;         // and at the same height every cycle
    }
  }
}

TEST_F(GeneratedWalk, RoundTripsThroughBvhWithTheRigsOwnChannelOrders) {
  const fs::path dir = anyrig::testing::temp_dir("retarget");
  for (const WalkRig& r : *rigs_) {
    const Skeleton& s = r.bvh.skeleton;
    const Motion m = walk(r, 2);
    const fs::path file = dir / "walk.bvh";
    write_bvh(file, s, m);
    const BvhFile b = read_bvh(file);
    ASSERT_EQ(b.skeleton.size(), s.size()) << r.name;
    for (int j = 0; j < s.size(); ++j) {
      const Joint &a = s.joints[j], &z = b.skeleton.joints[j];
      EXPECT_EQ(z.name, a.name) << r.name;
      EXPECT_EQ(z.parent, a.parent) << r.name << " " << a.name;
      EXPECT_EQ(z.channels, a.channels) << r.name << " " << a.name;  // same channels, same order
      EXPECT_LT((z.offset - a.offset).norm(), 1e-9 * std::max(1.0, a.offset.norm())) << r.name << " " << a.name;
      EXPECT_EQ(z.has_end_site, a.has_end_site) << r.name << " " << a.name;
    }
    ASSERT_EQ(b.motion.frames, m.frames) << r.name;
    ASSERT_EQ(b.motion.channels, m.channels) << r.name;
    EXPECT_NEAR(b.motion.frame_time, m.frame_time, 1e-9 * m.frame_time) << r.name;
    double worst = 0;
    for (std::size_t i = 0; i < m.values.size(); ++i)
      worst = std::max(worst, std::abs(b.motion.values[i] - m.values[i]) / std::max(1.0, std::abs(m.values[i])));
    EXPECT_LT(worst, 1e-9) << r.name;  // format_bvh promises 1e-9 relative
    // and the values are finite angles and positions, not NaN
    for (double v : m.values) ASSERT_TRUE(std::isfinite(v)) << r.name;
  }
  fs::remove_all(dir);
}

TEST_F(GeneratedWalk, JointsTurnLittleFromOneFrameToTheNext) {
  // A walk at 30 fps turns no joint by more than about 20 degrees from one frame to the next
  // (measured at most 19 degrees on the CMU, LaFAN1 and finger-less procedural rigs). Two
  // faults once made single-frame flips, both fixed by carrying each joint from its canonical
  // local rotation (solve_rotations):
  // - Bandai Namco: UpperLeg_L turned 160 degrees in one frame and back. Its rest bones all run
  //   along +X, so once the hub stood the body up, the thigh's carried direction pointed up
  //   while its target pointed down, and the smallest rotation between nearly opposite vectors
  //   swapped its axis as the thigh swung through the vertical.
  // - Reallusion (CC_Base_Pelvis, CC_Base_Head) and procedural rigs with fingers (the hands):
  //   180 degrees, from a canonical prior whose twist was arbitrary where every canonical bone
  //   of a joint lay along one line.
  // Asserted: at most 60 degrees a frame, three times the largest measured on clean rigs.
  for (const WalkRig& r : *rigs_) {
    const Skeleton& s = r.bvh.skeleton;
    const std::vector<Pose> P = poses(s, walk(r, 2));
    double worst = 0;
    std::string where;
    for (std::size_t f = 1; f < P.size(); ++f)
      for (int j = 0; j < s.size(); ++j) {
        const double a = Eigen::AngleAxisd(P[f - 1].rotation[j].transpose() * P[f].rotation[j]).angle() * 180.0 / M_PI;
        if (a > worst) worst = a, where = s.joints[j].name + " at frame " + std::to_string(f);
      }
    std::printf("[walk] %-14s largest rotation of a joint between frames: %.1f degrees (%s)\n", r.name.c_str(), worst,
                where.c_str());
    EXPECT_LT(worst, 60.0) << r.name << ": " << where;
  }
}
