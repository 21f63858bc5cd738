// FitBinomialGlm() beyond the R reference values: separation and boundary fits (warned, finite), refused input
// (0 attempts, successes outside 0..attempts, bad options), rate intervals inside 0..100 %, the optimum against a
// grid search, contribution rates from the LR statistics, and aliased terms.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/binomial_glm.h"
#include "tests/unit/core/seed_binomial_fixture.h"

namespace fieldtune {
namespace {

constexpr double kIdentity = 1e-9;          // exact identities, up to the fit's convergence
constexpr double kGridSlack = 1e-9;         // the optimiser's rate may not be below any grid point's by more

BinomialDataset SeedDataset() { return testing::SeedBinomialDataset(); }

BinomialDataset OneFactor(const std::vector<std::pair<double, double>>& x_successes, double attempts) {
  BinomialDataset d;
  d.factors = {{"x", "", "", -1, 1}};
  d.response = "rate";
  int run = 0;
  for (const auto& [x, s] : x_successes) d.runs.push_back({{x}, s, attempts, ++run});
  return d;
}

bool HasWarning(const BinomialAnalysis& a, const std::string& word) {
  return std::any_of(a.warnings.begin(), a.warnings.end(),
                     [&](const std::string& w) { return w.find(word) != std::string::npos; });
}

void ExpectFinite(const BinomialAnalysis& a) {
  for (const GlmCoefficient& c : a.coefficients) {
    EXPECT_TRUE(std::isfinite(c.estimate)) << c.term;
    EXPECT_TRUE(std::isfinite(c.std_error)) << c.term;
  }
  EXPECT_TRUE(std::isfinite(a.fit.deviance));
  for (const DevianceTest& t : a.deviance_table) EXPECT_TRUE(std::isfinite(t.lr_chisq)) << t.term;
}

void ExpectInsideRates(const RatePrediction& p, const std::string& where) {
  EXPECT_GE(p.ci_low, 0.0) << where;
  EXPECT_LE(p.ci_high, 100.0) << where;
  EXPECT_LE(p.ci_low, p.rate) << where;
  EXPECT_GE(p.ci_high, p.rate) << where;
}

// Complete separation: no successes below x = 0, all above. The MLE is at infinity; the fit must say so, name the
// runs and stay finite with intervals inside 0..100 %.
TEST(BinomialGlmTest, CompleteSeparationIsWarnedWithFiniteOutput) {
  const BinomialDataset d = OneFactor({{-1, 0}, {-0.5, 0}, {0.5, 50}, {1, 50}}, 50);
  BinomialGlmOptions options;
  options.family = BinomialFamily::kBinomial;
  options.model.order = ModelOrder::kLinear;
  StatusOr<BinomialAnalysis> a = FitBinomialGlm(d, options);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_TRUE(a->separation.detected);
  EXPECT_EQ(a->separation.runs, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_NE(std::find(a->separation.terms.begin(), a->separation.terms.end(), "A"), a->separation.terms.end())
      << "the slope diverges";
  EXPECT_TRUE(HasWarning(*a, "separation")) << "a clear warning";
  ExpectFinite(*a);
  // Its deviance tends to 0 (a perfect fit at infinity).
  EXPECT_LT(a->fit.deviance, 1e-6);
  for (double x : {-1.0, -0.25, 0.0, 0.25, 1.0, 3.0}) {
    ExpectInsideRates(PredictRate(a->model, {x}), "x " + std::to_string(x));
  }
}

// Quasi-complete separation (a boundary fit): the saturated quadratic on three settings, one of them with no
// successes. The other settings' fitted rates are still their pooled rates (the saturated fit's identity).
TEST(BinomialGlmTest, BoundaryRunIsReportedAndTheRestFitsExactly) {
  const BinomialDataset d = OneFactor({{-1, 0}, {-1, 0}, {0, 30}, {0, 35}, {1, 60}, {1, 55}}, 100);
  for (BinomialFamily family : {BinomialFamily::kBinomial, BinomialFamily::kQuasiBinomial}) {
    BinomialGlmOptions options;
    options.family = family;
    options.model.order = ModelOrder::kQuadratic;
    StatusOr<BinomialAnalysis> a = FitBinomialGlm(d, options);
    ASSERT_TRUE(a.ok()) << a.status().ToString();
    EXPECT_TRUE(a->separation.detected);
    EXPECT_EQ(a->separation.runs, (std::vector<int>{1, 2}));
    EXPECT_TRUE(HasWarning(*a, "run(s) 1, 2"));
    ExpectFinite(*a);
    EXPECT_NEAR(a->runs[2].fitted, 32.5, kIdentity * 100);
    EXPECT_NEAR(a->runs[4].fitted, 57.5, kIdentity * 100);
    EXPECT_LT(a->runs[0].fitted, 1e-3);
    ASSERT_TRUE(a->optimum.available);
    ExpectInsideRates(a->optimum.prediction, "optimum");
    for (double x = -1.5; x <= 1.5; x += 0.25) ExpectInsideRates(PredictRate(a->model, {x}), "x " + std::to_string(x));
  }
}

TEST(BinomialGlmTest, SeedFitHasNoSeparation) {
  StatusOr<BinomialAnalysis> a = FitBinomialGlm(SeedDataset(), BinomialGlmOptions());
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_FALSE(a->separation.detected);
  EXPECT_TRUE(a->separation.terms.empty());
  EXPECT_FALSE(HasWarning(*a, "separation"));
}

TEST(BinomialGlmTest, ZeroAttemptsIsInvalidArgument) {
  BinomialDataset d = SeedDataset();
  d.runs[4].attempts = 0;
  d.runs[4].successes = 0;
  StatusOr<BinomialAnalysis> a = FitBinomialGlm(d, BinomialGlmOptions());
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(a.status().message().find("run 5"), std::string::npos) << a.status().message();
  EXPECT_NE(a.status().message().find("attempts"), std::string::npos) << a.status().message();
}

TEST(BinomialGlmTest, BadCountsAndOptionsAreInvalidArgument) {
  BinomialDataset more = SeedDataset();
  more.runs[0].successes = 301;
  EXPECT_EQ(FitBinomialGlm(more, BinomialGlmOptions()).status().code(), StatusCode::kInvalidArgument);
  BinomialDataset negative = SeedDataset();
  negative.runs[0].successes = -1;
  EXPECT_EQ(FitBinomialGlm(negative, BinomialGlmOptions()).status().code(), StatusCode::kInvalidArgument);
  BinomialDataset nan = SeedDataset();
  nan.runs[0].attempts = NAN;
  EXPECT_EQ(FitBinomialGlm(nan, BinomialGlmOptions()).status().code(), StatusCode::kInvalidArgument);
  BinomialDataset few = SeedDataset();
  few.runs.resize(9);  // 10 terms
  EXPECT_EQ(FitBinomialGlm(few, BinomialGlmOptions()).status().code(), StatusCode::kInvalidArgument);

  const std::vector<Factor> factors = SeedDataset().factors;
  BinomialGlmOptions o;
  EXPECT_TRUE(o.Validate(factors).ok());
  o.confidence = 1.0;
  EXPECT_NE(o.Validate(factors).message().find("confidence"), std::string::npos);
  o = BinomialGlmOptions();
  o.max_iterations = 0;
  EXPECT_NE(o.Validate(factors).message().find("max_iterations"), std::string::npos);
  o = BinomialGlmOptions();
  o.tolerance = 0;
  EXPECT_NE(o.Validate(factors).message().find("tolerance"), std::string::npos);
  o = BinomialGlmOptions();
  o.optimize.max_solutions = 0;
  EXPECT_NE(o.Validate(factors).message().find("max_solutions"), std::string::npos);
  EXPECT_EQ(FitBinomialGlm(SeedDataset(), o).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseBinomialFamily("poisson").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(*ParseBinomialFamily("binomial"), BinomialFamily::kBinomial);
}

// The seed study's OLS optimum has a PI up to 114.7 %; the binomial intervals cannot leave 0..100 %, anywhere, even
// far outside the design.
TEST(BinomialGlmTest, RateIntervalsStayInsideZeroToHundred) {
  for (BinomialFamily family : {BinomialFamily::kBinomial, BinomialFamily::kQuasiBinomial}) {
    BinomialGlmOptions options;
    options.family = family;
    StatusOr<BinomialAnalysis> a = FitBinomialGlm(SeedDataset(), options);
    ASSERT_TRUE(a.ok()) << a.status().ToString();
    for (double x = -3; x <= 3; x += 0.5)
      for (double y = -3; y <= 3; y += 0.5)
        for (double z = -3; z <= 3; z += 0.5) {
          ExpectInsideRates(PredictRate(a->model, {x, y, z}, 0.99), "at " + std::to_string(x) + "," +
                                                                        std::to_string(y) + "," + std::to_string(z));
        }
    ASSERT_TRUE(a->optimum.available);
    ExpectInsideRates(a->optimum.prediction, "optimum");
  }
}

// The optimum found through core/optimize.h is the maximum of the predicted rate: no point of a fine grid over the
// cube predicts more, and the grid's best is next to it.
TEST(BinomialGlmTest, OptimumIsTheMaximumOfThePredictedRate) {
  StatusOr<BinomialAnalysis> a = FitBinomialGlm(SeedDataset(), BinomialGlmOptions());
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_TRUE(a->optimum.available);
  const double best = a->optimum.prediction.rate;
  double grid_best = 0;
  const int steps = 40;
  for (int i = 0; i <= steps; ++i)
    for (int j = 0; j <= steps; ++j)
      for (int l = 0; l <= steps; ++l) {
        const std::vector<double> x = {-1 + 2.0 * i / steps, -1 + 2.0 * j / steps, -1 + 2.0 * l / steps};
        grid_best = std::max(grid_best, PredictRate(a->model, x).rate);
      }
  EXPECT_GE(best, grid_best - kGridSlack);
  EXPECT_LT(best - grid_best, 0.5) << "a 0.05-coded grid gets within half a point of the maximum";
  EXPECT_EQ(a->optimum.actual.size(), 3u);
  EXPECT_NEAR(a->optimum.actual[0], a->model.factors[0].ToNatural(a->optimum.coded[0]), kIdentity);
  // Minimising finds a rate no larger than any grid point's too.
  BinomialGlmOptions low;
  low.maximize = false;
  StatusOr<BinomialAnalysis> b = FitBinomialGlm(SeedDataset(), low);
  ASSERT_TRUE(b.ok());
  EXPECT_LT(b->optimum.prediction.rate, best);
}

// K_j = delta_j + 1/2 sum delta_ij + delta_jj with delta = 1 - 1/LR (LR >= 1, else 0), from the deviance table.
TEST(BinomialGlmTest, ContributionRatesUseTheLikelihoodRatioStatistics) {
  StatusOr<BinomialAnalysis> a = FitBinomialGlm(SeedDataset(), BinomialGlmOptions());
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  auto delta = [&](const std::string& term) {
    for (const DevianceTest& t : a->deviance_table)
      if (t.term == term) return t.lr_chisq >= 1 ? 1 - 1 / t.lr_chisq : 0.0;
    ADD_FAILURE() << "no deviance row " << term;
    return 0.0;
  };
  const double k_a = delta("A") + 0.5 * (delta("AB") + delta("AC")) + delta("A^2");
  const double k_b = delta("B") + 0.5 * (delta("AB") + delta("BC")) + delta("B^2");
  const double k_c = delta("C") + 0.5 * (delta("AC") + delta("BC")) + delta("C^2");
  ASSERT_EQ(a->contribution.size(), 3u);
  EXPECT_NEAR(a->contribution[0].k, k_a, kIdentity);
  EXPECT_NEAR(a->contribution[1].k, k_b, kIdentity);
  EXPECT_NEAR(a->contribution[2].k, k_c, kIdentity);
}

// Runs only at x = +-1: A^2 is the intercept column again. It is named as aliased and the fit is the linear one.
TEST(BinomialGlmTest, AliasedTermIsNamedAndTheFitIsTheReducedOne) {
  const BinomialDataset d = OneFactor({{-1, 20}, {-1, 25}, {1, 60}, {1, 70}}, 100);
  BinomialGlmOptions quadratic;
  quadratic.model.order = ModelOrder::kQuadratic;
  BinomialGlmOptions linear;
  linear.model.order = ModelOrder::kLinear;
  StatusOr<BinomialAnalysis> q = FitBinomialGlm(d, quadratic);
  StatusOr<BinomialAnalysis> l = FitBinomialGlm(d, linear);
  ASSERT_TRUE(q.ok() && l.ok());
  EXPECT_EQ(q->aliased, (std::vector<std::string>{"A^2"}));
  EXPECT_TRUE(HasWarning(*q, "aliased"));
  EXPECT_NEAR(q->fit.deviance, l->fit.deviance, kIdentity);
  ASSERT_EQ(q->coefficients.size(), 2u);
  EXPECT_NEAR(q->coefficients[1].estimate, l->coefficients[1].estimate, kIdentity);
  // The saturated-by-setting fit: each setting's fitted rate is its pooled rate.
  EXPECT_NEAR(q->runs[0].fitted, 22.5, kIdentity * 100);
  EXPECT_NEAR(q->runs[2].fitted, 65.0, kIdentity * 100);
}

// Overdispersion is said when the binomial family is asked for and the runs vary more (the seed: Pearson ~4).
TEST(BinomialGlmTest, OverdispersionIsWarnedUnderTheBinomialFamily) {
  BinomialGlmOptions options;
  options.family = BinomialFamily::kBinomial;
  StatusOr<BinomialAnalysis> a = FitBinomialGlm(SeedDataset(), options);
  ASSERT_TRUE(a.ok());
  EXPECT_GT(a->fit.pearson_dispersion, 1.5);
  EXPECT_TRUE(HasWarning(*a, "quasi-binomial"));
  EXPECT_EQ(a->fit.dispersion, 1.0);
}

}  // namespace
}  // namespace fieldtune
