// A fitted binomial (logit) response surface and predictions of the success rate from it: the CI is computed on the
// link scale and transformed, so it always lies inside 0..100 %. Value types and pure functions; thread-safe.
#pragma once

#include <vector>

#include "core/factor.h"
#include "core/fitted_model.h"
#include "core/terms.h"

namespace fieldtune {

// Everything needed to predict without the data, on the logit scale in coded units.
struct BinomialModel {
  std::vector<Factor> factors;
  std::vector<Term> terms;                        // estimable terms, intercept first
  std::vector<double> beta;                       // logit-scale coefficients, one per term
  std::vector<std::vector<double>> cov_unscaled;  // (X'WX)^-1 at the fit (p x p); Cov(beta) = dispersion * this
  double dispersion = 1.0;  // 1 for the binomial, Pearson chi-squared / (n - p) for the quasi-binomial
  bool quasi = false;       // intervals use t(df_residual) instead of the normal quantile
  int df_residual = 0;
  std::vector<std::vector<double>> design_points;  // distinct coded settings that were run

  bool empty() const { return terms.empty(); }
};

// Rates are percentages (0..100), as the response is stored.
struct RatePrediction {
  double eta = 0;      // linear predictor x'beta (logit of the rate)
  double se_eta = 0;   // sqrt(dispersion * x'(X'WX)^-1 x)
  double rate = 0;     // 100 / (1 + exp(-eta))
  double ci_low = 0;   // 100 * logistic(eta -+ q se_eta), q the normal (binomial) or t(df) (quasi) quantile
  double ci_high = 0;
};

// Predicts at coded settings (one per factor); confidence in (0, 1). NaN interval when the quasi model has no
// residual degrees of freedom.
RatePrediction PredictRate(const BinomialModel& model, const std::vector<double>& coded, double confidence = 0.95);

// The link-scale model as a FittedModel (beta, xtx_inv = (X'WX)^-1, sigma2 = dispersion) so core/optimize.h can
// search the linear predictor: the rate is increasing in eta, so eta's optimum is the rate's.
FittedModel LinkScaleModel(const BinomialModel& model);

}  // namespace fieldtune
