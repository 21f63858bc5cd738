// Analyze() against the reference datasets (copied into tests/data with their sources): ChemReact (Myers,
// Montgomery & Anderson-Cook Table 7.6), codata (BHH2 Table 10.17) and heli (BHH2 Table 12.5). Expected numbers are
// R rsm 2.10.6 output and the Design-Expert-convention values listed with each dataset in the project's references.
#include <gtest/gtest.h>

#include "core/analysis.h"
#include "tests/unit/core/analysis_test_util.h"

namespace fieldtune {
namespace {

using testing_util::ExpectClose;
using testing_util::ExpectPrintsAs;
using testing_util::FindCoefficient;
using testing_util::FindRow;

// The references print F to 4 decimals, p to 4 significant digits and SS/MS/statistics to 6 decimals.
constexpr int kPrintedDecimals = 6;
constexpr int kPrintedFDecimals = 4;
constexpr double kFourSignificantDigits = 5e-4;   // relative
constexpr double kRsmPrintedRelative = 5e-7;      // rsm prints 7-9 significant digits
constexpr double kIdentityTolerance = 1e-9;

struct ExpectedAnova {
  const char* source;
  double ss;
  int df;
  double f;  // < 0: not tested
  double p;  // < 0: not tested
};

void ExpectAnova(const Analysis& a, const std::vector<ExpectedAnova>& rows) {
  for (const ExpectedAnova& e : rows) {
    const AnovaRow* r = FindRow(a, e.source);
    if (r == nullptr) continue;
    ExpectPrintsAs(std::string(e.source) + " SS", r->ss, e.ss, kPrintedDecimals);
    EXPECT_EQ(r->df, e.df) << e.source << " df";
    if (e.f >= 0) ExpectPrintsAs(std::string(e.source) + " F", r->f, e.f, kPrintedFDecimals);
    if (e.p >= 0) ExpectClose(std::string(e.source) + " p", r->p, e.p, kFourSignificantDigits * e.p);
  }
}

struct ExpectedCoefficient {
  const char* term;
  double estimate, se, ci_low, ci_high, vif;  // vif < 0: not listed
};

void ExpectCoefficients(const Analysis& a, const std::vector<ExpectedCoefficient>& rows) {
  for (const ExpectedCoefficient& e : rows) {
    const CoefficientRow* c = FindCoefficient(a, e.term);
    if (c == nullptr) continue;
    const std::string t = e.term;
    ExpectPrintsAs(t + " estimate", c->estimate, e.estimate, kPrintedDecimals);
    ExpectPrintsAs(t + " SE", c->std_error, e.se, kPrintedDecimals);
    ExpectPrintsAs(t + " CI low", c->ci_low, e.ci_low, kPrintedDecimals);
    ExpectPrintsAs(t + " CI high", c->ci_high, e.ci_high, kPrintedDecimals);
    if (e.vif >= 0) ExpectPrintsAs(t + " VIF", c->vif, e.vif, 4);
  }
}

void ExpectFit(const Analysis& a, const FitStatistics& e) {
  ExpectPrintsAs("std dev", a.fit.std_dev, e.std_dev, kPrintedDecimals);
  ExpectPrintsAs("mean", a.fit.mean, e.mean, kPrintedDecimals);
  ExpectPrintsAs("C.V.%", a.fit.cv_pct, e.cv_pct, kPrintedDecimals);
  ExpectPrintsAs("R2", a.fit.r2, e.r2, kPrintedDecimals);
  ExpectPrintsAs("adj R2", a.fit.adj_r2, e.adj_r2, kPrintedDecimals);
  ExpectPrintsAs("pred R2", a.fit.pred_r2, e.pred_r2, kPrintedDecimals);
  ExpectPrintsAs("PRESS", a.fit.press, e.press, kPrintedDecimals);
  ExpectPrintsAs("adequate precision", a.fit.adeq_precision, e.adeq_precision, kPrintedDecimals);
}

void ExpectRsmClose(const std::string& what, double actual, double expected) {
  ExpectClose(what, actual, expected, kRsmPrintedRelative * std::max(1.0, std::fabs(expected)));
}

Analysis AnalyzeOrFail(const Dataset& d, const AnalysisOptions& options = AnalysisOptions()) {
  StatusOr<Analysis> a = Analyze(d, options);
  EXPECT_TRUE(a.ok()) << a.status().ToString();
  return a.ok() ? *a : Analysis{};
}

Dataset ChemReact(bool blocked) {
  return testing_util::MakeDataset(testing_util::ReadFixture("chemreact.csv"),
                                   {{"Time", "Time", "min", 80, 90}, {"Temp", "Temp", "degF", 170, 180}},
                                   {"Time", "Temp"}, "Yield", blocked ? "Block" : "");
}

Dataset CoData() {
  return testing_util::MakeDataset(testing_util::ReadFixture("codata.csv"),
                                   {{"x1", "x1", "", -1, 1}, {"x2", "x2", "", -1, 1}}, {"x1", "x2"}, "y");
}

Dataset Heli() {
  return testing_util::MakeDataset(testing_util::ReadFixture("heli.csv"),
                                   {{"x1", "x1", "", -1, 1}, {"x2", "x2", "", -1, 1}, {"x3", "x3", "", -1, 1},
                                    {"x4", "x4", "", -1, 1}},
                                   {"x1", "x2", "x3", "x4"}, "ave", "block");
}

TEST(AnalyzeReferenceTest, ChemReactBlockedDesignExpertConventions) {
  const Analysis a = AnalyzeOrFail(ChemReact(true));
  ExpectAnova(a, {{"block", 69.531429, 1, -1, -1},
                  {"model", 27.479310, 5, 206.3846, 1.933e-07},
                  {"A", 6.956008, 1, 261.2171, 8.444e-07},
                  {"B", 2.669608, 1, 100.2511, 2.122e-05},
                  {"AB", 0.062500, 1, 2.3470, 0.1694},
                  {"A^2", 12.639224, 1, 474.6374, 1.083e-07},
                  {"B^2", 6.431481, 1, 241.5197, 1.104e-06},
                  {"residual", 0.186405, 7, -1, -1},
                  {"lack_of_fit", 0.053071, 3, 0.5307, 0.6851},
                  {"pure_error", 0.133333, 4, -1, -1},
                  {"total", 97.197143, 13, -1, -1}});
  ExpectPrintsAs("model MS", FindRow(a, "model")->ms, 5.495862, kPrintedDecimals);
  ExpectPrintsAs("residual MS", FindRow(a, "residual")->ms, 0.026629, kPrintedDecimals);
  FitStatistics fit;
  fit.std_dev = 0.163185, fit.mean = 80.585714, fit.cv_pct = 0.202498, fit.r2 = 0.993262, fit.adj_r2 = 0.988450;
  fit.pred_r2 = 0.972520, fit.press = 0.760261, fit.adeq_precision = 78.559478;
  ExpectFit(a, fit);
  ExpectCoefficients(a, {{"Intercept", 81.866662, 0.066620, 81.709131, 82.024193, -1},
                         {"A", 0.932541, 0.057699, 0.796105, 1.068977, 1.0000},
                         {"B", 0.577712, 0.057699, 0.441276, 0.714148, 1.0000},
                         {"AB", 0.125000, 0.081592, -0.067935, 0.317935, 1.0000},
                         {"A^2", -1.308555, 0.060064, -1.450583, -1.166528, 1.0059},
                         {"B^2", -0.933442, 0.060064, -1.075470, -0.791414, 1.0059}});
  std::vector<std::string> sources;
  for (const AnovaRow& r : a.anova) sources.push_back(r.source);
  EXPECT_EQ(sources, (std::vector<std::string>{"block", "model", "A", "B", "AB", "A^2", "B^2", "residual",
                                               "lack_of_fit", "pure_error", "total"}));
  // Canonical analysis with block effects averaged out (rsm: x1 0.3722953975, x2 0.3343802034).
  ASSERT_TRUE(a.canonical.available);
  EXPECT_EQ(a.canonical.nature, "maximum");
  ExpectRsmClose("stationary x1", a.canonical.stationary_coded[0], 0.3722953975);
  ExpectRsmClose("stationary x2", a.canonical.stationary_coded[1], 0.3343802034);
  ExpectRsmClose("stationary Time", a.canonical.stationary_actual[0], 86.86147699);
  ExpectRsmClose("eigenvalue 1", a.canonical.eigenvalues[0], -0.923302713);
  ExpectRsmClose("eigenvalue 2", a.canonical.eigenvalues[1], -1.318694893);
}

TEST(AnalyzeReferenceTest, ChemReactBlockedAgreesWithRsm) {
  const Analysis a = AnalyzeOrFail(ChemReact(true));
  // Non-block coefficients and their SEs do not depend on how blocks are coded (rsm: treatment coding).
  struct Rsm { const char* term; double estimate, se; };
  for (const Rsm& e : {Rsm{"A", 0.932540814, 0.057698834}, {"B", 0.577712235, 0.057698834},
                       {"AB", 0.125, 0.081592313}, {"A^2", -1.308555445, 0.060063572},
                       {"B^2", -0.933442161, 0.060063572}}) {
    ExpectRsmClose(std::string(e.term) + " estimate", FindCoefficient(a, e.term)->estimate, e.estimate);
    ExpectRsmClose(std::string(e.term) + " SE", FindCoefficient(a, e.term)->std_error, e.se);
  }
  // The intercept with sum-to-zero blocks is rsm's block-B1 intercept plus half the B2 effect.
  ExpectRsmClose("intercept", FindCoefficient(a, "Intercept")->estimate, 84.095427203 - 4.457529762 / 2);
  ExpectRsmClose("block SS", FindRow(a, "block")->ss, 69.531429);
  ExpectRsmClose("residual SS", FindRow(a, "residual")->ss, 0.186405);
  ExpectRsmClose("lack of fit SS", FindRow(a, "lack_of_fit")->ss, 0.053071);
  ExpectRsmClose("pure error SS", FindRow(a, "pure_error")->ss, 0.133333);
  ExpectClose("lack of fit p", FindRow(a, "lack_of_fit")->p, 0.68509, 5e-6);
  // rsm's sequential FO / TWI / PQ SS after Block are the fit summary's linear / 2FI / quadratic rows.
  ASSERT_GE(a.fit_summary.size(), 4u);
  ExpectRsmClose("FO SS", a.fit_summary[1].seq_ss, 9.625617);
  ExpectRsmClose("TWI SS", a.fit_summary[2].seq_ss, 0.062500);
  ExpectRsmClose("PQ SS", a.fit_summary[3].seq_ss, 17.791193);
  EXPECT_EQ(a.fit_summary[1].seq_df, 2);
  EXPECT_EQ(a.fit_summary[3].seq_df, 2);
  ExpectClose("PQ F", a.fit_summary[3].seq_f, 334.05394, 5e-5);
  ExpectClose("fit summary quadratic PRESS = model PRESS", a.fit_summary[3].press, 0.760261, 5e-7);
  ExpectClose("fit summary quadratic pred R2", a.fit_summary[3].pred_r2, 0.972520, 5e-7);
  // rsm's R² counts the block SS as explained: 1 - SSE / corrected total = 0.9980822.
  ExpectClose("rsm R2", 1.0 - FindRow(a, "residual")->ss / FindRow(a, "total")->ss, 0.9980822, 5e-8);
}

TEST(AnalyzeReferenceTest, ChemReactIgnoringBlocksAgreesWithRsm) {
  const Analysis a = AnalyzeOrFail(ChemReact(false));
  struct Rsm { const char* term; double estimate, se; };
  for (const Rsm& e : {Rsm{"Intercept", 81.86621353, 1.20528265}, {"A", 0.93254081, 1.04388423},
                       {"B", 0.57771223, 1.04388423}, {"AB", 0.125, 1.47616377},
                       {"A^2", -1.30816269, 1.08666693}, {"B^2", -0.93304941, 1.08666693}}) {
    ExpectRsmClose(std::string(e.term) + " estimate", FindCoefficient(a, e.term)->estimate, e.estimate);
    ExpectRsmClose(std::string(e.term) + " SE", FindCoefficient(a, e.term)->std_error, e.se);
  }
  ExpectRsmClose("residual SS", FindRow(a, "residual")->ss, 69.729903);
  EXPECT_EQ(FindRow(a, "residual")->df, 8);
  ExpectRsmClose("lack of fit SS", FindRow(a, "lack_of_fit")->ss, 40.556570);
  ExpectRsmClose("pure error SS", FindRow(a, "pure_error")->ss, 29.173333);
  EXPECT_EQ(FindRow(a, "pure_error")->df, 5) << "6 centre points pooled across blocks";
  ExpectClose("lack of fit p", FindRow(a, "lack_of_fit")->p, 0.19276, 5e-6);
  ExpectClose("R2", a.fit.r2, 0.2825931, 5e-8);
  ExpectClose("adj R2", a.fit.adj_r2, -0.1657862, 5e-8);
  ExpectClose("model F", FindRow(a, "model")->f, 0.6302545, 5e-8);
  ExpectClose("model p", FindRow(a, "model")->p, 0.6829524, 5e-8);
}

TEST(AnalyzeReferenceTest, CoDataDesignExpertConventions) {
  const Analysis a = AnalyzeOrFail(CoData());
  ExpectAnova(a, {{"model", 1604.697917, 5, 50.3289, 1.228e-07},
                  {"A", 231.440833, 1, 36.2940, 5.988e-05},
                  {"B", 564.440833, 1, 88.5142, 6.895e-07},
                  {"AB", 657.031250, 1, 103.0340, 3.047e-07},
                  {"A^2", 83.722500, 1, 13.1292, 0.003493},
                  {"B^2", 68.062500, 1, 10.6734, 0.00674},
                  {"residual", 76.522083, 12, -1, -1},
                  {"lack_of_fit", 31.732083, 3, 2.1254, 0.1671},
                  {"pure_error", 44.790000, 9, -1, -1},
                  {"total", 1681.220000, 17, -1, -1}});
  ExpectPrintsAs("residual MS", FindRow(a, "residual")->ms, 6.376840, kPrintedDecimals);
  FitStatistics fit;
  fit.std_dev = 2.525241, fit.mean = 72.833333, fit.cv_pct = 3.467150, fit.r2 = 0.954484, fit.adj_r2 = 0.935519;
  fit.pred_r2 = 0.899234, fit.press = 169.410630, fit.adeq_precision = 21.840051;
  ExpectFit(a, fit);
  ExpectCoefficients(a, {{"Intercept", 78.633333, 1.330919, 75.733511, 81.533156, -1},
                         {"A", 4.391667, 0.728974, 2.803368, 5.979965, 1.0000},
                         {"B", -6.858333, 0.728974, -8.446632, -5.270035, 1.0000},
                         {"AB", -9.062500, 0.892807, -11.007760, -7.117240, 1.0000},
                         {"A^2", -4.575000, 1.262620, -7.326013, -1.823987, 1.0000},
                         {"B^2", -4.125000, 1.262620, -6.876013, -1.373987, 1.0000}});
  // rsm: FO 795.88167, TWI 657.03125, PQ 151.78500 (sequential).
  ASSERT_GE(a.fit_summary.size(), 4u);
  ExpectRsmClose("FO SS", a.fit_summary[1].seq_ss, 795.88167);
  ExpectRsmClose("TWI SS", a.fit_summary[2].seq_ss, 657.03125);
  ExpectRsmClose("PQ SS", a.fit_summary[3].seq_ss, 151.78500);
  ExpectClose("PQ F", a.fit_summary[3].seq_f, 11.90127, 5e-5);
  // The true stationary point (threshold 0) is far outside the region: rsm x1 -14.81386504, x2 15.44149316.
  ASSERT_TRUE(a.canonical.available);
  ExpectRsmClose("stationary x1", a.canonical.stationary_coded[0], -14.81386504);
  ExpectRsmClose("stationary x2", a.canonical.stationary_coded[1], 15.44149316);
  EXPECT_FALSE(a.canonical.inside_region);
}

TEST(AnalyzeReferenceTest, HeliBlockedAgreesWithRsm) {
  const Analysis a = AnalyzeOrFail(Heli());
  struct Rsm { const char* term; double estimate; };
  for (const Rsm& e : {Rsm{"A", -0.083333333}, {"B", 5.083333333}, {"C", 0.25}, {"D", -6.083333333},
                       {"AB", -2.875}, {"AC", -3.75}, {"AD", 4.375}, {"BC", 4.625}, {"BD", -1.5}, {"CD", -2.125},
                       {"A^2", -2.0375}, {"B^2", -1.6625}, {"C^2", -2.5375}, {"D^2", -0.1625}}) {
    ExpectRsmClose(std::string(e.term) + " estimate", FindCoefficient(a, e.term)->estimate, e.estimate);
  }
  ExpectRsmClose("A SE", FindCoefficient(a, "A")->std_error, 0.636559764);
  ExpectRsmClose("AB SE", FindCoefficient(a, "AB")->std_error, 0.779623306);
  ExpectRsmClose("A^2 SE", FindCoefficient(a, "A^2")->std_error, 0.603893616);
  ExpectRsmClose("AB p", FindCoefficient(a, "AB")->p, 0.00243604);
  ExpectRsmClose("block SS", FindRow(a, "block")->ss, 16.80556);
  ExpectRsmClose("residual SS", FindRow(a, "residual")->ss, 136.15);
  EXPECT_EQ(FindRow(a, "residual")->df, 14);
  ExpectRsmClose("lack of fit SS", FindRow(a, "lack_of_fit")->ss, 125.40);
  EXPECT_EQ(FindRow(a, "lack_of_fit")->df, 10);
  ExpectRsmClose("pure error SS", FindRow(a, "pure_error")->ss, 10.75);
  EXPECT_EQ(FindRow(a, "pure_error")->df, 4);
  ExpectClose("lack of fit F", FindRow(a, "lack_of_fit")->f, 4.66605, 5e-6);
  ExpectClose("lack of fit p", FindRow(a, "lack_of_fit")->p, 0.0755003, 5e-8);
  ASSERT_GE(a.fit_summary.size(), 4u);
  ExpectRsmClose("FO SS", a.fit_summary[1].seq_ss, 1510.0);
  ExpectRsmClose("TWI SS", a.fit_summary[2].seq_ss, 1114.0);
  ExpectRsmClose("PQ SS", a.fit_summary[3].seq_ss, 282.54444);
  // The model SS after blocks is the sum of rsm's FO + TWI + PQ.
  ExpectRsmClose("model SS", FindRow(a, "model")->ss, 1510.0 + 1114.0 + 282.54444);
  ExpectClose("rsm R2", 1.0 - FindRow(a, "residual")->ss / FindRow(a, "total")->ss, 0.9554993, 5e-8);
  ASSERT_TRUE(a.canonical.available);
  EXPECT_EQ(a.canonical.nature, "saddle");
  const double xs[] = {0.8607107091, -0.3307115249, -0.8394866242, -0.1161465147};
  const double eig[] = {3.258222318, -1.198323899, -3.807935270, -4.651963149};
  for (int i = 0; i < 4; ++i) {
    ExpectRsmClose("stationary x" + std::to_string(i + 1), a.canonical.stationary_coded[i], xs[i]);
    ExpectRsmClose("eigenvalue " + std::to_string(i + 1), a.canonical.eigenvalues[i], eig[i]);
  }
  // Identity: the fit summary's quadratic row (nested evaluation under the aliased cubic) is the model itself.
  ExpectClose("fit summary quadratic PRESS", a.fit_summary[3].press, a.fit.press, kIdentityTolerance * a.fit.press);
  ExpectClose("fit summary quadratic R2", a.fit_summary[3].r2, a.fit.r2, kIdentityTolerance);
  // A 30-run CCD cannot estimate the 35-term cubic.
  ASSERT_EQ(a.fit_summary.size(), 5u);
  EXPECT_TRUE(a.fit_summary[4].aliased);
}

}  // namespace
}  // namespace fieldtune
