// Benchmarks of the analysis engine (issue 2): (a) full Analyze of the seed data; (b) one new trial + incremental
// refit with n = 100,000 trials, 8 factors, quadratic (45 terms), budget < 1 ms; (c) full Analyze from scratch at
// n = 100,000, k = 8, budget < 1/5 of statsmodels' plain QR fit + Type III ANOVA of the same matrix (run.sh).
#include <benchmark/benchmark.h>

#include "core/analysis.h"
#include "core/anova.h"
#include "core/fit_state.h"
#include "tests/bench/bench_data.h"

namespace fieldtune {
namespace {

constexpr int kLargeN = 100000;
constexpr int kLargeK = 8;

// The seed study's 17 runs (JIA et al., Trans. CSAM 2022, 53(5): 86-92, Table 2) in coded units (Box-Behnken).
Dataset SeedDataset() {
  const double runs[17][4] = {{-1, -1, 0, 58}, {1, -1, 0, 62}, {-1, 1, 0, 30}, {1, 1, 0, 71}, {-1, 0, -1, 56},
                              {1, 0, -1, 72},  {-1, 0, 1, 52}, {1, 0, 1, 44},  {0, -1, -1, 74}, {0, 1, -1, 44},
                              {0, -1, 1, 38},  {0, 1, 1, 62},  {0, 0, 0, 45},  {0, 0, 0, 35},  {0, 0, 0, 38},
                              {0, 0, 0, 37},   {0, 0, 0, 49}};
  Dataset d;
  d.factors = {{"omega", "", "rad/s", 2.62, 3.39}, {"theta", "", "deg", 140, 170}, {"lM", "", "mm", 40, 58}};
  d.response = "success";
  for (int i = 0; i < 17; ++i) d.runs.push_back({{runs[i][0], runs[i][1], runs[i][2]}, 0, runs[i][3], i + 1});
  return d;
}

void BM_AnalyzeSeed(benchmark::State& state) {
  const Dataset d = SeedDataset();
  const AnalysisOptions options;
  for (auto _ : state) {
    StatusOr<Analysis> a = Analyze(d, options);
    benchmark::DoNotOptimize(a);
  }
}
BENCHMARK(BM_AnalyzeSeed)->Unit(benchmark::kMicrosecond);

void BM_IncrementalRefit(benchmark::State& state) {
  const Dataset d = bench::RandomDataset(kLargeN, kLargeK);
  const std::vector<Term> terms = BuildTerms(ModelOrder::kQuadratic, kLargeK);
  StatusOr<FitState> fit_state = FitState::Create(kLargeK, terms, 1);
  if (!fit_state.ok() || !fit_state->AddTrials(d.runs).ok()) {
    state.SkipWithError("cannot build the state");
    return;
  }
  std::vector<int> indices(terms.size());
  for (size_t i = 0; i < indices.size(); ++i) indices[i] = static_cast<int>(i);
  bench::SplitMix64 rng(bench::kBenchSeed + 1);
  int run = kLargeN;
  for (auto _ : state) {
    const Observation o = bench::RandomTrial(rng, kLargeK, ++run);
    Status added = fit_state->AddTrial(o.coded, 0, o.y, o.run);
    StatusOr<Analysis> refit = RefitModel(*fit_state, indices);
    benchmark::DoNotOptimize(added);
    benchmark::DoNotOptimize(refit);
  }
  state.counters["n"] = fit_state->n();
  state.counters["terms"] = static_cast<double>(terms.size());
}
BENCHMARK(BM_IncrementalRefit)->Unit(benchmark::kMicrosecond);

void BM_AnalyzeFromScratch(benchmark::State& state) {
  const Dataset d = bench::RandomDataset(kLargeN, kLargeK);
  AnalysisOptions options;
  options.diagnostics = state.range(0) != 0;
  options.fit_summary = state.range(0) != 0;
  double r2 = 0, intercept = 0;
  for (auto _ : state) {
    StatusOr<Analysis> a = Analyze(d, options);
    benchmark::DoNotOptimize(a);
    if (a.ok()) r2 = a->fit.r2, intercept = a->coefficients[0].estimate;
  }
  // Printed beside statsmodels' r2 and intercept on the same data, as a cross-check.
  state.counters["r2"] = r2;
  state.counters["intercept"] = intercept;
}
// Arg 1: everything (diagnostics, fit summary); arg 0: fit + ANOVA + fit statistics, as statsmodels is timed.
BENCHMARK(BM_AnalyzeFromScratch)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fieldtune
