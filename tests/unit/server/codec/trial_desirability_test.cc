// Tests for server/trial_desirability: each trial's overall desirability against values computed by hand from the
// Derringer–Suich definitions (core/desirability.h), default limits from the observed range.
#include "server/codec/trial_desirability.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fieldtune {
namespace {

constexpr double kHand = 1e-12;  // a closed form evaluated by hand in double precision

TEST(TrialDesirabilityTest, DefaultLimitsAndImportanceWeightedGeometricMean) {
  DesirabilitySpec up;  // maximize, limits from the observed range 30..74 (the seed table's lowest and best runs)
  up.goal = Goal::kMaximize;
  up.importance = 4;
  DesirabilitySpec down;  // minimize with given limits 20..30, weight 2
  down.goal = Goal::kMinimize;
  down.lower = 20;
  down.upper = 30;
  down.weight = 2;
  down.importance = 1;
  const std::vector<std::vector<double>> values = {{30, 52, 74, 63}, {25, 22, 18, 29}};
  StatusOr<std::optional<std::vector<double>>> d = TrialDesirability({up, down}, values);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  ASSERT_TRUE(d->has_value());
  ASSERT_EQ((*d)->size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    const double d_up = (values[0][i] - 30.0) / 44.0;
    const double d_down = std::pow(std::clamp((30.0 - values[1][i]) / 10.0, 0.0, 1.0), 2.0);
    const double expected = d_up <= 0 || d_down <= 0 ? 0.0 : std::pow(std::pow(d_up, 4) * d_down, 1.0 / 5.0);
    std::printf("trial %zu: d %.6f, %.6f -> D expected %.12f actual %.12f\n", i, d_up, d_down, expected, (**d)[i]);
    EXPECT_NEAR((**d)[i], expected, kHand);
  }
  EXPECT_EQ((**d)[0], 0.0) << "the lowest run has d = 0 under the default lower limit";
}

TEST(TrialDesirabilityTest, NoRangeYetAndBadInput) {
  DesirabilitySpec up;
  up.goal = Goal::kMaximize;
  StatusOr<std::optional<std::vector<double>>> flat = TrialDesirability({up, up}, {{50, 50}, {1, 2}});
  ASSERT_TRUE(flat.ok());
  EXPECT_FALSE(flat->has_value()) << "a default limit needs two distinct values";
  EXPECT_FALSE(TrialDesirability({up, up}, {{1, 2}, {1}}).ok()) << "a value per trial for every response";
  EXPECT_FALSE(TrialDesirability({up}, {{1, 2}, {1, 2}}).ok()) << "one value list per goal";
  DesirabilitySpec bad = up;
  bad.lower = 5;
  bad.upper = 1;
  EXPECT_FALSE(TrialDesirability({bad, up}, {{1, 2}, {1, 2}}).ok()) << "lower above upper";
}

}  // namespace
}  // namespace fieldtune
