// Private to core/surrogate.cc and core/surrogate_map.cc (Eigen types): the prepared data and the posterior of a
// Surrogate. Not part of core's public API. Immutable after construction: thread-safe for const use.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "core/surrogate.h"

namespace fieldtune {

struct SurrogateData {
  enum class NoiseRule { kResidual, kPureError, kFitted };

  std::vector<Term> terms;
  std::vector<SurrogateTrial> trials;
  SurrogateOptions options;
  int k = 0;
  Eigen::MatrixXd x;          // n x k coded settings
  Eigen::MatrixXd f;          // n x p trend model matrix
  Eigen::VectorXd y;          // n
  Eigen::VectorXd binomial;   // n binomial variances (0 for measured values)
  Eigen::MatrixXd ftf_inv;    // (F'F)^-1, for the trend's leverage
  double max_leverage = 0.0;
  int typical_attempts = 0;   // median attempts of the trials with attempts (0 when none)
  int residual_df = 0;
  double residual_ms = 0.0;          // ordinary least squares SSE / (n - p)
  double residual_ms_floored = 0.0;  // the same, at least variance_floor
  double variance_floor = 0.0;
  double mean_binomial = 0.0;
  int pure_error_df = 0;
  double pure_error_ms = 0.0;
  NoiseRule noise_rule = NoiseRule::kResidual;
  double fixed_noise2 = 0.0;  // noise² for kResidual and kPureError
  int noise_df = 0;
  double spacing = 1.0;       // the length scales' prior median
};

struct Surrogate::Impl {
  SurrogateData data;
  SurrogateHyperparameters hyper;
  double log_posterior = 0.0;
  Eigen::LLT<Eigen::MatrixXd> llt;    // Sigma = amplitude² K + diag(noise² + b) = L L'
  Eigen::MatrixXd g;                  // L^-1 F
  Eigen::LLT<Eigen::MatrixXd> a_llt;  // F' Sigma^-1 F
  Eigen::VectorXd beta;               // generalised least-squares trend coefficients
  Eigen::VectorXd weights;            // Sigma^-1 (y - F beta)
  double quantile = 0.0;

  double Mean(const double* x) const;
  // Posterior variance of the mean response at x; the trend row in `leverage_row` when not null.
  double Variance(const std::vector<double>& x, Eigen::VectorXd* leverage_row) const;
};

double SquaredDistance(const std::vector<double>& a, const std::vector<double>& b);
double Matern52(double r);
StatusOr<SurrogateData> PrepareData(const std::vector<Term>& terms, const std::vector<SurrogateTrial>& trials,
                                    const SurrogateOptions& options);
// amplitude² k(x, xs_i) for every row of xs.
Eigen::VectorXd CrossCovariance(const SurrogateData& d, const SurrogateHyperparameters& h, const double* x,
                                const Eigen::MatrixXd& xs);
// amplitude² K(xs, xs) + diag(extra_diagonal) + jitter.
Eigen::MatrixXd TrialCovariance(const SurrogateData& d, const SurrogateHyperparameters& h, const Eigen::MatrixXd& xs,
                                const Eigen::VectorXd& extra_diagonal);
StatusOr<std::shared_ptr<Surrogate::Impl>> BuildPosterior(SurrogateData data, const SurrogateHyperparameters& hyper,
                                                          double log_posterior);

}  // namespace fieldtune
