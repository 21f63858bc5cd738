// Benchmarks of the binomial response surface (issue 15): (a) FitBinomialGlm of the seed study (17 runs, successes out
// of 300), budget < 0.5 ms, with and without the optimum search; (b) n = 100,000 runs, k = 8, full quadratic (45
// terms) with every per-term LR test, budget 3x the OLS full analysis (Analyze with diagnostics and fit summary) of
// the same settings, measured in the same run: the ratios are printed after the table. The machine is shared: run
// with --benchmark_repetitions=5 and read the best.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <string>

#include "core/analysis.h"
#include "core/binomial_glm.h"
#include "tests/unit/core/seed_binomial_fixture.h"
#include "tests/bench/bench_data.h"

namespace fieldtune {
namespace {

constexpr int kLargeN = 100000;
constexpr int kLargeK = 8;
constexpr int kLargeAttempts = 100;
constexpr double kSeedBudgetMs = 0.5;
constexpr double kLargeBudgetRatio = 3.0;

BinomialDataset SeedDataset() { return testing::SeedBinomialDataset(); }

// The OLS benchmark's settings (bench::RandomDataset) with successes out of 100 drawn from the logit surface
// eta = (TrueQuadratic(x) - 50) / 10 (rates between about 2 % and 98 %).
BinomialDataset LargeDataset() {
  const Dataset ols = bench::RandomDataset(kLargeN, kLargeK);
  BinomialDataset d;
  d.factors = ols.factors;
  d.response = ols.response;
  bench::SplitMix64 rng(bench::kBenchSeed + 7);
  d.runs.reserve(kLargeN);
  for (const Observation& o : ols.runs) {
    const double p = 1.0 / (1.0 + std::exp(-(bench::TrueQuadratic(o.coded) - 50.0) / 10.0));
    int s = 0;
    for (int a = 0; a < kLargeAttempts; ++a) s += rng.Uniform() < p ? 1 : 0;
    d.runs.push_back({o.coded, static_cast<double>(s), kLargeAttempts, o.run});
  }
  return d;
}

void BM_BinomialSeed(benchmark::State& state) {
  const BinomialDataset d = SeedDataset();
  BinomialGlmOptions options;
  options.optimum = state.range(0) != 0;
  double deviance = 0;
  for (auto _ : state) {
    StatusOr<BinomialAnalysis> a = FitBinomialGlm(d, options);
    benchmark::DoNotOptimize(a);
    if (a.ok()) deviance = a->fit.deviance;
  }
  state.counters["deviance"] = deviance;  // 42.1353979 (R)
}
// Arg 0: fit, Wald and LR tests, lack of fit, statistics; arg 1: and the optimum (multi-start SLSQP).
BENCHMARK(BM_BinomialSeed)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_OlsFullAnalysisLarge(benchmark::State& state) {
  const Dataset d = bench::RandomDataset(kLargeN, kLargeK);
  const AnalysisOptions options;  // diagnostics and fit summary: the full analysis
  for (auto _ : state) {
    StatusOr<Analysis> a = Analyze(d, options);
    benchmark::DoNotOptimize(a);
  }
}
BENCHMARK(BM_OlsFullAnalysisLarge)->Unit(benchmark::kMillisecond);

void BM_BinomialLarge(benchmark::State& state) {
  const BinomialDataset d = LargeDataset();
  BinomialGlmOptions options;
  options.optimum = false;  // as the OLS analysis: no optimum (it would start from every distinct setting)
  options.likelihood_ratio_tests = state.range(0) != 0;
  int iterations = 0;
  for (auto _ : state) {
    StatusOr<BinomialAnalysis> a = FitBinomialGlm(d, options);
    benchmark::DoNotOptimize(a);
    if (a.ok()) iterations = a->fit.iterations;
  }
  state.counters["irls_iterations"] = iterations;
}
// Arg 1: with the 44 per-term LR refits (the full analysis); arg 0: fit and Wald tests only.
BENCHMARK(BM_BinomialLarge)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// Keeps each benchmark's best CPU time (ms) over the repetitions for the verdict lines.
class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    benchmark::ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      const double to_ms = 1e3 / benchmark::GetTimeUnitMultiplier(r.time_unit);
      const double ms = r.GetAdjustedCPUTime() * to_ms;
      auto [it, added] = cpu_ms_.emplace(r.benchmark_name(), ms);
      if (!added) it->second = std::min(it->second, ms);  // the best repetition
    }
  }
  double Ms(const std::string& name) const {
    auto it = cpu_ms_.find(name);
    return it == cpu_ms_.end() ? NAN : it->second;
  }

 private:
  std::map<std::string, double> cpu_ms_;
};

}  // namespace
}  // namespace fieldtune

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  fieldtune::RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double seed = reporter.Ms("BM_BinomialSeed/0"), seed_opt = reporter.Ms("BM_BinomialSeed/1");
  const double ols = reporter.Ms("BM_OlsFullAnalysisLarge"), large = reporter.Ms("BM_BinomialLarge/1"),
               large_wald = reporter.Ms("BM_BinomialLarge/0");
  std::cout << "binomial fit of the seed (cpu): " << seed << " ms (budget " << fieldtune::kSeedBudgetMs << " ms: "
            << (seed < fieldtune::kSeedBudgetMs ? "ok" : "OVER") << "); with the optimum " << seed_opt << " ms\n";
  std::cout << "n=100k k=8 (cpu): binomial with LR tests " << large << " ms, OLS full analysis " << ols
            << " ms, ratio " << large / ols << " (budget " << fieldtune::kLargeBudgetRatio << ": "
            << (large / ols <= fieldtune::kLargeBudgetRatio ? "ok" : "OVER") << "); fit + Wald only " << large_wald
            << " ms, ratio " << large_wald / ols << "\n";
  benchmark::Shutdown();
  return 0;
}
