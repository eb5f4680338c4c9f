// Parity of the whole training pipeline on the two backends: `train` (load_clips +
// train_model) with make_compute("cpu") (Eigen, double) and make_compute("vulkan") (GLSL,
// float32) on the real CMU walks and on a procedural set, then the same k-means labels and
// centroids, the same coefficients, the same DTW distances and the same generated BVH motion,
// each within a stated tolerance. CTest sets ANYRIG_VALIDATION=1 (this file sets it too when
// run directly), so the validation layer is on and any message fails the Vulkan operation.
// Skips, saying so, only where no Vulkan device exists or (for the CMU tests) the data folder
// is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "rig/bvh.hpp"
#include "motion/clip.hpp"
#include "compute/compute.hpp"
#include "evaluation/dtw.hpp"
#include "evaluation/evaluate.hpp"
#include "learning/features.hpp"
#include "core/fileio.hpp"
#include "generation/generate.hpp"
#include "learning/model.hpp"
#include "synthesis/synth.hpp"
#include "test_support.hpp"
#include "learning/train.hpp"

using namespace anyrig;
using anyrig::testing::data_dir;
namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------------------------
// Tolerances (float32 on the device against double on the CPU).

/// Coefficients: for every cluster, max |theta_vk - theta_cpu| over that cluster's coefficient
/// matrix ((features + bias) x 6T), divided by max |theta_cpu| over the same matrix.
/// Measured on CMU (lavapipe): 3.1e-5. Where it comes from (measured with the same Gram problems
/// on the CPU): rounding G and B to float and iterating in double gives 3.8e-6; a plain float32
/// loop of theta -= alpha G theta - alpha B gives 1.8e-5: the error is float32 accumulation over
/// the 1000 iterations, not the Gram products (those are formed in double on the host).
constexpr double kThetaRel = 1e-4;
/// DTW distances: |d_vk - d_cpu| <= kDtwRel * max(|d_cpu|, floor) per joint and channel group
/// (and |dmean| / |mean| for the means), where floor = (la + lb) * 2^-24 * max|input| of the pair
/// is the smallest distance float32 inputs can resolve: the device rounds every curve value to
/// float (relative 2^-24), each local cost inherits that, and the warping path sums at most
/// la + lb costs. Only a pair whose true distance lies below the floor (a prediction equal to the
/// truth to ~1e-15, as when a cluster holds nothing but identical joints: the zero-offset children
/// of a root share its position curve and are fitted exactly) is judged against the floor; the
/// test prints how many such pairs there are and their largest absolute difference.
constexpr double kDtwRel = 1e-5;
/// Generated BVH: every rotation channel of every frame, in degrees (difference taken modulo 360).
constexpr double kBvhDeg = 1e-3;
/// Centroids (standardised feature units): |c_vk - c_cpu| <= kCentroidRel * max(1, |c_cpu|).
constexpr double kCentroidRel = 1e-5;

// Before any Vulkan instance exists: validation on unless the caller said otherwise.
const bool kValidationSet = [] {
  setenv("ANYRIG_VALIDATION", "1", 0);
  return true;
}();

/// "" when a Vulkan device answers, else why not.
std::string no_vulkan_reason() {
  const BackendFactory* vulkan = find_backend("vulkan");
  if (!vulkan) return "this build has no Vulkan backend";
  if (vulkan->devices().devices.empty()) return "no Vulkan device present";
  return "";
}

#define REQUIRE_VULKAN()                                       \
  do {                                                         \
    const std::string why = no_vulkan_reason();                \
    if (!why.empty()) GTEST_SKIP() << why;                     \
  } while (0)

#define REQUIRE_CMU()                                                                      \
  do {                                                                                     \
    if (!fs::is_directory(data_dir() / "cmu-walk"))                                        \
      GTEST_SKIP() << "no real data at " << (data_dir() / "cmu-walk") << " (set ANYRIG_DATA)"; \
  } while (0)

/// One data set trained on both backends, with the rigs to generate for.
struct Trained {
  std::vector<Clip> clips;
  Model cpu, vk;
  std::string vk_name;
  std::vector<std::pair<std::string, BvhFile>> rigs;  ///< name, rig (its motion unused)
};

Trained train_both(std::vector<Clip> clips) {
  Trained t;
  t.clips = std::move(clips);
  auto cpu = make_compute("cpu");
  auto vk = make_compute("vulkan");
  t.vk_name = vk->name();
  const TrainOptions opt;  // the paper's defaults: gd, alpha 0.01, 1000 iterations, k = largest rig
  t.cpu = train_model(t.clips, opt, *cpu);
  t.vk = train_model(t.clips, opt, *vk);
  return t;
}

/// The real CMU walks (load_clips, as `anyrig train --data ../shared/data/cmu-walk` reads them)
/// and two CMU rigs of different subjects for generate. Trained once per process.
const Trained& cmu() {
  static const Trained t = [] {
    std::vector<std::string> paths;
    for (const auto& p : list_bvh_files({(data_dir() / "cmu-walk").string()})) paths.push_back(p.string());
    Trained r = train_both(load_clips(paths, ClipOptions{}));
    // Two rigs of different subjects: the first file, and the first file of another subject.
    const std::string s0 = subject_of(paths.front());
    std::string second;
    for (const auto& p : paths)
      if (subject_of(p) != s0) {
        second = p;
        break;
      }
    for (const std::string& p : {paths.front(), second.empty() ? paths.back() : second})
      r.rigs.emplace_back(fs::path(p).filename().string(), read_bvh(p));
    return r;
  }();
  return t;
}

/// 20 procedural rigs (synth seed 7), and two rigs the model did not see for generate.
const Trained& synth() {
  static const Trained t = [] {
    SynthParams p;
    p.seed = 7;
    p.rigs = 20;
    std::vector<Clip> clips;
    for (const SynthClip& s : synth_clips(p)) {
      BvhFile f = s.bvh;
      f.source = s.name + ".bvh";
      clips.push_back(prepare_clip(f, ClipOptions{}));
    }
    Trained r = train_both(std::move(clips));
    for (int i : {100, 101}) {
      SynthClip s = synth_clip(7, i);
      s.bvh.source = s.name + ".bvh";
      r.rigs.emplace_back(s.name, s.bvh);
    }
    return r;
  }();
  return t;
}

// ---------------------------------------------------------------------------------------------
// The checks, shared by both data sets.

void check_kmeans(const Trained& t) {
  const Model& a = t.cpu;
  const Model& b = t.vk;
  ASSERT_EQ(a.k(), b.k());
  ASSERT_EQ(a.centroids.rows(), b.centroids.rows());
  ASSERT_EQ(a.centroids.cols(), b.centroids.cols());
  EXPECT_EQ(a.sizes, b.sizes) << "cluster sizes differ";
  double worst = 0;
  for (int c = 0; c < a.centroids.rows(); ++c)
    for (int d = 0; d < a.centroids.cols(); ++d) {
      const double x = a.centroids(c, d), y = b.centroids(c, d);
      const double e = std::abs(x - y) / std::max(1.0, std::abs(x));
      worst = std::max(worst, e);
      EXPECT_LE(e, kCentroidRel) << "centroid " << c << " dim " << d << ": cpu " << x << " vulkan " << y;
    }
  // Labels: every training joint of every clip, predicted (nearest centroid) under each model.
  int joints = 0, differ = 0;
  for (const Clip& clip : t.clips) {
    std::vector<int> la, lb;
    predict_curves(a, clip.rig, &la);
    predict_curves(b, clip.rig, &lb);
    for (std::size_t j = 0; j < la.size(); ++j) {
      ++joints;
      if (la[j] != lb[j]) {
        ++differ;
        ADD_FAILURE() << clip.source << " joint " << clip.rig.skeleton.joints[j].name << ": cluster " << la[j]
                      << " (cpu) vs " << lb[j] << " (vulkan)";
      }
    }
  }
  std::printf("[parity] %s: k = %d, %d joints, labels differing %d, centroid worst |dc|/max(1,|c|) %.3g\n",
              t.vk_name.c_str(), a.k(), joints, differ, worst);
}

void check_theta(const Trained& t) {
  const Model& a = t.cpu;
  const Model& b = t.vk;
  ASSERT_EQ(a.k(), b.k());
  const int T = a.frames;
  double worst_cluster = 0, worst_block = 0, worst_elem = 0, worst_elem_theta = 0, worst_big = 0;
  int worst_cluster_at = -1;
  for (int c = 0; c < a.k(); ++c) {
    const RowMatrix& x = a.theta[c];
    const RowMatrix& y = b.theta[c];
    ASSERT_EQ(x.rows(), y.rows());
    ASSERT_EQ(x.cols(), y.cols());
    const double scale = x.cwiseAbs().maxCoeff();
    const double diff = (x - y).cwiseAbs().maxCoeff();
    const double rel = scale > 0 ? diff / scale : diff;
    if (rel > worst_cluster) worst_cluster = rel, worst_cluster_at = c;
    EXPECT_LE(rel, kThetaRel) << "cluster " << c << ": max |dtheta| " << diff << ", max |theta| " << scale;
    // For the report: the same per channel block (T columns) and elementwise.
    for (int ch = 0; ch < kChannels; ++ch) {
      const double s = x.middleCols(ch * T, T).cwiseAbs().maxCoeff();
      const double d = (x - y).middleCols(ch * T, T).cwiseAbs().maxCoeff();
      if (s > 0) worst_block = std::max(worst_block, d / s);
    }
    for (int i = 0; i < x.size(); ++i) {
      const double v = std::abs(x.data()[i]);
      if (v == 0) continue;
      const double e = std::abs(x.data()[i] - y.data()[i]) / v;
      if (e > worst_elem) worst_elem = e, worst_elem_theta = x.data()[i];
      if (v >= 1e-3 * scale) worst_big = std::max(worst_big, e);
    }
  }
  std::printf("[parity] theta: worst per-cluster max|dtheta|/max|theta| %.3g (cluster %d); per channel block "
              "%.3g; elementwise worst |dtheta|/|theta| %.3g (at theta = %.3g), %.3g over the elements with "
              "|theta| >= 1e-3 max|theta| of their cluster\n",
              worst_cluster, worst_cluster_at, worst_block, worst_elem, worst_elem_theta, worst_big);
}

void check_dtw(const Trained& t) {
  auto cpu = make_compute("cpu");
  auto vk = make_compute("vulkan");
  // The same predicted curves (the CPU model's) and the same true curves on both backends.
  std::vector<RowMatrix> pred;
  for (const Clip& c : t.clips) pred.push_back(predict_curves(t.cpu, c.rig));
  const int T = t.cpu.frames;
  const Scores sa = score_curves(pred, t.clips, T, *cpu);
  const Scores sb = score_curves(pred, t.clips, T, *vk);
  EXPECT_EQ(sa.joints, sb.joints);
  const double rt = std::abs(sa.dtw_translation - sb.dtw_translation) / std::abs(sa.dtw_translation);
  const double rr = std::abs(sa.dtw_rotation - sb.dtw_rotation) / std::abs(sa.dtw_rotation);
  EXPECT_LE(rt, kDtwRel) << "mean translation DTW: cpu " << sa.dtw_translation << " vulkan " << sb.dtw_translation;
  EXPECT_LE(rr, kDtwRel) << "mean rotation DTW: cpu " << sa.dtw_rotation << " vulkan " << sb.dtw_rotation;
  // Every joint, both groups, through curve_dtw directly.
  double worst[2] = {0, 0}, floor_abs = 0;
  int pairs = 0, below_floor = 0;
  for (std::size_t i = 0; i < t.clips.size(); ++i) {
    const int L = std::min(T, t.clips[i].frames);
    const RowMatrix truth = clip_targets(t.clips[i], T);
    for (CurveGroup g : {CurveGroup::translation, CurveGroup::rotation}) {
      const int first = g == CurveGroup::translation ? 0 : 3;
      const auto da = curve_dtw(pred[i], truth, T, g, *cpu, L);
      const auto db = curve_dtw(pred[i], truth, T, g, *vk, L);
      ASSERT_EQ(da.size(), db.size());
      for (std::size_t j = 0; j < da.size(); ++j) {
        ++pairs;
        double mx = 0;
        for (int c = 0; c < 3; ++c)
          for (int f = 0; f < L; ++f) {
            const int col = target_index(first + c, f, T);
            mx = std::max({mx, std::abs(pred[i](j, col)), std::abs(truth(j, col))});
          }
        const double floor = 2.0 * L * std::ldexp(1.0, -24) * mx;
        const double diff = std::abs(da[j] - db[j]);
        if (std::abs(da[j]) < floor) {
          ++below_floor;
          floor_abs = std::max(floor_abs, diff);
        } else {
          worst[static_cast<int>(g)] = std::max(worst[static_cast<int>(g)], diff / std::abs(da[j]));
        }
        EXPECT_LE(diff, kDtwRel * std::max(std::abs(da[j]), floor))
            << t.clips[i].source << " joint " << j << " group " << static_cast<int>(g) << ": cpu " << da[j]
            << " vulkan " << db[j] << " (float32 floor " << floor << ")";
      }
    }
  }
  std::printf("[parity] DTW: %d pairs; worst relative: translation %.3g, rotation %.3g; means: translation "
              "%.3g, rotation %.3g (cpu %.6f / %.4f deg); %d pair(s) below the float32 floor, largest "
              "|d_vk - d_cpu| there %.3g\n",
              pairs, worst[0], worst[1], rt, rr, sa.dtw_translation, sa.dtw_rotation, below_floor, floor_abs);
}

void check_generate(const Trained& t) {
  for (const auto& [name, rig] : t.rigs) {
    const Rig target = make_rig(rig.skeleton, &rig.motion, rig.source);
    GenerateOptions g;
    // The files as written and read back, so that what is compared is the BVH text itself.
    const BvhFile fa = parse_bvh(format_bvh(rig.skeleton, generate_motion(t.cpu, target, g)), name + " (cpu)");
    const BvhFile fb = parse_bvh(format_bvh(rig.skeleton, generate_motion(t.vk, target, g)), name + " (vulkan)");
    ASSERT_EQ(fa.motion.frames, fb.motion.frames);
    ASSERT_EQ(fa.motion.channels, fb.motion.channels);
    ASSERT_EQ(fa.skeleton.size(), fb.skeleton.size());
    double worst = 0, worst_pos = 0;
    std::string where;
    int values = 0;
    for (int f = 0; f < fa.motion.frames; ++f)
      for (const Joint& j : fa.skeleton.joints)
        for (std::size_t c = 0; c < j.channels.size(); ++c) {
          const int o = j.first_channel + static_cast<int>(c);
          const double x = fa.motion.frame(f)[o], y = fb.motion.frame(f)[o];
          if (!is_rotation(j.channels[c])) {
            worst_pos = std::max(worst_pos, std::abs(x - y));
            continue;
          }
          ++values;
          const double d = std::abs(std::remainder(x - y, 360.0));
          if (d > worst) worst = d, where = j.name + " " + channel_name(j.channels[c]) + " frame " + std::to_string(f);
          EXPECT_LE(d, kBvhDeg) << name << " " << j.name << " " << channel_name(j.channels[c]) << " frame " << f
                                << ": cpu " << x << " vulkan " << y;
        }
    std::printf("[parity] generate %s: %d frames, %d rotation values, worst %.3g deg (%s); worst position "
                "channel %.3g rig units\n",
                name.c_str(), fa.motion.frames, values, worst, where.c_str(), worst_pos);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// One test per data set (each trains on both backends once; CTest runs every test in its own
// process, so four tests a set would train four times). SCOPED_TRACE names the failing check.

static void check_all(const Trained& t) {
  {
    SCOPED_TRACE("k-means labels, sizes and centroids");
    check_kmeans(t);
  }
  {
    SCOPED_TRACE("coefficients");
    check_theta(t);
  }
  {
    SCOPED_TRACE("DTW distances");
    check_dtw(t);
  }
  {
    SCOPED_TRACE("generated BVH");
    check_generate(t);
  }
}

// The real CMU walks.
TEST(Parity, CmuWalksTrainTheSameOnCpuAndVulkan) {
  REQUIRE_VULKAN();
  REQUIRE_CMU();
  check_all(cmu());
}

// A procedural set: the parity holds without the real data.
TEST(Parity, ProceduralWalksTrainTheSameOnCpuAndVulkan) {
  REQUIRE_VULKAN();
  check_all(synth());
}
