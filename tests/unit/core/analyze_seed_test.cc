// Analyze() on the seed study (JIA et al., Trans. CSAM 2022, 53(5): 86-92, Table 2; numbers as restated in the
// project's seed README): coefficients, every ANOVA row, R², adjusted/predicted R², warnings, CSV-coding variant.
#include <gtest/gtest.h>

#include "core/analysis.h"
#include "tests/unit/core/analysis_test_util.h"

namespace fieldtune {
namespace {

using testing_util::ExpectClose;
using testing_util::ExpectPrintsAs;
using testing_util::FindCoefficient;
using testing_util::FindRow;

std::vector<Factor> SeedFactors() {
  return {{"omega", "omega", "rad/s", 2.62, 3.39}, {"theta", "theta", "deg", 140, 170}, {"lM", "lM", "mm", 40, 58}};
}

Analysis AnalyzeFixture(const std::string& file) {
  Dataset d = testing_util::MakeDataset(testing_util::ReadFixture(file), SeedFactors(), {"omega", "theta", "lM"},
                                        "success");
  AnalysisOptions options;
  StatusOr<Analysis> a = Analyze(d, options);
  EXPECT_TRUE(a.ok()) << a.status().ToString();
  return a.ok() ? *a : Analysis{};
}

TEST(AnalyzeSeedTest, CoefficientsMatchThePaper) {
  const Analysis a = AnalyzeFixture("tea_bbd_midpoint.csv");
  struct Expected { const char* term; double value; int decimals; };
  for (const Expected& e : {Expected{"Intercept", 40.80, 2}, {"A", 6.625, 3}, {"B", -3.125, 3}, {"C", -6.25, 2},
                            {"AB", 9.25, 2}, {"AC", -6.00, 2}, {"BC", 13.50, 2}, {"A^2", 7.975, 3},
                            {"B^2", 6.475, 3}, {"C^2", 7.225, 3}}) {
    const CoefficientRow* c = FindCoefficient(a, e.term);
    ASSERT_NE(c, nullptr);
    ExpectPrintsAs(std::string("coefficient ") + e.term, c->estimate, e.value, e.decimals);
  }
}

TEST(AnalyzeSeedTest, EveryAnovaRowMatchesThePaper) {
  const Analysis a = AnalyzeFixture("tea_bbd_midpoint.csv");
  struct Expected { const char* source; double ss; int df; double f; double p; };
  const double kNotTested = -1;
  for (const Expected& e : {Expected{"model", 2698.45, 9, 5.87, 0.0146}, {"A", 351.12, 1, 6.87, 0.0343},
                            {"B", 78.13, 1, 1.53, 0.2561}, {"C", 312.50, 1, 6.12, 0.0426},
                            {"AB", 342.25, 1, 6.70, 0.0360}, {"AC", 144.00, 1, 2.82, 0.1370},
                            {"BC", 729.00, 1, 14.27, 0.0069}, {"A^2", 267.79, 1, 5.24, 0.0558},
                            {"B^2", 176.53, 1, 3.46, 0.1054}, {"C^2", 219.79, 1, 4.30, 0.0767},
                            {"residual", 357.55, 7, kNotTested, kNotTested},
                            {"lack_of_fit", 216.75, 3, 2.05, 0.2492},
                            {"pure_error", 140.80, 4, kNotTested, kNotTested},
                            {"total", 3056.00, 16, kNotTested, kNotTested}}) {
    const AnovaRow* r = FindRow(a, e.source);
    ASSERT_NE(r, nullptr);
    ExpectPrintsAs(std::string(e.source) + " SS", r->ss, e.ss, 2);
    EXPECT_EQ(r->df, e.df) << e.source << " df";
    if (e.f != kNotTested) {
      ExpectPrintsAs(std::string(e.source) + " F", r->f, e.f, 2);
      ExpectPrintsAs(std::string(e.source) + " p", r->p, e.p, 4);
    }
  }
  ExpectPrintsAs("model MS", FindRow(a, "model")->ms, 299.83, 2);
  ExpectPrintsAs("residual MS", FindRow(a, "residual")->ms, 51.08, 2);
  ExpectPrintsAs("lack of fit MS", FindRow(a, "lack_of_fit")->ms, 72.25, 2);
  ExpectPrintsAs("pure error MS", FindRow(a, "pure_error")->ms, 35.20, 2);
  // Design-Expert's row order.
  std::vector<std::string> sources;
  for (const AnovaRow& r : a.anova) sources.push_back(r.source);
  EXPECT_EQ(sources, (std::vector<std::string>{"model", "A", "B", "C", "AB", "AC", "BC", "A^2", "B^2", "C^2",
                                               "residual", "lack_of_fit", "pure_error", "total"}));
}

TEST(AnalyzeSeedTest, FitStatisticsAndWarnings) {
  const Analysis a = AnalyzeFixture("tea_bbd_midpoint.csv");
  ExpectPrintsAs("R2", a.fit.r2, 0.883, 3);
  ExpectPrintsAs("adjusted R2", a.fit.adj_r2, 0.733, 3);
  ExpectPrintsAs("predicted R2", a.fit.pred_r2, -0.21, 2);
  EXPECT_TRUE(testing_util::HasWarningContaining(a, "Predicted R² is negative")) << "negative predicted R² warning";
  EXPECT_TRUE(a.aliased.empty());
  EXPECT_EQ(a.n, 17);
  // Exact identities: std dev = sqrt(residual MS); mean of the 17 responses (sum 867 / 17).
  constexpr double kIdentityTolerance = 1e-12;
  ExpectClose("std dev", a.fit.std_dev, std::sqrt(FindRow(a, "residual")->ms), kIdentityTolerance);
  ExpectClose("mean", a.fit.mean, 867.0 / 17.0, kIdentityTolerance);
}

TEST(AnalyzeSeedTest, CsvCentreThreeGivesIndependentToolsValues) {
  // omega centre written 3.00 but coded with the design midpoint 3.005 and half-range 0.385.
  const Analysis a = AnalyzeFixture("tea_bbd.csv");
  ExpectPrintsAs("intercept", FindCoefficient(a, "Intercept")->estimate, 40.885, 3);
  ExpectPrintsAs("SSE", FindRow(a, "residual")->ss, 358.06, 2);
}


TEST(AnalyzeSeedTest, ContributionRatesAndRanking) {
  const Analysis a = AnalyzeFixture("tea_bbd_midpoint.csv");
  ASSERT_EQ(a.contribution.size(), 3u);
  struct Expected { const char* factor; double k; int rank; };
  // Published: A 2.41, B 1.94, C 2.39; ranking A (omega) > C (lM) > B (theta). The paper truncates to 2 decimals:
  // B's K from the published F values is 1.947 (printed 1.94); A 2.4117 and C 2.3917 print the same either way.
  for (const Expected& e : {Expected{"omega", 2.41, 1}, {"theta", 1.94, 3}, {"lM", 2.39, 2}}) {
    bool found = false;
    for (const Contribution& c : a.contribution) {
      if (c.factor != e.factor) continue;
      found = true;
      testing_util::ExpectTruncatesTo(std::string("contribution ") + e.factor, c.k, e.k, 2);
      EXPECT_EQ(c.rank, e.rank) << e.factor;
    }
    EXPECT_TRUE(found) << e.factor;
  }
}

TEST(AnalyzeSeedTest, CanonicalAnalysisIsASaddle) {
  const Analysis a = AnalyzeFixture("tea_bbd_midpoint.csv");
  ASSERT_TRUE(a.canonical.available);
  EXPECT_EQ(a.canonical.nature, "saddle");
  ASSERT_EQ(a.canonical.eigenvalues.size(), 3u);
  const double expected[] = {13.875, 10.484, -2.684};
  for (int i = 0; i < 3; ++i) {
    ExpectPrintsAs("eigenvalue " + std::to_string(i), a.canonical.eigenvalues[i], expected[i], 3);
  }
}

TEST(AnalyzeSeedTest, FitSummaryFlagsTheBoxBehnkenCubicAsAliased) {
  const Analysis a = AnalyzeFixture("tea_bbd_midpoint.csv");
  ASSERT_EQ(a.fit_summary.size(), 5u);
  const FitSummaryRow& quadratic = a.fit_summary[3];
  const FitSummaryRow& cubic = a.fit_summary[4];
  EXPECT_EQ(quadratic.model, "quadratic");
  EXPECT_FALSE(quadratic.aliased);
  EXPECT_TRUE(cubic.aliased) << "a 17-run BBD cannot estimate the 20-term cubic";
  // The quadratic row's lack of fit and R² are the quadratic model's (published LOF 216.75 on 3 df, R² 0.883).
  ExpectPrintsAs("quadratic LOF SS", quadratic.lof_ss, 216.75, 2);
  EXPECT_EQ(quadratic.lof_df, 3);
  ExpectPrintsAs("quadratic R2", quadratic.r2, 0.883, 3);
  ExpectPrintsAs("quadratic pred R2", quadratic.pred_r2, -0.21, 2);
  // Identity: the sequential SS of linear + 2FI + quadratic add up to the model SS 2698.45.
  double sum = 0;
  for (int i = 1; i <= 3; ++i) sum += a.fit_summary[i].seq_ss;
  ExpectPrintsAs("sum of sequential SS", sum, 2698.45, 2);
  // The aliased cubic fits every distinct setting of the BBD, so what it adds over the quadratic is exactly the
  // published lack of fit: 216.75 on 3 df, F 2.05, p 0.2492.
  ExpectPrintsAs("cubic sequential SS", cubic.seq_ss, 216.75, 2);
  EXPECT_EQ(cubic.seq_df, 3);
  ExpectPrintsAs("cubic sequential F", cubic.seq_f, 2.05, 2);
  ExpectPrintsAs("cubic sequential p", cubic.seq_p, 0.2492, 4);
  int suggested = 0;
  for (const FitSummaryRow& r : a.fit_summary) suggested += r.suggested ? 1 : 0;
  EXPECT_EQ(suggested, 1);
  // Rule: the highest non-aliased order with sequential p < 0.05 -> the quadratic here.
  EXPECT_TRUE(quadratic.suggested) << "quadratic sequential p " << quadratic.seq_p;
}

TEST(AnalyzeSeedTest, FittedModelCarriesTheCodedModel) {
  const Analysis a = AnalyzeFixture("tea_bbd_midpoint.csv");
  ASSERT_EQ(a.fitted.terms.size(), 10u);
  ExpectPrintsAs("fitted intercept", a.fitted.beta[0], 40.80, 2);
  ExpectPrintsAs("sigma2", a.fitted.sigma2, 51.08, 2);
  EXPECT_EQ(a.fitted.df_residual, 7);
  EXPECT_EQ(a.fitted.n, 17);
  EXPECT_EQ(a.fitted.design_points.size(), 13u);  // 12 edge midpoints + the centre
  // Exact identity for a BBD with 5 centre points: Var(b0)/sigma^2 = 1/5, so (X'X)^-1_00 = 0.2.
  constexpr double kIdentityTolerance = 1e-12;
  ExpectClose("(X'X)^-1 intercept", a.fitted.xtx_inv[0][0], 0.2, kIdentityTolerance);
}

}  // namespace
}  // namespace fieldtune
