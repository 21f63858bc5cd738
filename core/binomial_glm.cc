// FitBinomialGlm(): validation, the IRLS fit, Wald and likelihood-ratio tests, deviance lack of fit, fit statistics,
// contribution rates, separation report and the rate's optimum.
#include "core/binomial_glm.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/analyze.h"
#include "core/contribution.h"
#include "core/distributions.h"
#include "core/logistic_irls.h"
#include "core/setting_groups.h"

namespace fieldtune {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A run with no or all successes whose fitted logit is beyond this (rate within 6e-6 of 0 or 1) is at the boundary.
constexpr double kBoundaryEta = 12.0;
// A coefficient whose last Newton step is at least this (logit units) was still diverging when the fit stopped;
// in a converged fit the last step is below 1e-4.
constexpr double kDivergingStep = 0.01;

double XLogY(double x, double y) { return x > 0 ? x * std::log(y) : 0.0; }

// log C(n, s) + s log mu + (n - s) log(1 - mu), as R's dbinom(log = TRUE) for integer counts.
double LogLikelihood(const BinomialDesign& d, const std::vector<double>& mu) {
  double ll = 0;
  for (int i = 0; i < d.n; ++i) {
    const double s = d.successes[i], n = d.attempts[i];
    ll += std::lgamma(n + 1) - std::lgamma(s + 1) - std::lgamma(n - s + 1) + XLogY(s, mu[i]) + XLogY(n - s, 1 - mu[i]);
  }
  return ll;
}

std::string Percent(double x) {
  std::ostringstream s;
  s.precision(3);
  s << x;
  return s.str();
}

Status ValidateData(const BinomialDataset& data, int num_terms) {
  FIELDTUNE_RETURN_IF_ERROR(ValidateFactors(data.factors));
  const size_t k = data.factors.size();
  for (const BinomialObservation& o : data.runs) {
    const std::string run = "run " + std::to_string(o.run);
    if (o.coded.size() != k) {
      return InvalidArgumentError(run + " has " + std::to_string(o.coded.size()) + " settings, expected " +
                                  std::to_string(k) + " (one per factor)");
    }
    for (size_t j = 0; j < k; ++j) {
      if (!std::isfinite(o.coded[j])) {
        return InvalidArgumentError(run + ": setting of " + data.factors[j].key + " is not a finite number");
      }
    }
    if (!std::isfinite(o.attempts) || !(o.attempts > 0)) {
      return InvalidArgumentError(run + ": attempts must be a positive number (a run with 0 attempts has no rate)");
    }
    if (!std::isfinite(o.successes) || o.successes < 0 || o.successes > o.attempts) {
      return InvalidArgumentError(run + ": successes must be between 0 and the attempts");
    }
  }
  const int n = static_cast<int>(data.runs.size());
  if (n < num_terms) {
    return InvalidArgumentError("there are " + std::to_string(n) + " runs but the model has " +
                                std::to_string(num_terms) + " terms");
  }
  return Status::Ok();
}

BinomialDesign BuildDesign(const BinomialDataset& data, const std::vector<Term>& terms) {
  BinomialDesign d;
  d.n = static_cast<int>(data.runs.size());
  d.p = static_cast<int>(terms.size());
  d.x.resize(static_cast<size_t>(d.n) * d.p);
  d.successes.resize(d.n);
  d.attempts.resize(d.n);
  // Each term as its list of factor indices repeated by power (A^2B: 0, 0, 1): a row is p short products.
  std::vector<std::vector<int>> factors_of(terms.size());
  for (size_t t = 0; t < terms.size(); ++t) {
    for (size_t i = 0; i < terms[t].powers.size(); ++i) {
      factors_of[t].insert(factors_of[t].end(), terms[t].powers[i], static_cast<int>(i));
    }
  }
  for (int r = 0; r < d.n; ++r) {
    const BinomialObservation& o = data.runs[r];
    double* row = d.x.data() + static_cast<size_t>(r) * d.p;
    for (int t = 0; t < d.p; ++t) {
      double v = 1.0;
      for (int i : factors_of[t]) v *= o.coded[i];
      row[t] = v;
    }
    d.successes[r] = o.successes;
    d.attempts[r] = o.attempts;
  }
  return d;
}

// Wald coefficients from the fit's covariance.
void FillCoefficients(const IrlsFit& fit, const std::vector<Term>& terms, double dispersion, bool quasi, int df,
                      double confidence, BinomialAnalysis* out) {
  const int r = static_cast<int>(fit.columns.size());
  const double upper = 0.5 + 0.5 * confidence;
  const double q = quasi ? TQuantile(upper, df) : NormalQuantile(upper);
  for (int a = 0; a < r; ++a) {
    GlmCoefficient c;
    c.term = terms[fit.columns[a]].Name();
    c.estimate = fit.beta[a];
    c.std_error = std::sqrt(dispersion * fit.cov_unscaled[static_cast<size_t>(a) * r + a]);
    c.statistic = c.estimate / c.std_error;
    c.p = quasi ? TTwoSided(c.statistic, df) : NormalTwoSided(c.statistic);
    c.ci_low = c.estimate - q * c.std_error;
    c.ci_high = c.estimate + q * c.std_error;
    out->coefficients.push_back(c);
  }
}

// Drops each non-intercept column in turn and refits (all refits together, DropOneDeviances).
void FillDevianceTable(const BinomialDesign& design, const IrlsFit& full, const std::vector<Term>& terms,
                       double dispersion, bool quasi, const IrlsOptions& irls, BinomialAnalysis* out) {
  const int r = static_cast<int>(full.columns.size());
  const int df = out->fit.df_residual;
  std::vector<int> drop;
  for (int j = 0; j < r; ++j) {
    if (!terms[full.columns[j]].IsIntercept()) drop.push_back(j);
  }
  const std::vector<double> deviances = DropOneDeviances(design, full, drop, irls);
  for (size_t k = 0; k < drop.size(); ++k) {
    DevianceTest t;
    t.term = terms[full.columns[drop[k]]].Name();
    t.df = 1;
    t.deviance = std::max(0.0, deviances[k] - full.deviance);  // R's pmax(0, ...)
    t.lr_chisq = t.deviance / dispersion;
    t.chisq_p = ChiSquaredUpperTail(t.lr_chisq, t.df);
    t.f = t.deviance / t.df / dispersion;
    t.f_p = quasi ? FUpperTail(t.f, t.df, df) : kNaN;
    t.p = quasi ? t.f_p : t.chisq_p;
    out->deviance_table.push_back(t);
  }
}

// Lack of fit against each distinct setting's pooled rate.
void FillLackOfFit(const SettingGroups& groups, const BinomialDesign& design, bool quasi, BinomialAnalysis* out) {
  const std::vector<int>& setting_of = groups.group_of;
  std::vector<double> s_sum(groups.size(), 0.0), n_sum(groups.size(), 0.0);
  for (int i = 0; i < design.n; ++i) {
    s_sum[setting_of[i]] += design.successes[i];
    n_sum[setting_of[i]] += design.attempts[i];
  }
  DevianceLackOfFit& lof = out->lack_of_fit;
  lof.settings = groups.size();
  lof.pe_df = design.n - lof.settings;
  lof.lof_df = lof.settings - static_cast<int>(out->terms.size());
  if (lof.pe_df <= 0 || lof.lof_df <= 0) return;
  std::vector<double> mu(design.n);
  for (int i = 0; i < design.n; ++i) mu[i] = s_sum[setting_of[i]] / n_sum[setting_of[i]];
  lof.pe_deviance = BinomialDeviance(design, mu);
  // A setting with no or all successes contributes 0 to Pearson's sum (its runs are all 0 or all n).
  double x2 = 0;
  for (int i = 0; i < design.n; ++i) {
    if (mu[i] <= 0 || mu[i] >= 1) continue;
    const double e = design.attempts[i] * mu[i], res = design.successes[i] - e;
    x2 += res * res / (e * (1 - mu[i]));
  }
  lof.pe_dispersion = x2 / lof.pe_df;
  lof.lof_deviance = std::max(0.0, out->fit.deviance - lof.pe_deviance);
  lof.chisq_p = ChiSquaredUpperTail(lof.lof_deviance, lof.lof_df);
  lof.f = lof.lof_deviance / lof.lof_df / lof.pe_dispersion;
  lof.f_p = FUpperTail(lof.f, lof.lof_df, lof.pe_df);
  lof.p = quasi ? lof.f_p : lof.chisq_p;
  lof.available = true;
}

void FillRuns(const BinomialDataset& data, const BinomialDesign& design, const IrlsFit& fit, BinomialAnalysis* out) {
  out->runs.reserve(design.n);
  for (int i = 0; i < design.n; ++i) {
    const double s = design.successes[i], n = design.attempts[i], mu = fit.mu[i];
    RunFit r;
    r.run = data.runs[i].run;
    r.observed = 100.0 * s / n;
    r.fitted = 100.0 * mu;
    r.pearson_residual = (s - n * mu) / std::sqrt(n * mu * (1 - mu));
    const double dev = 2.0 * (XLogY(s, s / (n * mu)) + XLogY(n - s, (n - s) / (n * (1 - mu))));
    r.deviance_residual = (s >= n * mu ? 1.0 : -1.0) * std::sqrt(std::max(0.0, dev));
    out->runs.push_back(r);
  }
}

void FillSeparation(const BinomialDataset& data, const BinomialDesign& design, const IrlsFit& fit,
                    const std::vector<Term>& terms, BinomialAnalysis* out) {
  SeparationReport& sep = out->separation;
  for (int i = 0; i < design.n; ++i) {
    const bool none = design.successes[i] == 0, all = design.successes[i] == design.attempts[i];
    if ((none && fit.eta[i] < -kBoundaryEta) || (all && fit.eta[i] > kBoundaryEta)) {
      sep.runs.push_back(data.runs[i].run);
    }
  }
  for (size_t a = 0; a < fit.columns.size(); ++a) {
    if (std::fabs(fit.last_step[a]) >= kDivergingStep) sep.terms.push_back(terms[fit.columns[a]].Name());
  }
  sep.detected = !sep.runs.empty();
  if (!sep.detected) {
    sep.terms.clear();
    return;
  }
  std::string runs, diverging;
  for (size_t i = 0; i < sep.runs.size(); ++i) runs += (i ? ", " : "") + std::to_string(sep.runs[i]);
  for (size_t i = 0; i < sep.terms.size(); ++i) diverging += (i ? ", " : "") + sep.terms[i];
  out->warnings.push_back(
      "separation: the fitted rate of run(s) " + runs +
      " (no or all successes) is numerically 0 or 100 %, so the maximum likelihood estimate does not exist" +
      (diverging.empty() ? std::string() : " (estimates of " + diverging + " diverge)") +
      "; the estimates shown are where the fit stopped, their SEs and Wald tests are meaningless and rates near "
      "those runs are extrapolated: add runs between them, or fit a smaller model");
}

void FillOptimum(const BinomialGlmOptions& options, BinomialAnalysis* out, Status* status) {
  OptimizeOptions optimize = options.optimize;
  optimize.confidence = options.confidence;
  StatusOr<RateOptimum> best = OptimizeRate(out->model, options.maximize, optimize);
  if (!best.ok()) {
    *status = best.status();
    return;
  }
  out->optimum = std::move(best).value();
}

void AddWarnings(const BinomialGlmOptions& options, BinomialAnalysis* out) {
  const GlmFitStatistics& f = out->fit;
  if (!f.converged) {
    out->warnings.push_back("the fit did not converge in " + std::to_string(options.max_iterations) +
                            " iterations; estimates are where it stopped");
  }
  if (!out->aliased.empty()) {
    std::string names;
    for (size_t i = 0; i < out->aliased.size(); ++i) names += (i ? ", " : "") + out->aliased[i];
    out->warnings.push_back("aliased terms not estimated: " + names);
  }
  if (f.df_residual > 0 && f.pearson_dispersion > 1.5 && options.family == BinomialFamily::kBinomial) {
    out->warnings.push_back("the runs vary " + Percent(f.pearson_dispersion) +
                            " times more than binomial sampling explains (Pearson dispersion); the quasi-binomial "
                            "family's wider intervals are the honest ones");
  }
  if (options.family == BinomialFamily::kQuasiBinomial && f.df_residual == 0) {
    out->warnings.push_back("no residual degrees of freedom: the quasi-binomial dispersion cannot be estimated");
  }
  if (out->lack_of_fit.available && out->lack_of_fit.p < 0.05) {
    out->warnings.push_back("significant lack of fit (p = " + Percent(out->lack_of_fit.p) +
                            "): the surface misses the replicated settings' rates");
  }
  if (out->optimum.available && out->optimum.flags.unvisited_corner) {
    out->warnings.push_back("the optimum is at a corner the design never ran: its rate is an extrapolation");
  }
}

}  // namespace

StatusOr<RateOptimum> OptimizeRate(const BinomialModel& model, bool maximize, const OptimizeOptions& options) {
  ResponseGoal goal;
  goal.name = "rate";
  goal.model = LinkScaleModel(model);
  goal.desirability.goal = Goal::kNone;
  StatusOr<std::vector<Solution>> best = OptimizeModel({goal}, 0, maximize, options);
  if (!best.ok()) return best.status();
  const Solution& s = best->front();
  RateOptimum out;
  out.available = true;
  out.coded = s.coded;
  out.actual = s.actual;
  out.prediction = PredictRate(model, s.coded, options.confidence);
  out.flags = s.flags;
  return out;
}

const char* BinomialFamilyName(BinomialFamily family) {
  return family == BinomialFamily::kBinomial ? "binomial" : "quasibinomial";
}

StatusOr<BinomialFamily> ParseBinomialFamily(const std::string& name) {
  if (name == "binomial") return BinomialFamily::kBinomial;
  if (name == "quasibinomial" || name == "quasi") return BinomialFamily::kQuasiBinomial;
  return InvalidArgumentError("family must be binomial or quasibinomial, not '" + name + "'");
}

Status BinomialGlmOptions::Validate(const std::vector<Factor>& factors) const {
  if (!(confidence > 0 && confidence < 1)) return InvalidArgumentError("binomial: confidence must be in (0, 1)");
  if (max_iterations < 1) return InvalidArgumentError("binomial: max_iterations must be >= 1");
  if (!(tolerance > 0 && tolerance < 1)) return InvalidArgumentError("binomial: tolerance must be in (0, 1)");
  if (family != BinomialFamily::kBinomial && family != BinomialFamily::kQuasiBinomial) {
    return InvalidArgumentError("binomial: family is not binomial or quasibinomial");
  }
  if (optimum) {
    Status s = optimize.Validate(factors);
    if (!s.ok()) return InvalidArgumentError("binomial: " + s.message());
  }
  return Status::Ok();
}

StatusOr<BinomialAnalysis> FitBinomialGlm(const BinomialDataset& data, const BinomialGlmOptions& options) {
  const int k = static_cast<int>(data.factors.size());
  if (k == 0) return InvalidArgumentError("the dataset has no factors");
  FIELDTUNE_RETURN_IF_ERROR(options.Validate(data.factors));
  StatusOr<std::vector<Term>> terms = ResolveModelTerms(options.model, k);
  if (!terms.ok()) return terms.status();
  FIELDTUNE_RETURN_IF_ERROR(ValidateData(data, static_cast<int>(terms->size())));

  const bool quasi = options.family == BinomialFamily::kQuasiBinomial;
  const BinomialDesign design = BuildDesign(data, *terms);
  IrlsOptions irls;
  irls.max_iterations = options.max_iterations;
  irls.tolerance = options.tolerance;
  std::vector<int> all(terms->size());
  for (size_t t = 0; t < all.size(); ++t) all[t] = static_cast<int>(t);
  const IrlsFit fit = FitLogistic(design, all, {}, irls);
  if (fit.columns.size() == 1 && all.size() > 1) {
    return FailedPreconditionError("no model term is estimable from these runs (singular design)");
  }

  BinomialAnalysis out;
  out.response = data.response;
  out.family = BinomialFamilyName(options.family);
  out.model_name = options.model.terms.empty() ? ModelOrderName(options.model.order) : "custom";
  out.n = design.n;
  for (int i = 0; i < design.n; ++i) out.attempts += design.attempts[i], out.successes += design.successes[i];
  for (int c : fit.columns) out.terms.push_back((*terms)[c].Name());
  for (int c : fit.aliased) out.aliased.push_back((*terms)[c].Name());
  const int r = static_cast<int>(fit.columns.size());

  GlmFitStatistics& f = out.fit;
  f.deviance = fit.deviance;
  f.df_residual = design.n - r;
  f.iterations = fit.iterations;
  f.converged = fit.converged;
  f.pearson_chisq = PearsonChiSquared(design, fit.mu);
  f.pearson_dispersion = f.df_residual > 0 ? f.pearson_chisq / f.df_residual : kNaN;
  f.dispersion = quasi ? f.pearson_dispersion : 1.0;
  f.deviance_p = ChiSquaredUpperTail(f.deviance, f.df_residual);
  const std::vector<double> pooled(design.n, out.successes / out.attempts);
  f.null_deviance = BinomialDeviance(design, pooled);
  f.df_null = design.n - 1;
  f.deviance_r2 = f.null_deviance > 0 ? 1.0 - f.deviance / f.null_deviance : kNaN;
  f.log_likelihood = LogLikelihood(design, fit.mu);
  f.null_log_likelihood = LogLikelihood(design, pooled);
  f.mcfadden_r2 = 1.0 - f.log_likelihood / f.null_log_likelihood;
  f.aic = quasi ? kNaN : -2.0 * f.log_likelihood + 2.0 * r;

  FillCoefficients(fit, *terms, f.dispersion, quasi, f.df_residual, options.confidence, &out);
  if (options.likelihood_ratio_tests) FillDevianceTable(design, fit, *terms, f.dispersion, quasi, irls, &out);
  std::vector<const std::vector<double>*> settings;
  settings.reserve(data.runs.size());
  for (const BinomialObservation& o : data.runs) settings.push_back(&o.coded);
  const SettingGroups groups = GroupSettings(settings);
  FillLackOfFit(groups, design, quasi, &out);
  FillRuns(data, design, fit, &out);

  BinomialModel& m = out.model;
  m.factors = data.factors;
  for (int c : fit.columns) m.terms.push_back((*terms)[c]);
  m.beta = fit.beta;
  m.cov_unscaled.assign(r, std::vector<double>(r));
  for (int a = 0; a < r; ++a)
    for (int b = 0; b < r; ++b) m.cov_unscaled[a][b] = fit.cov_unscaled[static_cast<size_t>(a) * r + b];
  m.dispersion = f.dispersion;
  m.quasi = quasi;
  m.df_residual = f.df_residual;
  m.design_points.reserve(groups.size());
  for (int run : groups.first_run) m.design_points.push_back(data.runs[run].coded);

  // Contribution rates: the LR statistic of each term (deviance / dispersion; for a 1-df term the quasi F) in place
  // of the ANOVA F of core/contribution.h.
  std::vector<AnovaRow> lr_rows;
  for (const DevianceTest& t : out.deviance_table) lr_rows.push_back({t.term, t.deviance, t.df, kNaN, t.lr_chisq, t.p});
  out.contribution = ContributionRates(data.factors, m.terms, lr_rows);

  FillSeparation(data, design, fit, m.terms, &out);
  if (options.optimum && std::isfinite(f.dispersion)) {
    Status optimum_status;
    FillOptimum(options, &out, &optimum_status);
    if (!optimum_status.ok()) return optimum_status;
  }
  AddWarnings(options, &out);
  return out;
}

}  // namespace fieldtune
