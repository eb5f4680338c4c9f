// Evaluation of walks (docs/QUALITY.md): the quality measures of quality.hpp on the
// straight walking cycles of held-out clips, for the walk method, the paper's method, the
// baselines and a real walk of another subject. Each predicted walk is compared with every
// true cycle of a clip at its own duration; a clip's numbers are the mean over its cycles and
// a row's the mean over clips (the real walk's pose error: the median over other subjects).
#pragma once
#include <map>
#include <string>
#include <vector>

#include "evaluation/evaluate.hpp"
#include "evaluation/quality.hpp"
#include "learning/train.hpp"

namespace anyrig {

/// Every straight walking cycle of `clip` at its own duration (frame spacing as recorded),
/// each turned to head +Z from the origin (cycle_clip).
std::vector<Clip> true_cycles(const Clip& clip, const GaitOptions& options);

/// A motion of `rig` as a clip for the measures: forward kinematics scaled by the reference,
/// ground and heading as written (no re-grounding: penetration stays visible).
Clip motion_as_clip(const Rig& rig, const Motion& motion, const std::string& source);

/// Predicted world positions (T frames x joints, normalised by `reference`) as a clip of T
/// frames lasting `seconds`, expressed in the units of `target` (the canonical reference:
/// positions are rescaled by target.scale / reference.scale). For the baselines (no solve).
Clip positions_as_clip(const Clip& like, const Reference& reference, const Reference& target,
                       std::vector<Vec3> positions, int T, double seconds);

/// Mean of the measures of one predicted walk against each true cycle.
WalkQuality mean_quality(const Clip& predicted, const std::vector<Clip>& truths, const QualityOptions& options);

/// Rows: "method" (the walk method, solved on the rig), "paper" (the paper's method, when
/// paper clips are given), "all_points" (one cluster, the walk method's targets, no solve),
/// "nearest_joint" (the world-position cycle of the training joint nearest in feature space,
/// copied: the paper's baseline on cycles), "nearest_joint_relative" (the same joint's
/// parent-relative cycle, put together from the hub path: the copy in the walk method's own
/// targets, a stronger baseline), "real_walk" (another subject's real cycle on the same
/// skeleton: pose error is the median over other subjects' clips; its stride, foot-lift and arm-swing ratios likewise;
/// skating and penetration are the held-out clips' own).
struct WalkEvaluation {
  std::map<std::string, WalkQuality> rows;
  std::map<std::string, int> scored;  ///< clips scored per row
  /// The paper's curve DTW (evaluate.hpp) on the held-out cycles time-normalised to T, in the
  /// walk method's targets, for "method", "all_points" and "nearest_joint_relative" (not with
  /// a model file).
  std::map<std::string, Scores> dtw;
  int train_clips = 0, test_clips = 0, test_cycles = 0;
  std::vector<std::string> test_sources, skipped;  ///< skipped: held-out clips with no straight cycle
  TrainReport train;
  double cycle_seconds = 0;
  Solver solver = Solver::exact;  ///< the walk model's solver ...
  double ridge = 0;          ///< ... and ridge (exact)
};

struct WalkEvaluateOptions {
  EvaluateOptions split;     ///< share and seed
  bool by_subject = true;    ///< split subjects (every clip of a subject on one side), else clips
  bool select = false;       ///< choose solver and ridge by cross-validation on the training side (select.hpp)
  QualityOptions quality;
  void check() const;        ///< throws std::invalid_argument
};

/// Split `clips` (prepared with the canonical reference), train the walk method on one side
/// (`walk`, Method::walk) and, where `paper_clips` (the same files prepared with the paper's
/// reference, same order) is not empty, the paper's method (`paper`), and score the other
/// side. Needs clips of at least two subjects when splitting by subject.
WalkEvaluation evaluate_walk_split(const std::vector<Clip>& clips, const std::vector<Clip>& paper_clips,
                                   const TrainOptions& walk, const TrainOptions& paper,
                                   const WalkEvaluateOptions& options, Compute& compute, const Progress& progress = {});

/// Train on every clip of `train` (and `paper_train`), score every clip of `test` (and
/// `paper_test`): a family of rigs the model never saw. Rows as above; "real_walk" compares
/// test clips with each other.
WalkEvaluation evaluate_walk_transfer(const std::vector<Clip>& train, const std::vector<Clip>& paper_train,
                                      const std::vector<Clip>& test, const std::vector<Clip>& paper_test,
                                      const TrainOptions& walk, const TrainOptions& paper,
                                      const WalkEvaluateOptions& options, Compute& compute, const Progress& progress = {});

/// A trained walk model on every clip given: rows "method" and "real_walk" (baselines need the
/// training data, which a model file does not hold).
WalkEvaluation evaluate_walk_model(const Model& model, const std::vector<Clip>& clips, const WalkEvaluateOptions& options);

}  // namespace anyrig
