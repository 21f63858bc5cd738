// Benchmarks of Suggest (core/suggest): a batch of 5 on the seed study (k = 3, 17 Box–Behnken runs) and on a k = 8
// study (a 277-run central composite design, a full quadratic with noise). Issue 4 budget for
// optimisation plus a suggestion batch: < 5 ms (k = 3), < 100 ms (k = 8).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>

#include "core/design.h"
#include "core/suggest.h"
#include "tests/unit/core/seed_bbd_fixture.h"

namespace fieldtune {
namespace {

StudyState SeedState() {
  StudyState s;
  s.factors = testing::SeedFactors();
  const auto x = testing::SeedBbdCoded();
  const auto y = testing::SeedSuccess();
  for (size_t i = 0; i < x.size(); ++i) {
    s.design.push_back({static_cast<int>(i) + 1, x[i], true});
    s.trials.push_back({x[i], y[i], false});
  }
  return s;
}

// A central composite design from core/design.h: 2^8 factorial + 16 axial points at alpha = 2 + 5 centre runs (277),
// y = 50 + sum (i+1) x_i - sum x_i^2 + 0.5 x_1 x_2 + uniform noise (a fixed LCG sequence, SD about 1).
StudyState EightFactorState() {
  const int k = 8;
  DesignSpec spec;
  spec.type = DesignType::kCentralComposite;
  spec.k = k;
  spec.centre_points = 5;
  spec.alpha_kind = AlphaKind::kCustom;
  spec.alpha_value = 2.0;
  StatusOr<Design> design = GenerateDesign(spec);
  StudyState s;
  if (!design.ok()) return s;
  for (int i = 0; i < k; ++i) s.factors.push_back({"x" + std::to_string(i + 1), "", "", 0.0, 10.0});
  s.region.shape = RegionShape::kSphere;
  s.region.radius = 2.0;
  std::uint64_t state = 12345;
  for (const DesignRun& run : design->runs) {
    const auto& x = run.coded;
    double y = 50 + 0.5 * x[0] * x[1];
    for (int i = 0; i < k; ++i) y += (i + 1) * x[i] - x[i] * x[i];
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    y += (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5) * 3.46;
    s.design.push_back({run.run_order, x, true});
    s.trials.push_back({x, y, false});
  }
  return s;
}

void Run(benchmark::State& state, const StudyState& study) {
  for (auto _ : state) {
    StatusOr<SuggestResult> r = Suggest(study, 5);
    benchmark::DoNotOptimize(r);
    if (!r.ok()) state.SkipWithError(r.status().ToString().c_str());
  }
}

void BM_SuggestBatch5SeedK3(benchmark::State& state) { Run(state, SeedState()); }
BENCHMARK(BM_SuggestBatch5SeedK3)->Unit(benchmark::kMillisecond);

void BM_SuggestBatch5QuadraticK8(benchmark::State& state) { Run(state, EightFactorState()); }
BENCHMARK(BM_SuggestBatch5QuadraticK8)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fieldtune
