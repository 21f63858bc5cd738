// FitState: adding trials one at a time (Givens updates) and refitting gives exactly what Analyze gives on all of
// them; replicates and blocks; exclusion (removal) of a trial; deletion identities for the per-run diagnostics.
#include "core/fit_state.h"

#include <gtest/gtest.h>

#include "core/analysis.h"
#include "core/analyze.h"
#include "core/anova.h"
#include "tests/unit/core/analysis_test_util.h"

namespace fieldtune {
namespace {

using testing_util::ExpectClose;

// Same arithmetic up to rotation order: agreement to round-off.
constexpr double kIdentityTolerance = 1e-9;

Dataset Seed() {
  return testing_util::MakeDataset(testing_util::ReadFixture("tea_bbd_midpoint.csv"),
                                   {{"omega", "omega", "rad/s", 2.62, 3.39}, {"theta", "theta", "deg", 140, 170},
                                    {"lM", "lM", "mm", 40, 58}},
                                   {"omega", "theta", "lM"}, "success");
}

Dataset ChemReactBlocked() {
  return testing_util::MakeDataset(testing_util::ReadFixture("chemreact.csv"),
                                   {{"Time", "Time", "min", 80, 90}, {"Temp", "Temp", "degF", 170, 180}},
                                   {"Time", "Temp"}, "Yield", "Block");
}

std::vector<int> AllTerms(const FitState& s) {
  std::vector<int> idx(s.terms().size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<int>(i);
  return idx;
}

void ExpectSameFit(const Analysis& incremental, const Analysis& full) {
  ASSERT_EQ(incremental.coefficients.size(), full.coefficients.size());
  for (size_t i = 0; i < full.coefficients.size(); ++i) {
    const std::string t = full.coefficients[i].term;
    EXPECT_EQ(incremental.coefficients[i].term, t);
    ExpectClose(t + " estimate", incremental.coefficients[i].estimate, full.coefficients[i].estimate,
                kIdentityTolerance);
    ExpectClose(t + " SE", incremental.coefficients[i].std_error, full.coefficients[i].std_error, kIdentityTolerance);
  }
  ASSERT_EQ(incremental.anova.size(), full.anova.size());
  for (size_t i = 0; i < full.anova.size(); ++i) {
    const std::string s = full.anova[i].source;
    EXPECT_EQ(incremental.anova[i].source, s);
    EXPECT_EQ(incremental.anova[i].df, full.anova[i].df) << s;
    ExpectClose(s + " SS", incremental.anova[i].ss, full.anova[i].ss, kIdentityTolerance * (1 + full.anova[i].ss));
    if (std::isfinite(full.anova[i].f)) {
      ExpectClose(s + " F", incremental.anova[i].f, full.anova[i].f, kIdentityTolerance * (1 + full.anova[i].f));
    }
  }
  ExpectClose("R2", incremental.fit.r2, full.fit.r2, kIdentityTolerance);
  ExpectClose("adj R2", incremental.fit.adj_r2, full.fit.adj_r2, kIdentityTolerance);
}

StatusOr<FitState> BuildIncrementally(const Dataset& d, const std::vector<Term>& terms) {
  const int blocks = d.block_names.size() > 1 ? static_cast<int>(d.block_names.size()) : 1;
  StatusOr<FitState> s = FitState::Create(static_cast<int>(d.factors.size()), terms, blocks);
  if (!s.ok()) return s;
  for (const Observation& o : d.runs) {
    Status st = s->AddTrial(o.coded, o.block, o.y, o.run);
    if (!st.ok()) return st;
  }
  return s;
}

TEST(FitStateTest, OneTrialAtATimeEqualsAnalyzeOnAll) {
  const Dataset d = Seed();
  StatusOr<FitState> s = FitState::Create(3, BuildTerms(ModelOrder::kQuadratic, 3), 1);
  ASSERT_TRUE(s.ok());
  for (size_t i = 0; i < d.runs.size(); ++i) {
    ASSERT_TRUE(s->AddTrial(d.runs[i].coded, 0, d.runs[i].y, d.runs[i].run).ok());
    if (i + 1 < 10) continue;
    // Refit after every trial once there are as many runs as terms, and compare with Analyze on the prefix.
    Dataset prefix = d;
    prefix.runs.resize(i + 1);
    AnalysisOptions options;
    options.fit_summary = false;
    StatusOr<Analysis> full = Analyze(prefix, options);
    StatusOr<Analysis> inc = RefitModel(*s, AllTerms(*s));
    ASSERT_EQ(full.ok(), inc.ok()) << "after " << i + 1 << " trials";
    if (!full.ok()) continue;
    SCOPED_TRACE("after " + std::to_string(i + 1) + " trials");
    EXPECT_EQ(inc->aliased, full->aliased);
    if (full->aliased.empty()) ExpectSameFit(*inc, *full);
  }
  EXPECT_EQ(s->n(), 17);
  EXPECT_EQ(s->PureErrorDf(), 4) << "five centre points";
  ExpectClose("pure error SS (published 140.80)", s->PureErrorSs(), 140.8, kIdentityTolerance);
}

TEST(FitStateTest, BlocksAndReplicatesIncrementally) {
  const Dataset d = ChemReactBlocked();
  StatusOr<FitState> s = BuildIncrementally(d, BuildTerms(ModelOrder::kQuadratic, 2));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->PureErrorDf(), 4) << "3 + 3 centre points, within blocks";
  AnalysisOptions options;
  options.fit_summary = false;
  StatusOr<Analysis> full = Analyze(d, options);
  StatusOr<Analysis> inc = RefitModel(*s, AllTerms(*s));
  ASSERT_TRUE(full.ok() && inc.ok());
  ExpectSameFit(*inc, *full);
  // Design-Expert's ChemReact model SS 27.479310 comes out of the incremental path too.
  testing_util::ExpectPrintsAs("model SS", testing_util::FindRow(*inc, "model")->ss, 27.479310, 6);
}

TEST(FitStateTest, RemovingATrialEqualsAnalyzeWithoutIt) {
  const Dataset d = Seed();
  StatusOr<FitState> s = BuildIncrementally(d, BuildTerms(ModelOrder::kQuadratic, 3));
  ASSERT_TRUE(s.ok());
  for (int run : {14, 3}) {  // a replicated centre point, then an edge point
    ASSERT_TRUE(s->RemoveTrial(run).ok());
  }
  EXPECT_EQ(s->RemoveTrial(99).code(), StatusCode::kNotFound);
  Dataset rest = d;
  rest.runs.erase(std::remove_if(rest.runs.begin(), rest.runs.end(),
                                 [](const Observation& o) { return o.run == 14 || o.run == 3; }),
                  rest.runs.end());
  AnalysisOptions options;
  options.fit_summary = false;
  StatusOr<Analysis> full = Analyze(rest, options);
  StatusOr<Analysis> inc = RefitModel(*s, AllTerms(*s));
  ASSERT_TRUE(full.ok() && inc.ok());
  ExpectSameFit(*inc, *full);
  EXPECT_EQ(s->PureErrorDf(), 3);
  // Adding the trials back restores the published analysis (SSE 357.55).
  ASSERT_TRUE(s->AddTrial(d.runs[13].coded, 0, d.runs[13].y, 14).ok());
  ASSERT_TRUE(s->AddTrial(d.runs[2].coded, 0, d.runs[2].y, 3).ok());
  StatusOr<Analysis> back = RefitModel(*s, AllTerms(*s));
  ASSERT_TRUE(back.ok());
  testing_util::ExpectPrintsAs("SSE", testing_util::FindRow(*back, "residual")->ss, 357.55, 2);
}

TEST(FitStateTest, FullAnalysisOnDemandFromTheLiveState) {
  const Dataset d = ChemReactBlocked();
  const AnalysisOptions options;
  StatusOr<std::vector<Term>> model = ResolveModelTerms(options.model, 2);
  ASSERT_TRUE(model.ok());
  StatusOr<FitState> s = BuildIncrementally(d, StateTermsFor(*model, 2, options.fit_summary));
  ASSERT_TRUE(s.ok());
  StatusOr<Analysis> live = AnalyzeFitState(*s, d.factors, d.response, options);
  StatusOr<Analysis> full = Analyze(d, options);
  ASSERT_TRUE(live.ok() && full.ok());
  ExpectSameFit(*live, *full);
  ExpectClose("PRESS", live->fit.press, full->fit.press, kIdentityTolerance);
  ExpectClose("adequate precision", live->fit.adeq_precision, full->fit.adeq_precision, kIdentityTolerance);
  ASSERT_EQ(live->diagnostics.size(), full->diagnostics.size());
  for (size_t i = 0; i < full->diagnostics.size(); ++i) {
    ExpectClose("Cook's D run " + std::to_string(full->diagnostics[i].run), live->diagnostics[i].cooks_distance,
                full->diagnostics[i].cooks_distance, kIdentityTolerance);
  }
  ASSERT_EQ(live->fit_summary.size(), full->fit_summary.size());
  for (size_t i = 0; i < full->fit_summary.size(); ++i) {
    ExpectClose(full->fit_summary[i].model + " sequential SS", live->fit_summary[i].seq_ss,
                full->fit_summary[i].seq_ss, kIdentityTolerance * (1 + full->fit_summary[i].seq_ss));
  }
  EXPECT_EQ(live->canonical.nature, full->canonical.nature);
}

TEST(FitStateTest, ShiftingTheResponseByAMillionChangesOnlyTheIntercept) {
  // Identity: y + c changes the intercept by c and nothing else. The factor never forms y'y - b'X'y, so the
  // residual SS keeps its digits (normal equations would lose about 8 of them here).
  constexpr double kShift = 1e6;
  constexpr double kShiftTolerance = 1e-7;
  Dataset shifted = Seed();
  for (Observation& o : shifted.runs) o.y += kShift;
  StatusOr<FitState> a = BuildIncrementally(Seed(), BuildTerms(ModelOrder::kQuadratic, 3));
  StatusOr<FitState> b = BuildIncrementally(shifted, BuildTerms(ModelOrder::kQuadratic, 3));
  ASSERT_TRUE(a.ok() && b.ok());
  StatusOr<Analysis> fa = RefitModel(*a, AllTerms(*a));
  StatusOr<Analysis> fb = RefitModel(*b, AllTerms(*b));
  ASSERT_TRUE(fa.ok() && fb.ok());
  ExpectClose("SSE", testing_util::FindRow(*fb, "residual")->ss, testing_util::FindRow(*fa, "residual")->ss,
              kShiftTolerance);
  ExpectClose("pure error", b->PureErrorSs(), a->PureErrorSs(), kShiftTolerance);
  ExpectClose("intercept", fb->coefficients[0].estimate - kShift, fa->coefficients[0].estimate, kShiftTolerance);
  for (size_t i = 1; i < fa->coefficients.size(); ++i) {
    ExpectClose(fa->coefficients[i].term, fb->coefficients[i].estimate, fa->coefficients[i].estimate,
                kShiftTolerance);
  }
}

TEST(FitStateTest, RejectsBadTrialsAndLeavesTheStateUnchanged) {
  StatusOr<FitState> s = FitState::Create(2, BuildTerms(ModelOrder::kLinear, 2), 1);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->AddTrial({0.0}, 0, 1.0).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s->AddTrial({0.0, 0.0}, 0, std::nan("")).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s->n(), 0);
  EXPECT_EQ(RefitModel(*s, AllTerms(*s)).status().code(), StatusCode::kFailedPrecondition);
  EXPECT_FALSE(FitState::Create(2, {BuildTerms(ModelOrder::kLinear, 2)[1]}, 1).ok()) << "no intercept first";
}

// Deletion identities: the externally studentized residual and Cook's distance of run i equal what a refit
// without run i gives.
TEST(FitStateTest, DiagnosticsEqualRefitsWithoutEachRun) {
  const Dataset d = ChemReactBlocked();
  // Default options: the model's leverages come out of the fit summary's nested pass.
  StatusOr<Analysis> a = Analyze(d, AnalysisOptions());
  ASSERT_TRUE(a.ok());
  const int p = 7;  // intercept, block, 5 terms
  double leverage_sum = 0;
  for (const RunDiagnostic& diag : a->diagnostics) leverage_sum += diag.leverage;
  ExpectClose("sum of leverages = number of parameters", leverage_sum, p, kIdentityTolerance);
  const double mse = testing_util::FindRow(*a, "residual")->ms;
  for (const RunDiagnostic& diag : a->diagnostics) {
    StatusOr<FitState> s = BuildIncrementally(d, BuildTerms(ModelOrder::kQuadratic, 2));
    ASSERT_TRUE(s.ok());
    ASSERT_TRUE(s->RemoveTrial(diag.run).ok());
    StatusOr<ModelEvaluation> without = EvaluateModel(*s, AllTerms(*s));
    ASSERT_TRUE(without.ok());
    const std::string r = "run " + std::to_string(diag.run);
    const double s_deleted = std::sqrt(without->mse);
    ExpectClose(r + " external studentized", diag.student_external,
                diag.residual / (s_deleted * std::sqrt(1 - diag.leverage)), kIdentityTolerance);
    // Cook's D = sum over runs of (yhat_j - yhat_j(i))^2 / (p MSE).
    double sum = 0;
    for (const RunDiagnostic& other : a->diagnostics) {
      const Observation& o = d.runs[other.run - 1];
      const double yhat_without = FittedValue(without->full, s->Row(o.coded, o.block));
      sum += (other.predicted - yhat_without) * (other.predicted - yhat_without);
    }
    ExpectClose(r + " Cook's distance", diag.cooks_distance, sum / (p * mse), kIdentityTolerance);
    // DFFITS = (yhat_i - yhat_i(i)) / (s_(i) sqrt(h_i)).
    const Observation& self = d.runs[diag.run - 1];
    const double own_without = FittedValue(without->full, s->Row(self.coded, self.block));
    ExpectClose(r + " DFFITS", diag.dffits, (diag.predicted - own_without) / (s_deleted * std::sqrt(diag.leverage)),
                kIdentityTolerance);
    ExpectClose(r + " internal studentized", diag.student_internal,
                diag.residual / std::sqrt(mse * (1 - diag.leverage)), kIdentityTolerance);
  }
}

}  // namespace
}  // namespace fieldtune
