// Test fixture: the seed study (seed_bbd_fixture.h: JIA et al., Trans. CSAM 2022, Table 2, coded Box-Behnken) as
// binomial data, each run's rate x 3 successes out of 3 x 100 attempts. Test-only.
#pragma once

#include "core/binomial_glm.h"
#include "tests/unit/core/seed_bbd_fixture.h"

namespace fieldtune::testing {

inline constexpr double kSeedAttempts = 300;

inline BinomialDataset SeedBinomialDataset() {
  BinomialDataset d;
  d.factors = SeedFactors();
  d.response = "success";
  const std::vector<std::vector<double>> coded = SeedBbdCoded();
  const std::vector<double> success = SeedSuccess();
  for (size_t i = 0; i < coded.size(); ++i) {
    d.runs.push_back({coded[i], success[i] / 100.0 * kSeedAttempts, kSeedAttempts, static_cast<int>(i) + 1});
  }
  return d;
}

}  // namespace fieldtune::testing
