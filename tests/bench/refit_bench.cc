// The live refit after one new trial (issue 18): ModelCache::Apply of one trial — the incremental analysis update
// (core/incremental_analysis.h, O(p^2)), its O(p^3) analysis and the snapshot's publication — with the study already
// holding n = 100 or n = 100,000 trials at distinct random settings, k = 3 and k = 8, quadratic model with the fit
// summary. run.sh prints mean(n = 100,000) / mean(n = 100) per k (budget <= 2: the refit cost does not grow with n).
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "server/live/model_cache.h"
#include "tests/bench/bench_data.h"

namespace fieldtune {
namespace {

Study BenchStudy(int k) {
  Study s;
  s.id = 1;
  for (int i = 0; i < k; ++i) s.factors.push_back({bench::FactorKey(i), "", "", -1.0, 1.0});
  ResponseDef r;
  r.key = "y";
  r.goal = "maximize";
  s.responses = {r};
  return s;
}

Trial ToTrial(const Observation& o, std::int64_t id) {
  Trial t;
  t.id = id;
  t.study_id = 1;
  t.cursor = id;
  t.data.settings = o.coded;  // factors span [-1, 1]: natural = coded
  t.data.responses["y"] = ResponseValue{o.y, std::nullopt, std::nullopt};
  return t;
}

// range(0): k; range(1): trials already in the study.
void BM_LiveRefit(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const int n = static_cast<int>(state.range(1));
  const Dataset d = bench::RandomDataset(n, k);
  std::vector<Trial> trials;
  trials.reserve(n);
  for (const Observation& o : d.runs) trials.push_back(ToTrial(o, o.run));
  ModelCache cache(nullptr);
  cache.Load(BenchStudy(k), trials);
  trials.clear();
  bench::SplitMix64 rng(bench::kBenchSeed + 7);
  std::int64_t id = n;
  for (auto _ : state) {
    ++id;
    const Trial t = ToTrial(bench::RandomTrial(rng, k, static_cast<int>(id)), id);
    cache.Apply({Change{1, std::nullopt, {t}}});
    benchmark::DoNotOptimize(cache.Get(1));
  }
  const ResponseModel* m = cache.Get(1)->Find("y");
  if (m == nullptr || !m->estimable) state.SkipWithError("the model is not estimable");
  state.counters["n"] = m ? m->n : 0;
}
BENCHMARK(BM_LiveRefit)->Args({3, 100})->Args({3, 100000})->Args({8, 100})->Args({8, 100000})
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace fieldtune
