// k-means initialisation, regression, the model file and the whole pipeline on procedural
// and real data.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "rig/bvh.hpp"
#include "core/error.hpp"
#include "evaluation/evaluate.hpp"
#include "core/fileio.hpp"
#include "generation/generate.hpp"
#include "learning/model.hpp"
#include "synthesis/synth.hpp"
#include "test_support.hpp"
#include "learning/train.hpp"

using namespace anyrig;
using anyrig::testing::data_dir;
using anyrig::testing::temp_dir;
namespace fs = std::filesystem;

namespace {

std::vector<Clip> synth_set(std::uint64_t seed, int rigs) {
  std::vector<Clip> clips;
  SynthParams p;
  p.seed = seed;
  p.rigs = rigs;
  for (const SynthClip& s : synth_clips(p)) {
    BvhFile f = s.bvh;
    f.source = s.name + ".bvh";
    clips.push_back(prepare_clip(f, ClipOptions{}));
  }
  return clips;
}

}  // namespace

TEST(KMeans, PaperInitialisationGivesTheKnownLabels) {
  // Three "skeletons": clip 1 has the most joints (3), so its joints seed the centroids.
  RowMatrix pts(7, 2);
  pts << 0, 0,   // clip 0
      10, 0,     // clip 0
      0.2, 0.1,  // clip 1 (seed 0)
      9.8, 0.2,  // clip 1 (seed 1)
      5, 9,      // clip 1 (seed 2)
      0.1, -0.3,  // clip 2
      5.2, 8.7;   // clip 2
  const std::vector<int> clip{0, 0, 1, 1, 1, 2, 2};
  auto cpu = make_cpu_compute();
  const Clustering c = cluster_joints(pts, clip, {"a.bvh", "b.bvh", "c.bvh"}, KMeansOptions{}, *cpu);
  EXPECT_EQ(c.init_clip, 1);
  EXPECT_EQ(c.centroids.rows(), 3);
  EXPECT_EQ(c.labels, (std::vector<int>{0, 1, 0, 1, 2, 0, 2}));
  EXPECT_TRUE(c.converged);
  EXPECT_NEAR(c.centroids(0, 0), (0 + 0.2 + 0.1) / 3, 1e-12);
  EXPECT_EQ(c.sizes, (std::vector<int>{3, 2, 2}));
}

TEST(KMeans, TiesBetweenLargestSkeletonsGoToTheFirstPath) {
  RowMatrix pts(4, 1);
  pts << 0, 1, 5, 6;
  auto cpu = make_cpu_compute();
  // two clips of two joints: "a.bvh" (rows 2, 3) sorts first and seeds
  const Clustering c = cluster_joints(pts, {1, 1, 0, 0}, {"a.bvh", "b.bvh"}, KMeansOptions{}, *cpu);
  EXPECT_EQ(c.init_clip, 0);
  KMeansOptions too_many;
  too_many.k = 3;
  EXPECT_THROW(cluster_joints(pts, {1, 1, 0, 0}, {"a.bvh", "b.bvh"}, too_many, *cpu), std::invalid_argument);
}

TEST(Regression, GradientDescentMatchesTheExactSolveOnWellConditionedProblems) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 5; ++trial) {
    const int rows = 200, n = 6, targets = 40;
    RowMatrix X(rows, n), Y(rows, targets);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c + 1 < n; ++c) X(r, c) = g(rng);
      X(r, n - 1) = 1;
      for (int t = 0; t < targets; ++t) Y(r, t) = g(rng);
    }
    std::vector<int> labels(rows);
    for (int r = 0; r < rows; ++r) labels[r] = r % 2;
    const auto grams = cluster_grams(X, Y, labels, 2);
    RegressionOptions o;
    o.alpha = 0.3;
    o.iterations = 4000;
    auto cpu = make_cpu_compute();
    const auto gd = fit_gradient_descent(grams, o, *cpu);
    const auto ex = fit_exact(grams, 0.0);
    for (int c = 0; c < 2; ++c) {
      const double rel = (gd[c] - ex[c]).norm() / ex[c].norm();
      EXPECT_LT(rel, 1e-4) << "trial " << trial << " cluster " << c;
    }
    EXPECT_NEAR(regression_cost(grams, gd), regression_cost(grams, ex), 1e-8);
  }
}

TEST(Regression, TooLargeAlphaIsReportedNamingAlpha) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  RowMatrix X(50, 3), Y(50, 4);
  for (int r = 0; r < 50; ++r) {
    X(r, 0) = 3 * g(rng), X(r, 1) = g(rng), X(r, 2) = 1;
    for (int t = 0; t < 4; ++t) Y(r, t) = g(rng);
  }
  const auto grams = cluster_grams(X, Y, std::vector<int>(50, 0), 1);
  RegressionOptions o;
  o.alpha = 5.0;
  auto cpu = make_cpu_compute();
  try {
    fit_gradient_descent(grams, o, *cpu);
    FAIL() << "divergence not detected";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--alpha 5"), std::string::npos) << e.what();
  }
}

TEST(Regression, RidgeShrinksCoefficientsOfCollinearFeatures) {
  RowMatrix X(20, 3), Y(20, 1);
  for (int r = 0; r < 20; ++r) {
    X(r, 0) = r * 0.1;
    X(r, 1) = r * 0.1 + 1e-9 * (r % 3);  // nearly the same feature
    X(r, 2) = 1;
    Y(r, 0) = std::sin(r);
  }
  const auto grams = cluster_grams(X, Y, std::vector<int>(20, 0), 1);
  const auto plain = fit_exact(grams, 0.0);
  const auto ridge = fit_exact(grams, 1e-3);
  EXPECT_LT(ridge[0].norm(), plain[0].norm());
  EXPECT_TRUE(ridge[0].allFinite());
}

TEST(Model, SavesAndLoadsExactly) {
  const auto clips = synth_set(5, 6);
  auto cpu = make_cpu_compute();
  const Model m = train_model(clips, TrainOptions{}, *cpu);
  const fs::path dir = temp_dir("model");
  save_model(dir / "m.json", m);
  const Model r = load_model(dir / "m.json");
  EXPECT_EQ(r.frames, m.frames);
  EXPECT_EQ(r.k(), m.k());
  EXPECT_EQ(r.features.to_string(), m.features.to_string());
  for (int c = 0; c < m.k(); ++c) EXPECT_EQ((r.theta[c] - m.theta[c]).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((r.centroids - m.centroids).cwiseAbs().maxCoeff(), 0.0);
  // a prediction from the reloaded model equals the original's
  const RowMatrix a = predict_curves(m, clips[0].rig);
  const RowMatrix b = predict_curves(r, clips[0].rig);
  EXPECT_EQ((a - b).cwiseAbs().maxCoeff(), 0.0);
  fs::remove_all(dir);
}

TEST(Model, CorruptTruncatedForeignAndOtherVersionsAreRefusedNamingTheFile) {
  const auto clips = synth_set(6, 4);
  auto cpu = make_cpu_compute();
  const fs::path dir = temp_dir("badmodel");
  save_model(dir / "m.json", train_model(clips, TrainOptions{}, *cpu));
  const std::string good = read_file(dir / "m.json");
  auto expect_refused = [&](const std::string& text, const std::string& needle) {
    write_file_atomic(dir / "bad.json", text);
    try {
      load_model(dir / "bad.json");
      FAIL() << "accepted: " << needle;
    } catch (const InputError& e) {
      const std::string w = e.what();
      EXPECT_NE(w.find("bad.json"), std::string::npos) << w;
      EXPECT_NE(w.find(needle), std::string::npos) << w;
      EXPECT_EQ(w.find('\n'), std::string::npos) << w;
    }
  };
  expect_refused(good.substr(0, good.size() / 2), "truncated");
  expect_refused("{\"hello\": 1}", "not an anyrig model");
  expect_refused("\x7f" "ELF\x01\x02", "not an anyrig model");
  std::string v2 = good;
  v2.replace(v2.find("\"version\":1"), 11, "\"version\":2");
  expect_refused(v2, "version 2");
  std::string k = good;
  k.replace(k.find("\"k\":"), 4, "\"k\":1");  // k no longer matches the coefficient blocks
  expect_refused(k, "corrupt");
  fs::remove_all(dir);
}

TEST(EndToEnd, ProceduralHeldOutErrorIsBelowBothBaselines) {
  // One 80/20 split of 40 clips holds out 8 walks, and which 8 moves each score by several
  // percent; the claim is about the expected error, so it is averaged over five splits.
  // T = 60 frames (2 s, what the CMU set gives by default): the procedural walks draw their
  // speed partly apart from the rig (stride ratio, cadence), so over the whole 4 s clip the
  // root's unpredictable drift dominates every method's translation error alike (measured:
  // the method still wins on average, but by 1 to 5%, within split noise).
  const auto clips = synth_set(21, 40);
  auto cpu = make_cpu_compute();
  TrainOptions options;
  options.frames = 60;
  double method = 0, all_points = 0, nearest = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    EvaluateOptions e;
    e.seed = seed;
    const SplitReport r = evaluate_split(clips, options, e, *cpu);
    ASSERT_EQ(r.train_clips, 32);
    ASSERT_EQ(r.test_clips, 8);
    ASSERT_TRUE(std::isfinite(r.method.dtw_translation));
    ASSERT_GT(r.method.dtw_translation, 0.0);
    method += r.method.dtw_translation / 5;
    all_points += r.all_points.dtw_translation / 5;
    nearest += r.nearest_joint.dtw_translation / 5;
  }
  EXPECT_LT(method, all_points);
  EXPECT_LT(method, nearest);
}

TEST(EndToEnd, GeneratedWalkForANewRigReadsBackAndMovesForward) {
  const auto clips = synth_set(31, 12);
  auto cpu = make_cpu_compute();
  const Model m = train_model(clips, TrainOptions{}, *cpu);
  const SynthClip rig = synth_clip(9999, 0);
  const Rig target = make_rig(rig.bvh.skeleton, &rig.bvh.motion, rig.name);
  const Motion motion = generate_motion(m, target, GenerateOptions{});
  const fs::path dir = temp_dir("gen");
  write_bvh(dir / "out.bvh", rig.bvh.skeleton, motion);
  const BvhFile back = read_bvh(dir / "out.bvh");
  ASSERT_EQ(back.skeleton.size(), rig.bvh.skeleton.size());
  for (int j = 0; j < back.skeleton.size(); ++j) {
    EXPECT_EQ(back.skeleton.joints[j].name, rig.bvh.skeleton.joints[j].name);
    EXPECT_EQ(back.skeleton.joints[j].rotation_order(), rig.bvh.skeleton.joints[j].rotation_order());
  }
  EXPECT_EQ(back.motion.frames, m.frames);
  const Pose first = forward_kinematics(back.skeleton, back.motion.frame(0));
  const Pose last = forward_kinematics(back.skeleton, back.motion.frame(back.motion.frames - 1));
  EXPECT_GT(last.position[0].z() - first.position[0].z(), 0.2 * target.reference.height);
  fs::remove_all(dir);
}

TEST(EndToEnd, RealCmuWalks) {
  const fs::path cmu = data_dir() / "cmu-walk";
  if (!fs::exists(cmu)) GTEST_SKIP() << "real data not found at " << cmu << " (set ANYRIG_DATA)";
  std::vector<std::string> paths;
  for (const auto& p : list_bvh_files({cmu.string()})) paths.push_back(p.string());
  ASSERT_EQ(paths.size(), 54u);
  const auto clips = load_clips(paths, ClipOptions{});
  auto cpu = make_cpu_compute();
  TrainReport rep;
  const Model m = train_model(clips, TrainOptions{}, *cpu, &rep);
  EXPECT_EQ(rep.k, 31);
  EXPECT_LE(rep.exact_cost, rep.gd_cost + 1e-9);
  const BvhFile rig = read_bvh(paths[10]);
  const Rig target = make_rig(rig.skeleton, &rig.motion, rig.source);
  const fs::path dir = temp_dir("cmu");
  write_bvh(dir / "walk.bvh", rig.skeleton, generate_motion(m, target, GenerateOptions{}));
  const BvhFile back = read_bvh(dir / "walk.bvh");
  ASSERT_EQ(back.skeleton.size(), rig.skeleton.size());
  for (int j = 0; j < back.skeleton.size(); ++j) {
    EXPECT_EQ(back.skeleton.joints[j].name, rig.skeleton.joints[j].name);
    EXPECT_EQ(back.skeleton.joints[j].channels, rig.skeleton.joints[j].channels);
    EXPECT_TRUE(back.skeleton.joints[j].offset.isApprox(rig.skeleton.joints[j].offset, 1e-12) ||
                back.skeleton.joints[j].offset.norm() < 1e-12);
  }
  EXPECT_EQ(back.motion.frames, m.frames);
  for (double v : back.motion.values) ASSERT_TRUE(std::isfinite(v));
  const Pose a = forward_kinematics(back.skeleton, back.motion.frame(0));
  const Pose b = forward_kinematics(back.skeleton, back.motion.frame(back.motion.frames - 1));
  EXPECT_GT(b.position[0].z() - a.position[0].z(), 0.5 * target.reference.height);  // about a metre in two seconds
  fs::remove_all(dir);
}

TEST(EndToEnd, GaitCyclesAlignTheWalksAndBeatAllPoints) {
  const auto clips = synth_set(21, 40);
  auto cpu = make_cpu_compute();
  EvaluateOptions e;
  TrainOptions cycles;
  cycles.alignment = Alignment::cycles;
  cycles.frames = 32;
  const SplitReport r = evaluate_split(clips, cycles, e, *cpu);
  EXPECT_EQ(r.train.frames, 32);
  EXPECT_GT(r.train.clips, r.train_clips);  // several cycles per training clip
  ASSERT_TRUE(std::isfinite(r.method.dtw_translation));
  EXPECT_LT(r.method.dtw_translation, r.all_points.dtw_translation);
  // aligned cycles fit much better per frame than the paper's unaligned first T frames
  EvaluateOptions plain;
  TrainOptions sixty;
  sixty.frames = 60;
  const SplitReport p = evaluate_split(clips, sixty, plain, *cpu);
  EXPECT_LT(r.method.dtw_translation / 32, 0.75 * p.method.dtw_translation / 60);
}
