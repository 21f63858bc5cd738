// The binomial (logit) surface as a surrogate: rates, delta-method SDs, link-scale intervals and the believer's
// rank-one update of (X'WX)^-1 (core/surrogate.h, Surrogate::FromBinomial).
#include "core/logit_posterior.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/distributions.h"
#include "core/logistic_irls.h"
#include "core/point_class.h"

namespace fieldtune {
namespace {

double Median(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  const size_t h = v.size() / 2;
  return v.size() % 2 == 1 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

}  // namespace

StatusOr<LogitPosterior> LogitPosterior::Build(const BinomialModel& model, const std::vector<SurrogateTrial>& trials,
                                               const SurrogateOptions& options) {
  const size_t p = model.terms.size();
  if (p == 0 || model.beta.size() != p || model.cov_unscaled.size() != p) {
    return InvalidArgumentError("surrogate: the binomial model has no terms or inconsistent coefficients");
  }
  for (const std::vector<double>& row : model.cov_unscaled) {
    if (row.size() != p) return InvalidArgumentError("surrogate: the binomial model's covariance is not p x p");
  }
  FIELDTUNE_RETURN_IF_ERROR(options.Validate(static_cast<int>(model.factors.size())));
  if (!std::isfinite(model.dispersion) || !(model.dispersion > 0.0) || (model.quasi && model.df_residual < 1)) {
    return InvalidArgumentError("surrogate: the binomial model has no dispersion estimate (no residual df)");
  }
  std::vector<int> attempts;
  for (const SurrogateTrial& t : trials) {
    if (t.coded.size() != model.factors.size()) return InvalidArgumentError("surrogate: a trial has the wrong settings");
    if (t.attempts <= 0) return InvalidArgumentError("surrogate: the binomial surface needs every trial's attempts");
    attempts.push_back(t.attempts);
  }
  if (attempts.empty()) return InvalidArgumentError("surrogate: the binomial surface needs trials");
  LogitPosterior out;
  out.model_ = model;
  out.trials_ = trials;
  out.scale_ = options.proportion_scale;
  out.typical_attempts_ = static_cast<int>(std::lround(Median(attempts)));
  out.cov_.resize(p * p);
  for (size_t a = 0; a < p; ++a)
    for (size_t b = 0; b < p; ++b) out.cov_[a * p + b] = model.cov_unscaled[a][b];
  const double upper = 0.5 + 0.5 * options.confidence;
  out.quantile_ = model.quasi ? TQuantile(upper, model.df_residual) : NormalQuantile(upper);
  out.hyper_.amplitude = 0.0;
  out.hyper_.noise = std::sqrt(model.dispersion);
  std::vector<std::vector<double>> settings;
  for (const SurrogateTrial& t : trials) {
    double eta = 0.0, v = 0.0;
    out.Linear(t.coded, &eta, &v);
    out.max_leverage_ = std::max(out.max_leverage_, v);
    settings.push_back(t.coded);
  }
  out.spacing_ = DesignSpacing(settings);
  return out;
}

void LogitPosterior::Linear(const std::vector<double>& coded, double* eta, double* v) const {
  const std::vector<double> row = ModelRow(model_.terms, coded);
  const size_t p = row.size();
  *eta = 0.0;
  *v = 0.0;
  for (size_t a = 0; a < p; ++a) {
    *eta += row[a] * model_.beta[a];
    double s = 0.0;
    for (size_t b = 0; b < p; ++b) s += cov_[a * p + b] * row[b];
    *v += row[a] * s;
  }
  *v = std::max(0.0, *v);
}

double LogitPosterior::Mean(const std::vector<double>& coded) const {
  const std::vector<double> row = ModelRow(model_.terms, coded);
  double eta = 0.0;
  for (size_t a = 0; a < row.size(); ++a) eta += row[a] * model_.beta[a];
  return scale_ * LogitInverse(eta);
}

void LogitPosterior::MeanSd(const std::vector<double>& coded, double* mean, double* sd) const {
  double eta = 0.0, v = 0.0;
  Linear(coded, &eta, &v);
  const double mu = LogitInverse(eta);
  *mean = scale_ * mu;
  *sd = scale_ * mu * (1.0 - mu) * std::sqrt(model_.dispersion * v);
}

std::vector<double> LogitPosterior::MeanGradient(const std::vector<double>& coded, double* mean) const {
  std::vector<double> row = ModelRow(model_.terms, coded);
  double eta = 0.0;
  for (size_t a = 0; a < row.size(); ++a) eta += row[a] * model_.beta[a];
  const double mu = LogitInverse(eta), slope = scale_ * mu * (1.0 - mu);
  *mean = scale_ * mu;
  for (double& v : row) v *= slope;
  return row;
}

double LogitPosterior::RunVarianceAtMean(double mean) const {
  const double mu = std::clamp(mean / scale_, 0.0, 1.0);
  return model_.dispersion * scale_ * scale_ * mu * (1.0 - mu) / std::max(1, typical_attempts_);
}

SurrogatePrediction LogitPosterior::Predict(const std::vector<double>& coded, int m, int attempts) const {
  SurrogatePrediction out;
  out.m = m;
  double eta = 0.0, v = 0.0;
  Linear(coded, &eta, &v);
  const double mu = LogitInverse(eta), slope = scale_ * mu * (1.0 - mu);
  const double se_eta = std::sqrt(model_.dispersion * v);
  const int n = attempts > 0 ? attempts : typical_attempts_;
  // One run of n attempts has variance dispersion / (n mu (1 - mu)) on the logit scale (the GLM's weight).
  const double se_eta_pred = std::sqrt(se_eta * se_eta + model_.dispersion / (m * n * mu * (1.0 - mu)));
  out.mean = scale_ * mu;
  out.se = slope * se_eta;
  out.se_pred = slope * se_eta_pred;
  out.leverage = v;
  const double q = quantile_;
  out.ci_low = scale_ * LogitInverse(eta - q * se_eta);
  out.ci_high = scale_ * LogitInverse(eta + q * se_eta);
  out.pi_low = scale_ * LogitInverse(eta - q * se_eta_pred);
  out.pi_high = scale_ * LogitInverse(eta + q * se_eta_pred);
  return out;
}

LogitPosterior LogitPosterior::Believe(const std::vector<double>& coded) const {
  LogitPosterior out = *this;
  const std::vector<double> row = ModelRow(model_.terms, coded);
  const size_t p = row.size();
  double eta = 0.0;
  for (size_t a = 0; a < p; ++a) eta += row[a] * model_.beta[a];
  const double mu = LogitInverse(eta);
  const double w = typical_attempts_ * mu * (1.0 - mu);
  // (H + w f f')^-1 = C - w (C f)(C f)' / (1 + w f'C f), C = H^-1 (Sherman-Morrison).
  std::vector<double> cf(p, 0.0);
  double fcf = 0.0;
  for (size_t a = 0; a < p; ++a) {
    for (size_t b = 0; b < p; ++b) cf[a] += cov_[a * p + b] * row[b];
    fcf += row[a] * cf[a];
  }
  const double c = w / (1.0 + w * fcf);
  for (size_t a = 0; a < p; ++a)
    for (size_t b = 0; b < p; ++b) out.cov_[a * p + b] -= c * cf[a] * cf[b];
  out.trials_.push_back({coded, scale_ * mu, typical_attempts_});
  return out;
}

}  // namespace fieldtune
