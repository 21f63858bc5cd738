// Benchmarks of Suggest (core/suggest) and Recommend against the frozen pre-surrogate Suggest
// (tests/bench/baseline_suggest_v1.*, main fd50ed4) on the same studies in the same run. Issue 10 budgets: k = 3 with
// 60 trials, 5 suggestions < 20 ms; k = 8 with 200 trials < 300 ms; the seed's recommendation (k = 3, 17 trials)
// a few ms at most (/optimum < 5 ms p50 through the API). Compare BM_Suggest* with BM_Baseline* of the same study.
// Issue 15's logit surface (Surrogate::FromBinomial) on the seed as successes out of 100: the surface alone with its
// Matérn residual (/1) against the bare GLM surface (/0, amplitude 0) in the same run, and Suggest / Recommend on it.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>

#include "core/binomial_glm.h"
#include "core/design.h"
#include "core/optimize.h"
#include "core/suggest.h"
#include "core/surrogate.h"
#include "tests/bench/baseline_suggest_v1.h"
#include "tests/bench/bench_data.h"
#include "tests/unit/core/seed_bbd_fixture.h"

namespace fieldtune {
namespace {

// A fixed LCG: uniform noise in [-0.5, 0.5) * width (deterministic across runs and machines).
struct Noise {
  std::uint64_t state = 12345;
  double Next(double width) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5) * width;
  }
};

// The seed study (17 Box–Behnken runs of the paper's Table 2), success rates out of 100 attempts, bounds 0..100.
StudyState SeedState() {
  StudyState s;
  s.factors = testing::SeedFactors();
  s.min_value = 0;
  s.max_value = 100;
  const auto x = testing::SeedBbdCoded();
  const auto y = testing::SeedSuccess();
  for (size_t i = 0; i < x.size(); ++i) {
    s.design.push_back({static_cast<int>(i) + 1, x[i], true});
    s.trials.push_back({x[i], y[i], false, 100});
  }
  return s;
}

// The seed study after a long season: its 17 runs plus 43 trials at Halton settings, valued by the paper's quadratic
// plus noise (SD about 5 points, clipped to 0..100): 60 trials.
StudyState SeedSeason60() {
  StudyState s = SeedState();
  const FittedModel model = testing::SeedModel();
  Noise noise;
  for (const auto& u : HaltonPoints(3, 43, 1)) {
    std::vector<double> x = {2 * u[0] - 1, 2 * u[1] - 1, 2 * u[2] - 1};
    const double y = std::clamp(Predict(model, x).mean + noise.Next(17.3), 0.0, 100.0);
    s.trials.push_back({x, y, false, 100});
  }
  return s;
}

// k = 8: 200 trials at Halton settings of the cube, y = 50 + sum (i+1) x_i - sum x_i^2 + 0.5 x_1 x_2 + noise (SD 1).
StudyState EightFactor200() {
  const int k = 8;
  StudyState s;
  for (int i = 0; i < k; ++i) s.factors.push_back({bench::FactorKey(i), "", "", 0.0, 10.0});
  Noise noise;
  for (const auto& u : HaltonPoints(k, 200, 1)) {
    std::vector<double> x(k);
    for (int i = 0; i < k; ++i) x[i] = 2 * u[i] - 1;
    double y = 50 + 0.5 * x[0] * x[1];
    for (int i = 0; i < k; ++i) y += (i + 1) * x[i] - x[i] * x[i];
    s.trials.push_back({x, y + noise.Next(3.46), false, 0});
  }
  return s;
}

template <typename F>
void Run(benchmark::State& state, const StudyState& study, F suggest) {
  for (auto _ : state) {
    StatusOr<SuggestResult> r = suggest(study);
    benchmark::DoNotOptimize(r);
    if (!r.ok()) state.SkipWithError(r.status().ToString().c_str());
  }
}

auto Current(int count) {
  return [count](const StudyState& s) { return Suggest(s, count); };
}
auto Baseline(int count) {
  return [count](const StudyState& s) { return baseline_v1::BaselineSuggest(s, count); };
}

void BM_SuggestBatch5SeedK3n17(benchmark::State& state) { Run(state, SeedState(), Current(5)); }
void BM_BaselineBatch5SeedK3n17(benchmark::State& state) { Run(state, SeedState(), Baseline(5)); }
void BM_SuggestBatch5K3n60(benchmark::State& state) { Run(state, SeedSeason60(), Current(5)); }
void BM_BaselineBatch5K3n60(benchmark::State& state) { Run(state, SeedSeason60(), Baseline(5)); }
void BM_SuggestBatch5K8n200(benchmark::State& state) { Run(state, EightFactor200(), Current(5)); }
void BM_BaselineBatch5K8n200(benchmark::State& state) { Run(state, EightFactor200(), Baseline(5)); }
BENCHMARK(BM_SuggestBatch5SeedK3n17)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BaselineBatch5SeedK3n17)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SuggestBatch5K3n60)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BaselineBatch5K3n60)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SuggestBatch5K8n200)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BaselineBatch5K8n200)->Unit(benchmark::kMillisecond);

// The recommendation alone (what /optimum adds): cold, and warm-started from the previous call's hyperparameters (the
// server's cache).
void RunRecommend(benchmark::State& state, const StudyState& study, bool warm) {
  SuggestOptions options;
  if (warm) {
    StatusOr<Recommendation> first = Recommend(study);
    if (first.ok()) options.warm_start = first->hyperparameters;
  }
  for (auto _ : state) {
    StatusOr<Recommendation> r = Recommend(study, options);
    benchmark::DoNotOptimize(r);
    if (!r.ok()) state.SkipWithError(r.status().ToString().c_str());
  }
}
void BM_RecommendSeedK3n17(benchmark::State& state) { RunRecommend(state, SeedState(), false); }
void BM_RecommendSeedK3n17Warm(benchmark::State& state) { RunRecommend(state, SeedState(), true); }
void BM_RecommendK3n60(benchmark::State& state) { RunRecommend(state, SeedSeason60(), false); }
void BM_RecommendK3n60Warm(benchmark::State& state) { RunRecommend(state, SeedSeason60(), true); }
BENCHMARK(BM_RecommendSeedK3n17)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RecommendSeedK3n17Warm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RecommendK3n60)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RecommendK3n60Warm)->Unit(benchmark::kMillisecond);

}  // namespace
// The seed study with its quasi-binomial logit surface (StudyState::binomial), successes out of 100 per run.
StudyState SeedBinomialState() {
  StudyState s = SeedState();
  BinomialDataset data;
  data.factors = s.factors;
  data.response = "success";
  for (size_t i = 0; i < s.trials.size(); ++i) {
    data.runs.push_back({s.trials[i].coded, s.trials[i].y, 100.0, static_cast<int>(i) + 1});
  }
  BinomialGlmOptions options;
  options.family = BinomialFamily::kQuasiBinomial;
  options.likelihood_ratio_tests = false;
  options.optimum = false;
  StatusOr<BinomialAnalysis> fit = FitBinomialGlm(data, options);
  if (fit.ok()) s.binomial = fit->model;
  return s;
}

void BM_LogitSurfaceSeed(benchmark::State& state) {
  const StudyState study = SeedBinomialState();
  std::vector<SurrogateTrial> trials;
  for (const StudyTrial& t : study.trials) trials.push_back({t.coded, t.y, t.attempts});
  SurrogateOptions options;
  options.residual = state.range(0) == 1;
  for (auto _ : state) {
    StatusOr<Surrogate> s = Surrogate::FromBinomial(*study.binomial, trials, options);
    benchmark::DoNotOptimize(s);
    if (!s.ok()) state.SkipWithError(s.status().ToString().c_str());
  }
}
BENCHMARK(BM_LogitSurfaceSeed)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
void BM_SuggestBinomialBatch5SeedK3n17(benchmark::State& state) { Run(state, SeedBinomialState(), Current(5)); }
void BM_RecommendBinomialSeedK3n17(benchmark::State& state) { RunRecommend(state, SeedBinomialState(), false); }
// Warm-started from the previous recommendation's hyperparameters (the logit surface's own, in logit units).
void BM_RecommendBinomialSeedK3n17Warm(benchmark::State& state) { RunRecommend(state, SeedBinomialState(), true); }
BENCHMARK(BM_SuggestBinomialBatch5SeedK3n17)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RecommendBinomialSeedK3n17)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RecommendBinomialSeedK3n17Warm)->Unit(benchmark::kMillisecond);

}  // namespace fieldtune
