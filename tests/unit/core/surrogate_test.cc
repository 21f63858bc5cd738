// Tests of core/surrogate: the universal-kriging identity (no residual process = the least-squares fit with its SE,
// CI and PI, checked against core's own Analyze/Predict on the seed study tests/data/tea_bbd_midpoint.csv), the
// binomial noise by hand, pure error pooling, determinism and bad input.
#include "core/surrogate.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/analysis.h"
#include "tests/unit/core/analysis_test_util.h"
#include "tests/unit/core/seed_bbd_fixture.h"

namespace fieldtune {
namespace {

// The identity is exact algebra; the two computations differ only in rounding (and the 1e-10 relative jitter).
constexpr double kIdentityTolerance = 1e-6;
constexpr double kExactTolerance = 1e-12;

Analysis SeedAnalysis() {
  Dataset d = testing_util::MakeDataset(testing_util::ReadFixture("tea_bbd_midpoint.csv"), testing::SeedFactors(),
                                        {"omega", "theta", "lM"}, "success");
  AnalysisOptions options;
  StatusOr<Analysis> a = Analyze(d, options);
  EXPECT_TRUE(a.ok()) << a.status().ToString();
  return a.ok() ? *a : Analysis{};
}

std::vector<SurrogateTrial> SeedTrials() {
  Dataset d = testing_util::MakeDataset(testing_util::ReadFixture("tea_bbd_midpoint.csv"), testing::SeedFactors(),
                                        {"omega", "theta", "lM"}, "success");
  std::vector<SurrogateTrial> trials;
  for (const Observation& o : d.runs) trials.push_back({o.coded, o.y, 0});
  return trials;
}

// Design points, the unvisited corner the seed's quadratic peaks at, octant centres and off-grid points.
std::vector<std::vector<double>> ProbePoints() {
  return {{0, 0, 0},     {1, -1, 0},     {1, -1, -1},    {-1, 1, 1},     {0.5, 0.5, 0.5},
          {-0.5, 0.5, -0.5}, {0.3, -0.7, 0.1}, {0.9, 0.2, -0.4}, {-1, -1, -1}};
}

void ExpectSameAsLeastSquares(const Surrogate& s, const FittedModel& fitted) {
  for (const auto& x : ProbePoints()) {
    for (int m : {1, 3}) {
      const Prediction ls = Predict(fitted, x, m, 0.95);
      const SurrogatePrediction gp = s.Predict(x, m, 0);
      std::printf("(%.1f,%.1f,%.1f) m=%d LS %.6f se %.6f pi %.6f..%.6f | GP %.6f se %.6f pi %.6f..%.6f\n", x[0], x[1],
                  x[2], m, ls.mean, ls.se_mean, ls.pi_low, ls.pi_high, gp.mean, gp.se, gp.pi_low, gp.pi_high);
      EXPECT_NEAR(gp.mean, ls.mean, kIdentityTolerance);
      EXPECT_NEAR(gp.se, ls.se_mean, kIdentityTolerance);
      EXPECT_NEAR(gp.ci_low, ls.ci_low, kIdentityTolerance);
      EXPECT_NEAR(gp.ci_high, ls.ci_high, kIdentityTolerance);
      EXPECT_NEAR(gp.se_pred, ls.se_pred, kIdentityTolerance);
      EXPECT_NEAR(gp.pi_low, ls.pi_low, kIdentityTolerance);
      EXPECT_NEAR(gp.pi_high, ls.pi_high, kIdentityTolerance);
      EXPECT_NEAR(gp.leverage, ls.leverage, kIdentityTolerance);
    }
  }
}

TEST(Surrogate, WithoutResidualItIsTheLeastSquaresFitAndItsIntervals) {
  const Analysis a = SeedAnalysis();
  ASSERT_FALSE(a.fitted.empty());
  SurrogateOptions options;
  options.residual = false;
  StatusOr<Surrogate> s = Surrogate::Fit(a.fitted.terms, SeedTrials(), options);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->hyperparameters().amplitude, 0.0);
  EXPECT_EQ(s->noise_df(), a.fitted.df_residual);
  // The seed's residual mean square 357.55 / 7 = 51.08 (the paper's ANOVA) is the noise without a residual process.
  EXPECT_NEAR(s->hyperparameters().noise * s->hyperparameters().noise, a.fitted.sigma2, kIdentityTolerance);
  ExpectSameAsLeastSquares(*s, a.fitted);
}

TEST(Surrogate, AmplitudeZeroWithTheResidualNoiseIsTheLeastSquaresFit) {
  // The same identity through WithHyperparameters: any length scales, amplitude 0, noise = the residual SD.
  const Analysis a = SeedAnalysis();
  SurrogateHyperparameters h{{0.3, 1.0, 2.0}, 0.0, std::sqrt(a.fitted.sigma2)};
  SurrogateOptions options;
  options.residual = false;  // quantiles on the residual df
  StatusOr<Surrogate> s = Surrogate::WithHyperparameters(a.fitted.terms, SeedTrials(), h, options);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ExpectSameAsLeastSquares(*s, a.fitted);
}

TEST(BinomialVariance, ByHandForThreeTrials) {
  // scale² p(1-p)/a with p = (successes + 1/2) / (attempts + 1), percent (scale 100):
  // 88/100: p = 88.5/101, var = 1e4 * 88.5 * 12.5 / 101² / 100 = 110625 / 10201.
  EXPECT_NEAR(BinomialVariance(88.0, 100, 100.0), 110625.0 / 10201.0, kExactTolerance);
  // 3/20 = 15 %: p = 3.5/21, var = 1e4 * 3.5 * 17.5 / 21² / 20 = 612500 / 8820... = 1e4 * 61.25 / 441 / 20.
  EXPECT_NEAR(BinomialVariance(15.0, 20, 100.0), 1e4 * 61.25 / 441.0 / 20.0, kExactTolerance);
  // 0/50: p = 0.5/51, var = 1e4 * 0.5 * 50.5 / 51² / 50.
  EXPECT_NEAR(BinomialVariance(0.0, 50, 100.0), 1e4 * 0.5 * 50.5 / 2601.0 / 50.0, kExactTolerance);
  EXPECT_EQ(BinomialVariance(42.0, 0, 100.0), 0.0) << "a measured value has no binomial part";
}

TEST(Surrogate, BinomialNoiseWeightsTheTrials) {
  // Intercept-only trend, amplitude 0, no run-to-run noise: the posterior mean is the inverse-variance weighted mean
  // of the three trials and its variance 1 / sum(1 / b_i), with b_i the hand-computed binomial variances above.
  const std::vector<SurrogateTrial> trials = {{{-1.0}, 88.0, 100}, {{0.0}, 15.0, 20}, {{1.0}, 0.0, 50}};
  const double b[] = {110625.0 / 10201.0, 1e4 * 61.25 / 441.0 / 20.0, 1e4 * 0.5 * 50.5 / 2601.0 / 50.0};
  const double y[] = {88.0, 15.0, 0.0};
  double sw = 0.0, swy = 0.0;
  for (int i = 0; i < 3; ++i) {
    sw += 1.0 / b[i];
    swy += y[i] / b[i];
  }
  StatusOr<Surrogate> s = Surrogate::WithHyperparameters({Term{{0}}}, trials, {{1.0}, 0.0, 0.0});
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const SurrogatePrediction p = s->Predict({0.5}, 1, 0);
  constexpr double kJitterTolerance = 1e-6;  // the covariance's 1e-10 relative jitter
  EXPECT_NEAR(p.mean, swy / sw, kJitterTolerance);
  EXPECT_NEAR(p.se * p.se, 1.0 / sw, kJitterTolerance);
}

TEST(PooledPureError, PoolsReplicatedSettingsOnly) {
  // Seed centre runs 45, 35, 38, 37, 49: SS = 140.8 on 4 df (the paper's pure error 140.80).
  const PureError pe = PooledPureError(SeedTrials(), 100.0);
  EXPECT_EQ(pe.df, 4);
  EXPECT_NEAR(pe.ss, 140.8, 1e-9);
}

TEST(Surrogate, MapFitIsDeterministicAndKeepsAResidual) {
  const Analysis a = SeedAnalysis();
  StatusOr<Surrogate> s1 = Surrogate::Fit(a.fitted.terms, SeedTrials());
  StatusOr<Surrogate> s2 = Surrogate::Fit(a.fitted.terms, SeedTrials());
  ASSERT_TRUE(s1.ok() && s2.ok()) << s1.status().ToString();
  const SurrogateHyperparameters& h = s1->hyperparameters();
  std::printf("MAP: l = %.4f %.4f %.4f, amplitude %.4f, noise %.4f, log posterior %.4f, spacing %.4f\n",
              h.length_scales[0], h.length_scales[1], h.length_scales[2], h.amplitude, h.noise, s1->log_posterior(),
              s1->design_spacing());
  EXPECT_EQ(h.length_scales, s2->hyperparameters().length_scales);
  EXPECT_EQ(h.amplitude, s2->hyperparameters().amplitude);
  for (const auto& x : ProbePoints()) EXPECT_EQ(s1->Predict(x).mean, s2->Predict(x).mean);
  // With replicates (4 pure-error df) the noise is the pure error: 140.8 / 4 = 35.2.
  EXPECT_NEAR(h.noise * h.noise, 35.2, 1e-9);
  EXPECT_EQ(s1->noise_df(), 4);
  // The log-normal prior has no mass at 0: the residual process survives 17 runs.
  EXPECT_GT(h.amplitude, 0.0);
  // A warm start at the optimum ends at the same optimum (to the search's tolerance).
  SurrogateOptions warm;
  warm.warm_start = h;
  StatusOr<Surrogate> s3 = Surrogate::Fit(a.fitted.terms, SeedTrials(), warm);
  ASSERT_TRUE(s3.ok());
  EXPECT_NEAR(s3->log_posterior(), s1->log_posterior(), 1e-6);
}

// The MAP fit ends at a maximum of its own objective: nudging any hyperparameter by 2 % either way (in its log) lowers
// the log posterior. A wrong analytic gradient would stop L-BFGS elsewhere. Checked with the noise fixed by the pure
// error (the seed's 5 centre runs) and with the noise fitted too (one centre run only: no replicates).
void ExpectLocalMaximum(const std::vector<Term>& terms, const std::vector<SurrogateTrial>& trials) {
  StatusOr<Surrogate> s = Surrogate::Fit(terms, trials);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const SurrogateHyperparameters h = s->hyperparameters();
  StatusOr<double> at = SurrogateLogPosterior(terms, trials, h);
  ASSERT_TRUE(at.ok());
  EXPECT_NEAR(*at, s->log_posterior(), 1e-9) << "the objective the search reports is the one evaluated here";
  constexpr double kNudge = 0.02;
  // The search stops when the logs move less than 1e-4; the objective's curvature makes that a change of order 1e-8.
  constexpr double kStopSlack = 1e-6;
  const int dims = static_cast<int>(h.length_scales.size()) + 2;
  for (int d = 0; d < dims; ++d) {
    for (double sign : {-1.0, 1.0}) {
      SurrogateHyperparameters g = h;
      const double f = std::exp(sign * kNudge);
      if (d < static_cast<int>(h.length_scales.size())) {
        g.length_scales[d] *= f;
      } else if (d == dims - 2) {
        g.amplitude *= f;
      } else {
        g.noise *= f;
      }
      StatusOr<double> v = SurrogateLogPosterior(terms, trials, g);
      ASSERT_TRUE(v.ok());
      EXPECT_LE(*v, *at + kStopSlack) << "hyperparameter " << d << " nudged by " << sign * kNudge;
    }
  }
}

TEST(Surrogate, MapIsALocalMaximumOfTheLogPosterior) {
  const Analysis a = SeedAnalysis();
  ExpectLocalMaximum(a.fitted.terms, SeedTrials());
  const std::vector<SurrogateTrial> all = SeedTrials();
  const std::vector<SurrogateTrial> one_centre(all.begin(), all.begin() + 13);
  ExpectLocalMaximum(a.fitted.terms, one_centre);
}

TEST(Surrogate, BelieverKeepsTheMeanAndShrinksTheUncertainty) {
  const Analysis a = SeedAnalysis();
  StatusOr<Surrogate> s = Surrogate::Fit(a.fitted.terms, SeedTrials());
  ASSERT_TRUE(s.ok());
  const std::vector<double> corner = {1, -1, -1};
  const Surrogate b = s->Believe(corner);
  for (const auto& x : ProbePoints()) EXPECT_NEAR(b.Mean(x), s->Mean(x), 1e-7);
  EXPECT_LT(b.Predict(corner).se, 0.8 * s->Predict(corner).se);
  // Sd is the MAP's posterior SD: Predict's SE of the same surrogate with its hyperparameters fixed (no uncertainty
  // in them to take in).
  StatusOr<Surrogate> fixed = Surrogate::WithHyperparameters(a.fitted.terms, SeedTrials(), s->hyperparameters());
  ASSERT_TRUE(fixed.ok());
  const std::vector<double> sd = s->Sd(ProbePoints());
  for (size_t i = 0; i < sd.size(); ++i) EXPECT_NEAR(sd[i], fixed->Predict(ProbePoints()[i]).se, 1e-9);
}

// Predict's SE takes in the hyperparameters' uncertainty (core/surrogate.h): never below the MAP's SD, the same
// mean, and at the seed's unvisited corner, where the length scales decide how much the residual can do, wider.
TEST(Surrogate, HyperparameterUncertaintyOnlyWidensTheIntervals) {
  const Analysis a = SeedAnalysis();
  StatusOr<Surrogate> s = Surrogate::Fit(a.fitted.terms, SeedTrials());
  ASSERT_TRUE(s.ok());
  StatusOr<Surrogate> fixed = Surrogate::WithHyperparameters(a.fitted.terms, SeedTrials(), s->hyperparameters());
  ASSERT_TRUE(fixed.ok());
  for (const auto& x : ProbePoints()) {
    const SurrogatePrediction marginal = s->Predict(x), map = fixed->Predict(x);
    EXPECT_NEAR(marginal.mean, map.mean, 1e-9);
    EXPECT_GE(marginal.se, map.se - 1e-12);
    EXPECT_GE(marginal.se_pred, map.se_pred - 1e-12);
    EXPECT_NEAR(marginal.ci_high - marginal.mean, s->quantile() * marginal.se, 1e-9);
  }
  const std::vector<double> corner = {1, -1, -1};
  EXPECT_GT(s->Predict(corner).se, 1.05 * fixed->Predict(corner).se);
}

// Covariance(x, x)'s diagonal is Sd()², and Covariance(a, b) is its block; the off-diagonal is checked by Gaussian
// conditioning: after one more run at b (the believer: noise RunVariance(b)), var(a) drops by cov(a, b)² / (var(b) +
// noise(b)).
TEST(Surrogate, CovarianceIsTheOneTheBelieverConditionsOn) {
  const Analysis a = SeedAnalysis();
  StatusOr<Surrogate> s = Surrogate::Fit(a.fitted.terms, SeedTrials());
  ASSERT_TRUE(s.ok());
  const std::vector<std::vector<double>> points = ProbePoints();
  const size_t m = points.size();
  const std::vector<double> cov = s->Covariance(points, points);
  ASSERT_EQ(cov.size(), m * m);
  const std::vector<double> sd = s->Sd(points);
  const std::vector<std::vector<double>> some = {points[1], points[4]};
  const std::vector<double> block = s->Covariance(some, points);  // rows 1 and 4 of the full matrix
  for (size_t i = 0; i < m; ++i) {
    EXPECT_NEAR(cov[i * m + i], sd[i] * sd[i], 1e-9 * (1.0 + sd[i] * sd[i]));
    for (size_t j = 0; j < m; ++j) EXPECT_NEAR(cov[i * m + j], cov[j * m + i], 1e-9 * (1.0 + cov[i * m + i]));
    EXPECT_NEAR(block[i], cov[1 * m + i], 1e-12 * (1.0 + cov[i * m + i]));
    EXPECT_NEAR(block[m + i], cov[4 * m + i], 1e-12 * (1.0 + cov[i * m + i]));
  }
  // Measured values (no attempts): a new run's noise is the fitted noise alone.
  EXPECT_NEAR(s->RunVariance(points[0]), s->hyperparameters().noise * s->hyperparameters().noise, kExactTolerance);
  for (size_t b : {size_t{2}, size_t{6}}) {
    const Surrogate believed = s->Believe(points[b]);
    const std::vector<double> after = believed.Sd(points);
    for (size_t i = 0; i < m; ++i) {
      const double expected =
          cov[i * m + i] - cov[i * m + b] * cov[i * m + b] / (cov[b * m + b] + s->RunVariance(points[b]));
      // Rounding of two Cholesky factorisations and the 1e-10 relative jitter: far below 1e-6 of the variance.
      EXPECT_NEAR(after[i] * after[i], expected, 1e-6 * cov[i * m + i]) << "point " << i << " after a run at " << b;
    }
  }
}

TEST(Surrogate, SetPosteriorIsSdAndCovarianceOnTheSameSettings) {
  // OnSet shares one cross-covariance among the queries: the same numbers as Sd and Covariance (the same sums, in a
  // different grouping: equal to rounding).
  const Analysis a = SeedAnalysis();
  StatusOr<Surrogate> s = Surrogate::Fit(a.fitted.terms, SeedTrials());
  ASSERT_TRUE(s.ok());
  const std::vector<std::vector<double>> points = ProbePoints();
  std::vector<double> means;
  const std::vector<double> sd = s->Sd(points, &means);
  const SetPosterior set = s->OnSet(points);
  ASSERT_EQ(set.sd().size(), points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_NEAR(set.mean()[i], means[i], 1e-12 * (1.0 + std::abs(means[i])));
    EXPECT_NEAR(set.sd()[i], sd[i], 1e-12 * (1.0 + sd[i]));
    EXPECT_NEAR(s->RunVarianceAtMean(set.mean()[i]), s->RunVariance(points[i]), 1e-12);
  }
  const std::vector<size_t> rows = {4, 1}, cols = {0, 2, 4, 6};
  std::vector<std::vector<double>> row_points, col_points;
  for (size_t r : rows) row_points.push_back(points[r]);
  for (size_t c : cols) col_points.push_back(points[c]);
  const std::vector<double> expected = s->Covariance(row_points, col_points);
  const std::vector<double> got = set.Covariance(rows, cols);
  ASSERT_EQ(got.size(), expected.size());
  for (size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], expected[i], 1e-12 * (1.0 + std::abs(expected[i])));
}

TEST(Surrogate, RejectsBadInput) {
  const Analysis a = SeedAnalysis();
  std::vector<SurrogateTrial> trials = SeedTrials();
  SurrogateOptions bad;
  bad.confidence = 1.0;
  EXPECT_EQ(Surrogate::Fit(a.fitted.terms, trials, bad).status().code(), StatusCode::kInvalidArgument);
  bad = {};
  bad.proportion_scale = 0.0;
  EXPECT_EQ(Surrogate::Fit(a.fitted.terms, trials, bad).status().code(), StatusCode::kInvalidArgument);
  bad = {};
  bad.warm_start = SurrogateHyperparameters{{1.0}, 1.0, 1.0};
  EXPECT_EQ(Surrogate::Fit(a.fitted.terms, trials, bad).status().code(), StatusCode::kInvalidArgument);
  std::vector<SurrogateTrial> nan = trials;
  nan[3].y = std::nan("");
  EXPECT_EQ(Surrogate::Fit(a.fitted.terms, nan).status().code(), StatusCode::kInvalidArgument);
  std::vector<SurrogateTrial> wrong = trials;
  wrong[2].coded = {0.0, 0.0};
  EXPECT_EQ(Surrogate::Fit(a.fitted.terms, wrong).status().code(), StatusCode::kInvalidArgument);
  std::vector<SurrogateTrial> negative = trials;
  negative[0].attempts = -1;
  EXPECT_EQ(Surrogate::Fit(a.fitted.terms, negative).status().code(), StatusCode::kInvalidArgument);
  std::vector<SurrogateTrial> few(trials.begin(), trials.begin() + 10);
  EXPECT_EQ(Surrogate::Fit(a.fitted.terms, few).status().code(), StatusCode::kInvalidArgument)
      << "10 trials leave no residual df for 10 terms";
  EXPECT_EQ(Surrogate::WithHyperparameters(a.fitted.terms, trials, {{1, 1, 1}, -1.0, 1.0}).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fieldtune
