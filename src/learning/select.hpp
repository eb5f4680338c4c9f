// Model selection for the walk method (docs/PIPELINE.md §14): the ridge term
// of the exact solve chosen by cross-validation over held-out subjects, and the solver
// (gradient descent or the exact solve) chosen the same way.
#pragma once
#include <string>
#include <vector>

#include "learning/model.hpp"
#include "learning/train.hpp"

namespace anyrig {

struct SelectionOptions {
  /// Ridge terms tried for the exact solve (added to the standardised Gram matrix's diagonal,
  /// bias excluded).
  std::vector<double> ridges = {1e-4, 1e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0, 3.0};
  bool try_gd = true;  ///< also the paper's gradient descent (the options' alpha and iterations)
  int folds = 5;       ///< subject groups held out in turn (fewer when there are fewer subjects)
  void check() const;  ///< throws std::invalid_argument
};

struct Selection {
  std::vector<double> ridges;    ///< as tried
  std::vector<double> cv_error;  ///< per ridge: mean squared error of the held-out position targets
  double gd_error = 0;           ///< the same for gradient descent (NaN where it diverged or was not tried)
  Solver solver = Solver::exact;  ///< the winner
  double ridge = 0;              ///< the winning ridge (exact)
  int folds = 0;
  std::string split;             ///< "subject" or "clip" (fewer than two subjects)
};

/// Cross-validates `base` (Method::walk) on `clips`: subjects are dealt round-robin, in sorted
/// order, into `folds` groups, each held out once; the error is the mean squared error of the
/// held-out cycles' position targets (the parent-relative curves the walk method predicts),
/// averaged over joints and folds. Returns the options with the winning solver and ridge.
TrainOptions select_solver(const std::vector<Clip>& clips, const TrainOptions& base, const SelectionOptions& options,
                           Compute& compute, Selection* report = nullptr, const Progress& progress = {});

}  // namespace anyrig
