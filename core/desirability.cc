// Derringer–Suich desirability functions and their defaults from the observed range.
#include "core/desirability.h"

#include <cmath>

namespace fieldtune {
namespace {

bool WeightOk(double w) { return std::isfinite(w) && w >= kMinDesirabilityWeight && w <= kMaxDesirabilityWeight; }

}  // namespace

const char* GoalName(Goal goal) {
  switch (goal) {
    case Goal::kNone:
      return "none";
    case Goal::kMaximize:
      return "maximize";
    case Goal::kMinimize:
      return "minimize";
    case Goal::kTarget:
      return "target";
    case Goal::kInRange:
      return "in_range";
  }
  return "none";
}

StatusOr<Goal> ParseGoal(const std::string& name) {
  for (Goal g : {Goal::kNone, Goal::kMaximize, Goal::kMinimize, Goal::kTarget, Goal::kInRange}) {
    if (name == GoalName(g)) return g;
  }
  return InvalidArgumentError("goal: unknown goal '" + name + "' (maximize|minimize|target|in_range|none)");
}

StatusOr<DesirabilitySpec> ResolveDesirability(const DesirabilitySpec& spec, double observed_min, double observed_max) {
  DesirabilitySpec out = spec;
  if (spec.goal == Goal::kNone) return out;
  if (!WeightOk(spec.weight)) return InvalidArgumentError("goal: weight must be in [0.1, 10]");
  if (spec.goal == Goal::kTarget && !WeightOk(spec.weight_upper)) {
    return InvalidArgumentError("goal: weight_upper must be in [0.1, 10]");
  }
  if (spec.importance < kMinImportance || spec.importance > kMaxImportance) {
    return InvalidArgumentError("goal: importance must be in [1, 5]");
  }
  if (!out.lower) out.lower = observed_min;
  if (!out.upper) out.upper = observed_max;
  if (!std::isfinite(*out.lower) || !std::isfinite(*out.upper)) {
    return InvalidArgumentError("goal: lower and upper limits must be finite (give them or an observed range)");
  }
  if (!(*out.lower < *out.upper)) return InvalidArgumentError("goal: lower limit must be below the upper limit");
  if (spec.goal == Goal::kTarget) {
    if (!out.target || !std::isfinite(*out.target)) return InvalidArgumentError("goal: target needs a target value");
    if (!(*out.lower < *out.target && *out.target < *out.upper)) {
      return InvalidArgumentError("goal: target must lie strictly between the lower and upper limits");
    }
  }
  return out;
}

double IndividualDesirability(const DesirabilitySpec& spec, double y) {
  if (spec.goal == Goal::kNone) return 1.0;
  const double lo = spec.lower.value();
  const double hi = spec.upper.value();
  switch (spec.goal) {
    case Goal::kMaximize:
      if (y <= lo) return 0.0;
      if (y >= hi) return 1.0;
      return std::pow((y - lo) / (hi - lo), spec.weight);
    case Goal::kMinimize:
      if (y <= lo) return 1.0;
      if (y >= hi) return 0.0;
      return std::pow((hi - y) / (hi - lo), spec.weight);
    case Goal::kTarget: {
      const double t = spec.target.value();
      if (y < lo || y > hi) return 0.0;
      if (y <= t) return std::pow((y - lo) / (t - lo), spec.weight);
      return std::pow((hi - y) / (hi - t), spec.weight_upper);
    }
    case Goal::kInRange:
      return (y >= lo && y <= hi) ? 1.0 : 0.0;
    case Goal::kNone:
      break;
  }
  return 1.0;
}

double OverallDesirability(const std::vector<double>& d, const std::vector<int>& importance,
                           const std::vector<Goal>& goals) {
  double log_sum = 0.0;
  double r_sum = 0.0;
  for (size_t i = 0; i < d.size(); ++i) {
    if (goals[i] == Goal::kNone) continue;
    if (d[i] <= 0.0) return 0.0;
    log_sum += importance[i] * std::log(d[i]);
    r_sum += importance[i];
  }
  return r_sum == 0.0 ? 1.0 : std::exp(log_sum / r_sum);
}

}  // namespace fieldtune
