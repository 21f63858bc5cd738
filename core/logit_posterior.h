// Private to core/surrogate.cc and core/logit_posterior.cc: the binomial (logit) surface behind
// Surrogate::FromBinomial (core/surrogate.h states the model): a Gaussian process on the logit scale fitted by a
// Laplace approximation, and its answers on the rate scale by the delta method. Immutable once built: thread-safe for
// const use.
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

  // The latent surface: a Gaussian surrogate of the logit at the Laplace mode (its working responses and variances).
  const Surrogate& latent() const { return latent_; }
  double Rate(double eta) const;   // scale * logistic(eta)
  double Slope(double eta) const;  // d rate / d eta = scale mu (1 - mu)

  SurrogatePrediction Predict(const std::vector<double>& coded, int m, int attempts) const;
  double Mean(const std::vector<double>& coded) const;
  double ExpectedRate(const std::vector<double>& coded) const;  // Surrogate::ExpectedMean
  void MeanSd(const std::vector<double>& coded, double* mean, double* sd) const;
  // The variance of one new run of typical_attempts() where the rate is `mean` (response units):
  // dispersion scale² mu (1 - mu) / n, the GLM's variance of a run.
  double RunVarianceAtMean(double mean) const;
  // The same surface after one more run of typical_attempts() at `coded` observed at its rate there: on the logit
  // scale a working response at the latent mean with variance dispersion / (n mu (1 - mu)).
  LogitPosterior Believe(const std::vector<double>& coded) const;

  const SurrogateHyperparameters& hyperparameters() const { return hyper_; }
  double quantile() const { return quantile_; }
  int noise_df() const { return df_residual_; }
  double design_spacing() const { return latent_.design_spacing(); }
  double max_leverage() const { return latent_.max_leverage(); }
  const std::vector<SurrogateTrial>& trials() const { return trials_; }
  int k() const { return latent_.k(); }
  int typical_attempts() const { return typical_attempts_; }
  double dispersion() const { return dispersion_; }
  int laplace_iterations() const { return iterations_; }  // Newton steps to the mode, over every MAP round
  bool converged() const { return converged_; }           // whether the last round's Newton steps converged

 private:
  explicit LogitPosterior(Surrogate latent) : latent_(std::move(latent)) {}

  Surrogate latent_;
  std::vector<SurrogateTrial> trials_;
  SurrogateHyperparameters hyper_;  // the latent's length scales and amplitude; noise = sqrt(dispersion)
  double dispersion_ = 1.0;
  double scale_ = 100.0;
  double quantile_ = 0.0;
  int df_residual_ = 0;
  int typical_attempts_ = 0;
  int iterations_ = 0;
  bool converged_ = false;
};

}  // namespace fieldtune
