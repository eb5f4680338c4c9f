#include "learning/train.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "learning/walk_targets.hpp"

namespace anyrig {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TrainOptions default_train_options(Method method) {
  TrainOptions o;
  o.method = method;
  const bool paper = method == Method::paper;
  o.clip.reference = paper ? ReferenceMode::paper : ReferenceMode::canonical;
  o.features = FeatureSet::parse(paper ? "position,offset,depth,children" : "position,offset");
  o.regression.solver = paper ? Solver::gd : Solver::exact;
  o.regression.ridge = paper ? 0.0 : kWalkRidge;
  return o;
}

const char* alignment_name(Alignment a) {
  return a == Alignment::first_frames ? "none" : a == Alignment::xcorr ? "xcorr" : "cycles";
}

void TrainOptions::check() const {
  if (method == Method::walk && alignment != Alignment::first_frames)
    throw std::invalid_argument("--align and --gait-cycles with --paper only: the walk method always trains on gait cycles");
  clip.check();
  gait.check();
  kmeans.check();
  regression.check();
  if (frames < 0) throw std::invalid_argument("--frames must be positive");
  if (threads < 0) throw std::invalid_argument("the thread count must be zero (automatic) or positive");
}

namespace {

constexpr int kGramChunk = 32;  ///< clips per pass-2 task (fixed: sums do not depend on threads)

/// Pass 1's result: every joint of every clip as a row of standardised clustering features.
struct RigTable {
  std::vector<std::string> names;
  std::vector<int> frames, joints;   ///< joints: clip i's body joints (its rows)
  std::vector<std::vector<int>> body;  ///< clip i's body joints (body_joints)
  std::vector<long long> first_row;  ///< clip i's rows are [first_row[i], first_row[i + 1])
  RowMatrix points;                  ///< rows x (rig features [+ 3T curve]), standardised
  std::vector<int> clip_of_row;
  std::vector<int> part_of_row;      ///< part_bits() of the row's joint
  long long rows() const { return first_row.back(); }
};

// Pass 1: the rigs alone, their features standardised into model.rig_std; T decided (the
// shortest clip where options.frames is 0) and every clip checked to be long enough.
RigTable read_rigs(const ClipSource& source, const TrainOptions& options, int workers, Model& model) {
  const int nclips = source.count();
  RigTable t;
  t.names.resize(nclips);
  t.frames.resize(nclips);
  t.joints.resize(nclips);
  t.body.resize(nclips);
  std::vector<RowMatrix> per_clip(nclips);
  std::vector<std::vector<int>> parts(nclips);
  parallel_for(nclips, workers, [&](std::int64_t i, int) {
    const ClipRig r = source.rig(i);
    t.names[i] = r.source;
    t.frames[i] = r.frames;
    t.body[i] = body_joints(r.rig);
    t.joints[i] = static_cast<int>(t.body[i].size());
    per_clip[i] = select_rows(rig_features(r.rig, options.features), t.body[i]);
    const std::vector<LongBone> bones = long_bone_ends(r.rig);
    for (int j : t.body[i])
      parts[i].push_back(r.rig.layout.roles.empty() ? 0 : part_bits(r.rig.layout.roles[j].role, bones[j]));
  });
  model.frames = options.frames > 0 ? options.frames : *std::min_element(t.frames.begin(), t.frames.end());
  const int T = model.frames;
  t.first_row.assign(nclips + 1, 0);
  for (int i = 0; i < nclips; ++i) {
    if (t.frames[i] < T)  // clip_targets' refusal, before any work is spent on the clips
      throw InputError(t.names[i], 0, "the clip has " + std::to_string(t.frames[i]) + " frames at " +
                                          std::to_string(static_cast<int>(options.clip.fps)) +
                                          " fps, fewer than the " + std::to_string(T) + " needed");
    t.first_row[i + 1] = t.first_row[i] + t.joints[i];
  }
  if (t.rows() > std::numeric_limits<int>::max()) throw InputError("train: more joints than anyrig can count");
  t.points.resize(t.rows(), options.features.rig_count());
  t.clip_of_row.resize(static_cast<std::size_t>(t.rows()));
  t.part_of_row.reserve(static_cast<std::size_t>(t.rows()));
  for (int i = 0; i < nclips; ++i) {
    t.points.middleRows(t.first_row[i], t.joints[i]) = per_clip[i];
    std::fill_n(t.clip_of_row.begin() + t.first_row[i], t.joints[i], i);
    t.part_of_row.insert(t.part_of_row.end(), parts[i].begin(), parts[i].end());
    RowMatrix().swap(per_clip[i]);
  }
  model.rig_std = Standardiser::fit(t.points);
  t.points = model.rig_std.apply(t.points);  // the design matrix without its bias column
  return t;
}

// The clip that `source` hands out for clip i, checked against pass 1's rig.
const Clip& source_clip(const ClipSource& source, const RigTable& t, int i, Clip& storage) {
  const Clip& c = source.clip(i, storage);
  if (body_joints(c.rig) != t.body[i]) throw std::logic_error("clip source: clip and rig differ");
  return c;
}

// The targets of clip i's body joints (pass 1's rows).
RowMatrix body_targets(const ClipSource& source, const RigTable& t, int i, int T) {
  Clip storage;
  return select_rows(clip_targets(source_clip(source, t, i, storage), T), t.body[i]);
}

// Curve features: each joint's translation curve (every clip's, held in memory) joins its rig
// features for the clustering, standardised into model.curve_std.
void add_curve_features(const ClipSource& source, RigTable& t, int workers, Model& model) {
  const int T = model.frames;
  RowMatrix curve(t.rows(), 3 * T);
  parallel_for(source.count(), workers, [&](std::int64_t i, int) {
    curve.middleRows(t.first_row[i], t.joints[i]) = body_targets(source, t, static_cast<int>(i), T).leftCols(3 * T);
  });
  model.curve_std = Standardiser::fit(curve);
  RowMatrix both(t.rows(), t.points.cols() + 3 * T);
  both << t.points, model.curve_std.apply(curve);
  t.points = std::move(both);
}

// Pass 2: each clip's targets into its clusters' sums, which are then divided by their rows.
// Tasks of kGramChunk clips prepare their clips in parallel (the costly part); their rows are
// then added into the sums in row order, one task after the other whatever thread ran it,
// exactly as cluster_grams() adds the rows of a joint table: the same sums to the last bit, on
// any thread count.
std::vector<ClusterGram> stream_grams(const ClipSource& source, const RigTable& t, const std::vector<int>& labels,
                                      int k, int f, int T, int workers) {
  const int nclips = source.count();
  const Eigen::Index n = f + 1, targets = static_cast<Eigen::Index>(kChannels) * T;
  std::vector<ClusterGram> grams(k);
  for (auto& g : grams) {
    g.gram.G = RowMatrix::Zero(n, n);
    g.gram.B = RowMatrix::Zero(n, targets);
    g.yy = Eigen::RowVectorXd::Zero(targets);
  }
  struct Rows {
    RowMatrix X, Y;
    long long r0 = 0;
  };
  auto add_rows = [&](const Rows& rw) {  // cluster_grams' loop
    for (Eigen::Index r = 0; r < rw.X.rows(); ++r) {
      ClusterGram& g = grams[labels[rw.r0 + r]];
      g.gram.G.noalias() += rw.X.row(r).transpose() * rw.X.row(r);
      g.gram.B.noalias() += rw.X.row(r).transpose() * rw.Y.row(r);
      g.yy += rw.Y.row(r).array().square().matrix();
      ++g.rows;
    }
  };
  std::mutex mu;
  std::map<std::int64_t, Rows> pending;
  std::int64_t next_to_add = 0;
  parallel_for((nclips + kGramChunk - 1) / kGramChunk, workers, [&](std::int64_t task, int) {
    const int c0 = static_cast<int>(task) * kGramChunk, c1 = std::min(nclips, c0 + kGramChunk);
    Rows rw;
    rw.r0 = t.first_row[c0];
    const long long m = t.first_row[c1] - rw.r0;
    rw.X.resize(m, n);
    rw.Y.resize(m, targets);
    rw.X.leftCols(f) = t.points.middleRows(rw.r0, m).leftCols(f);
    rw.X.col(f).setOnes();
    for (int i = c0; i < c1; ++i) rw.Y.middleRows(t.first_row[i] - rw.r0, t.joints[i]) = body_targets(source, t, i, T);
    std::lock_guard<std::mutex> lock(mu);
    pending.emplace(task, std::move(rw));
    for (auto it = pending.find(next_to_add); it != pending.end(); it = pending.find(next_to_add)) {
      add_rows(it->second);
      pending.erase(it);
      ++next_to_add;
    }
  });
  for (auto& g : grams)
    if (g.rows > 0) {
      g.gram.G /= g.rows;
      g.gram.B /= g.rows;
      g.yy /= g.rows;
    }
  return grams;
}

// Both solvers on the sums; the model keeps the chosen one's coefficients. Gradient descent
// that diverges is an error only where it is the chosen solver.
void solve(std::vector<ClusterGram>& grams, const TrainOptions& options, Compute& compute, Model& model,
           TrainReport& rep, bool keep_grams) {
  auto t0 = std::chrono::steady_clock::now();
  GradientDescentFit fit = try_gradient_descent(grams, options.regression, compute);
  if (fit.diverged() && options.regression.solver == Solver::gd) throw UsageError(fit.divergence);
  const bool gd_ok = !fit.diverged();
  std::vector<RowMatrix> gd = std::move(fit.theta);
  rep.seconds["gradient_descent"] = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  std::vector<RowMatrix> exact = fit_exact(grams, options.regression.ridge);
  rep.seconds["exact_solve"] = seconds_since(t0);
  rep.gd_cost = gd_ok ? regression_cost(grams, gd) : std::nan("");
  rep.exact_cost = regression_cost(grams, exact);
  if (keep_grams) {
    rep.keep_grams = true;
    rep.gd_theta = gd_ok ? gd : std::vector<RowMatrix>{};
    if (gd_ok) fill_empty_clusters(rep.gd_theta, grams, model.centroids);
  }
  model.theta = options.regression.solver == Solver::gd ? std::move(gd) : std::move(exact);
  fill_empty_clusters(model.theta, grams, model.centroids);
  if (keep_grams) rep.grams = std::move(grams);
}

}  // namespace

Model train_model_streaming(const ClipSource& source, const TrainOptions& options, Compute& compute,
                            TrainReport* report, const Progress& progress) {
  options.check();
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  const int nclips = source.count();
  if (nclips <= 0) throw InputError("train: no clips to train on");
  if (options.method != Method::paper)
    throw std::invalid_argument("train_model_streaming: the walk method cuts clips into cycles in memory; use train_model");
  const int workers = thread_count(options.threads);
  TrainReport rep;
  rep.backend = compute.name();
  Model model;
  model.clip = options.clip;
  model.features = options.features;
  model.regression = options.regression;

  auto t0 = std::chrono::steady_clock::now();
  RigTable table = read_rigs(source, options, workers, model);
  rep.seconds["rigs"] = seconds_since(t0);
  const int T = model.frames;
  if (options.features.curve) {
    t0 = std::chrono::steady_clock::now();
    add_curve_features(source, table, workers, model);
    rep.seconds["curves"] = seconds_since(t0);
  }
  say("joint table: " + std::to_string(table.rows()) + " joints from " + std::to_string(nclips) + " clips, T = " +
      std::to_string(T) + " frames, " + std::to_string(table.points.cols()) + " clustering features");

  t0 = std::chrono::steady_clock::now();
  const Clustering cl = cluster_joints(table.points, table.clip_of_row, table.names, options.kmeans, compute);
  rep.seconds["kmeans"] = seconds_since(t0);
  model.centroids = cl.centroids;
  model.sizes = cl.sizes;
  say("k-means: k = " + std::to_string(cl.centroids.rows()) + ", " + std::to_string(cl.iterations) +
      " iterations" + (cl.converged ? " (converged)" : " (stopped at the maximum)"));
  const int k = static_cast<int>(cl.centroids.rows());
  std::vector<int>().swap(table.clip_of_row);
  rep.cluster_parts.assign(k, 0);
  for (std::size_t r = 0; r < table.part_of_row.size(); ++r) rep.cluster_parts[cl.labels[r]] |= table.part_of_row[r];

  t0 = std::chrono::steady_clock::now();
  std::vector<ClusterGram> grams =
      stream_grams(source, table, cl.labels, k, options.features.rig_count(), T, workers);
  RowMatrix().swap(table.points);
  rep.seconds["grams"] = seconds_since(t0);
  solve(grams, options, compute, model, rep, report && report->keep_grams);
  say("regression: gradient descent cost " + (std::isnan(rep.gd_cost) ? std::string("diverged") : std::to_string(rep.gd_cost)) +
      ", exact solve cost " + std::to_string(rep.exact_cost));

  model.train_clips = nclips;
  model.train_joints = static_cast<int>(table.rows());
  model.train_sources = std::move(table.names);
  rep.clips = model.train_clips;
  rep.joints = model.train_joints;
  rep.k = k;
  rep.frames = T;
  rep.kmeans_iterations = cl.iterations;
  rep.kmeans_converged = cl.converged;
  if (report) *report = rep;
  return model;
}

std::vector<Clip> align_paper_clips(const std::vector<Clip>& clips, const TrainOptions& options,
                                    const Clip& reference, int& frames, const Progress& progress) {
  auto say = [&](const std::string& s) {
    if (progress) progress(s);
  };
  if (options.alignment == Alignment::xcorr) {
    if (frames == 0) frames = xcorr_frames(clips, options.clip.fps);
    std::vector<Clip> out = xcorr_aligned(clips, reference, frames);
    say("aligned " + std::to_string(out.size()) + " clips to " + reference.source + " by cross-correlation, " +
        std::to_string(frames) + " frames each");
    return out;
  }
  if (options.alignment == Alignment::cycles) {
    if (frames == 0) frames = kWalkFrames;
    std::vector<std::string> skipped;
    std::vector<Clip> out = walking_cycles(clips, frames, options.gait, &skipped);
    say(std::to_string(out.size()) + " straight walking cycles from " + std::to_string(clips.size() - skipped.size()) +
        " of " + std::to_string(clips.size()) + " clips, " + std::to_string(frames) + " frames each");
    if (out.empty()) throw InputError("train: no straight walking cycle found in any clip");
    return out;
  }
  return clips;
}

Model train_model(const std::vector<Clip>& clips, const TrainOptions& options, Compute& compute,
                  TrainReport* report, const Progress& progress) {
  options.check();
  if (clips.empty()) throw InputError("train: no clips to train on");
  if (options.method == Method::walk) {
    // Cut the clips into time-normalised gait cycles and train the paper's stages on those.
    const int T = options.frames > 0 ? options.frames : kWalkFrames;
    std::vector<std::string> skipped;
    std::vector<double> seconds;
    std::vector<Vec3> hub_path;
    std::vector<double> phases;
    std::vector<GaitCycle> cut;
    WalkPeaks peaks;
    const std::vector<Clip> cycles =
        walk_cycles(clips, T, options.gait, &skipped, &seconds, &hub_path, &phases, &cut, &peaks);
    if (cycles.empty())
      throw InputError("train: no straight walking cycle found in any of the " + std::to_string(clips.size()) +
                       " clip(s) (try --paper)");
    if (progress)
      progress(std::to_string(cycles.size()) + (options.gait.max_turn_degrees < 180 ? " straight" : "") +
               " walking cycles from " +
               std::to_string(clips.size() - skipped.size()) + " of " + std::to_string(clips.size()) + " clips, " +
               std::to_string(T) + " frames each");
    TrainOptions inner = options;
    inner.method = Method::paper;
    inner.frames = T;
    TrainReport own;
    TrainReport* rep = report ? report : &own;
    Model m = train_model(cycles, inner, compute, rep, progress);
    rep->clips = static_cast<int>(clips.size() - skipped.size());  // clips, not cycles
    m.method = Method::walk;
    m.cluster_parts = rep->cluster_parts;
    double sum = 0;
    for (double x : seconds) sum += x;
    m.cycle_seconds = sum / static_cast<double>(seconds.size());
    m.train_cycles = static_cast<int>(cycles.size());
    m.stance = stance_schedule(clips, T, options.gait, &phases);
    m.hub_path = hub_path;
    m.foot_clearance = peaks.foot_clearance;
    m.arm_swing = peaks.arm_swing;
    m.peak_gain = peak_gains(m, cycles);
    m.pace = fit_pace(m, cycles, cut, &peaks);
    return m;
  }
  if (options.alignment != Alignment::first_frames) {
    TrainOptions inner = options;
    inner.alignment = Alignment::first_frames;
    const std::vector<Clip> cut = align_paper_clips(clips, options, clips.front(), inner.frames, progress);
    return train_model(cut, inner, compute, report, progress);
  }
  // The same stages as streaming, over clips already in memory.
  const VectorClipSource source(clips);
  TrainReport rep;
  rep.keep_grams = report && report->keep_grams;
  Model m = train_model_streaming(source, options, compute, &rep, progress);
  // the stage names of the in-memory path: the joint table is both passes over the clips
  double table = 0;
  for (const char* stage : {"rigs", "curves", "grams"})
    if (rep.seconds.count(stage)) table += rep.seconds.at(stage);
  rep.seconds["joint_table"] = table;
  if (report) *report = std::move(rep);
  return m;
}

}  // namespace anyrig
