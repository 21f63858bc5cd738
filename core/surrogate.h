// A universal-kriging Gaussian-process surrogate of one response: the study's polynomial trend with its coefficients
// integrated out under a flat prior, a Matérn-5/2 residual with one length scale per factor, per-trial noise (pure
// error plus the binomial variance of successes/attempts), hyperparameters by maximum a posteriori. Immutable value
// once built: thread-safe for concurrent const use; Fit is deterministic for the same input.
//
// Model, in coded units:  y_i = f(x_i)'beta + z(x_i) + e_i,  z ~ GP(0, amplitude² k(x, x')),
//   k = Matérn-5/2 of r = |(x - x') / length_scales|,  e_i ~ N(0, noise² + b_i) independent,
//   b_i = scale² p_i (1 - p_i) / attempts_i for a trial given as successes/attempts (p_i = (successes + 1/2) /
//   (attempts + 1): the binomial variance, kept away from 0 at an all-or-nothing trial), 0 for a measured value.
// beta has a flat prior, so the predictor is the universal-kriging one and, with amplitude 0, the generalised
// least-squares fit: for unweighted trials exactly the least-squares fit, its SE, CI and PI (t on n - p df) — the
// identity the unit test checks on the seed study.
//
// Noise (`noise²`, the run-to-run variance beyond the binomial part):
//   * with a residual process and at least kMinPureErrorDf pure-error degrees of freedom: the pooled within-setting
//     variance of the replicated settings minus their mean binomial variance (the lack of fit belongs to the residual
//     process, so only the replicates measure noise); CI/PI quantiles on the pure-error df;
//   * with a residual process and fewer replicates: a hyperparameter fitted with the others, its prior centred on the
//     polynomial's residual mean square minus the mean binomial variance (the only noise measure there is; at least
//     1 % of the residual mean square) with a log-SD of 1 (a factor e either way); quantiles on the residual df;
//   * without a residual process (amplitude fixed at 0): the residual mean square of the (weighted) least-squares fit,
//     the REML estimate, quantiles on its n - p df — lack of fit has nowhere else to go.
//
// Priors of the MAP fit (independent normals on the log of each hyperparameter; the log keeps them positive and
// makes the prior scale-free):
//   * length scale j: median = the design's spacing (the median over distinct settings of the distance to the nearest
//     other setting, coded), log-SD 2. The design resolves features about its spacing; shorter ones it cannot see nor
//     rule out, so the prior is wide (a factor e² at one SD) and the likelihood decides once the runs show a sharper
//     feature. Bounded to [kMinLengthScale, kMaxLengthScale].
//   * amplitude²: median = the polynomial's residual mean square, log-SD 1 on the log of the amplitude. The residual
//     mean square is the size of what the polynomial already misses where the design went; 17 runs cannot show that
//     there is nothing where the design never went, and a log-normal prior has zero density at amplitude 0, so the
//     MAP never collapses the residual process and the surrogate stays uncertain far from the runs.
//   * noise² (when fitted): see above.
// The restricted likelihood (beta integrated out) is maximised by NLopt L-BFGS with analytic gradients from
// deterministic starts: the prior medians and length scales half and twice as long; with a caller's warm start, the
// warm start and the prior medians only (the previous optimum is usually still the optimum).
// Predict's SE, CI and PI (what the user is told) take in the hyperparameters' own uncertainty: the mean squared
// deviation from the MAP's mean under a Laplace approximation of their posterior (the Hessian of the log posterior at
// the MAP, each curvature at least the smallest prior precision), by three-point Gauss–Hermite quadrature along each
// of its principal axes, never below the MAP's variance. A MAP of a few runs often holds the residual at a length
// scale that shows almost no variance at an unvisited corner while shorter ones, nearly as likely, show a lot; the
// MAP's own interval there undercovers. Mean, MeanSd, Sd, Covariance and OnSet (the acquisition's joint posterior,
// evaluated thousands of times per suggestion) are the MAP's; so is everything after Believe or WithHyperparameters
// (fixed hyperparameters have no uncertainty to take in). The sigma-point posteriors (2 per hyperparameter) are built
// on the first Predict.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "core/binomial_model.h"
#include "core/status.h"
#include "core/terms.h"

namespace fieldtune {

// One observed trial: coded settings, value, and `attempts` > 0 when the value is a success rate of that many attempts
// (then the binomial variance is part of its noise).
struct SurrogateTrial {
  std::vector<double> coded;
  double y = 0.0;
  int attempts = 0;
};

// The hyperparameters (also a warm start for the next fit).
struct SurrogateHyperparameters {
  std::vector<double> length_scales;  // one per factor, coded units
  double amplitude = 0.0;             // SD of the residual process
  double noise = 0.0;                 // run-to-run SD beyond the binomial part
};

struct SurrogateOptions {
  bool residual = true;  // false: amplitude 0, the (weighted) least-squares fit
  // Response units of a proportion of 1 for trials with attempts (100: the server stores success rates in percent).
  double proportion_scale = 100.0;
  double confidence = 0.95;  // of the CI and PI
  // Hyperparameters of an earlier fit of the same study (same factors): one more start of the MAP search (for
  // FromBinomial, of its first round; an earlier FromBinomial's hyperparameters(), logit units).
  std::optional<SurrogateHyperparameters> warm_start;
  // Where the MAP search evaluates the likelihood: at most this many trials, but at least the trend's terms + 20 (a
  // deterministic spread-out subset; the posterior itself uses every trial). Each evaluation costs O(n³) in them;
  // 40 trials of a few factors already pin the hyperparameters' logs to a few tenths, and the prior does the rest.
  int max_fit_trials = 40;

  // OK when usable for `k` factors; otherwise InvalidArgument naming the field.
  Status Validate(int k) const;
};

// The posterior of the mean response at one setting, and of the mean of m new runs there.
struct SurrogatePrediction {
  double mean = 0.0;
  double se = 0.0;       // SD of the posterior of the mean response
  double ci_low = 0.0, ci_high = 0.0;
  double se_pred = 0.0;  // for the mean of m new runs: sqrt(se² + (noise² + b) / m)
  double pi_low = 0.0, pi_high = 0.0;
  double leverage = 0.0;  // of the polynomial trend alone under ordinary least squares, x'(F'F)^-1 x
  int m = 1;
};

class LogitPosterior;  // core/logit_posterior.h
class SetPosterior;

class Surrogate {
 public:
  // Fits the surrogate to `trials` with the polynomial `terms` (intercept first, from core/terms.h). InvalidArgument
  // for bad options, settings of the wrong size, non-finite values, negative attempts, or fewer trials than
  // terms + 1 or a trend the distinct settings cannot estimate (the surrogate needs the polynomial's residual df).
  static StatusOr<Surrogate> Fit(const std::vector<Term>& terms, const std::vector<SurrogateTrial>& trials,
                                 const SurrogateOptions& options = {});
  // The same data with fixed hyperparameters (no search). amplitude 0 gives the (weighted) least-squares fit with
  // `hyper.noise` as its noise SD.
  static StatusOr<Surrogate> WithHyperparameters(const std::vector<Term>& terms,
                                                 const std::vector<SurrogateTrial>& trials,
                                                 const SurrogateHyperparameters& hyper,
                                                 const SurrogateOptions& options = {});

  // The binomial (logit) surface of a success rate as the surrogate (issue 15), in response units of
  // options.proportion_scale (rates in percent). A Gaussian process on the logit scale:
  //   successes_i ~ quasi-Binomial(attempts_i, logistic(eta(x_i))),  eta(x) = f(x)'beta + z(x),
  //   z ~ GP(0, amplitude² Matérn-5/2), beta flat (universal kriging),
  // f the GLM `model`'s estimable terms (fitted to `trials`, core/binomial_glm.h). The priors of the length scales and
  // the amplitude are Fit's (above), on the logit scale: the amplitude's median is the polynomial's residual mean
  // square on the working scale, the GLM's working residuals (p - mu) / (mu (1 - mu)) squared over n - p; so 17 runs
  // cannot collapse the residual, and a link that is wrong where the design never went (a quadratic in the rate is
  // not one in its logit) widens the intervals there instead of being silently believed. The likelihood is handled by
  // a Laplace approximation: Newton (IRLS) on the latent logits, each step the kriging posterior of the working
  // responses z = eta + (p - mu) / (mu (1 - mu)) with known variances dispersion / (attempts mu (1 - mu)) (the
  // quasi-binomial dispersion of `model`, Pearson's, scales them; no other noise), iterated to the mode; the
  // hyperparameters by MAP on that working model, alternated with the mode until they settle. Deterministic.
  // Mean = scale * logistic(eta_hat), eta_hat the latent posterior mean (the rate at the latent mean, the posterior
  // median of the rate); its SD the delta method, scale mu (1 - mu) sd(eta), so an interval computed on the logit
  // scale between the bounds 0 and scale (core/bounded_interval.h) is exactly eta_hat -+ q sd(eta) transformed; q is
  // t(df_residual) for the quasi-binomial, the normal quantile for the binomial. The PI adds dispersion /
  // (m n mu (1 - mu)) on the logit scale for m new runs of n attempts (the trials' median attempts). Covariances are
  // the latent's times the slopes; Believe() adds one run of the median attempts observed at the rate there (a working
  // response at the latent mean with that run's working variance). With options.residual false (or no residual df)
  // the amplitude is 0 and the surface is the GLM itself: its rates, CIs and (X'WX)^-1 (the unit test holds them to
  // R's glm). hyperparameters(): the latent's length scales and amplitude (logit units), noise = sqrt(dispersion).
  // InvalidArgument for an empty or inconsistent model, a model without an interval (quasi-binomial with no residual
  // df, non-finite dispersion) or trials without attempts.
  static StatusOr<Surrogate> FromBinomial(const BinomialModel& model, const std::vector<SurrogateTrial>& trials,
                                          const SurrogateOptions& options = {});
  // Whether this is the binomial surface of FromBinomial (a Gaussian process on the logit scale).
  bool logit() const { return logit_ != nullptr; }

  // Posterior at `coded` (one value per factor). `m` >= 1 new runs for the PI, their attempts (0 = measured values;
  // > 0 adds the binomial variance at the predicted rate). Intervals are symmetric here (FromBinomial: on the logit
  // scale, and attempts <= 0 means the trials' median); see core/bounded_interval.h for physical bounds.
  SurrogatePrediction Predict(const std::vector<double>& coded, int m = 1, int attempts = 0) const;
  // Posterior mean only (cheap: O(n k)). FromBinomial: the rate at the latent mean (the rate's posterior median).
  double Mean(const std::vector<double>& coded) const;
  // The response's posterior mean (what the setting gives on average): Mean() for the Gaussian surface; for
  // FromBinomial the expected rate E[scale logistic(eta)], eta ~ N(eta_hat, sd²) the latent's posterior, by MacKay's
  // probit approximation scale logistic(eta_hat / sqrt(1 + pi sd² / 8)) (within about 0.02 of the proportion's
  // scale). Below the median where the rate is above a half and uncertain, so it does not reward a corner just for
  // being unvisited. O(n² + n k), as MeanSd.
  double ExpectedMean(const std::vector<double>& coded) const;
  // Posterior mean and SD of the mean response at one setting (one cross-covariance for both; O(n² + n k)).
  void MeanSd(const std::vector<double>& coded, double* mean, double* sd) const;
  // Posterior SDs of the mean response at many settings at once (one triangular solve for all); their posterior
  // means too when `means` is not null.
  std::vector<double> Sd(const std::vector<std::vector<double>>& coded, std::vector<double>* means = nullptr) const;
  // Posterior covariances of the mean response between every setting of `a` and every setting of `b` (row-major,
  // a.size() x b.size(); Covariance(x, x)'s diagonal is Sd(x)²). O(|a| |b| (n + p)) for n trials and p trend terms.
  std::vector<double> Covariance(const std::vector<std::vector<double>>& a,
                                 const std::vector<std::vector<double>>& b) const;
  // The posterior over a fixed set of settings, for several covariance queries among them (SurrogateSet): the
  // cross-covariances with the trials computed once for the whole set.
  SetPosterior OnSet(const std::vector<std::vector<double>>& coded) const;
  // The noise variance of one new run at `coded` (noise² plus the binomial variance at the posterior mean for the
  // trials' typical attempts): what a run there adds to the posterior's uncertainty about it.
  double RunVariance(const std::vector<double>& coded) const;
  // The same where the posterior mean is `mean` (known already: no cross-covariance).
  double RunVarianceAtMean(double mean) const;

  // The same surrogate after observing `coded` at its current posterior mean (the kriging believer: the mean is
  // unchanged, the uncertainty near `coded` shrinks). Hyperparameters are kept.
  Surrogate Believe(const std::vector<double>& coded) const;

  const SurrogateHyperparameters& hyperparameters() const;
  double quantile() const;        // two-sided t quantile of the CI/PI at options.confidence
  int noise_df() const;           // degrees of freedom of the noise estimate (the quantile's)
  double log_posterior() const;   // restricted log likelihood + log prior at the hyperparameters (NaN when fixed)
  double design_spacing() const;  // the length scales' prior median (coded)
  double max_leverage() const;    // largest trend leverage over the trials (the design hull of core/point_class.h)
  const std::vector<SurrogateTrial>& trials() const;
  int k() const;

  struct Impl;

 private:
  friend struct SurrogateInternal;  // core/surrogate_internal.h: the known-noise working model of FromBinomial
  explicit Surrogate(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
  explicit Surrogate(std::shared_ptr<const LogitPosterior> logit) : logit_(std::move(logit)) {}
  std::shared_ptr<const Impl> impl_;            // the Gaussian process, or
  std::shared_ptr<const LogitPosterior> logit_;  // the binomial surface (exactly one of the two is set)
};

// A Surrogate's posterior over one fixed set of settings (Surrogate::OnSet): means, SDs and covariances between
// members, equal to Surrogate::Sd and Surrogate::Covariance on the same settings (to rounding) at a fraction of the
// cost when the same set is queried more than once. Immutable: thread-safe for concurrent const use.
class SetPosterior {
 public:
  const std::vector<double>& mean() const { return mean_; }  // posterior means, in the set's order
  const std::vector<double>& sd() const { return sd_; }      // posterior SDs of the mean response
  // Posterior covariances between set[rows[i]] and set[cols[j]] (row-major, rows.size() x cols.size()).
  std::vector<double> Covariance(const std::vector<size_t>& rows, const std::vector<size_t>& cols) const;

  struct Impl;

 private:
  friend class Surrogate;
  std::shared_ptr<const Impl> impl_;
  std::vector<double> mean_, sd_;
};

// The MAP search's objective at `hyper`: restricted log likelihood (on the search's trial subset) plus the log priors,
// up to a constant. For checks and diagnostics; InvalidArgument as Fit, or for non-positive amplitude or noise.
StatusOr<double> SurrogateLogPosterior(const std::vector<Term>& terms, const std::vector<SurrogateTrial>& trials,
                                       const SurrogateHyperparameters& hyper, const SurrogateOptions& options = {});

// The binomial variance of one trial in response units: scale² p(1 - p) / attempts with p = (y/scale * attempts +
// 1/2) / (attempts + 1); 0 when attempts is 0.
double BinomialVariance(double y, int attempts, double scale);

// The attempts a new run is assumed to have: the median attempts of the trials with attempts (> 0), rounded; 0 when
// none has any.
int TypicalAttempts(const std::vector<SurrogateTrial>& trials);

// Pure error of `trials`: the pooled within-setting sum of squares and its df (settings equal to 1e-9 coded).
struct PureError {
  double ss = 0.0;
  int df = 0;
  double mean_binomial = 0.0;  // mean binomial variance over the replicated trials
};
PureError PooledPureError(const std::vector<SurrogateTrial>& trials, double proportion_scale);

}  // namespace fieldtune
