// Private to core/surrogate.cc and core/logit_posterior.cc: the universal-kriging machinery of core/surrogate.h on a
// latent scale with known per-trial noise variances (the logit surface's Laplace working model: working responses and
// their variances, no noise hyperparameter). Pure functions on value types; thread-safe.
#pragma once

#include <optional>
#include <vector>

#include "core/status.h"
#include "core/surrogate.h"
#include "core/terms.h"

namespace fieldtune {

// A Gaussian working model: y_i = f(x_i)'beta + z(x_i) + e_i with e_i ~ N(0, variances_i) known.
struct KnownNoiseData {
  std::vector<Term> terms;                  // the trend, intercept first
  std::vector<std::vector<double>> coded;   // n settings
  std::vector<double> y;                    // n working responses
  std::vector<double> variances;            // n noise variances, > 0
  // The amplitude's prior median (core/surrogate.h's rule, computed by the caller once, so that it does not move
  // with the working responses between iterations).
  double amplitude_median = 1.0;
  int noise_df = 0;  // reported as Surrogate::noise_df
};

struct SurrogateInternal {
  // The MAP fit (options.residual) or, with `hyper` set, the posterior at those hyperparameters (noise is ignored:
  // the variances are the noise). InvalidArgument for bad sizes or non-finite values, n <= p, or a trend the
  // settings cannot estimate.
  static StatusOr<Surrogate> FitKnownNoise(const KnownNoiseData& data, const SurrogateOptions& options,
                                           const std::optional<SurrogateHyperparameters>& hyper);
  // `s` (a Gaussian surrogate) after one more observation at `coded` equal to its posterior mean there, with noise
  // variance `variance` (the kriging believer; hyperparameters kept).
  static Surrogate BelieveWithVariance(const Surrogate& s, const std::vector<double>& coded, double variance);
  // The posterior mean of the latent function at every trial (the fitted values, without noise).
  static std::vector<double> FittedAtTrials(const Surrogate& s);
};

}  // namespace fieldtune
