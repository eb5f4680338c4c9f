#include "evaluation/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "evaluation/dtw.hpp"
#include "motion/gait.hpp"
#include "core/error.hpp"

namespace anyrig {

std::uint64_t SplitMix64::next() {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::uint64_t SplitMix64::below(std::uint64_t n) {
  // rejection keeps it unbiased
  const std::uint64_t limit = ~0ull - (~0ull % n);
  std::uint64_t v;
  do v = next();
  while (v >= limit);
  return v % n;
}

void EvaluateOptions::check() const {
  if (!(split > 0 && split < 1)) throw std::invalid_argument("--split must lie strictly between 0 and 1");
}

namespace {

// Curves in the T-frame layout cut to their first L frames.
RowMatrix cut_frames(const RowMatrix& curves, int T, int L) {
  if (L == T) return curves;
  RowMatrix out(curves.rows(), kChannels * L);
  for (int c = 0; c < kChannels; ++c) out.middleCols(c * L, L) = curves.middleCols(c * T, L);
  return out;
}

}  // namespace

Scores score_curves(const std::vector<RowMatrix>& predicted, const std::vector<Clip>& clips, int T,
                    Compute& compute) {
  if (predicted.size() != clips.size()) throw std::invalid_argument("score_curves: one prediction per clip");
  // One DTW batch per distinct length.
  std::map<int, std::vector<int>> by_length;
  for (std::size_t i = 0; i < clips.size(); ++i) by_length[std::min(T, clips[i].frames)].push_back(static_cast<int>(i));
  Scores s;
  for (const auto& [L, members] : by_length) {
    int rows = 0;
    for (int i : members) rows += clips[i].rig.skeleton.size();
    RowMatrix pred(rows, kChannels * L), truth(rows, kChannels * L);
    std::vector<int> depth;
    int r = 0;
    for (int i : members) {
      const int n = clips[i].rig.skeleton.size();
      pred.middleRows(r, n) = cut_frames(predicted[i], T, L);
      truth.middleRows(r, n) = clip_targets(clips[i], L);
      for (int j = 0; j < n; ++j) depth.push_back(clips[i].rig.skeleton.depth(j));
      r += n;
    }
    const auto dt = curve_dtw(pred, truth, L, CurveGroup::translation, compute);
    const auto dr = curve_dtw(pred, truth, L, CurveGroup::rotation, compute);
    for (int q = 0; q < rows; ++q) {
      s.dtw_translation += dt[q];
      s.dtw_rotation += dr[q];
      auto& g = s.by_depth[depth[q]];
      g.dtw_translation += dt[q];
      g.dtw_rotation += dr[q];
      ++g.joints;
    }
    s.joints += rows;
  }
  if (s.joints > 0) {
    s.dtw_translation /= s.joints;
    s.dtw_rotation /= s.joints;
  }
  for (auto& [d, g] : s.by_depth) {
    g.dtw_translation /= g.joints;
    g.dtw_rotation /= g.joints;
  }
  return s;
}

void split_clips(int count, const EvaluateOptions& options, std::vector<int>& train, std::vector<int>& test) {
  options.check();
  if (count < 2) throw InputError("evaluate: a split needs at least two clips, got " + std::to_string(count));
  std::vector<int> order(count);
  for (int i = 0; i < count; ++i) order[i] = i;
  SplitMix64 rng(options.seed);
  for (int i = count - 1; i > 0; --i) std::swap(order[i], order[rng.below(i + 1)]);
  const int n_train = std::clamp(static_cast<int>(std::lround(options.split * count)), 1, count - 1);
  train.assign(order.begin(), order.begin() + n_train);
  test.assign(order.begin() + n_train, order.end());
  std::sort(train.begin(), train.end());  // sorted path order, as the k-means tie rule expects
  std::sort(test.begin(), test.end());
}

std::vector<RowMatrix> nearest_joint_curves(const Model& model, const JointTable& training,
                                            const std::vector<Clip>& clips) {
  const RowMatrix train_x = model.rig_std.apply(training.rig);
  std::vector<RowMatrix> out;
  for (const Clip& c : clips) {
    const RowMatrix x = model.rig_std.apply(rig_features(c.rig, model.features));
    RowMatrix y(x.rows(), training.targets.cols());
    for (Eigen::Index j = 0; j < x.rows(); ++j) {
      Eigen::Index best;
      (train_x.rowwise() - x.row(j)).rowwise().squaredNorm().minCoeff(&best);
      y.row(j) = training.targets.row(best);
    }
    out.push_back(std::move(y));
  }
  return out;
}

Scores evaluate_model(const Model& model, const std::vector<Clip>& clips, Compute& compute) {
  std::vector<RowMatrix> pred;
  for (const Clip& c : clips) pred.push_back(predict_curves(model, c.rig));
  return score_curves(pred, clips, model.frames, compute);
}

SplitReport evaluate_split(const std::vector<Clip>& clips, const TrainOptions& train_options,
                           const EvaluateOptions& eval, Compute& compute, const Progress& progress) {
  std::vector<int> tr, te;
  split_clips(static_cast<int>(clips.size()), eval, tr, te);
  std::vector<Clip> train, test;
  for (int i : tr) train.push_back(clips[i]);
  for (int i : te) test.push_back(clips[i]);
  TrainOptions options = train_options;
  if (options.alignment != Alignment::first_frames) {
    // the window is found on every clip, before the split, so that both sides are cut alike
    if (options.alignment == Alignment::xcorr && options.frames == 0) options.frames = xcorr_frames(clips, options.clip.fps);
    const Clip reference = train.front();
    int frames = options.frames;
    train = align_paper_clips(train, options, reference, frames);
    test = align_paper_clips(test, options, reference, frames);
    options.frames = frames;
    options.alignment = Alignment::first_frames;
  }
  SplitReport rep;
  rep.train_clips = static_cast<int>(tr.size());
  rep.test_clips = static_cast<int>(te.size());
  for (int i : te) rep.test_sources.push_back(clips[i].source);
  if (progress)
    progress("split: " + std::to_string(rep.train_clips) + " clips to train, " + std::to_string(rep.test_clips) +
             " held out (seed " + std::to_string(eval.seed) + ")" +
             (train_options.alignment == Alignment::cycles
                  ? "; as gait cycles: " + std::to_string(train.size()) + " to train, " + std::to_string(test.size()) +
                        " held out"
                  : std::string()));
  const Model model = train_model(train, options, compute, &rep.train, progress);
  rep.method = evaluate_model(model, test, compute);
  TrainOptions one = options;
  one.kmeans.k = 1;
  const Model all = train_model(train, one, compute, nullptr, {});
  rep.all_points = evaluate_model(all, test, compute);
  const JointTable table = build_joint_table(train, options.features, model.frames);
  rep.nearest_joint = score_curves(nearest_joint_curves(model, table, test), test, model.frames, compute);
  if (progress) progress("scored " + std::to_string(rep.method.joints) + " held-out joints");
  return rep;
}

}  // namespace anyrig
