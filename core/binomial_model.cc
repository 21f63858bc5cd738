// Rate predictions from a BinomialModel and its link-scale FittedModel for the optimiser.
#include "core/binomial_model.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "core/distributions.h"
#include "core/logistic_irls.h"

namespace fieldtune {
namespace {

double QuadraticForm(const std::vector<std::vector<double>>& m, const std::vector<double>& row) {
  double v = 0.0;
  for (size_t i = 0; i < row.size(); ++i) {
    double s = 0.0;
    for (size_t j = 0; j < row.size(); ++j) s += m[i][j] * row[j];
    v += row[i] * s;
  }
  return v;
}

}  // namespace

RatePrediction PredictRate(const BinomialModel& model, const std::vector<double>& coded, double confidence) {
  assert(coded.size() == model.factors.size() && "PredictRate: one coded value per factor");
  assert(model.beta.size() == model.terms.size() && model.cov_unscaled.size() == model.terms.size());
  const std::vector<double> row = ModelRow(model.terms, coded);
  RatePrediction out;
  for (size_t i = 0; i < row.size(); ++i) out.eta += row[i] * model.beta[i];
  out.se_eta = std::sqrt(model.dispersion * std::max(0.0, QuadraticForm(model.cov_unscaled, row)));
  const double upper = 0.5 + 0.5 * confidence;
  const double q = model.quasi ? TQuantile(upper, model.df_residual) : NormalQuantile(upper);
  out.rate = 100.0 * LogitInverse(out.eta);
  if (!std::isfinite(q) || !std::isfinite(out.se_eta)) {
    out.ci_low = out.ci_high = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  out.ci_low = 100.0 * LogitInverse(out.eta - q * out.se_eta);
  out.ci_high = 100.0 * LogitInverse(out.eta + q * out.se_eta);
  return out;
}

FittedModel LinkScaleModel(const BinomialModel& model) {
  FittedModel m;
  m.factors = model.factors;
  m.terms = model.terms;
  m.beta = model.beta;
  m.xtx_inv = model.cov_unscaled;
  m.sigma2 = model.dispersion;
  m.df_residual = model.df_residual;
  m.n = model.df_residual + static_cast<int>(model.terms.size());
  m.design_points = model.design_points;
  for (const std::vector<double>& p : model.design_points) {
    const double v = QuadraticForm(model.cov_unscaled, ModelRow(model.terms, p));
    m.max_design_leverage = std::max(m.max_design_leverage, v);
  }
  return m;
}

}  // namespace fieldtune
