// D per trial from each response's observed values and goal.
#include "server/codec/trial_desirability.h"

#include <algorithm>
#include <string>

namespace fieldtune {

StatusOr<std::optional<std::vector<double>>> TrialDesirability(const std::vector<DesirabilitySpec>& goals,
                                                               const std::vector<std::vector<double>>& values) {
  if (goals.size() != values.size()) return InvalidArgumentError("desirability: one value list per goal");
  const size_t n = values.empty() ? 0 : values.front().size();
  std::vector<DesirabilitySpec> resolved;
  std::vector<int> importance;
  std::vector<Goal> kinds;
  for (size_t r = 0; r < goals.size(); ++r) {
    if (values[r].size() != n) return InvalidArgumentError("desirability: every response needs a value per trial");
    const bool needs_range = goals[r].goal != Goal::kNone && !(goals[r].lower && goals[r].upper);
    const auto [low, high] = std::minmax_element(values[r].begin(), values[r].end());
    if (needs_range && (n == 0 || !(*low < *high))) return std::optional<std::vector<double>>();
    StatusOr<DesirabilitySpec> spec = ResolveDesirability(goals[r], n ? *low : 0.0, n ? *high : 0.0);
    if (!spec.ok()) return InvalidArgumentError("response " + std::to_string(r + 1) + ": " + spec.status().message());
    resolved.push_back(*spec);
    importance.push_back(spec->importance);
    kinds.push_back(spec->goal);
  }
  std::vector<double> out;
  for (size_t i = 0; i < n; ++i) {
    std::vector<double> d;
    for (size_t r = 0; r < goals.size(); ++r) d.push_back(IndividualDesirability(resolved[r], values[r][i]));
    out.push_back(OverallDesirability(d, importance, kinds));
  }
  return std::optional<std::vector<double>>(std::move(out));
}

}  // namespace fieldtune
