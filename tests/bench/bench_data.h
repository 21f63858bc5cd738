// Deterministic benchmark data shared with tests/bench/statsmodels_baseline.py: splitmix64 uniforms, coded settings
// in [-1, 1]^k, and y = a fixed full quadratic + N(0, 1) noise (Box-Muller). Test-only; thread-compatible.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/analysis.h"

namespace fieldtune::bench {

inline constexpr uint64_t kBenchSeed = 20221005;

// "x1", "x2", ...: factor i's key. Appended rather than "x" + std::to_string(...): once inlined after such a loop,
// GCC 12 reports a false -Wrestrict (its bug 105329) for that, and for assigning a literal to a std::string (hence
// the assign(1, 'y') below and in optimize_bench.cc).
inline std::string FactorKey(int i) {
  std::string key = "x";
  key += std::to_string(i + 1);
  return key;
}

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }  // [0, 1)

 private:
  uint64_t state_;
};

// The true surface: 50 + sum (i+1) x_i + sum 0.5 (-1)^(i+j) x_i x_j - sum (i+1)/2 x_i^2.
inline double TrueQuadratic(const std::vector<double>& x) {
  const int k = static_cast<int>(x.size());
  double y = 50;
  for (int i = 0; i < k; ++i) y += (i + 1) * x[i] - 0.5 * (i + 1) * x[i] * x[i];
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j) y += ((i + j) % 2 == 0 ? 0.5 : -0.5) * x[i] * x[j];
  return y;
}

// One trial: k uniforms for the settings, then two for the noise.
inline Observation RandomTrial(SplitMix64& rng, int k, int run) {
  Observation o;
  o.coded.resize(k);
  for (int i = 0; i < k; ++i) o.coded[i] = 2.0 * rng.Uniform() - 1.0;
  const double u1 = rng.Uniform(), u2 = rng.Uniform();
  const double noise = std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(2.0 * M_PI * u2);
  o.y = TrueQuadratic(o.coded) + noise;
  o.run = run;
  return o;
}

inline Dataset RandomDataset(int n, int k, uint64_t seed = kBenchSeed) {
  Dataset d;
  for (int i = 0; i < k; ++i) d.factors.push_back({FactorKey(i), "", "", -1.0, 1.0});
  d.response.assign(1, 'y');
  SplitMix64 rng(seed);
  d.runs.reserve(n);
  for (int r = 0; r < n; ++r) d.runs.push_back(RandomTrial(rng, k, r + 1));
  return d;
}

}  // namespace fieldtune::bench
