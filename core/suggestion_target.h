// Which response the suggestions work on, from the responses' goals: one rule for GET /suggestions and
// `fieldtune analyze --suggest`. Pure function on value types; thread-safe.
#pragma once

#include <vector>

#include "core/desirability.h"

namespace fieldtune {

struct SuggestionTarget {
  // Two or more responses have a goal: Suggest explores the trials' overall desirability D (maximised) over them.
  bool desirability = false;
  // The responses served, as indices into the goals given: the responses with a goal (desirability), else the one
  // response Suggest works on (the first with a maximize or minimize goal, else the first response).
  std::vector<int> responses;
  // The direction Suggest searches: kMaximize for D; the response's own kMaximize or kMinimize otherwise (any other
  // goal is searched as maximize).
  Goal goal = Goal::kMaximize;
};

// The target for responses with these goals (in study order). Empty `responses` when there is no response.
SuggestionTarget ChooseSuggestionTarget(const std::vector<Goal>& goals);

}  // namespace fieldtune
