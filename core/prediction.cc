// Prediction from a FittedModel: mean, SE, confidence interval and prediction interval for the mean of m new runs.
#include <cassert>
#include <cmath>
#include <limits>

#include "core/distributions.h"
#include "core/fitted_model.h"

namespace fieldtune {
namespace {

// Two-sided t quantile for `confidence`, or NaN when it is undefined (no residual df, bad confidence).
double TwoSidedT(double confidence, int df) {
  if (df <= 0 || !(confidence > 0.0 && confidence < 1.0)) return std::numeric_limits<double>::quiet_NaN();
  return TQuantile(0.5 + 0.5 * confidence, static_cast<double>(df));
}

}  // namespace

Prediction Predict(const FittedModel& model, const std::vector<double>& coded, int m, double confidence) {
  assert(coded.size() == model.factors.size() && "Predict: one coded value per factor");
  assert(model.beta.size() == model.terms.size() && model.xtx_inv.size() == model.terms.size());
  assert(m >= 1);
  const std::vector<double> row = ModelRow(model.terms, coded);
  const size_t p = row.size();

  Prediction out;
  out.m = m;
  for (size_t i = 0; i < p; ++i) out.mean += row[i] * model.beta[i];
  double v = 0.0;
  for (size_t i = 0; i < p; ++i) {
    double s = 0.0;
    for (size_t j = 0; j < p; ++j) s += model.xtx_inv[i][j] * row[j];
    v += row[i] * s;
  }
  out.leverage = v;
  out.se_mean = std::sqrt(model.sigma2 * v);
  out.se_pred = std::sqrt(model.sigma2 * (1.0 / m + v));
  const double t = TwoSidedT(confidence, model.df_residual);
  out.ci_low = out.mean - t * out.se_mean;
  out.ci_high = out.mean + t * out.se_mean;
  out.pi_low = out.mean - t * out.se_pred;
  out.pi_high = out.mean + t * out.se_pred;
  return out;
}

}  // namespace fieldtune
