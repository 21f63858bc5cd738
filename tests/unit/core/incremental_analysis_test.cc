// IncrementalAnalysis against Analyze() on the same data, after trials are added one at a time, removed (exclusion),
// corrected and added back: the same coefficients, ANOVA, fit statistics, fit summary, equation, contribution and
// canonical analysis to round-off (an exact identity: the same least-squares problem, factored two ways), the run
// statistics left out, and Analyze's error for too few runs. Data: the seed study (tests/data/tea_bbd_midpoint.csv,
// JIA et al. 2022, Table 2) and a reproducible pseudo-random 3-factor study with distinct settings.
#include "core/incremental_analysis.h"

#include <cmath>
#include <cstdint>
#include <gtest/gtest.h>

#include "core/analysis.h"
#include "tests/unit/core/analysis_test_util.h"

namespace fieldtune {
namespace {

using testing_util::ExpectClose;

// The same least-squares problem solved by Givens updates (incremental) and by one Householder QR (Analyze):
// agreement to round-off, relative to max(1, |value|).
constexpr double kIdentityTolerance = 1e-9;

void ExpectSame(const std::string& what, double incremental, double full) {
  if (std::isnan(full)) {
    EXPECT_TRUE(std::isnan(incremental)) << what << ": expected NaN, actual " << incremental;
    return;
  }
  ExpectClose(what, incremental, full, kIdentityTolerance * std::max(1.0, std::fabs(full)));
}

Dataset Seed() {
  return testing_util::MakeDataset(testing_util::ReadFixture("tea_bbd_midpoint.csv"),
                                   {{"omega", "omega", "rad/s", 2.62, 3.39}, {"theta", "theta", "deg", 140, 170},
                                    {"lM", "lM", "mm", 40, 58}},
                                   {"omega", "theta", "lM"}, "success");
}

// 60 runs at distinct pseudo-random coded settings in [-1, 1]^3 around a known quadratic (splitmix64, fixed seed).
Dataset Scattered() {
  Dataset d = Seed();
  d.runs.clear();
  std::uint64_t s = 20261217;
  auto uniform = [&s] {
    s += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = s;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) / 9007199254740992.0;
  };
  for (int i = 0; i < 60; ++i) {
    Observation o;
    for (int j = 0; j < 3; ++j) o.coded.push_back(2 * uniform() - 1);
    const double a = o.coded[0], b = o.coded[1], c = o.coded[2];
    o.y = 50 + 4 * a - 3 * b + 2 * a * b - 5 * a * a - 2 * c * c + 3 * (uniform() - 0.5);
    o.run = 100 + i;
    d.runs.push_back(o);
  }
  return d;
}

// Everything Current() computes against Analyze() of `data`; the run statistics are absent.
void ExpectMatchesAnalyze(const IncrementalAnalysis& live, const Dataset& data) {
  AnalysisOptions options;
  StatusOr<Analysis> full = Analyze(data, options);
  StatusOr<Analysis> inc = live.Current();
  ASSERT_TRUE(full.ok()) << full.status().message();
  ASSERT_TRUE(inc.ok()) << inc.status().message();
  EXPECT_EQ(inc->n, full->n);
  EXPECT_EQ(inc->model, full->model);
  EXPECT_EQ(inc->terms, full->terms);
  EXPECT_EQ(inc->aliased, full->aliased);
  ASSERT_EQ(inc->coefficients.size(), full->coefficients.size());
  for (size_t i = 0; i < full->coefficients.size(); ++i) {
    const CoefficientRow &a = inc->coefficients[i], &b = full->coefficients[i];
    ExpectSame(b.term + " estimate", a.estimate, b.estimate);
    ExpectSame(b.term + " SE", a.std_error, b.std_error);
    ExpectSame(b.term + " t", a.t, b.t);
    ExpectSame(b.term + " p", a.p, b.p);
    ExpectSame(b.term + " CI low", a.ci_low, b.ci_low);
    ExpectSame(b.term + " VIF", a.vif, b.vif);
  }
  ASSERT_EQ(inc->anova.size(), full->anova.size());
  for (size_t i = 0; i < full->anova.size(); ++i) {
    const AnovaRow &a = inc->anova[i], &b = full->anova[i];
    EXPECT_EQ(a.source, b.source);
    EXPECT_EQ(a.df, b.df) << b.source;
    ExpectSame(b.source + " SS", a.ss, b.ss);
    ExpectSame(b.source + " MS", a.ms, b.ms);
    ExpectSame(b.source + " F", a.f, b.f);
    ExpectSame(b.source + " p", a.p, b.p);
  }
  ExpectSame("std dev", inc->fit.std_dev, full->fit.std_dev);
  ExpectSame("mean", inc->fit.mean, full->fit.mean);
  ExpectSame("CV", inc->fit.cv_pct, full->fit.cv_pct);
  ExpectSame("R2", inc->fit.r2, full->fit.r2);
  ExpectSame("adj R2", inc->fit.adj_r2, full->fit.adj_r2);
  ASSERT_EQ(inc->fit_summary.size(), full->fit_summary.size());
  for (size_t i = 0; i < full->fit_summary.size(); ++i) {
    const FitSummaryRow &a = inc->fit_summary[i], &b = full->fit_summary[i];
    EXPECT_EQ(a.model, b.model);
    EXPECT_EQ(a.seq_df, b.seq_df) << b.model;
    EXPECT_EQ(a.lof_df, b.lof_df) << b.model;
    ExpectSame(b.model + " seq SS", a.seq_ss, b.seq_ss);
    ExpectSame(b.model + " seq p", a.seq_p, b.seq_p);
    ExpectSame(b.model + " LOF SS", a.lof_ss, b.lof_ss);
    ExpectSame(b.model + " R2", a.r2, b.r2);
    ExpectSame(b.model + " adj R2", a.adj_r2, b.adj_r2);
    EXPECT_EQ(a.aliased, b.aliased) << b.model;
    EXPECT_EQ(a.suggested, b.suggested) << b.model;
    EXPECT_TRUE(std::isnan(a.press) && std::isnan(a.pred_r2)) << b.model << ": PRESS needs the pass over the runs";
  }
  ASSERT_EQ(inc->contribution.size(), full->contribution.size());
  for (size_t i = 0; i < full->contribution.size(); ++i) {
    EXPECT_EQ(inc->contribution[i].factor, full->contribution[i].factor);
    ExpectSame("K " + full->contribution[i].factor, inc->contribution[i].k, full->contribution[i].k);
  }
  EXPECT_EQ(inc->canonical.available, full->canonical.available);
  EXPECT_EQ(inc->canonical.nature, full->canonical.nature);
  ASSERT_EQ(inc->canonical.eigenvalues.size(), full->canonical.eigenvalues.size());
  for (size_t i = 0; i < full->canonical.eigenvalues.size(); ++i) {
    ExpectSame("eigenvalue", inc->canonical.eigenvalues[i], full->canonical.eigenvalues[i]);
  }
  for (size_t i = 0; i < full->canonical.stationary_coded.size(); ++i) {
    ExpectSame("stationary point", inc->canonical.stationary_coded[i], full->canonical.stationary_coded[i]);
  }
  ASSERT_EQ(inc->fitted.beta.size(), full->fitted.beta.size());
  for (size_t i = 0; i < full->fitted.beta.size(); ++i) ExpectSame("beta", inc->fitted.beta[i], full->fitted.beta[i]);
  ExpectSame("sigma2", inc->fitted.sigma2, full->fitted.sigma2);
  EXPECT_EQ(inc->fitted.df_residual, full->fitted.df_residual);
  // Left out: the run statistics and the warnings they raise (Analyze adds those after the model's own).
  EXPECT_TRUE(std::isnan(inc->fit.press) && std::isnan(inc->fit.pred_r2) && std::isnan(inc->fit.adeq_precision));
  EXPECT_TRUE(inc->diagnostics.empty());
  EXPECT_TRUE(inc->fitted.design_points.empty());
  ASSERT_LE(inc->warnings.size(), full->warnings.size());
  for (size_t i = 0; i < inc->warnings.size(); ++i) EXPECT_EQ(inc->warnings[i], full->warnings[i]);
}

IncrementalAnalysis Empty() {
  StatusOr<IncrementalAnalysis> live = IncrementalAnalysis::Create(Seed().factors, "success", AnalysisOptions{});
  EXPECT_TRUE(live.ok()) << live.status().message();
  return std::move(live).value();
}

TEST(IncrementalAnalysisTest, TrialByTrialEqualsAnalyzeOfTheSeed) {
  const Dataset seed = Seed();
  IncrementalAnalysis live = Empty();
  Dataset prefix = seed;
  prefix.runs.clear();
  for (const Observation& o : seed.runs) {
    ASSERT_TRUE(live.Add(o).ok());
    prefix.runs.push_back(o);
    if (prefix.runs.size() >= 10) ExpectMatchesAnalyze(live, prefix);  // 10 parameters: estimable from 10 runs
  }
  EXPECT_EQ(live.n(), 17);
}

TEST(IncrementalAnalysisTest, TooFewRunsIsAnalyzesError) {
  const Dataset seed = Seed();
  IncrementalAnalysis live = Empty();
  Dataset prefix = seed;
  prefix.runs.resize(6);
  for (const Observation& o : prefix.runs) ASSERT_TRUE(live.Add(o).ok());
  StatusOr<Analysis> full = Analyze(prefix, AnalysisOptions{});
  StatusOr<Analysis> inc = live.Current();
  ASSERT_FALSE(full.ok());
  ASSERT_FALSE(inc.ok());
  EXPECT_EQ(inc.status().code(), full.status().code());
  EXPECT_EQ(inc.status().message(), full.status().message());
}

TEST(IncrementalAnalysisTest, ExclusionCorrectionAndInclusionEqualAnalyze) {
  for (const Dataset& data : {Seed(), Scattered()}) {
    IncrementalAnalysis live = Empty();
    for (const Observation& o : data.runs) ASSERT_TRUE(live.Add(o).ok());
    ExpectMatchesAnalyze(live, data);

    // Exclusion of the third run (a factorial point in the seed).
    Dataset excluded = data;
    const Observation third = data.runs[2];
    excluded.runs.erase(excluded.runs.begin() + 2);
    ASSERT_TRUE(live.Remove(third.run).ok());
    EXPECT_EQ(live.n(), static_cast<int>(data.runs.size()) - 1);
    ExpectMatchesAnalyze(live, excluded);
    EXPECT_EQ(live.Remove(third.run).code(), StatusCode::kNotFound);

    // Correction of the last run's value (a centre replicate in the seed), then of a run's settings.
    Dataset corrected = excluded;
    corrected.runs.back().y += 10;
    ASSERT_TRUE(live.Replace(corrected.runs.back()).ok());
    ExpectMatchesAnalyze(live, corrected);
    corrected.runs[0].coded = {0.25, -0.5, 0.75};
    ASSERT_TRUE(live.Replace(corrected.runs[0]).ok());
    ExpectMatchesAnalyze(live, corrected);

    // A bad correction changes nothing; an unknown run is NotFound.
    Observation bad = corrected.runs[1];
    bad.y = std::nan("");
    EXPECT_EQ(live.Replace(bad).code(), StatusCode::kInvalidArgument);
    ExpectMatchesAnalyze(live, corrected);
    Observation unknown = corrected.runs[1];
    unknown.run = 9999;
    EXPECT_EQ(live.Replace(unknown).code(), StatusCode::kNotFound);

    // Inclusion: the excluded run back.
    ASSERT_TRUE(live.Add(third).ok());
    corrected.runs.push_back(third);
    ExpectMatchesAnalyze(live, corrected);
  }
}

}  // namespace
}  // namespace fieldtune
