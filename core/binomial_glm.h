// The binomial (logit) response surface of a success rate kept as successes out of attempts: a GLM fitted by IRLS on
// the study's polynomial terms in coded units, beside the Design-Expert (least squares) analysis of the same runs.
// Conventions follow R's glm(cbind(s, n - s) ~ ..., family = binomial | quasibinomial), summary.glm and
// anova.glm (see tests/reference_r/binomial_glm.R). Rates are percentages. Value types; thread-compatible.
#pragma once

#include <string>
#include <vector>

#include "core/analysis.h"
#include "core/binomial_model.h"
#include "core/optimize.h"
#include "core/status.h"

namespace fieldtune {

// One run: coded settings and its successes out of attempts (attempts > 0; counts need not be integers).
struct BinomialObservation {
  std::vector<double> coded;
  double successes = 0;
  double attempts = 0;
  int run = 0;  // the caller's run number (1-based, for messages and the separation report)
};

struct BinomialDataset {
  std::vector<Factor> factors;
  std::string response;  // e.g. "success"
  std::vector<BinomialObservation> runs;
};

enum class BinomialFamily {
  kBinomial,       // dispersion fixed at 1: z tests, LR chi-squared tests
  kQuasiBinomial,  // dispersion = Pearson chi-squared / (n - p): t tests, F tests (the field's extra variation)
};

const char* BinomialFamilyName(BinomialFamily family);  // "binomial", "quasibinomial"
StatusOr<BinomialFamily> ParseBinomialFamily(const std::string& name);

struct BinomialGlmOptions {
  ModelSpec model;
  BinomialFamily family = BinomialFamily::kQuasiBinomial;
  double confidence = 0.95;     // coefficient and rate intervals
  int max_iterations = 25;      // Newton steps (R's maxit)
  double tolerance = 1e-10;     // relative predicted deviance decrease at convergence (R's epsilon is 1e-8)
  bool likelihood_ratio_tests = true;  // refit without each term (all refits batched: 2-3x the fit at n = 100k)
  bool optimum = true;          // search the predicted rate's optimum
  bool maximize = true;         // the optimum searched: the maximum (true) or the minimum of the rate
  OptimizeOptions optimize;     // region, starts and tolerances of the optimum search (m is not used)

  // OK when usable for `factors`; otherwise InvalidArgument naming the field.
  Status Validate(const std::vector<Factor>& factors) const;
};

struct GlmCoefficient {
  std::string term;
  double estimate = 0;     // logit scale, coded units
  double std_error = 0;    // sqrt(dispersion) * sqrt((X'WX)^-1_jj)
  double statistic = 0;    // Wald z (binomial) or t (quasi) = estimate / std_error, as summary.glm
  double p = 0;            // two-sided, normal or t(n - p)
  double ci_low = 0, ci_high = 0;  // estimate -+ q * std_error, q the normal or t(n - p) quantile
};

// The Type III analysis of deviance of one term: the full model against the model without the term (drop1 form).
struct DevianceTest {
  std::string term;
  int df = 1;
  double deviance = 0;   // increase of the residual deviance when the term is dropped
  double lr_chisq = 0;   // deviance / dispersion (R drop1(test = "Chisq")'s LRT or "scaled dev.")
  double chisq_p = 0;    // P(chi-squared(df) > lr_chisq)
  double f = 0;          // (deviance / df) / dispersion, as anova(reduced, full, test = "F")
  double f_p = 0;        // P(F(df, n - p) > f); NaN for the binomial family
  double p = 0;          // the family's test: chisq_p (binomial) or f_p (quasi)
};

// Deviance lack of fit against the settings' own rates (a saturated-by-setting model), where settings repeat.
struct DevianceLackOfFit {
  bool available = false;   // false without replicated settings or without df left for lack of fit
  int settings = 0;         // distinct settings
  double lof_deviance = 0;  int lof_df = 0;
  double pe_deviance = 0;   int pe_df = 0;   // within settings ("pure error")
  double pe_dispersion = 0;  // Pearson chi-squared of the settings model / pe_df
  double chisq_p = 0;       // P(chi-squared(lof_df) > lof_deviance): the binomial test
  double f = 0, f_p = 0;    // (lof_deviance / lof_df) / pe_dispersion on (lof_df, pe_df): the quasi test
  double p = 0;             // the family's test
};

struct GlmFitStatistics {
  double deviance = 0;       int df_residual = 0;
  double null_deviance = 0;  int df_null = 0;   // intercept-only model
  double deviance_p = 0;     // P(chi-squared(df_residual) > deviance): goodness of fit if the binomial holds
  double pearson_chisq = 0;
  double dispersion = 1.0;   // used for SEs and tests: 1, or pearson_chisq / df_residual (quasi)
  double pearson_dispersion = 0;  // pearson_chisq / df_residual, reported for both families
  double deviance_r2 = 0;    // 1 - deviance / null_deviance (deviance explained)
  double mcfadden_r2 = 0;    // 1 - logLik / logLik(null), R's logLik (binomial coefficients included)
  double log_likelihood = 0, null_log_likelihood = 0;
  double aic = 0;            // -2 logLik + 2p (binomial family; NaN for the quasi-binomial, as R)
  int iterations = 0;
  bool converged = false;
};

struct RunFit {
  int run = 0;
  double observed = 0;   // 100 * successes / attempts
  double fitted = 0;     // 100 * mu
  double pearson_residual = 0, deviance_residual = 0;
};

// The rate's optimum over the region: the linear predictor's, searched with core/optimize.h.
struct RateOptimum {
  bool available = false;
  std::vector<double> coded, actual;
  RatePrediction prediction;
  SolutionFlags flags;   // on_boundary, outside_design_hull (var of eta above every run's), unvisited_corner
};

// Separation or a boundary fit: runs with no or all successes whose fitted rate goes to 0 or 1 and estimates that
// diverge (the maximum likelihood estimate does not exist, or lies at infinity).
struct SeparationReport {
  bool detected = false;
  std::vector<int> runs;           // run numbers of the boundary runs
  std::vector<std::string> terms;  // terms whose estimate was still moving by O(1) per step (diverging)
};

struct BinomialAnalysis {
  std::string response;
  std::string family;               // "binomial" or "quasibinomial"
  std::string model_name;           // order name or "custom"
  int n = 0;
  double attempts = 0, successes = 0;  // totals
  std::vector<std::string> terms;   // estimable terms, intercept first
  std::vector<std::string> aliased;
  std::vector<GlmCoefficient> coefficients;
  std::vector<DevianceTest> deviance_table;  // one per non-intercept term (empty without LR tests)
  DevianceLackOfFit lack_of_fit;
  GlmFitStatistics fit;
  std::vector<RunFit> runs;
  std::vector<Contribution> contribution;  // K_j from the LR statistics (lr_chisq in place of F)
  RateOptimum optimum;
  SeparationReport separation;
  BinomialModel model;
  std::vector<std::string> warnings;
};

// The rate's optimum of `model` over options.region (the maximum when `maximize`, else the minimum): the linear
// predictor's, searched with core/optimize.h (m unused), its rate and interval at options.confidence. Optimize's
// status on error (InvalidArgument for bad options).
StatusOr<RateOptimum> OptimizeRate(const BinomialModel& model, bool maximize, const OptimizeOptions& options);

// Fits the binomial surface. InvalidArgument for bad options, a run with 0 (or negative) attempts, successes outside
// 0..attempts, non-finite input or fewer runs than terms; FailedPrecondition when no term is estimable.
StatusOr<BinomialAnalysis> FitBinomialGlm(const BinomialDataset& data, const BinomialGlmOptions& options);

}  // namespace fieldtune
