// Training (paper IV-A, IV-B): joint table -> k-means -> regression per cluster, from clips in
// memory (train_model) or streamed from a clip source in two passes (train_model_streaming), so
// that a training set far larger than memory (100k procedural clips: 3.1 million joints, 9 GB
// of curves) trains too. Pass 1 reads only the rigs (skeleton, reference pose, frame count):
// the rig features of every joint, the Standardiser and k-means. Pass 2 prepares each clip,
// labels its joints and adds them into per-cluster sums G = sum x x^T, B = sum x y^T, sum y^2
// and a row count, which are then divided by the rows: exactly the ClusterGram that
// cluster_grams() makes, so gradient descent, the exact solve and everything after them are
// the same either way. The sums are also what a run split over several machines would add
// together. See docs/SCALING.md.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "compute/compute.hpp"
#include "core/progress.hpp"
#include "learning/features.hpp"
#include "learning/kmeans.hpp"
#include "learning/model.hpp"
#include "learning/regression.hpp"
#include "motion/clip_source.hpp"
#include "motion/gait.hpp"

namespace anyrig {

/// T of the walk method when --frames is not given: frames per time-normalised cycle.
constexpr int kWalkFrames = 60;
/// Ridge term of the walk method's exact solve where cross-validation cannot choose one (fewer
/// than two clips) and none is given (docs/PIPELINE.md §14).
constexpr double kWalkRidge = 0.1;

/// How the paper's method takes its T frames from each clip.
enum class Alignment {
  first_frames,  ///< the first T frames (the paper's); T default: the shortest clip
  /// T frames from the lag at which the stride best matches the first clip's, by
  /// cross-correlation (the paper's future-work idea); T default: xcorr_frames()
  xcorr,
  cycles,  ///< every straight walking cycle, time-normalised to T frames; T default: kWalkFrames
};
const char* alignment_name(Alignment a);       ///< "none", "xcorr" or "cycles"

struct TrainOptions {
  Method method = Method::paper;  ///< walk: train_model() cuts the clips into gait cycles first
  /// The paper's method only: how T frames are taken from each clip (the walk method always
  /// trains on gait cycles).
  Alignment alignment = Alignment::first_frames;
  GaitOptions gait;              ///< cycle detection (the walk method; the paper's on cycles)
  ClipOptions clip;              ///< resampling rate, heading, reference pose
  int frames = 0;                ///< T; 0: the method's and alignment's default
  FeatureSet features;           ///< paper default: position, offset, depth, children
  KMeansOptions kmeans;          ///< k = 0: the largest joint count
  RegressionOptions regression;  ///< solver, alpha, iterations, ridge
  /// Threads that read and prepare clips while training (0: ANYRIG_CPU_THREADS where set,
  /// else the hardware's). The model does not depend on it.
  int threads = 0;
  void check() const;            ///< throws std::invalid_argument
};

/// What `anyrig train` uses for a method where no option says otherwise: walk: position,offset
/// features, the exact solve with ridge kWalkRidge (select_solver() may choose another), the
/// canonical reference; paper: the four rig features, gradient descent, no ridge, the paper's
/// reference. Everything else is TrainOptions' own default.
TrainOptions default_train_options(Method method);

struct TrainReport {
  int clips = 0, joints = 0, k = 0, frames = 0, kmeans_iterations = 0;
  bool kmeans_converged = false;
  std::string backend;
  double gd_cost = 0, exact_cost = 0;  ///< mean of (x.theta - y)^2 / 2 over every target value
  std::map<std::string, double> seconds;  ///< wall time of each stage
  /// Set by the caller: keep the per-cluster Gram statistics and the gradient-descent
  /// coefficients (model selection re-solves them for several ridge terms).
  bool keep_grams = false;
  std::vector<ClusterGram> grams;
  std::vector<RowMatrix> gd_theta;  ///< empty where gradient descent diverged
  /// Per cluster, the body parts of the training joints k-means put in it (part_bits() of each;
  /// the walk method keeps them as Model::cluster_parts).
  std::vector<int> cluster_parts;
};

/// The paper's clips as `options.alignment` cuts them: as they are (first_frames), aligned to
/// `reference` by cross-correlation (xcorr), or their straight walking cycles (cycles; an
/// InputError where there is none). `frames`: T, where 0 resolves to the alignment's default
/// (xcorr: over these clips); on return, the T the clips are cut to (first_frames: unchanged).
std::vector<Clip> align_paper_clips(const std::vector<Clip>& clips, const TrainOptions& options,
                                    const Clip& reference, int& frames, const Progress& progress = {});

/// Trains on prepared clips (for Method::walk, prepared with the reference mode the options
/// name: their walking cycles are cut here; InputError when there are none; for the paper's
/// method, cut first as options.alignment says, against the first clip). `report` and
/// `progress` may be null/empty. The stages are those
/// of train_model_streaming() (stream.hpp) over the clips in memory; `report->seconds` has
/// "joint_table" (both passes over the clips), "kmeans", "gradient_descent", "exact_solve"
/// and the streaming stage names.
Model train_model(const std::vector<Clip>& clips, const TrainOptions& options, Compute& compute,
                  TrainReport* report = nullptr, const Progress& progress = {});

/// Trains from a source in two passes (above); the same model as train_model() on the same
/// clips, up to the order of floating-point sums (~1e-15 relative), on any thread count.
/// Curve features (FeatureSet::curve) are handled, but need every joint's 3T translation
/// curve in memory for the clustering (an extra pass over the clips; 3.1 million joints at
/// T = 120: 9 GB), which is what streaming otherwise avoids. Pass 2 runs on
/// options.threads threads (0: ANYRIG_CPU_THREADS where set, else the hardware's).
/// `report->seconds` gets "rigs", "curves" (with curve features), "kmeans", "grams",
/// "gradient_descent" and "exact_solve".
Model train_model_streaming(const ClipSource& source, const TrainOptions& options, Compute& compute,
                            TrainReport* report = nullptr, const Progress& progress = {});

}  // namespace anyrig
