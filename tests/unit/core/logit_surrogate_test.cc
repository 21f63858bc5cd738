// Surrogate::FromBinomial (issue 15): the logit surface as the suggestions' surrogate, a Gaussian process on the logit
// scale (the GLM's polynomial trend, a Matérn residual) fitted by a Laplace approximation. Without the residual
// (amplitude 0) it is the GLM itself: its rates and link-scale CIs are R's glm's (tests/data/binomial_glm_reference.csv,
// printed by tests/reference_r/binomial_glm.R) and PredictRate's, and its believer is the exact refit with one more
// run at the fitted rate. With the residual, the Laplace mode solves the GLM's score equations F'(s - n mu) = 0 (the
// trend's coefficients have a flat prior), its covariances obey the Gaussian update under Believe, and Suggest and
// Recommend give its rate's maximum with its link-scale intervals.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "core/binomial_glm.h"
#include "core/suggest.h"
#include "core/surrogate.h"
#include "tests/unit/core/analysis_test_util.h"
#include "tests/unit/core/seed_binomial_fixture.h"

namespace fieldtune {
namespace {

constexpr double kIdentity = 1e-9;   // the same formula computed two ways (relative)
constexpr double kRefit = 1e-6;      // against a second IRLS fit converged to tolerance 1e-10 (relative)
// R prints 17 significant digits of a fit converged to 1e-14; ours converges to 1e-10 (as binomial_glm_reference_test).
constexpr double kR = 1e-6;
// The score equations at the Laplace mode, relative to the total successes: Newton stops when no logit moves more than
// 1e-10, so the fitted counts are that close to the mode's.
constexpr double kScore = 1e-8;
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

SurrogateOptions NoResidual() {
  SurrogateOptions o;
  o.residual = false;
  return o;
}

std::vector<SurrogateTrial> SeedTrials() {
  std::vector<SurrogateTrial> out;
  for (const BinomialObservation& o : testing::SeedBinomialDataset().runs) {
    out.push_back({o.coded, 100.0 * o.successes / o.attempts, static_cast<int>(o.attempts)});
  }
  return out;
}

TEST(LogitSurrogateTest, WithoutResidualPredictionsArePredictRatesWithLinkScaleIntervals) {
  for (BinomialFamily family : {BinomialFamily::kBinomial, BinomialFamily::kQuasiBinomial}) {
    const BinomialAnalysis fit = SeedFit(family);
    StatusOr<Surrogate> s = Surrogate::FromBinomial(fit.model, SeedTrials(), NoResidual());
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    EXPECT_TRUE(s->logit());
    for (const std::vector<double>& x : kPoints) {
      const RatePrediction r = PredictRate(fit.model, x, 0.95);
      const SurrogatePrediction p = s->Predict(x, 1, -1);
      const double mu = r.rate / 100.0;
      // The same fit reached twice (the GLM's IRLS, then the surface's Newton from it): kRefit, not kIdentity.
      EXPECT_LT(Rel(r.rate, p.mean), kRefit);
      EXPECT_LT(Rel(r.rate, s->Mean(x)), kRefit);
      EXPECT_LT(Rel(100.0 * mu * (1 - mu) * r.se_eta, p.se), kRefit);  // the delta method
      EXPECT_LT(Rel(r.ci_low, p.ci_low), kRefit);
      EXPECT_LT(Rel(r.ci_high, p.ci_high), kRefit);
      // One new run of the trials' 300 attempts: dispersion / (300 mu (1 - mu)) more on the logit scale.
      const double q = family == BinomialFamily::kQuasiBinomial ? s->quantile() : 1.959963984540054;
      const double se_pred = std::sqrt(r.se_eta * r.se_eta + fit.fit.dispersion / (300.0 * mu * (1 - mu)));
      EXPECT_LT(Rel(100.0 / (1.0 + std::exp(-(r.eta + q * se_pred))), p.pi_high), kRefit);
      EXPECT_LT(Rel(100.0 / (1.0 + std::exp(-(r.eta - q * se_pred))), p.pi_low), kRefit);
      double mean = 0, sd = 0;
      s->MeanSd(x, &mean, &sd);
      EXPECT_LT(Rel(p.se, sd), kIdentity);
    }
  }
}

// Amplitude 0 against R's glm itself (the reference numbers binomial_glm_reference_test matches FitBinomialGlm to), on
// the seed data and on Bliss's beetles: the rate, its delta-method SD and the link-scale CI at R's prediction points.
TEST(LogitSurrogateTest, WithoutResidualItIsRsGlmFitAndCi) {
  const testing_util::Table t = testing_util::ReadFixture("binomial_glm_reference.csv");
  auto ref = [&](const std::string& dataset, const std::string& family, const std::string& kind,
                 const std::string& name) {
    for (size_t r = 0; r < t.rows.size(); ++r) {
      if (t.rows[r][0] == dataset && t.rows[r][1] == family && t.rows[r][2] == kind && t.rows[r][3] == name) {
        return t.Number(r, "value");
      }
    }
    ADD_FAILURE() << "no reference " << dataset << " " << family << " " << kind << " " << name;
    return std::nan("");
  };
  const testing_util::Table beetle = testing_util::ReadFixture("beetle_bliss.csv");
  BinomialDataset beetles;
  beetles.factors = {{"dose", "log10 CS2", "log10 mg/l", 1.6907, 1.8839}};
  beetles.response = "killed";
  std::vector<SurrogateTrial> beetle_trials;
  for (size_t r = 0; r < beetle.rows.size(); ++r) {
    const double coded = beetles.factors[0].ToCoded(beetle.Number(r, "dose"));
    beetles.runs.push_back({{coded}, beetle.Number(r, "killed"), beetle.Number(r, "beetles"), static_cast<int>(r) + 1});
    beetle_trials.push_back({{coded}, 100.0 * beetle.Number(r, "killed") / beetle.Number(r, "beetles"),
                             static_cast<int>(beetle.Number(r, "beetles"))});
  }
  struct Case {
    std::string dataset;
    BinomialDataset data;
    std::vector<SurrogateTrial> trials;
    std::vector<std::pair<std::string, std::vector<double>>> points;
  };
  const std::vector<Case> cases = {
      {"seed", testing::SeedBinomialDataset(), SeedTrials(),
       {{"0;0;0", {0, 0, 0}}, {"1;-1;-1", {1, -1, -1}}, {"-0.5;0.5;0.25", {-0.5, 0.5, 0.25}}, {"1;1;1", {1, 1, 1}}}},
      {"beetle", beetles, beetle_trials, {{"-1", {-1}}, {"0", {0}}, {"0.3", {0.3}}, {"1", {1}}}}};
  int compared = 0;
  for (const Case& c : cases) {
    for (BinomialFamily family : {BinomialFamily::kBinomial, BinomialFamily::kQuasiBinomial}) {
      const std::string fam = BinomialFamilyName(family);
      StatusOr<Surrogate> s = Surrogate::FromBinomial(SeedFit(family, c.data).model, c.trials, NoResidual());
      ASSERT_TRUE(s.ok()) << s.status().ToString();
      EXPECT_EQ(s->hyperparameters().amplitude, 0.0);
      for (const auto& [key, x] : c.points) {
        const SurrogatePrediction p = s->Predict(x, 1, -1);
        const double rate = ref(c.dataset, fam, "pred_rate", key), mu = rate / 100.0;
        EXPECT_LT(Rel(rate, p.mean), kR) << c.dataset << " " << fam << " " << key;
        EXPECT_LT(Rel(100.0 * mu * (1 - mu) * ref(c.dataset, fam, "pred_se_eta", key), p.se), kR) << key;
        EXPECT_LT(Rel(ref(c.dataset, fam, "pred_ci_low", key), p.ci_low), kR) << c.dataset << " " << fam << " " << key;
        EXPECT_LT(Rel(ref(c.dataset, fam, "pred_ci_high", key), p.ci_high), kR) << c.dataset << " " << fam << " " << key;
        compared += 4;
      }
    }
  }
  EXPECT_EQ(compared, 64);
}

// The residual surface's Laplace mode: the trend's coefficients have a flat prior, so the mode solves the polynomial's
// score equations sum_i f_j(x_i) (s_i - n_i mu_i) = 0 for every term j, as the GLM's fit does (here with mu the
// surface's rate at each run, residual included); the residual is there (amplitude > 0: the log-normal prior has no
// mass at 0) and the fit is deterministic.
TEST(LogitSurrogateTest, LaplaceModeSolvesTheScoreEquationsWithAResidual) {
  for (BinomialFamily family : {BinomialFamily::kBinomial, BinomialFamily::kQuasiBinomial}) {
    const BinomialAnalysis fit = SeedFit(family);
    StatusOr<Surrogate> s = Surrogate::FromBinomial(fit.model, SeedTrials());
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    EXPECT_GT(s->hyperparameters().amplitude, 0.0);
    EXPECT_EQ(s->hyperparameters().length_scales.size(), 3u);
    double total = 0.0;
    std::vector<double> score(fit.model.terms.size(), 0.0);
    for (const SurrogateTrial& t : SeedTrials()) {
      const std::vector<double> row = ModelRow(fit.model.terms, t.coded);
      const double residual = t.attempts * (t.y - s->Mean(t.coded)) / 100.0;  // s_i - n_i mu_i
      for (size_t j = 0; j < row.size(); ++j) score[j] += row[j] * residual;
      total += t.attempts * t.y / 100.0;
    }
    for (size_t j = 0; j < score.size(); ++j) EXPECT_LT(std::fabs(score[j]) / total, kScore) << "term " << j;
    StatusOr<Surrogate> again = Surrogate::FromBinomial(fit.model, SeedTrials());
    ASSERT_TRUE(again.ok());
    for (const std::vector<double>& x : kPoints) {
      EXPECT_EQ(s->Predict(x).mean, again->Predict(x).mean);
      EXPECT_EQ(s->Predict(x).se, again->Predict(x).se);
      const SurrogatePrediction p = s->Predict(x);
      EXPECT_GT(p.ci_low, 0.0);
      EXPECT_LT(p.ci_high, 100.0);
    }
    std::printf("  %s: amplitude %.3f (logit), length scales %.3f %.3f %.3f; at the corner 1,-1,-1 %.2f %% CI "
                "%.2f..%.2f (GLM %.2f %% CI %.2f..%.2f)\n",
                BinomialFamilyName(family), s->hyperparameters().amplitude,
                s->hyperparameters().length_scales[0], s->hyperparameters().length_scales[1],
                s->hyperparameters().length_scales[2], s->Predict(kPoints[1]).mean, s->Predict(kPoints[1]).ci_low,
                s->Predict(kPoints[1]).ci_high, PredictRate(fit.model, kPoints[1]).rate,
                PredictRate(fit.model, kPoints[1]).ci_low, PredictRate(fit.model, kPoints[1]).ci_high);
  }
}

// A warm start at the surface's own hyperparameters (Recommendation::hyperparameters of the last call) finds the same
// MAP: its length scales and amplitude to within the rounds' stopping rule (logs moving < 1e-3 per round, a few rounds)
// and the same rates; the mode still solves the score equations. A warm start for other factors is refused.
TEST(LogitSurrogateTest, WarmStartAtItsOwnHyperparametersKeepsTheFit) {
  constexpr double kWarmLog = 1e-2;   // |log h_warm - log h_cold|: a few rounds of kHyperTolerance 1e-3
  constexpr double kWarmRate = 1e-3;  // relative rate at the check points, which such a change moves far less
  const BinomialAnalysis fit = SeedFit(BinomialFamily::kQuasiBinomial);
  StatusOr<Surrogate> cold = Surrogate::FromBinomial(fit.model, SeedTrials());
  ASSERT_TRUE(cold.ok()) << cold.status().ToString();
  SurrogateOptions options;
  options.warm_start = cold->hyperparameters();
  StatusOr<Surrogate> warm = Surrogate::FromBinomial(fit.model, SeedTrials(), options);
  ASSERT_TRUE(warm.ok()) << warm.status().ToString();
  for (size_t j = 0; j < 3; ++j) {
    EXPECT_LT(std::fabs(std::log(warm->hyperparameters().length_scales[j] / cold->hyperparameters().length_scales[j])),
              kWarmLog) << "length scale " << j;
  }
  EXPECT_LT(std::fabs(std::log(warm->hyperparameters().amplitude / cold->hyperparameters().amplitude)), kWarmLog);
  for (const std::vector<double>& x : kPoints) EXPECT_LT(Rel(warm->Mean(x), cold->Mean(x)), kWarmRate);
  double total = 0.0;
  std::vector<double> score(fit.model.terms.size(), 0.0);
  for (const SurrogateTrial& t : SeedTrials()) {
    const std::vector<double> row = ModelRow(fit.model.terms, t.coded);
    const double residual = t.attempts * (t.y - warm->Mean(t.coded)) / 100.0;
    for (size_t j = 0; j < row.size(); ++j) score[j] += row[j] * residual;
    total += t.attempts * t.y / 100.0;
  }
  for (size_t j = 0; j < score.size(); ++j) EXPECT_LT(std::fabs(score[j]) / total, kScore) << "term " << j;
  options.warm_start->length_scales.pop_back();
  StatusOr<Surrogate> bad = Surrogate::FromBinomial(fit.model, SeedTrials(), options);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
}

// Without the residual, the kriging believer: one more run of 300 attempts at x observed at the fitted rate. Refitting with that run (its
// successes 300 mu, a non-integer count the GLM takes) leaves beta where it was, and x'(X'WX)^-1 x anywhere is the
// believed one.
TEST(LogitSurrogateTest, BelieveIsTheRefitWithOneRunAtTheFittedRate) {
  const BinomialAnalysis fit = SeedFit(BinomialFamily::kBinomial);
  StatusOr<Surrogate> s = Surrogate::FromBinomial(fit.model, SeedTrials(), NoResidual());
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
// and SDs are MeanSd's, its covariances Covariance's with Sd² on the diagonal; and with Believe (a kriging update on
// the logit scale, computed apart) they obey the Gaussian update exactly: observing one run at b takes
// cov(a, b)² / (Var b + RunVariance(b)) from Var a, RunVariance(b) being dispersion scale² mu (1 - mu) / 300. With and
// without the residual process.
TEST(LogitSurrogateTest, CovariancesAreTheDeltaMethodsAndAgreeWithBelieve) {
  const BinomialAnalysis fit = SeedFit(BinomialFamily::kQuasiBinomial);
  for (bool residual : {false, true}) {
  SurrogateOptions options;
  options.residual = residual;
  StatusOr<Surrogate> s = Surrogate::FromBinomial(fit.model, SeedTrials(), options);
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
    EXPECT_LT(Rel(cov[a * m + a] - drop, sd_after * sd_after), kRefit) << a << " residual " << residual;
    EXPECT_LT(Rel(s->Mean(kPoints[a]), mean), kIdentity) << "the believer keeps the mean";
  }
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

// Suggest and Recommend with StudyState::binomial: the recommendation is the surface's rate maximum over the cube (no
// setting of a 0.1 grid predicts more), predicted with the surface's own link-scale CI; every suggestion is predicted
// by the logit surface, inside 0..100. (Before the residual process this was the GLM's OptimizeRate and PredictRate.)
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
  StatusOr<Surrogate> surface = Surrogate::FromBinomial(fit.model, SeedTrials());
  ASSERT_TRUE(surface.ok());
  const SurrogatePrediction at = surface->Predict(rec.coded, 1, -1);
  EXPECT_LT(Rel(at.mean, rec.predicted), kIdentity);
  EXPECT_LT(Rel(at.ci_low, rec.ci_low), kIdentity);
  EXPECT_LT(Rel(at.ci_high, rec.ci_high), kIdentity);
  double grid_max = 0.0;
  for (double a = -1; a <= 1.0001; a += 0.1)
    for (double b = -1; b <= 1.0001; b += 0.1)
      for (double c = -1; c <= 1.0001; c += 0.1) grid_max = std::max(grid_max, surface->ExpectedMean({a, b, c}));
  // The maximiser of the expected rate finds at least the grid's best.
  EXPECT_GE(surface->ExpectedMean(rec.coded), grid_max - 1e-6);
  EXPECT_EQ(rec.rule, "rate_posterior_mean");
  // The surface's own hyperparameters, a warm start for the next call (identity: the same deterministic fit).
  ASSERT_TRUE(rec.hyperparameters.has_value());
  EXPECT_EQ(rec.hyperparameters->length_scales, surface->hyperparameters().length_scales);
  EXPECT_EQ(rec.hyperparameters->amplitude, surface->hyperparameters().amplitude);
  EXPECT_EQ(rec.hyperparameters->noise, std::sqrt(fit.model.dispersion));
  StatusOr<Recommendation> alone = Recommend(state);
  ASSERT_TRUE(alone.ok());
  EXPECT_EQ(alone->coded, rec.coded);
  EXPECT_EQ(alone->predicted, rec.predicted);
  ASSERT_FALSE(result->suggestions.empty());
  for (const Suggestion& g : result->suggestions) {
    EXPECT_LT(Rel(surface->Mean(g.coded), g.predicted), kIdentity) << SuggestionReasonName(g.reason);
    EXPECT_GT(g.ci_low, 0.0);
    EXPECT_LT(g.ci_high, 100.0);
    EXPECT_LE(g.ci_low, g.predicted);
    EXPECT_GE(g.ci_high, g.predicted);
  }
  std::printf("  logit recommendation %.4f %.4f %.4f: %.3f %% CI %.3f..%.3f; %zu suggestions, first %s\n",
              rec.coded[0], rec.coded[1], rec.coded[2], rec.predicted, rec.ci_low, rec.ci_high,
              result->suggestions.size(), SuggestionReasonName(result->suggestions[0].reason));
}

// ExpectedMean on the logit surface is the rate's posterior mean E[100 logistic(eta)], eta ~ N(eta_hat, sd²) the
// latent posterior: checked against the integral by the trapezoid rule over +-8 SD (2001 nodes) at the seed's
// settings and unvisited corners, within MacKay's probit approximation's error (0.02 of the scale at most, far less
// for the SDs here), and below the rate at the latent mean wherever that is above 50 %.
TEST(LogitSurrogate, ExpectedMeanIsTheRatesPosteriorMean) {
  const BinomialAnalysis fit = SeedFit(BinomialFamily::kQuasiBinomial);
  StatusOr<Surrogate> surface = Surrogate::FromBinomial(fit.model, SeedTrials());
  ASSERT_TRUE(surface.ok());
  const std::vector<std::vector<double>> points = {{0, 0, 0}, {1, 0, 1}, {1, -1, -1}, {-1, 1, 1}, {1, 1, -1}};
  for (const std::vector<double>& x : points) {
    double rate = 0.0, sd = 0.0;
    surface->MeanSd(x, &rate, &sd);
    const double mu = rate / 100.0, eta = std::log(mu / (1.0 - mu)), sd_eta = sd / (100.0 * mu * (1.0 - mu));
    constexpr int kNodes = 2001;
    constexpr double kPi = 3.14159265358979323846;
    double integral = 0.0;
    for (int i = 0; i < kNodes; ++i) {
      const double z = -8.0 + 16.0 * i / (kNodes - 1);
      const double w = (i == 0 || i == kNodes - 1 ? 0.5 : 1.0) * 16.0 / (kNodes - 1);
      integral += w * std::exp(-0.5 * z * z) / std::sqrt(2.0 * kPi) * 100.0 / (1.0 + std::exp(-(eta + sd_eta * z)));
    }
    EXPECT_NEAR(surface->ExpectedMean(x), integral, 2.0) << x[0] << " " << x[1] << " " << x[2];
    if (mu > 0.5) {
      EXPECT_LT(surface->ExpectedMean(x), rate);
    }
  }
}

}  // namespace
}  // namespace fieldtune
