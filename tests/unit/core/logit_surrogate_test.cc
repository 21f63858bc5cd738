// Surrogate::FromBinomial (issue 15): the logit surface as the suggestions' surrogate. Its predictions are
// PredictRate's (core/binomial_model.h) to rounding; its believer is the exact refit with one more run at the fitted
// rate (the GLM's beta is unchanged and (X'WX)^-1 gets that run's information); Suggest and Recommend on it give the
// rate's maximum with the link-scale intervals; the PI is the stated quasi-binomial one.
#include <cmath>

#include <gtest/gtest.h>

#include "core/binomial_glm.h"
#include "core/suggest.h"
#include "core/surrogate.h"
#include "tests/unit/core/seed_binomial_fixture.h"

namespace fieldtune {
namespace {

constexpr double kIdentity = 1e-9;   // the same formula computed two ways (relative)
constexpr double kRefit = 1e-6;      // against a second IRLS fit converged to tolerance 1e-10 (relative)
constexpr double kOptimumCoded = 1e-3;  // two optimisers (SLSQP, pattern search) on the same smooth function
const std::vector<std::vector<double>> kPoints = {{0, 0, 0}, {1, -1, -1}, {-0.5, 0.5, 0.25}, {0.3, 0.9, -0.7}};

double Rel(double expected, double actual) { return std::fabs(expected - actual) / std::max(std::fabs(expected), 1e-12); }

BinomialAnalysis SeedFit(BinomialFamily family, const BinomialDataset& d = testing::SeedBinomialDataset()) {
  BinomialGlmOptions options;
  options.family = family;
  options.likelihood_ratio_tests = false;
  StatusOr<BinomialAnalysis> a = FitBinomialGlm(d, options);
  EXPECT_TRUE(a.ok()) << a.status().ToString();
  return *a;
}

std::vector<SurrogateTrial> SeedTrials() {
  std::vector<SurrogateTrial> out;
  for (const BinomialObservation& o : testing::SeedBinomialDataset().runs) {
    out.push_back({o.coded, 100.0 * o.successes / o.attempts, static_cast<int>(o.attempts)});
  }
  return out;
}

TEST(LogitSurrogateTest, PredictionsArePredictRatesWithLinkScaleIntervals) {
  for (BinomialFamily family : {BinomialFamily::kBinomial, BinomialFamily::kQuasiBinomial}) {
    const BinomialAnalysis fit = SeedFit(family);
    StatusOr<Surrogate> s = Surrogate::FromBinomial(fit.model, SeedTrials());
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    EXPECT_TRUE(s->logit());
    for (const std::vector<double>& x : kPoints) {
      const RatePrediction r = PredictRate(fit.model, x, 0.95);
      const SurrogatePrediction p = s->Predict(x, 1, -1);
      const double mu = r.rate / 100.0;
      EXPECT_LT(Rel(r.rate, p.mean), kIdentity);
      EXPECT_LT(Rel(r.rate, s->Mean(x)), kIdentity);
      EXPECT_LT(Rel(100.0 * mu * (1 - mu) * r.se_eta, p.se), kIdentity);  // the delta method
      EXPECT_LT(Rel(r.ci_low, p.ci_low), kIdentity);
      EXPECT_LT(Rel(r.ci_high, p.ci_high), kIdentity);
      // One new run of the trials' 300 attempts: dispersion / (300 mu (1 - mu)) more on the logit scale.
      const double q = family == BinomialFamily::kQuasiBinomial ? s->quantile() : 1.959963984540054;
      const double se_pred = std::sqrt(r.se_eta * r.se_eta + fit.fit.dispersion / (300.0 * mu * (1 - mu)));
      EXPECT_LT(Rel(100.0 / (1.0 + std::exp(-(r.eta + q * se_pred))), p.pi_high), kIdentity);
      EXPECT_LT(Rel(100.0 / (1.0 + std::exp(-(r.eta - q * se_pred))), p.pi_low), kIdentity);
      double mean = 0, sd = 0;
      s->MeanSd(x, &mean, &sd);
      EXPECT_LT(Rel(p.se, sd), kIdentity);
    }
  }
}

// The kriging believer: one more run of 300 attempts at x observed at the fitted rate. Refitting with that run (its
// successes 300 mu, a non-integer count the GLM takes) leaves beta where it was, and x'(X'WX)^-1 x anywhere is the
// believed one.
TEST(LogitSurrogateTest, BelieveIsTheRefitWithOneRunAtTheFittedRate) {
  const BinomialAnalysis fit = SeedFit(BinomialFamily::kBinomial);
  StatusOr<Surrogate> s = Surrogate::FromBinomial(fit.model, SeedTrials());
  ASSERT_TRUE(s.ok());
  const std::vector<double> at = {0.5, -0.5, 0.3};
  const Surrogate believed = s->Believe(at);
  BinomialDataset more = testing::SeedBinomialDataset();
  more.runs.push_back({at, 300.0 * s->Mean(at) / 100.0, 300.0, 18});
  const BinomialAnalysis refit = SeedFit(BinomialFamily::kBinomial, more);
  for (size_t j = 0; j < fit.model.beta.size(); ++j) {
    EXPECT_NEAR(fit.model.beta[j], refit.model.beta[j], kRefit * std::max(1.0, std::fabs(fit.model.beta[j])));
  }
  for (const std::vector<double>& x : kPoints) {
    const RatePrediction r = PredictRate(refit.model, x, 0.95);
    const double mu = r.rate / 100.0;
    const double se_eta = believed.Predict(x, 1, -1).se / (100.0 * mu * (1 - mu));
    EXPECT_LT(Rel(r.se_eta, se_eta), kRefit) << x[0] << "," << x[1] << "," << x[2];
    EXPECT_LT(believed.Predict(x).se, s->Predict(x).se * (1 + kIdentity));  // information only grows
  }
  EXPECT_EQ(believed.trials().size(), s->trials().size() + 1);
}

// The covariances the knowledge gradient reads (Covariance, OnSet, RunVariance) on the logit surface: OnSet's means
// and SDs are MeanSd's, its covariances Covariance's with Sd² on the diagonal; and with Believe (a Sherman-Morrison
// update of (X'WX)^-1, computed apart) they obey the Gaussian update exactly: observing one run at b takes
// cov(a, b)² / (Var b + RunVariance(b)) from Var a, RunVariance(b) being dispersion scale² mu (1 - mu) / 300.
TEST(LogitSurrogateTest, CovariancesAreTheDeltaMethodsAndAgreeWithBelieve) {
  const BinomialAnalysis fit = SeedFit(BinomialFamily::kQuasiBinomial);
  StatusOr<Surrogate> s = Surrogate::FromBinomial(fit.model, SeedTrials());
  ASSERT_TRUE(s.ok());
  const SetPosterior set = s->OnSet(kPoints);
  const std::vector<double> cov = s->Covariance(kPoints, kPoints);
  const std::vector<size_t> all = {0, 1, 2, 3};
  const std::vector<double> set_cov = set.Covariance(all, all);
  const size_t m = kPoints.size();
  for (size_t i = 0; i < m; ++i) {
    double mean = 0, sd = 0;
    s->MeanSd(kPoints[i], &mean, &sd);
    EXPECT_LT(Rel(mean, set.mean()[i]), kIdentity);
    EXPECT_LT(Rel(sd, set.sd()[i]), kIdentity);
    EXPECT_LT(Rel(sd * sd, cov[i * m + i]), kIdentity);
    for (size_t j = 0; j < m; ++j) EXPECT_LT(Rel(cov[i * m + j], set_cov[i * m + j]), kIdentity);
  }
  const double rate_b = s->Mean(kPoints[2]), mu_b = rate_b / 100.0;
  EXPECT_LT(Rel(fit.fit.dispersion * 1e4 * mu_b * (1 - mu_b) / 300.0, s->RunVariance(kPoints[2])), kIdentity);
  const Surrogate believed = s->Believe(kPoints[2]);
  const double var_b = cov[2 * m + 2];
  for (size_t a = 0; a < m; ++a) {
    double mean = 0, sd_after = 0;
    believed.MeanSd(kPoints[a], &mean, &sd_after);
    const double drop = cov[a * m + 2] * cov[a * m + 2] / (var_b + s->RunVariance(kPoints[2]));
    EXPECT_LT(Rel(cov[a * m + a] - drop, sd_after * sd_after), kRefit) << a;
  }
}

TEST(LogitSurrogateTest, RefusesAModelWithoutAnInterval) {
  BinomialAnalysis fit = SeedFit(BinomialFamily::kQuasiBinomial);
  BinomialModel no_df = fit.model;
  no_df.df_residual = 0;
  EXPECT_FALSE(Surrogate::FromBinomial(no_df, SeedTrials()).ok());
  std::vector<SurrogateTrial> values = SeedTrials();
  values[3].attempts = 0;
  EXPECT_FALSE(Surrogate::FromBinomial(fit.model, values).ok());
  BinomialModel empty;
  EXPECT_FALSE(Surrogate::FromBinomial(empty, SeedTrials()).ok());
}

// Suggest and Recommend with StudyState::binomial: the recommendation is the rate's maximum over the cube
// (OptimizeRate), predicted with PredictRate's CI; every suggestion is predicted by the logit surface, inside 0..100.
TEST(LogitSurrogateTest, SuggestAndRecommendOnTheLogitSurface) {
  const BinomialAnalysis fit = SeedFit(BinomialFamily::kQuasiBinomial);
  StudyState state;
  state.factors = testing::SeedFactors();
  state.response = "success";
  int order = 0;
  for (const SurrogateTrial& t : SeedTrials()) {
    state.design.push_back({++order, t.coded, true});
    state.trials.push_back({t.coded, t.y, false, t.attempts});
  }
  state.binomial = fit.model;  // no physical bounds given: the logit surface's are 0..100 anyway
  StatusOr<SuggestResult> result = Suggest(state, 5);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->model, SuggestModel::kBinomial);
  const Recommendation& rec = result->recommendation;
  ASSERT_FALSE(rec.empty());
  StatusOr<RateOptimum> best = OptimizeRate(fit.model, true, OptimizeOptions{});
  ASSERT_TRUE(best.ok());
  for (size_t j = 0; j < rec.coded.size(); ++j) EXPECT_NEAR(rec.coded[j], best->coded[j], kOptimumCoded);
  const RatePrediction at = PredictRate(fit.model, rec.coded, 0.95);
  EXPECT_LT(Rel(at.rate, rec.predicted), kIdentity);
  EXPECT_LT(Rel(at.ci_low, rec.ci_low), kIdentity);
  EXPECT_LT(Rel(at.ci_high, rec.ci_high), kIdentity);
  EXPECT_GE(rec.predicted, best->prediction.rate - 1e-6);  // no worse than SLSQP's maximum
  EXPECT_EQ(rec.rule, "rate_maximum");
  EXPECT_FALSE(rec.hyperparameters.has_value());
  StatusOr<Recommendation> alone = Recommend(state);
  ASSERT_TRUE(alone.ok());
  EXPECT_EQ(alone->coded, rec.coded);
  EXPECT_EQ(alone->predicted, rec.predicted);
  ASSERT_FALSE(result->suggestions.empty());
  for (const Suggestion& g : result->suggestions) {
    const RatePrediction p = PredictRate(fit.model, g.coded, 0.95);
    EXPECT_LT(Rel(p.rate, g.predicted), kIdentity) << SuggestionReasonName(g.reason);
    EXPECT_GT(g.ci_low, 0.0);
    EXPECT_LT(g.ci_high, 100.0);
    EXPECT_LE(g.ci_low, g.predicted);
    EXPECT_GE(g.ci_high, g.predicted);
  }
  std::printf("  logit recommendation %.4f %.4f %.4f: %.3f %% CI %.3f..%.3f; %zu suggestions, first %s\n",
              rec.coded[0], rec.coded[1], rec.coded[2], rec.predicted, rec.ci_low, rec.ci_high,
              result->suggestions.size(), SuggestionReasonName(result->suggestions[0].reason));
}

}  // namespace
}  // namespace fieldtune
