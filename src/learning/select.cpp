#include "learning/select.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "learning/walk_targets.hpp"

namespace anyrig {

namespace {

// Mean squared error of a model's translation curves on held-out cycles (already relative).
double held_out_error(const Model& m, const std::vector<Clip>& cycles) {
  double sum = 0;
  long count = 0;
  const int T = m.frames;
  for (const Clip& c : cycles) {
    const RowMatrix pred = predict_curves(m, c.rig);
    const RowMatrix truth = clip_targets(c, T);
    const auto d = pred.leftCols(3 * T) - truth.leftCols(3 * T);
    sum += d.squaredNorm();
    count += d.size();
  }
  return count ? sum / static_cast<double>(count) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

void SelectionOptions::check() const {
  if (ridges.empty() && !try_gd) throw std::invalid_argument("model selection needs a ridge or gradient descent to try");
  for (double r : ridges)
    if (!(r >= 0) || !std::isfinite(r)) throw std::invalid_argument("ridge terms must be zero or positive");
  if (folds < 2) throw std::invalid_argument("cross-validation needs at least two folds");
}

TrainOptions select_solver(const std::vector<Clip>& clips, const TrainOptions& base, const SelectionOptions& o,
                           Compute& compute, Selection* report, const Progress& progress) {
  o.check();
  base.check();
  if (base.method != Method::walk) throw std::invalid_argument("select_solver: the walk method's options");
  // folds: subjects round-robin in sorted order; clips when there is one subject
  const std::vector<std::string> subjects = subjects_of(clips);
  const bool by_subject = subjects.size() >= 2;
  const int units = by_subject ? static_cast<int>(subjects.size()) : static_cast<int>(clips.size());
  const int folds = std::min(o.folds, units);
  if (folds < 2) throw InputError("train: choosing the solver needs clips of two subjects or two clips (give --ridge)");
  std::vector<int> fold_of(clips.size());
  for (std::size_t i = 0; i < clips.size(); ++i) {
    const int unit = by_subject ? static_cast<int>(std::lower_bound(subjects.begin(), subjects.end(), clips[i].subject) -
                                                   subjects.begin())
                                : static_cast<int>(i);
    fold_of[i] = unit % folds;
  }
  const int T = base.frames > 0 ? base.frames : kWalkFrames;
  std::vector<double> err(o.ridges.size(), 0.0);
  double gd_err = 0;
  int used = 0;
  for (int f = 0; f < folds; ++f) {
    std::vector<Clip> train, test;
    for (std::size_t i = 0; i < clips.size(); ++i) (fold_of[i] == f ? test : train).push_back(clips[i]);
    const std::vector<Clip> held = walk_cycles(test, T, base.gait);
    if (held.empty() || train.empty()) continue;
    // the Gram sums do not depend on the ridge: one training pass per fold, then one solve per ridge
    TrainOptions exact = base;
    exact.regression.solver = Solver::exact;
    exact.regression.ridge = 0;
    Model m;
    TrainReport rep;
    rep.keep_grams = true;
    try {
      m = train_model(train, exact, compute, &rep);
    } catch (const InputError&) {
      continue;  // no cycle on the training side of this fold
    }
    for (std::size_t r = 0; r < o.ridges.size(); ++r) {
      m.theta = fit_exact(rep.grams, o.ridges[r]);
      fill_empty_clusters(m.theta, rep.grams, m.centroids);
      err[r] += held_out_error(m, held);
    }
    if (o.try_gd) {
      if (rep.gd_theta.empty()) {
        gd_err = std::numeric_limits<double>::infinity();  // diverged on this fold
      } else {
        m.theta = rep.gd_theta;
        gd_err += held_out_error(m, held);
      }
    }
    ++used;
    if (progress) progress("cross-validation fold " + std::to_string(f + 1) + " of " + std::to_string(folds));
  }
  if (used == 0) throw InputError("train: no fold of the cross-validation has walking cycles on both sides (give --ridge)");
  for (double& e : err) e /= used;
  gd_err = o.try_gd && std::isfinite(gd_err) ? gd_err / used : std::numeric_limits<double>::quiet_NaN();
  Selection s;
  s.ridges = o.ridges;
  s.cv_error = err;
  s.gd_error = gd_err;
  s.folds = used;
  s.split = by_subject ? "subject" : "clip";
  std::size_t best = 0;
  for (std::size_t r = 1; r < err.size(); ++r)
    if (err[r] < err[best]) best = r;
  TrainOptions out = base;
  if (!err.empty() && !(std::isfinite(gd_err) && gd_err < err[best])) {
    s.solver = Solver::exact;
    s.ridge = o.ridges[best];
    out.regression.ridge = s.ridge;
  } else {
    s.solver = Solver::gd;
  }
  out.regression.solver = s.solver;
  if (progress) {
    std::ostringstream line;
    line << "cross-validated over " << used << " " << s.split << " folds:";
    for (std::size_t r = 0; r < err.size(); ++r) line << " ridge " << o.ridges[r] << " " << err[r] << ";";
    line << " gradient descent " << gd_err << " -> " << solver_name(s.solver);
    if (s.solver == Solver::exact) line << " with ridge " << s.ridge;
    progress(line.str());
  }
  if (report) *report = s;
  return out;
}

}  // namespace anyrig
