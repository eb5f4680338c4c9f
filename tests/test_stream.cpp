// Streaming training (stream.hpp): the rig-only synth draw, the clip sources, and the model of
// train_model_streaming() against the in-memory path (joint table -> cluster_grams) on the
// same clips.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <unistd.h>

#include "rig/bvh.hpp"
#include "core/error.hpp"
#include "learning/model.hpp"
#include "learning/train.hpp"
#include "synthesis/synth_source.hpp"
#include "synthesis/synth.hpp"
#include "test_support.hpp"

using namespace anyrig;
using anyrig::testing::temp_dir;
namespace fs = std::filesystem;

namespace {

std::vector<Clip> prepared(const ClipSource& s) {
  std::vector<Clip> out(s.count());
  for (int i = 0; i < s.count(); ++i) {
    Clip storage;
    out[i] = s.clip(i, storage);
  }
  return out;
}

double rel_diff(const RowMatrix& a, const RowMatrix& b) {
  const double scale = std::max(a.cwiseAbs().maxCoeff(), 1e-300);
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

void expect_same_skeleton(const Skeleton& a, const Skeleton& b) {
  ASSERT_EQ(a.size(), b.size());
  for (int j = 0; j < a.size(); ++j) {
    const Joint& x = a.joints[j];
    const Joint& y = b.joints[j];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.children, y.children);
    EXPECT_EQ(x.channels, y.channels);
    EXPECT_EQ(x.first_channel, y.first_channel);
    EXPECT_EQ(x.has_end_site, y.has_end_site);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(x.offset[c], y.offset[c]);
      EXPECT_EQ(x.end_site[c], y.end_site[c]);
    }
  }
}

/// The in-memory pipeline written out from its public pieces (the joint table, k-means on the
/// standardised features, cluster_grams, both solvers), independent of the streaming code.
struct InMemory {
  Standardiser rig_std;
  Clustering cl;
  std::vector<ClusterGram> grams;
  std::vector<RowMatrix> gd, exact;
};

InMemory in_memory(const std::vector<Clip>& clips, const TrainOptions& o, Compute& compute) {
  InMemory r;
  int T = o.frames;
  if (T == 0) {
    T = clips[0].frames;
    for (const Clip& c : clips) T = std::min(T, c.frames);
  }
  const JointTable table = build_joint_table(clips, o.features, T);
  r.rig_std = Standardiser::fit(table.rig);
  const RowMatrix s = r.rig_std.apply(table.rig);
  RowMatrix X(s.rows(), s.cols() + 1);
  X << s, Eigen::VectorXd::Ones(s.rows());
  RowMatrix points = s;
  if (o.features.curve) {
    const Standardiser cs = Standardiser::fit(table.curve);
    RowMatrix both(s.rows(), s.cols() + table.curve.cols());
    both << s, cs.apply(table.curve);
    points = both;
  }
  std::vector<std::string> names;
  for (const Clip& c : clips) names.push_back(c.source);
  r.cl = cluster_joints(points, table.clip, names, o.kmeans, compute);
  r.grams = cluster_grams(X, table.targets, r.cl.labels, static_cast<int>(r.cl.centroids.rows()));
  r.gd = fit_gradient_descent(r.grams, o.regression, compute);
  r.exact = fit_exact(r.grams, o.regression.ridge);
  fill_empty_clusters(r.gd, r.grams, r.cl.centroids);
  fill_empty_clusters(r.exact, r.grams, r.cl.centroids);
  return r;
}

}  // namespace

TEST(SynthRig, EqualsTheFullClipsSkeletonAndFrames) {
  for (std::uint64_t seed : {1ull, 7ull, 12345ull})
    for (int i = 0; i < 40; ++i) {
      const SynthRig r = synth_rig(seed, i);
      const SynthClip c = synth_clip(seed, i);
      EXPECT_EQ(r.name, c.name);
      expect_same_skeleton(r.skeleton, c.bvh.skeleton);
      EXPECT_EQ(r.frames, c.bvh.motion.frames);
      EXPECT_EQ(r.frame_time, c.bvh.motion.frame_time);
    }
  const SynthRig r = synth_rig(3, 5, 1.5);
  EXPECT_EQ(r.frames, synth_clip(3, 5, 1.5).bvh.motion.frames);
  EXPECT_THROW(synth_rig(1, -1), std::invalid_argument);
  EXPECT_THROW(synth_rig(1, 0, 0.0), std::invalid_argument);
}

TEST(Stream, ResampledFramesIsResamplesCount) {
  for (double src : {24.0, 25.0, 30.0, 50.0, 60.0, 100.0, 120.0, 29.97})
    for (int frames : {1, 2, 3, 7, 120, 481}) {
      Skeleton s;
      Motion m;
      m.frames = frames;
      m.channels = 1;
      m.frame_time = 1.0 / src;
      m.values.assign(frames, 0.0);
      EXPECT_EQ(resampled_frames(frames, m.frame_time, 30.0), resample(s, m, 30.0).frames) << src << " " << frames;
    }
}

// The synth source makes only the frames resample() keeps (60 and 120 fps rigs at 30 fps):
// the same motion as the whole clip resampled, bit for bit, on every clip compared here.
TEST(SynthResampled, EqualsTheWholeClipResampled) {
  auto expect_same_motion = [](const Motion& a, const Motion& b, const std::string& what) {
    EXPECT_EQ(a.frames, b.frames) << what;
    EXPECT_EQ(a.channels, b.channels) << what;
    EXPECT_EQ(a.frame_time, b.frame_time) << what;
    ASSERT_EQ(a.values.size(), b.values.size()) << what;
    // bytes, so that a 360-degree branch or a signed zero would show
    EXPECT_EQ(0, std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(double))) << what;
  };
  int dropped = 0;
  for (std::uint64_t seed : {1ull, 5ull, 777ull})
    for (int i = 0; i < 240; ++i) {
      const SynthClip whole = synth_clip(seed, i);
      const SynthClip part = synth_clip_resampled(seed, i, 4.0, 30.0);
      const std::string what = whole.name;
      EXPECT_EQ(part.name, whole.name);
      expect_same_skeleton(part.bvh.skeleton, whole.bvh.skeleton);
      expect_same_motion(part.bvh.motion, resample(whole.bvh.skeleton, whole.bvh.motion, 30.0), what);
      EXPECT_EQ(part.info.stride_m, whole.info.stride_m) << what;
      dropped += part.bvh.motion.frames < whole.bvh.motion.frames;
    }
  EXPECT_GT(dropped, 300);  // most rigs are drawn at 60 or 120 fps
  // other rates: dropping (120 -> 60, 60 -> 60) and interpolating (-> 24, 30 -> 60) alike
  for (double fps : {60.0, 24.0, 40.0})
    for (int i = 0; i < 12; ++i) {
      const SynthClip whole = synth_clip(9, i, 2.0);
      expect_same_motion(synth_clip_resampled(9, i, 2.0, fps).bvh.motion,
                         resample(whole.bvh.skeleton, whole.bvh.motion, fps), whole.name + " " + std::to_string(fps));
    }
  EXPECT_THROW(synth_clip_resampled(1, 0, 4.0, 0.0), std::invalid_argument);
  EXPECT_THROW(synth_clip_resampled(1, 0, 4.0, -30.0), std::invalid_argument);
  EXPECT_THROW(synth_clip_resampled(1, -1, 4.0, 30.0), std::invalid_argument);
}

// The synth source prepares its clips straight from the synthesised poses
// (synth_prepared_clip): prepare_clip(synth_clip()) up to the 1e-6 quantisation of the
// channel values it skips. Measured over these 240 clips (3 seeds x 80): positions at most
// 1.0e-8 of the clip's extent (its largest coordinate), rotation targets at most 1.1e-6
// degrees, heading identical; asserted with room: 2e-8 relative, 2e-5 degrees. Frames,
// sizes, skeleton and reference exactly.
TEST(Stream, SynthSourceIsPrepareClipToTheQuantisation) {
  double worst_pos = 0, worst_rot = 0, worst_heading = 0;
  for (std::uint64_t seed : {6ull, 1ull, 4242ull}) {
    const SynthClipSource synth(80, seed);
    for (int i = 0; i < 80; ++i) {
      const Clip want = prepare_clip(synth_clip(seed, i).bvh, ClipOptions{});
      Clip storage;
      const Clip& c = synth.clip(i, storage);
      ASSERT_EQ(c.source, want.source);
      ASSERT_EQ(c.subject, want.subject);
      expect_same_skeleton(c.rig.skeleton, want.rig.skeleton);
      ASSERT_EQ(c.frames, want.frames);
      ASSERT_EQ(c.fps, want.fps);
      ASSERT_EQ(c.position.size(), want.position.size());
      ASSERT_EQ(c.rotation.size(), want.rotation.size());
      EXPECT_EQ(c.rig.reference.source, want.rig.reference.source);
      EXPECT_EQ(c.rig.reference.scale, want.rig.reference.scale);
      for (std::size_t j = 0; j < want.rig.reference.joints.size(); ++j)
        EXPECT_EQ(c.rig.reference.joints[j], want.rig.reference.joints[j]);
      double extent = 0;
      for (const Vec3& p : want.position) extent = std::max(extent, p.cwiseAbs().maxCoeff());
      for (std::size_t k = 0; k < want.position.size(); ++k) {
        worst_pos = std::max(worst_pos, (c.position[k] - want.position[k]).cwiseAbs().maxCoeff() / extent);
        worst_rot = std::max(worst_rot, (c.rotation[k] - want.rotation[k]).cwiseAbs().maxCoeff());
      }
      worst_heading = std::max(worst_heading, std::abs(c.heading_degrees - want.heading_degrees));
    }
  }
  std::printf("synth source against prepare_clip(synth_clip): positions %.3g relative, rotations %.3g deg, heading %.3g deg\n",
              worst_pos, worst_rot, worst_heading);
  EXPECT_LT(worst_pos, 2e-8);
  EXPECT_LT(worst_rot, 2e-5);
  EXPECT_LT(worst_heading, 2e-5);
  // the same clip from a reused storage, and where the direct path does not apply (25 fps:
  // resampling interpolates) the channel path, prepare_clip's to the bit
  const SynthClipSource synth(6, 3);
  Clip storage;
  for (int i : {5, 2, 5}) {
    Clip fresh;
    const Clip& a = synth.clip(i, storage);
    const Clip& b = synth.clip(i, fresh);
    EXPECT_EQ(0, std::memcmp(a.position.data(), b.position.data(), b.position.size() * sizeof(Vec3))) << i;
    EXPECT_EQ(0, std::memcmp(a.rotation.data(), b.rotation.data(), b.rotation.size() * sizeof(Vec3))) << i;
    EXPECT_EQ(a.heading_degrees, b.heading_degrees);
  }
  ClipOptions at25;
  at25.fps = 25;  // no rate of the rigs (30, 60, 120) is a multiple
  const SynthClipSource synth25(6, 3, 2.0, at25);
  for (int i = 0; i < 6; ++i) {
    const Clip want = prepare_clip(synth_clip(3, i, 2.0).bvh, at25);
    Clip fresh;
    const Clip& c = synth25.clip(i, fresh);
    ASSERT_EQ(c.position.size(), want.position.size());
    EXPECT_EQ(0, std::memcmp(c.position.data(), want.position.data(), want.position.size() * sizeof(Vec3))) << i;
    EXPECT_EQ(0, std::memcmp(c.rotation.data(), want.rotation.data(), want.rotation.size() * sizeof(Vec3))) << i;
  }
}

// The model trained from the synth source against train_model on the clips materialised the
// file way (prepare_clip(synth_clip())): the same clusters, coefficients equal to the
// quantisation. Measured (40 clips, seed 11): 3.7e-7 relative (gradient descent), 5.3e-7
// (exact solve); asserted 2e-6.
TEST(Stream, SynthSourceModelEqualsTrainModelOnMaterialisedClips) {
  auto cpu = make_cpu_compute();
  const SynthClipSource source(40, 11);
  std::vector<Clip> clips;
  for (int i = 0; i < 40; ++i) clips.push_back(prepare_clip(synth_clip(11, i).bvh, ClipOptions{}));
  for (const Solver solver : {Solver::gd, Solver::exact}) {
    TrainOptions o;
    o.regression.solver = solver;
    const Model a = train_model_streaming(source, o, *cpu);
    const Model b = train_model(clips, o, *cpu);
    ASSERT_EQ(a.k(), b.k());
    EXPECT_EQ(a.sizes, b.sizes);
    EXPECT_EQ(rel_diff(a.centroids, b.centroids), 0.0);  // rigs alone: pass 1 is unchanged
    EXPECT_EQ(a.train_sources, b.train_sources);
    double worst = 0;
    for (int c = 0; c < a.k(); ++c) worst = std::max(worst, rel_diff(b.theta[c], a.theta[c]));
    std::printf("%s: coefficients %.3g relative\n", solver_name(solver), worst);
    EXPECT_LT(worst, 2e-6) << solver_name(solver);
  }
}

TEST(Stream, SourcesGiveWhatPrepareClipGives) {
  const SynthClipSource synth(12, 4);
  const fs::path dir = temp_dir("stream-src");
  SynthParams p;
  p.rigs = 12;
  p.seed = 4;
  std::vector<std::string> paths;
  for (const auto& f : write_synth(dir, p)) paths.push_back(f.string());
  const FileClipSource files(paths);
  ASSERT_EQ(synth.count(), 12);
  ASSERT_EQ(files.count(), 12);
  for (int i = 0; i < 12; ++i) {
    const SynthClip sc = synth_clip(4, i);
    const Clip want = prepare_clip(sc.bvh, ClipOptions{});
    for (const ClipSource* src : {static_cast<const ClipSource*>(&synth), static_cast<const ClipSource*>(&files)}) {
      const ClipRig r = src->rig(i);
      EXPECT_EQ(r.frames, want.frames);
      expect_same_skeleton(r.rig.skeleton, want.rig.skeleton);
      ASSERT_EQ(r.rig.reference.joints.size(), want.rig.reference.joints.size());
      for (std::size_t j = 0; j < want.rig.reference.joints.size(); ++j)
        EXPECT_LT((r.rig.reference.joints[j] - want.rig.reference.joints[j]).norm(), 1e-9);
      Clip storage;
      const Clip& c = src->clip(i, storage);
      ASSERT_EQ(c.frames, want.frames);
      ASSERT_EQ(c.position.size(), want.position.size());
      // the files: prepare_clip's own numbers; the synth source: up to the quantisation
      // (above), in body heights and degrees
      const bool is_synth = src == &synth;
      for (std::size_t k = 0; k < want.position.size(); ++k) {
        EXPECT_LT((c.position[k] - want.position[k]).norm(), is_synth ? 1e-7 : 1e-9);
        EXPECT_LT((c.rotation[k] - want.rotation[k]).norm(), is_synth ? 2e-5 : 1e-6);
      }
    }
    EXPECT_EQ(synth.rig(i).source, sc.name);
  }
  fs::remove_all(dir);
}

TEST(Stream, ModelEqualsTheInMemoryPipeline) {
  auto cpu = make_cpu_compute();
  const SynthClipSource source(40, 11);
  const std::vector<Clip> clips = prepared(source);
  for (const Solver solver : {Solver::gd, Solver::exact}) {
    TrainOptions o;
    o.regression.solver = solver;
    const InMemory ref = in_memory(clips, o, *cpu);
    TrainReport rep;
    const Model m = train_model_streaming(source, o, *cpu, &rep);
    ASSERT_EQ(m.k(), static_cast<int>(ref.cl.centroids.rows()));
    EXPECT_EQ(m.sizes, ref.cl.sizes);
    EXPECT_EQ(rel_diff(m.centroids, ref.cl.centroids), 0.0);
    EXPECT_EQ(m.rig_std.mean, ref.rig_std.mean);
    EXPECT_EQ(m.rig_std.sd, ref.rig_std.sd);
    EXPECT_EQ(m.train_clips, 40);
    EXPECT_EQ(m.train_joints, rep.joints);
    // The rows are added into the Gram sums in the order cluster_grams() adds them, so both
    // solvers give the in-memory coefficients (to the last bit, checked to 1e-12 relative).
    const auto& want = solver == Solver::gd ? ref.gd : ref.exact;
    double worst = 0;
    for (int c = 0; c < m.k(); ++c) worst = std::max(worst, rel_diff(want[c], m.theta[c]));
    EXPECT_LT(worst, 1e-12) << solver_name(solver);
    EXPECT_EQ(rep.exact_cost, regression_cost(ref.grams, ref.exact));
    // and train_model over the same clips in memory is the same model, bit for bit
    const Model v = train_model(clips, o, *cpu);
    for (int c = 0; c < m.k(); ++c) EXPECT_EQ(rel_diff(v.theta[c], m.theta[c]), 0.0);
    EXPECT_EQ(v.train_sources, m.train_sources);
    for (const char* stage : {"rigs", "kmeans", "grams", "gradient_descent", "exact_solve"})
      EXPECT_TRUE(rep.seconds.count(stage)) << stage;
  }
}

TEST(Stream, CurveFeaturesMatchTheInMemoryPipeline) {
  auto cpu = make_cpu_compute();
  const SynthClipSource source(16, 2);
  const std::vector<Clip> clips = prepared(source);
  TrainOptions o;
  o.features = FeatureSet::parse("position,offset,depth,children,curve");
  o.frames = 40;
  const InMemory ref = in_memory(clips, o, *cpu);
  const Model m = train_model_streaming(source, o, *cpu);
  EXPECT_EQ(m.sizes, ref.cl.sizes);
  EXPECT_EQ(m.centroids.cols(), 8 + 3 * 40);
  double worst = 0;
  for (int c = 0; c < m.k(); ++c) worst = std::max(worst, rel_diff(ref.gd[c], m.theta[c]));
  EXPECT_LT(worst, 1e-12);
}

TEST(Stream, SameModelOnAnyThreadCount) {
  auto cpu = make_cpu_compute();
  const SynthClipSource source(70, 3);  // three pass-2 tasks, the last one short
  TrainOptions o;
  o.threads = 1;
  const Model a = train_model_streaming(source, o, *cpu);
  for (int threads : {2, 3}) {
    o.threads = threads;
    const Model b = train_model_streaming(source, o, *cpu);
    ASSERT_EQ(a.k(), b.k());
    for (int c = 0; c < a.k(); ++c) EXPECT_EQ(rel_diff(a.theta[c], b.theta[c]), 0.0) << threads;
  }
}

TEST(Stream, FilesTrainAsLoadedClipsDo) {
  auto cpu = make_cpu_compute();
  const fs::path dir = temp_dir("stream-files");
  SynthParams p;
  p.rigs = 10;
  p.seed = 9;
  std::vector<std::string> paths;
  for (const auto& f : write_synth(dir, p)) paths.push_back(f.string());
  const Model a = train_model_streaming(FileClipSource(paths), TrainOptions{}, *cpu);
  const Model b = train_model(load_clips(paths, ClipOptions{}), TrainOptions{}, *cpu);
  ASSERT_EQ(a.k(), b.k());
  EXPECT_EQ(a.train_sources, b.train_sources);
  for (int c = 0; c < a.k(); ++c) EXPECT_EQ(rel_diff(a.theta[c], b.theta[c]), 0.0);
  fs::remove_all(dir);
}

TEST(Stream, RefusesWhatTrainModelRefuses) {
  auto cpu = make_cpu_compute();
  const SynthClipSource source(4, 1);
  TrainOptions o;
  o.frames = 100000;
  try {
    train_model_streaming(source, o, *cpu);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("synth_s1_000"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fewer than the 100000"), std::string::npos) << e.what();
  }
  EXPECT_THROW(train_model(std::vector<Clip>{}, TrainOptions{}, *cpu), InputError);
  EXPECT_THROW(SynthClipSource(0, 1), std::invalid_argument);
  o.frames = 0;
  o.threads = -1;
  EXPECT_THROW(train_model_streaming(source, o, *cpu), std::invalid_argument);
  // a file that cannot be read is named, in pass 1
  const FileClipSource missing({"/nonexistent/walk.bvh"});
  try {
    train_model_streaming(missing, TrainOptions{}, *cpu);
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("walk.bvh"), std::string::npos) << e.what();
  }
}
