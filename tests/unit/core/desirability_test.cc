// Tests for core/desirability: every Derringer–Suich goal against hand-computed values, the importance-weighted
// geometric mean, and Design-Expert's default limits (the observed range).
#include "core/desirability.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace fieldtune {
namespace {

// Hand-computed values are written to 10 significant digits.
constexpr double kHandTolerance = 1e-9;

DesirabilitySpec Spec(Goal goal, double lower, double upper, double weight = 1.0) {
  DesirabilitySpec s;
  s.goal = goal;
  s.lower = lower;
  s.upper = upper;
  s.weight = weight;
  return s;
}

void ExpectD(const DesirabilitySpec& s, double y, double expected) {
  const double d = IndividualDesirability(s, y);
  std::printf("%s y=%g: expected %.10f actual %.10f\n", GoalName(s.goal), y, expected, d);
  EXPECT_NEAR(d, expected, kHandTolerance);
}

TEST(DesirabilityTest, MaximizeWithWeights) {
  // L = 30, U = 74 (the seed's observed range); y = 52 -> (52 - 30) / 44 = 0.5.
  ExpectD(Spec(Goal::kMaximize, 30, 74, 1.0), 52, 0.5);
  ExpectD(Spec(Goal::kMaximize, 30, 74, 0.5), 52, 0.7071067812);  // 0.5^0.5 = sqrt(0.5)
  ExpectD(Spec(Goal::kMaximize, 30, 74, 2.0), 52, 0.25);          // 0.5^2
  ExpectD(Spec(Goal::kMaximize, 30, 74, 1.0), 63, 0.75);          // 33 / 44
  ExpectD(Spec(Goal::kMaximize, 30, 74, 1.0), 20, 0.0);           // below L
  ExpectD(Spec(Goal::kMaximize, 30, 74, 1.0), 88.7, 1.0);         // above U: capped at 1
}

TEST(DesirabilityTest, Minimize) {
  // L = 10, U = 20; y = 12 -> (20 - 12) / 10 = 0.8.
  ExpectD(Spec(Goal::kMinimize, 10, 20, 1.0), 12, 0.8);
  ExpectD(Spec(Goal::kMinimize, 10, 20, 2.0), 12, 0.64);  // 0.8^2
  ExpectD(Spec(Goal::kMinimize, 10, 20, 1.0), 5, 1.0);
  ExpectD(Spec(Goal::kMinimize, 10, 20, 1.0), 25, 0.0);
}

TEST(DesirabilityTest, TargetWithTwoWeights) {
  // L = 0, T = 10, U = 30, lower-side weight 2, upper-side weight 0.5.
  DesirabilitySpec s = Spec(Goal::kTarget, 0, 30, 2.0);
  s.target = 10;
  s.weight_upper = 0.5;
  ExpectD(s, 5, 0.25);             // ((5 - 0) / 10)^2
  ExpectD(s, 20, 0.7071067812);    // ((30 - 20) / 20)^0.5
  ExpectD(s, 10, 1.0);             // on target
  ExpectD(s, 27.5, 0.3535533906);  // ((30 - 27.5) / 20)^0.5 = 0.125^0.5 = 1 / (2 sqrt 2)
  ExpectD(s, -1, 0.0);
  ExpectD(s, 31, 0.0);
}

TEST(DesirabilityTest, InRangeAndNone) {
  const DesirabilitySpec s = Spec(Goal::kInRange, 1, 2);
  ExpectD(s, 1.5, 1.0);
  ExpectD(s, 1.0, 1.0);
  ExpectD(s, 2.0, 1.0);
  ExpectD(s, 0.5, 0.0);
  ExpectD(s, 2.5, 0.0);
  DesirabilitySpec none;
  ExpectD(none, 123.0, 1.0);
}

TEST(DesirabilityTest, OverallIsImportanceWeightedGeometricMean) {
  // d = (0.5, 0.8), importances (1, 3): D = (0.5^1 * 0.8^3)^(1/4) = 0.256^(1/4); 0.256 = 4^4 / 1000, so
  // D = 4 / 1000^(1/4) = 4 / 5.623413252 = 0.7113117640.
  const double d = OverallDesirability({0.5, 0.8}, {1, 3}, {Goal::kMaximize, Goal::kMinimize});
  std::printf("D(0.5^1, 0.8^3): expected %.10f actual %.10f\n", 0.7113117640, d);
  EXPECT_NEAR(d, 0.7113117640, kHandTolerance);
  // Equal importances: the plain geometric mean sqrt(0.5 * 0.8) = sqrt(0.4) = 0.6324555320.
  EXPECT_NEAR(OverallDesirability({0.5, 0.8}, {3, 3}, {Goal::kMaximize, Goal::kMaximize}), 0.6324555320,
              kHandTolerance);
  // A none goal does not count; a zero d makes D zero; nothing asked for gives 1.
  EXPECT_NEAR(OverallDesirability({0.5, 0.1}, {2, 5}, {Goal::kMaximize, Goal::kNone}), 0.5, kHandTolerance);
  EXPECT_EQ(OverallDesirability({0.0, 0.9}, {1, 1}, {Goal::kMaximize, Goal::kTarget}), 0.0);
  EXPECT_EQ(OverallDesirability({0.3}, {1}, {Goal::kNone}), 1.0);
}

TEST(DesirabilityTest, LimitsDefaultToObservedRange) {
  // Design-Expert: lower = smallest observed (30 %), upper = best observed (74 %) in the seed study.
  DesirabilitySpec s;
  s.goal = Goal::kMaximize;
  StatusOr<DesirabilitySpec> r = ResolveDesirability(s, 30, 74);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(*r->lower, 30);
  EXPECT_EQ(*r->upper, 74);
  EXPECT_EQ(r->importance, 3);
  // A given limit is kept; the other defaults.
  s.upper = 100;
  r = ResolveDesirability(s, 30, 74);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r->lower, 30);
  EXPECT_EQ(*r->upper, 100);
}

TEST(DesirabilityTest, RejectsBadGoals) {
  DesirabilitySpec s = Spec(Goal::kMaximize, 0, 1, 0.05);
  EXPECT_EQ(ResolveDesirability(s, 0, 1).status().code(), StatusCode::kInvalidArgument);  // weight < 0.1
  s.weight = 10.5;
  EXPECT_FALSE(ResolveDesirability(s, 0, 1).ok());  // weight > 10
  s.weight = 1;
  s.importance = 6;
  EXPECT_FALSE(ResolveDesirability(s, 0, 1).ok());  // importance > 5
  s.importance = 0;
  EXPECT_FALSE(ResolveDesirability(s, 0, 1).ok());
  s = Spec(Goal::kTarget, 0, 10);
  EXPECT_FALSE(ResolveDesirability(s, 0, 10).ok());  // no target
  s.target = 10;
  EXPECT_FALSE(ResolveDesirability(s, 0, 10).ok());  // target on U
  s.target = 4;
  s.weight_upper = 11;
  EXPECT_FALSE(ResolveDesirability(s, 0, 10).ok());
  s = Spec(Goal::kMinimize, 5, 5);
  EXPECT_FALSE(ResolveDesirability(s, 0, 10).ok());  // L == U
  DesirabilitySpec missing;
  missing.goal = Goal::kMaximize;
  EXPECT_FALSE(ResolveDesirability(missing, NAN, NAN).ok());  // no limits and no observed range
  DesirabilitySpec none;
  EXPECT_TRUE(ResolveDesirability(none, NAN, NAN).ok());  // none needs nothing
}

TEST(DesirabilityTest, GoalNamesRoundTrip) {
  for (Goal g : {Goal::kNone, Goal::kMaximize, Goal::kMinimize, Goal::kTarget, Goal::kInRange}) {
    StatusOr<Goal> parsed = ParseGoal(GoalName(g));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, g);
  }
  EXPECT_FALSE(ParseGoal("maximise").ok());
}

}  // namespace
}  // namespace fieldtune
