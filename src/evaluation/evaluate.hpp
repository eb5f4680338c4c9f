// Evaluation (paper V-C, SPEC step 12): DTW error of predicted against true curves, a split by
// clip, and two baselines: all points (one regression over every joint, no clusters) and
// nearest joint (the curves of the training joint nearest in feature space).
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "learning/model.hpp"
#include "learning/train.hpp"

namespace anyrig {

/// Mean DTW distances over joints: translation in normalised units (height 1), rotation in
/// degrees; and the same per joint depth.
struct Scores {
  double dtw_translation = 0, dtw_rotation = 0;
  int joints = 0;
  struct Group {
    double dtw_translation = 0, dtw_rotation = 0;
    int joints = 0;
  };
  std::map<int, Group> by_depth;
};

/// Scores predicted curves (one joints x 6T matrix per clip, T = `frames`) against each clip's
/// true curves over min(T, clip frames) frames.
Scores score_curves(const std::vector<RowMatrix>& predicted, const std::vector<Clip>& clips, int frames,
                    Compute& compute);

struct EvaluateOptions {
  double split = 0.8;      ///< share of clips for training
  std::uint64_t seed = 1;  ///< the shuffle before the split
  void check() const;      ///< throws std::invalid_argument
};

struct SplitReport {
  Scores method, all_points, nearest_joint;
  int train_clips = 0, test_clips = 0;
  std::vector<std::string> test_sources;
  TrainReport train;
};

/// Indices of the training and test clips for a split by clip (never one clip on both sides).
void split_clips(int count, const EvaluateOptions& options, std::vector<int>& train, std::vector<int>& test);

/// Train on the training share, predict the held-out clips' joints from their reference pose
/// alone, score the method and both baselines. Needs at least two clips. Where the training
/// options align the paper's clips (TrainOptions::alignment), both sides are cut the same way
/// after the split: cycles to T frames, or aligned by cross-correlation to the first training
/// clip over a window found on all the clips.
SplitReport evaluate_split(const std::vector<Clip>& clips, const TrainOptions& train,
                           const EvaluateOptions& options, Compute& compute, const Progress& progress = {});

/// Scores a trained model on every clip given (how a user checks a model on their own clips).
Scores evaluate_model(const Model& model, const std::vector<Clip>& clips, Compute& compute);

/// The nearest-joint baseline: for each joint of each clip, the training curves of the joint
/// nearest in standardised rig-feature space.
std::vector<RowMatrix> nearest_joint_curves(const Model& model, const JointTable& training,
                                            const std::vector<Clip>& clips);

/// A small, portable PRNG (splitmix64), so splits are the same on every machine.
struct SplitMix64 {
  std::uint64_t state;
  explicit SplitMix64(std::uint64_t seed) : state(seed) {}
  std::uint64_t next();
  /// Uniform integer in [0, n).
  std::uint64_t below(std::uint64_t n);
};

}  // namespace anyrig
