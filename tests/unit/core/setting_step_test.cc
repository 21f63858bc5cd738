// Tests of a factor's resolution (core/setting_step.h) and of Suggest rounding its suggestions to it: every setting
// is the decimal a person types (checked against strtod of that decimal), inside the region, predicted where it is.
#include "core/setting_step.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "core/suggest.h"
#include "tests/unit/core/seed_bbd_fixture.h"

namespace fieldtune {
namespace {

constexpr double kInside = 1e-9;  // coded: the region test's tolerance (core/suggest_search.h)

// The double strtod reads for `value` printed with `decimals` places: the decimal a person would type.
double TypedDecimal(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return std::strtod(text, nullptr);
}

TEST(StepDecimals, CountsTheStepsDecimalPlaces) {
  EXPECT_EQ(StepDecimals(0.01), 2);
  EXPECT_EQ(StepDecimals(0.05), 2);
  EXPECT_EQ(StepDecimals(0.25), 2);
  EXPECT_EQ(StepDecimals(5), 0);
  EXPECT_EQ(StepDecimals(0.001), 3);
  EXPECT_EQ(StepDecimals(1.0 / 3.0), -1);
  EXPECT_EQ(StepDecimals(0), -1);
  EXPECT_EQ(StepDecimals(-0.1), -1);
}

TEST(RoundToStep, GivesTheDoubleOfTheTypedDecimal) {
  // The numbers: a suggested omega of 3.23585 rad/s at 0.01 rad/s is 3.24, the double of "3.24".
  EXPECT_EQ(RoundToStep(3.23585, 0.01), 3.24);
  EXPECT_EQ(RoundToStep(0.81821, 0.01), 0.82);
  EXPECT_EQ(RoundToStep(3.3899999999999997, 0.01), 3.39);
  EXPECT_EQ(RoundToStep(152.994, 0.5), 153.0);
  EXPECT_EQ(RoundToStep(0.30000000000000004, 0.1), 0.3);
  // Every hundredth from -50 to 50, pushed a third of a step either way, against strtod of its decimal.
  int checked = 0;
  for (int i = -5000; i <= 5000; ++i) {
    for (double nudge : {-0.0033, 0.0, 0.0033}) {
      const double x = i / 100.0 + nudge;
      const double rounded = RoundToStep(x, 0.01);
      ASSERT_EQ(rounded, TypedDecimal(i / 100.0, 2)) << "x " << x;
      ++checked;
    }
  }
  std::printf("RoundToStep(x, 0.01): %d values equal strtod of their decimal\n", checked);
  // A step with no short decimal: the plain multiple.
  EXPECT_DOUBLE_EQ(RoundToStep(1.0, 1.0 / 3.0), 1.0);
  EXPECT_EQ(RoundToStep(1.234, 0.0), 1.234);
}

TEST(OnStepGrid, AcceptsTypedMultiplesOnly) {
  EXPECT_TRUE(OnStepGrid(2.62, 0.01));
  EXPECT_TRUE(OnStepGrid(3.39, 0.01));
  EXPECT_TRUE(OnStepGrid(140, 5));
  EXPECT_FALSE(OnStepGrid(2.62, 0.05));
  EXPECT_FALSE(OnStepGrid(3.005, 0.01));
}

StudyState SeedState() {
  StudyState s;
  s.factors = testing::SeedFactors();
  s.response = "success";
  const auto x = testing::SeedBbdCoded();
  const auto y = testing::SeedSuccess();
  for (size_t i = 0; i < x.size(); ++i) {
    s.design.push_back({static_cast<int>(i) + 1, x[i], true});
    s.trials.push_back({x[i], y[i], false});
  }
  return s;
}

// Every suggestion of `r` on its factors' grids, its coded settings those of its natural ones, inside the region.
void ExpectOnGridInside(const StudyState& s, const SuggestResult& r, double radius) {
  for (const Suggestion& g : r.suggestions) {
    double norm2 = 0;
    for (size_t i = 0; i < s.factors.size(); ++i) {
      const int d = StepDecimals(s.step[i]);
      EXPECT_EQ(g.actual[i], TypedDecimal(g.actual[i], d)) << s.factors[i].key << " " << g.actual[i];
      EXPECT_TRUE(OnStepGrid(g.actual[i], s.step[i])) << s.factors[i].key << " " << g.actual[i];
      EXPECT_EQ(g.coded[i], s.factors[i].ToCoded(g.actual[i]));
      EXPECT_LE(std::abs(g.coded[i]), radius + kInside);
      norm2 += g.coded[i] * g.coded[i];
    }
    if (s.region.shape == RegionShape::kSphere) {
      EXPECT_LE(std::sqrt(norm2), radius + kInside);
    }
  }
}

TEST(Suggest, RoundsSuggestionsToTheFactorsSteps) {
  StudyState s = SeedState();
  const StatusOr<SuggestResult> exact = Suggest(s, 5);
  s.step = {0.01, 5, 2};  // 0.01 rad/s, and coarse: 5 degrees, 2 mm (the seed's low/high are multiples of each)
  const StatusOr<SuggestResult> stepped = Suggest(s, 5);
  ASSERT_TRUE(exact.ok() && stepped.ok());
  ASSERT_EQ(stepped->suggestions.size(), 5u);
  ExpectOnGridInside(s, *stepped, 1.0);
  // The first suggestion is chosen before any rounding, so the stepped one is the exact one rounded: with low and
  // high on the grid the nearest multiple stays in the cube, within half a step per factor.
  const Suggestion& a = exact->suggestions.front();
  const Suggestion& b = stepped->suggestions.front();
  EXPECT_EQ(a.reason, b.reason);
  for (size_t i = 0; i < s.factors.size(); ++i) {
    std::printf("%s: exact %.6f stepped %s\n", s.factors[i].key.c_str(), a.actual[i],
                std::to_string(b.actual[i]).c_str());
    EXPECT_LE(std::abs(a.actual[i] - b.actual[i]), 0.5 * s.step[i] + 1e-12);
  }
  // Rounded picks keep the batch's spacing.
  for (size_t i = 0; i < stepped->suggestions.size(); ++i) {
    for (size_t j = i + 1; j < stepped->suggestions.size(); ++j) {
      const auto& p = stepped->suggestions[i].coded;
      const auto& q = stepped->suggestions[j].coded;
      double d2 = 0;
      for (size_t m = 0; m < p.size(); ++m) d2 += (p[m] - q[m]) * (p[m] - q[m]);
      if (stepped->suggestions[i].reason == SuggestionReason::kConfirm &&
          stepped->suggestions[j].reason == SuggestionReason::kConfirm) {
        continue;  // replicates share their setting
      }
      EXPECT_GE(std::sqrt(d2), SuggestOptions{}.min_distance);
    }
  }
}

TEST(Suggest, RoundsTowardsTheCentreWhenTheNearestMultipleLeavesTheRegion) {
  // 3.39 rad/s (the seed's high, where the recommendation is) is no multiple of 0.05: the nearest, 3.40, leaves the
  // cube, so the suggestion is at 3.35, the multiple towards the centre.
  StudyState s = SeedState();
  s.step = {0.05, 5, 2};
  const StatusOr<SuggestResult> r = Suggest(s, 1);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->suggestions.size(), 1u);
  const Suggestion& g = r->suggestions[0];
  ASSERT_NEAR(r->recommended_actual[0], 3.39, 1e-6) << "the seed's recommendation is the omega = 3.39 corner";
  EXPECT_EQ(g.reason, SuggestionReason::kConfirm);
  EXPECT_EQ(g.actual, (std::vector<double>{3.35, 140, 40}));
  EXPECT_LE(g.coded[0], 1.0);
}

TEST(Suggest, RoundedSuggestionsStayInsideTheSphere) {
  StudyState s = SeedState();
  s.region = SphereThrough(testing::SeedBbdCoded());  // radius sqrt(2): picks on its surface round outwards half the time
  s.step = {0.05, 5, 2};
  const StatusOr<SuggestResult> r = Suggest(s, 6);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_FALSE(r->suggestions.empty());
  ExpectOnGridInside(s, *r, s.region.radius);
}

TEST(Suggest, LeavesPlannedRunsAsPlanned) {
  StudyState s;
  s.factors = testing::SeedFactors();
  s.design.push_back({1, {0.3, -0.7, 0.1}, false});  // a custom run off every grid
  s.step = {0.05, 5, 2};
  const StatusOr<SuggestResult> r = Suggest(s, 1);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->suggestions.size(), 1u);
  EXPECT_EQ(r->suggestions[0].reason, SuggestionReason::kPlanned);
  EXPECT_EQ(r->suggestions[0].coded, (std::vector<double>{0.3, -0.7, 0.1}));
}

TEST(Suggest, RefusesAStepPerFactorMismatch) {
  StudyState s = SeedState();
  s.step = {0.01};
  EXPECT_FALSE(Suggest(s, 1).ok());
  s.step = {0.01, -1, 0};
  EXPECT_FALSE(Suggest(s, 1).ok());
}

}  // namespace
}  // namespace fieldtune
