// Analyze(): input errors, aliased terms, backward reduction and warnings. Expected numbers come from the seed paper
// (JIA et al. 2022, as restated in the seed README), rsm 2.10.6 output for ChemReact's first block (Myers,
// Montgomery & Anderson-Cook Table 7.6, in tests/data/chemreact.csv), or exact identities.
#include <gtest/gtest.h>

#include "core/analysis.h"
#include "tests/unit/core/analysis_test_util.h"

namespace fieldtune {
namespace {

using testing_util::ExpectClose;
using testing_util::FindCoefficient;
using testing_util::FindRow;
using testing_util::HasWarningContaining;

constexpr double kIdentityTolerance = 1e-9;
constexpr double kRsmPrintedRelative = 5e-7;

Dataset Seed() {
  return testing_util::MakeDataset(testing_util::ReadFixture("tea_bbd_midpoint.csv"),
                                   {{"omega", "omega", "rad/s", 2.62, 3.39}, {"theta", "theta", "deg", 140, 170},
                                    {"lM", "lM", "mm", 40, 58}},
                                   {"omega", "theta", "lM"}, "success");
}

std::vector<Term> Terms(const std::string& list, int k) {
  StatusOr<std::vector<Term>> t = ParseTermList(list, k);
  EXPECT_TRUE(t.ok()) << t.status().ToString();
  return t.ok() ? *t : std::vector<Term>{};
}

TEST(AnalyzeOptionsTest, FewerRunsThanTermsSaysHowMany) {
  Dataset d = Seed();
  d.runs.resize(9);
  StatusOr<Analysis> a = Analyze(d, AnalysisOptions());
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(a.status().message().find("9 runs"), std::string::npos) << a.status().message();
  EXPECT_NE(a.status().message().find("10 parameters"), std::string::npos) << a.status().message();
}

TEST(AnalyzeOptionsTest, BadRunsAreNamed) {
  Dataset d = Seed();
  d.runs[4].coded.pop_back();
  StatusOr<Analysis> a = Analyze(d, AnalysisOptions());
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(a.status().message().find("run 5"), std::string::npos) << a.status().message();

  d = Seed();
  d.runs[6].y = std::numeric_limits<double>::infinity();
  a = Analyze(d, AnalysisOptions());
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("run 7"), std::string::npos) << a.status().message();

  d = Seed();
  d.factors[1].low = d.factors[1].high;
  EXPECT_EQ(Analyze(d, AnalysisOptions()).status().code(), StatusCode::kInvalidArgument);
}

TEST(AnalyzeOptionsTest, SingularDesignIsAFailedPrecondition) {
  Dataset d = Seed();
  for (Observation& o : d.runs) o.coded = {0, 0, 0};  // every run at the centre: no effect is estimable
  AnalysisOptions options;
  options.model.order = ModelOrder::kLinear;
  StatusOr<Analysis> a = Analyze(d, options);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), StatusCode::kFailedPrecondition) << a.status().ToString();
}

TEST(AnalyzeOptionsTest, AliasedTermIsNamedAndTheRestIsTheQuadratic) {
  // On a 3-level design A^3 equals A at every run, so A^3 is aliased with A.
  AnalysisOptions options;
  options.model.terms = Terms("A B C AB AC BC A^2 B^2 C^2 A^3", 3);
  StatusOr<Analysis> a = Analyze(Seed(), options);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->aliased, std::vector<std::string>{"A^3"});
  EXPECT_TRUE(HasWarningContaining(*a, "A^3"));
  EXPECT_EQ(a->model, "custom");
  StatusOr<Analysis> q = Analyze(Seed(), AnalysisOptions());
  ASSERT_TRUE(q.ok());
  ASSERT_EQ(a->coefficients.size(), q->coefficients.size());
  for (size_t i = 0; i < q->coefficients.size(); ++i) {
    ExpectClose(q->coefficients[i].term, a->coefficients[i].estimate, q->coefficients[i].estimate, kIdentityTolerance);
  }
  ExpectClose("SSE", FindRow(*a, "residual")->ss, FindRow(*q, "residual")->ss, kIdentityTolerance);
}

TEST(AnalyzeOptionsTest, BackwardReductionKeepsHierarchy) {
  AnalysisOptions options;
  options.reduce = true;
  StatusOr<Analysis> a = Analyze(Seed(), options);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  // In the published ANOVA the removable terms with p > 0.10 are AC (0.1370) and B^2 (0.1054): AC goes first.
  ASSERT_FALSE(a->removed.empty());
  EXPECT_EQ(a->removed.front(), "AC");
  EXPECT_EQ(a->model, "reduced quadratic");
  // Hierarchy: every parent of a remaining term remains; B (p 0.2561 in the full model) stays under AB, BC.
  for (const Term& t : a->term_list) {
    for (size_t f = 0; f < t.powers.size(); ++f) {
      if (t.powers[f] == 0) continue;
      Term parent = t;
      parent.powers[f] -= 1;
      EXPECT_NE(std::find(a->term_list.begin(), a->term_list.end(), parent), a->term_list.end())
          << parent.Name() << " missing under " << t.Name();
    }
  }
  // Stopping rule: every term no other term contains has p <= alpha_out.
  for (const Term& t : a->term_list) {
    if (t.IsIntercept()) continue;
    bool contained = false;
    for (const Term& other : a->term_list) contained = contained || (!(other == t) && other.Contains(t));
    if (!contained) {
      EXPECT_LE(FindRow(*a, t.Name())->p, options.alpha_out) << t.Name();
    }
  }
  // Identity: the reduced model equals Analyze with its terms given as a list.
  AnalysisOptions custom;
  custom.model.terms = a->term_list;
  StatusOr<Analysis> same = Analyze(Seed(), custom);
  ASSERT_TRUE(same.ok());
  ExpectClose("reduced SSE", FindRow(*a, "residual")->ss, FindRow(*same, "residual")->ss, kIdentityTolerance);
}

TEST(AnalyzeOptionsTest, SeedWarnsAboutPredictedR2) {
  StatusOr<Analysis> a = Analyze(Seed(), AnalysisOptions());
  ASSERT_TRUE(a.ok());
  EXPECT_TRUE(HasWarningContaining(*a, "Predicted R² is negative"));
  EXPECT_TRUE(HasWarningContaining(*a, "differ by more than 0.2"));  // adjusted 0.733 vs predicted -0.21
  EXPECT_FALSE(HasWarningContaining(*a, "Lack of fit is significant"));  // p = 0.2492
}

TEST(AnalyzeOptionsTest, ChemReactFirstBlockLinearMatchesRsmAndWarnsAboutLackOfFit) {
  Dataset d = testing_util::MakeDataset(testing_util::ReadFixture("chemreact.csv"),
                                        {{"Time", "Time", "min", 80, 90}, {"Temp", "Temp", "degF", 170, 180}},
                                        {"Time", "Temp"}, "Yield", "Block");
  d.runs.resize(7);  // block B1: 2^2 factorial + 3 centre points
  d.block_names.clear();
  for (Observation& o : d.runs) o.block = 0;
  AnalysisOptions options;
  options.model.order = ModelOrder::kLinear;
  StatusOr<Analysis> a = Analyze(d, options);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  auto close = [](const std::string& what, double actual, double expected) {
    ExpectClose(what, actual, expected, kRsmPrintedRelative * std::max(1.0, std::fabs(expected)));
  };
  close("intercept", FindCoefficient(*a, "Intercept")->estimate, 82.81428571);
  close("A", FindCoefficient(*a, "A")->estimate, 0.875);
  close("A SE", FindCoefficient(*a, "A")->std_error, 0.72385994);
  close("residual SS", FindRow(*a, "residual")->ss, 8.3835714);
  close("lack of fit SS", FindRow(*a, "lack_of_fit")->ss, 8.2969048);
  close("lack of fit F", FindRow(*a, "lack_of_fit")->f, 95.73352);
  close("lack of fit p", FindRow(*a, "lack_of_fit")->p, 0.010338);
  close("R2", a->fit.r2, 0.3555348);
  close("adj R2", a->fit.adj_r2, 0.03330222);
  EXPECT_TRUE(HasWarningContaining(*a, "Lack of fit is significant"));
  EXPECT_FALSE(a->canonical.available) << "no second-order part";
}

TEST(AnalyzeOptionsTest, SaturatedModelHasUndefinedPress) {
  // 2^2 factorial with the 2FI model: 4 runs, 4 parameters, every leverage 1.
  Dataset d;
  d.factors = {{"a", "", "", -1, 1}, {"b", "", "", -1, 1}};
  d.runs = {{{-1, -1}, 0, 1.0, 1}, {{1, -1}, 0, 3.0, 2}, {{-1, 1}, 0, 2.0, 3}, {{1, 1}, 0, 7.0, 4}};
  AnalysisOptions options;
  options.model.order = ModelOrder::kTwoFactorInteraction;
  StatusOr<Analysis> a = Analyze(d, options);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_TRUE(std::isnan(a->fit.press));
  EXPECT_TRUE(HasWarningContaining(*a, "PRESS and predicted R² are undefined"));
  EXPECT_TRUE(HasWarningContaining(*a, "0 residual degrees of freedom"));
  // Exact: b0 = mean 13/4, A = (3 + 7 - 1 - 2)/4, AB = (1 - 3 - 2 + 7)/4.
  ExpectClose("intercept", FindCoefficient(*a, "Intercept")->estimate, 3.25, kIdentityTolerance);
  ExpectClose("A", FindCoefficient(*a, "A")->estimate, 1.75, kIdentityTolerance);
  ExpectClose("AB", FindCoefficient(*a, "AB")->estimate, 0.75, kIdentityTolerance);
}

}  // namespace
}  // namespace fieldtune
