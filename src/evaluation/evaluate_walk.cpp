#include "evaluation/evaluate_walk.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "core/error.hpp"
#include "core/mean.hpp"
#include "generation/generate.hpp"
#include "generation/retarget.hpp"
#include "learning/select.hpp"
#include "learning/walk_targets.hpp"

namespace anyrig {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Mean = FiniteMean;  // NaN when no value is finite

struct QualityMean {
  Mean pose, stride, skate, pen, true_skate, lift, arms, lift_cm, true_lift_cm, arms_cm, true_arms_cm;
  void add(const WalkQuality& q) {
    pose.add(q.pose_error_cm), stride.add(q.stride_ratio), skate.add(q.foot_skate_cm_per_s);
    pen.add(q.penetration_cm), true_skate.add(q.true_foot_skate_cm_per_s);
    lift.add(q.foot_lift_ratio), arms.add(q.arm_swing_ratio);
    lift_cm.add(q.foot_lift_cm), true_lift_cm.add(q.true_foot_lift_cm);
    arms_cm.add(q.arm_swing_cm), true_arms_cm.add(q.true_arm_swing_cm);
  }
  WalkQuality get() const {
    WalkQuality q;
    q.pose_error_cm = pose.get(), q.stride_ratio = stride.get(), q.foot_skate_cm_per_s = skate.get();
    q.penetration_cm = pen.get(), q.true_foot_skate_cm_per_s = true_skate.get();
    q.foot_lift_ratio = lift.get(), q.arm_swing_ratio = arms.get();
    q.foot_lift_cm = lift_cm.get(), q.true_foot_lift_cm = true_lift_cm.get();
    q.arm_swing_cm = arms_cm.get(), q.true_arm_swing_cm = true_arms_cm.get();
    set_ratios_of_means(q);
    return q;
  }
};

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// What a test needs: the models (any may be absent) and the pool of real walks.
struct Scorer {
  const Model* walk = nullptr;
  const Model* all_points = nullptr;
  const Model* paper = nullptr;
  const JointTable* nearest = nullptr;        // the walk model's training cycles (parent-relative)
  const JointTable* nearest_world = nullptr;  // the same cycles in world positions (the paper's targets)
  const std::vector<Clip>* pool = nullptr;
  QualityOptions quality;
  GaitOptions gait;
};

void score(const Scorer& s, const std::vector<Clip>& test, const std::vector<Clip>& paper_test, WalkEvaluation& ev) {
  std::map<std::string, QualityMean> rows;
  std::map<std::string, int> counts;
  // the real-walk pool: the first straight cycle of each clip
  std::vector<const Clip*> pool_clip;
  std::vector<Clip> pool_cycle;
  if (s.pool)
    for (const Clip& c : *s.pool) {
      std::vector<Clip> cyc = true_cycles(c, s.gait);
      if (cyc.empty()) continue;
      pool_clip.push_back(&c);
      pool_cycle.push_back(std::move(cyc.front()));
    }
  std::vector<RowMatrix> nearest, nearest_world;
  if (s.nearest) nearest = nearest_joint_curves(*s.walk, *s.nearest, test);
  if (s.nearest_world) nearest_world = nearest_joint_curves(*s.walk, *s.nearest_world, test);
  for (std::size_t i = 0; i < test.size(); ++i) {
    const Clip& c = test[i];
    const std::vector<Clip> truths = true_cycles(c, s.gait);
    if (truths.empty()) {
      ev.skipped.push_back(c.source);
      continue;
    }
    ev.test_cycles += static_cast<int>(truths.size());
    auto add = [&](const std::string& row, const WalkQuality& q) {
      rows[row].add(q);
      ++counts[row];
    };
    const double seconds = s.walk->cycle_seconds;
    {
      WalkOptions w;
      const Motion m = generate_walk(*s.walk, c.rig, w);
      add("method", mean_quality(motion_as_clip(c.rig, m, c.source), truths, s.quality));
    }
    if (s.all_points) {
      const RowMatrix curves = predict_curves(*s.all_points, c.rig);
      add("all_points", mean_quality(positions_as_clip(c, c.rig.reference, c.rig.reference,
                                                       walk_positions(*s.all_points, c.rig, curves),
                                                       s.all_points->frames, seconds),
                                     truths, s.quality));
    }
    if (s.nearest_world)
      add("nearest_joint", mean_quality(positions_as_clip(c, c.rig.reference, c.rig.reference,
                                                          predicted_positions(nearest_world[i], s.walk->frames),
                                                          s.walk->frames, seconds),
                                        truths, s.quality));
    if (s.nearest)
      add("nearest_joint_relative", mean_quality(positions_as_clip(c, c.rig.reference, c.rig.reference,
                                                          walk_positions(*s.walk, c.rig, nearest[i]),
                                                          s.walk->frames, seconds),
                                        truths, s.quality));
    if (s.paper && i < paper_test.size()) {
      const Clip& p = paper_test[i];
      const RowMatrix curves = predict_curves(*s.paper, p.rig);
      add("paper", mean_quality(positions_as_clip(c, p.rig.reference, c.rig.reference, predicted_positions(curves, s.paper->frames),
                                                  s.paper->frames, s.paper->frames / s.paper->clip.fps),
                                truths, s.quality));
    }
    // a real walk of another subject on the same skeleton
    std::vector<double> pose, stride, lift, arms, lift_cm, arms_cm;
    double true_lift_cm = kNaN, true_arms_cm = kNaN;
    for (std::size_t k = 0; k < pool_clip.size(); ++k) {
      const Clip& o = *pool_clip[k];
      if (o.subject == c.subject || o.source == c.source || o.rig.skeleton.size() != c.rig.skeleton.size()) continue;
      const WalkQuality q = mean_quality(pool_cycle[k], truths, s.quality);
      pose.push_back(q.pose_error_cm);
      stride.push_back(q.stride_ratio);
      lift.push_back(q.foot_lift_ratio);
      arms.push_back(q.arm_swing_ratio);
      lift_cm.push_back(q.foot_lift_cm);
      arms_cm.push_back(q.arm_swing_cm);
      true_lift_cm = q.true_foot_lift_cm, true_arms_cm = q.true_arm_swing_cm;  // the held-out clip's own
    }
    if (!pose.empty()) {
      WalkQuality q;
      q.pose_error_cm = median(pose);
      q.stride_ratio = median(stride);
      q.foot_lift_ratio = median(lift);
      q.arm_swing_ratio = median(arms);
      q.foot_lift_cm = median(lift_cm), q.arm_swing_cm = median(arms_cm);
      q.true_foot_lift_cm = true_lift_cm, q.true_arm_swing_cm = true_arms_cm;
      set_ratios_of_means(q);
      Mean skate;
      for (const Clip& t : truths) skate.add(foot_skate_cm_per_s(t, s.quality));
      q.foot_skate_cm_per_s = q.true_foot_skate_cm_per_s = skate.get();
      q.penetration_cm = 0;  // a prepared clip stands on its own lowest point
      add("real_walk", q);
    }
  }
  for (const auto& [name, m] : rows) ev.rows[name] = m.get();
  ev.scored = counts;
  ev.test_clips = static_cast<int>(test.size());
  for (const Clip& c : test) ev.test_sources.push_back(c.source);
}

Model train_all_points(const std::vector<Clip>& train, TrainOptions o, Compute& compute) {
  o.kmeans.k = 1;
  return train_model(train, o, compute);
}

}  // namespace

std::vector<Clip> true_cycles(const Clip& clip, const GaitOptions& options) {
  std::vector<Clip> out;
  const std::vector<GaitCycle> cycles = find_cycles(clip, options);
  for (std::size_t i = 0; i < cycles.size(); ++i)
    out.push_back(cycle_clip(clip, cycles[i], cycles[i].end - cycles[i].start, static_cast<int>(i)));
  return out;
}

Clip motion_as_clip(const Rig& r, const Motion& m, const std::string& source) {
  const Skeleton& rig = r.skeleton;
  const Reference& ref = r.reference;
  Clip c;
  c.source = source;
  c.subject = subject_of(source);
  c.rig = r;
  c.fps = m.fps();
  c.frames = m.frames;
  const int n = rig.size();
  c.position.resize(static_cast<std::size_t>(m.frames) * n);
  c.rotation.assign(static_cast<std::size_t>(m.frames) * n, Vec3::Zero());
  Pose pose;
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(rig, m.frame(f), pose);
    for (int j = 0; j < n; ++j) c.position[static_cast<std::size_t>(f) * n + j] = ref.scale * pose.position[j];
  }
  return c;
}

Clip positions_as_clip(const Clip& like, const Reference& reference, const Reference& target,
                       std::vector<Vec3> positions, int T, double seconds) {
  if (!(seconds > 0)) throw std::invalid_argument("curves_as_clip: duration must be positive");
  Clip c;
  c.source = like.source;
  c.subject = like.subject;
  c.rig = like.rig;
  c.rig.reference = target;
  c.frames = T;
  c.fps = T / seconds;
  if (positions.size() != static_cast<std::size_t>(T) * like.rig.skeleton.size())
    throw std::invalid_argument("positions_as_clip: T frames x joints");
  c.position = std::move(positions);
  c.rotation.assign(c.position.size(), Vec3::Zero());
  const double r = target.scale / reference.scale;
  for (Vec3& p : c.position) p *= r;
  return c;
}

WalkQuality mean_quality(const Clip& predicted, const std::vector<Clip>& truths, const QualityOptions& options) {
  QualityMean m;
  for (const Clip& t : truths) m.add(walk_quality(predicted, t, options));
  return m.get();
}

void WalkEvaluateOptions::check() const {
  split.check();
  quality.check();
}

WalkEvaluation evaluate_walk_split(const std::vector<Clip>& clips, const std::vector<Clip>& paper_clips,
                                   const TrainOptions& walk, const TrainOptions& paper,
                                   const WalkEvaluateOptions& options, Compute& compute, const Progress& progress) {
  options.check();
  if (!paper_clips.empty() && paper_clips.size() != clips.size())
    throw std::invalid_argument("evaluate_walk_split: paper clips must match the clips");
  std::vector<int> tr, te;
  if (options.by_subject) {
    const std::vector<std::string> subjects = subjects_of(clips);
    if (subjects.size() < 2) throw InputError("evaluate: splitting by subject needs clips of at least two subjects");
    std::vector<int> str, ste;
    split_clips(static_cast<int>(subjects.size()), options.split, str, ste);
    std::set<std::string> held;
    for (int i : ste) held.insert(subjects[i]);
    for (int i = 0; i < static_cast<int>(clips.size()); ++i) (held.count(clips[i].subject) ? te : tr).push_back(i);
  } else {
    split_clips(static_cast<int>(clips.size()), options.split, tr, te);
  }
  auto pick = [](const std::vector<Clip>& v, const std::vector<int>& idx) {
    std::vector<Clip> out;
    if (v.empty()) return out;
    for (int i : idx) out.push_back(v[i]);
    return out;
  };
  WalkEvaluation ev = evaluate_walk_transfer(pick(clips, tr), pick(paper_clips, tr), pick(clips, te),
                                             pick(paper_clips, te), walk, paper, options, compute, progress);
  return ev;
}

WalkEvaluation evaluate_walk_transfer(const std::vector<Clip>& train, const std::vector<Clip>& paper_train,
                                      const std::vector<Clip>& test, const std::vector<Clip>& paper_test,
                                      const TrainOptions& walk, const TrainOptions& paper,
                                      const WalkEvaluateOptions& options, Compute& compute, const Progress& progress) {
  options.check();
  if (walk.method != Method::walk) throw std::invalid_argument("evaluate_walk: the first options must be the walk method's");
  if (train.empty() || test.empty()) throw InputError("evaluate: nothing to train on or nothing held out");
  WalkEvaluation ev;
  ev.train_clips = static_cast<int>(train.size());
  if (progress)
    progress("evaluate: " + std::to_string(train.size()) + " clips to train, " + std::to_string(test.size()) +
             " held out");
  const TrainOptions chosen = options.select && train.size() >= 2
                                  ? select_solver(train, walk, SelectionOptions{}, compute, nullptr, progress)
                                  : walk;
  const Model model = train_model(train, chosen, compute, &ev.train, progress);
  ev.cycle_seconds = model.cycle_seconds;
  ev.solver = chosen.regression.solver;
  ev.ridge = chosen.regression.ridge;
  const Model all = train_all_points(train, chosen, compute);
  // the training cycles, cut once: in world positions for the paper's copy, in the walk
  // method's own targets for the relative copy
  std::vector<Clip> train_cycles = walking_cycles(train, model.frames, walk.gait);
  const JointTable table_world = build_joint_table(train_cycles, model.features, model.frames);
  to_walk_targets(train_cycles);
  const JointTable table = build_joint_table(train_cycles, model.features, model.frames);
  Model paper_model;
  const bool with_paper = !paper_train.empty() && !paper_test.empty();
  if (with_paper) paper_model = train_model(paper_train, paper, compute);
  Scorer s;
  s.walk = &model;
  s.all_points = &all;
  s.nearest = &table;
  s.nearest_world = &table_world;
  s.paper = with_paper ? &paper_model : nullptr;
  // real walks of other subjects: the training clips and the other held-out clips
  std::vector<Clip> pool = train;
  pool.insert(pool.end(), test.begin(), test.end());
  s.pool = &pool;
  s.quality = options.quality;
  s.gait = walk.gait;
  score(s, test, paper_test, ev);
  const std::vector<Clip> cycles = walk_cycles(test, model.frames, walk.gait);
  if (!cycles.empty()) {
    ev.dtw["method"] = evaluate_model(model, cycles, compute);
    ev.dtw["all_points"] = evaluate_model(all, cycles, compute);
    ev.dtw["nearest_joint_relative"] = score_curves(nearest_joint_curves(model, table, cycles), cycles, model.frames, compute);
  }
  return ev;
}

WalkEvaluation evaluate_walk_model(const Model& model, const std::vector<Clip>& clips, const WalkEvaluateOptions& options) {
  options.check();
  if (model.method != Method::walk) throw std::invalid_argument("evaluate_walk_model needs a walk model");
  WalkEvaluation ev;
  ev.cycle_seconds = model.cycle_seconds;
  Scorer s;
  s.walk = &model;
  s.pool = &clips;
  s.quality = options.quality;
  score(s, clips, {}, ev);
  return ev;
}

}  // namespace anyrig
