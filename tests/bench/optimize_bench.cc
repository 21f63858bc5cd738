// Benchmarks of Optimize (core/optimize): the seed model (k = 3, BBD, 10 terms) and a k = 8 full quadratic (45 terms) on
// a central composite design. Issue 4 budget for optimisation plus a suggestion batch: < 5 ms (k = 3), < 100 ms (k = 8).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>

#include "core/optimize.h"
#include "tests/bench/bench_data.h"
#include "tests/unit/core/seed_bbd_fixture.h"

namespace fieldtune {
namespace {

ResponseGoal SeedGoal() {
  ResponseGoal r;
  r.name = "success";
  r.model = testing::SeedModel();
  r.desirability.goal = Goal::kMaximize;
  r.observed_min = 30;  // the paper's Table 2: smallest and best observed success rates
  r.observed_max = 74;
  return r;
}

// k = 8: 2^8 factorial + 16 axial points at alpha = 2 + 1 centre point (273 runs, all distinct: 273 design starts),
// full quadratic with fixed pseudo-random coefficients (a saddle, so optima lie on the boundary).
ResponseGoal EightFactorGoal() {
  const int k = 8;
  std::vector<std::vector<double>> design;
  for (int mask = 0; mask < (1 << k); ++mask) {
    std::vector<double> x(k);
    for (int i = 0; i < k; ++i) x[i] = (mask >> i) & 1 ? 1.0 : -1.0;
    design.push_back(x);
  }
  for (int i = 0; i < k; ++i) {
    for (double a : {-2.0, 2.0}) {
      std::vector<double> x(k, 0.0);
      x[i] = a;
      design.push_back(x);
    }
  }
  design.push_back(std::vector<double>(k, 0.0));
  std::vector<Term> terms = BuildTerms(ModelOrder::kQuadratic, k);
  std::vector<double> beta;
  std::uint64_t state = 12345;
  for (size_t t = 0; t < terms.size(); ++t) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    beta.push_back(static_cast<double>(state >> 11) / 9007199254740992.0 * 10.0 - 5.0);
  }
  std::vector<Factor> factors;
  for (int i = 0; i < k; ++i) factors.push_back({bench::FactorKey(i), "", "", 0.0, 10.0});
  ResponseGoal r;
  r.name.assign(1, 'y');
  const int df = static_cast<int>(design.size() - terms.size());
  r.model = testing::ModelFromDesign(factors, design, std::move(terms), std::move(beta), 1.0, df);
  r.desirability.goal = Goal::kMaximize;
  r.observed_min = -20;
  r.observed_max = 20;
  return r;
}

void BM_OptimizeSeedK3(benchmark::State& state) {
  const std::vector<ResponseGoal> responses = {SeedGoal()};
  const OptimizeOptions options;
  for (auto _ : state) {
    StatusOr<OptimizationResult> r = Optimize(responses, options);
    benchmark::DoNotOptimize(r);
    if (!r.ok()) state.SkipWithError(r.status().ToString().c_str());
  }
}
BENCHMARK(BM_OptimizeSeedK3)->Unit(benchmark::kMillisecond);

void BM_OptimizeQuadraticK8(benchmark::State& state) {
  const std::vector<ResponseGoal> responses = {EightFactorGoal()};
  const OptimizeOptions options;
  for (auto _ : state) {
    StatusOr<OptimizationResult> r = Optimize(responses, options);
    benchmark::DoNotOptimize(r);
    if (!r.ok()) state.SkipWithError(r.status().ToString().c_str());
  }
}
BENCHMARK(BM_OptimizeQuadraticK8)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace fieldtune
