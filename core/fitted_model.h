// A fitted least-squares model in coded units and prediction from it (mean, SE, CI, PI for one run or the mean of m).
// Value types and pure functions; thread-safe for concurrent reads.
#pragma once

#include <vector>

#include "core/factor.h"
#include "core/terms.h"

namespace fieldtune {

// Everything needed to predict without the data: coefficients, their unscaled covariance and the noise estimate.
// Block effects (when present) are coded sum-to-zero and are averaged out in predictions, as Design-Expert does.
struct FittedModel {
  std::vector<Factor> factors;
  std::vector<Term> terms;                      // estimable terms, intercept first
  std::vector<double> beta;                     // one per term, coded units
  std::vector<std::vector<double>> xtx_inv;     // (X'X)^-1 restricted to `terms` (p x p), coded units
  double sigma2 = 0;                            // residual mean square
  int df_residual = 0;
  int n = 0;
  double max_design_leverage = 0;               // largest leverage over the runs the model was fitted on
  std::vector<std::vector<double>> design_points;  // distinct coded settings that were run

  bool empty() const { return terms.empty(); }
};

struct Prediction {
  double mean = 0;
  double se_mean = 0;          // SE of the fitted mean at x
  double ci_low = 0, ci_high = 0;
  double se_pred = 0;          // SE for the mean of m new runs: sigma * sqrt(1/m + v)
  double pi_low = 0, pi_high = 0;
  double leverage = 0;         // v = x'(X'X)^-1 x
  int m = 1;
};

// Predicts at coded settings `coded`. `m` >= 1 new runs for the prediction interval; `confidence` in (0, 1).
Prediction Predict(const FittedModel& model, const std::vector<double>& coded, int m = 1, double confidence = 0.95);

}  // namespace fieldtune
