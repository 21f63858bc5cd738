// Private to core/surrogate.cc and core/logit_posterior.cc: the binomial (logit) surface's answers behind
// Surrogate::FromBinomial (core/surrogate.h states the model). Immutable once built: thread-safe for const use.
#pragma once

#include <vector>

#include "core/binomial_model.h"
#include "core/status.h"
#include "core/surrogate.h"

namespace fieldtune {

class LogitPosterior {
 public:
  static StatusOr<LogitPosterior> Build(const BinomialModel& model, const std::vector<SurrogateTrial>& trials,
                                        const SurrogateOptions& options);

  SurrogatePrediction Predict(const std::vector<double>& coded, int m, int attempts) const;
  double Mean(const std::vector<double>& coded) const;
  void MeanSd(const std::vector<double>& coded, double* mean, double* sd) const;
  // The gradient of the fitted rate with respect to the coefficients at `coded`, scale mu (1 - mu) f(x) (the delta
  // method's; with dispersion() * cov_unscaled() it gives the rates' covariances), and the rate in *mean.
  std::vector<double> MeanGradient(const std::vector<double>& coded, double* mean) const;
  // The variance of one new run of typical_attempts() where the fitted rate is `mean` (response units):
  // dispersion scale² mu (1 - mu) / n, the GLM's variance of a run.
  double RunVarianceAtMean(double mean) const;
  const std::vector<double>& cov_unscaled() const { return cov_; }  // (X'WX)^-1, p x p (symmetric)
  double dispersion() const { return model_.dispersion; }
  const std::vector<Term>& terms() const { return model_.terms; }
  // The same surface after one more run of typical_attempts() at `coded` observed at its fitted rate.
  LogitPosterior Believe(const std::vector<double>& coded) const;

  const SurrogateHyperparameters& hyperparameters() const { return hyper_; }
  double quantile() const { return quantile_; }
  int noise_df() const { return model_.df_residual; }
  double design_spacing() const { return spacing_; }
  double max_leverage() const { return max_leverage_; }
  const std::vector<SurrogateTrial>& trials() const { return trials_; }
  int k() const { return static_cast<int>(model_.factors.size()); }
  int typical_attempts() const { return typical_attempts_; }

 private:
  LogitPosterior() = default;
  // eta = x'beta and v = x'(X'WX)^-1 x (unscaled) at `coded`.
  void Linear(const std::vector<double>& coded, double* eta, double* v) const;

  BinomialModel model_;
  std::vector<double> cov_;  // (X'WX)^-1, p x p row-major (model_.cov_unscaled, updated by Believe)
  std::vector<SurrogateTrial> trials_;
  SurrogateHyperparameters hyper_;  // amplitude 0; noise the dispersion's square root on the logit scale
  double scale_ = 100.0;
  double quantile_ = 0.0;
  double max_leverage_ = 0.0;
  double spacing_ = 1.0;
  int typical_attempts_ = 0;
};

}  // namespace fieldtune
