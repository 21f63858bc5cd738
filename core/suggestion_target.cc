// The one rule for the response Suggest works on.
#include "core/suggestion_target.h"

namespace fieldtune {

SuggestionTarget ChooseSuggestionTarget(const std::vector<Goal>& goals) {
  SuggestionTarget target;
  for (int i = 0; i < static_cast<int>(goals.size()); ++i) {
    if (goals[i] != Goal::kNone) target.responses.push_back(i);
  }
  if (target.responses.size() >= 2) {
    target.desirability = true;
    return target;
  }
  target.responses.clear();
  if (goals.empty()) return target;
  int index = 0;
  for (int i = 0; i < static_cast<int>(goals.size()); ++i) {
    if (goals[i] == Goal::kMaximize || goals[i] == Goal::kMinimize) {
      index = i;
      break;
    }
  }
  target.responses.push_back(index);
  target.goal = goals[index] == Goal::kMinimize ? Goal::kMinimize : Goal::kMaximize;
  return target;
}

}  // namespace fieldtune
