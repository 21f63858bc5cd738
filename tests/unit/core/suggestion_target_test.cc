// Tests of ChooseSuggestionTarget (core/suggestion_target.h): the response Suggest works on, by the rule the API and
// the CLI share (exact identities: which indices, which direction).
#include "core/suggestion_target.h"

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

TEST(SuggestionTargetTest, OneGoalIsThatResponseInItsDirection) {
  SuggestionTarget t = ChooseSuggestionTarget({Goal::kNone, Goal::kMinimize, Goal::kNone});
  EXPECT_FALSE(t.desirability);
  EXPECT_EQ(t.responses, std::vector<int>({1}));
  EXPECT_EQ(t.goal, Goal::kMinimize);
}

TEST(SuggestionTargetTest, TwoGoalsAreTheOverallDesirabilityMaximised) {
  SuggestionTarget t = ChooseSuggestionTarget({Goal::kMinimize, Goal::kNone, Goal::kTarget});
  EXPECT_TRUE(t.desirability);
  EXPECT_EQ(t.responses, std::vector<int>({0, 2}));
  EXPECT_EQ(t.goal, Goal::kMaximize);
}

TEST(SuggestionTargetTest, NoGoalIsTheFirstResponseMaximised) {
  SuggestionTarget t = ChooseSuggestionTarget({Goal::kNone, Goal::kNone});
  EXPECT_FALSE(t.desirability);
  EXPECT_EQ(t.responses, std::vector<int>({0}));
  EXPECT_EQ(t.goal, Goal::kMaximize);
}

TEST(SuggestionTargetTest, ATargetGoalAloneIsSearchedAsMaximize) {
  // One goal that is neither maximize nor minimize: the rule falls back to the first response, searched upward.
  SuggestionTarget t = ChooseSuggestionTarget({Goal::kNone, Goal::kTarget});
  EXPECT_EQ(t.responses, std::vector<int>({0}));
  EXPECT_EQ(t.goal, Goal::kMaximize);
}

TEST(SuggestionTargetTest, NoResponseIsNoTarget) {
  SuggestionTarget t = ChooseSuggestionTarget({});
  EXPECT_FALSE(t.desirability);
  EXPECT_TRUE(t.responses.empty());
}

}  // namespace
}  // namespace fieldtune
