// Derringer–Suich desirability (as Design-Expert defines it): per-response goals with limits, weights and importance,
// and the overall desirability D as the importance-weighted geometric mean. Value types and pure functions;
// thread-safe.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/status.h"

namespace fieldtune {

enum class Goal { kNone, kMaximize, kMinimize, kTarget, kInRange };

const char* GoalName(Goal goal);  // "none", "maximize", "minimize", "target", "in_range"
StatusOr<Goal> ParseGoal(const std::string& name);

inline constexpr double kMinDesirabilityWeight = 0.1;
inline constexpr double kMaxDesirabilityWeight = 10.0;
inline constexpr int kMinImportance = 1;
inline constexpr int kMaxImportance = 5;
inline constexpr int kDefaultImportance = 3;  // Design-Expert's "+++"

// One response's goal. Unset limits default to the observed range of the response (ResolveDesirability).
struct DesirabilitySpec {
  Goal goal = Goal::kNone;
  std::optional<double> lower;   // L: d = 0 below it (maximize), 1 below it (minimize)
  std::optional<double> upper;   // U: d = 1 above it (maximize), 0 above it (minimize)
  std::optional<double> target;  // T (target only); required, L < T < U
  double weight = 1.0;           // maximize / minimize; for target the weight of the lower side (L..T)
  double weight_upper = 1.0;     // target: the weight of the upper side (T..U)
  int importance = kDefaultImportance;
};

// Fills unset lower/upper from the observed range [observed_min, observed_max] (Design-Expert's defaults) and checks:
// weights in [0.1, 10], importance in [1, 5], L < U for maximize/minimize/in_range, L < T < U for target (T required).
// A none goal needs no limits. InvalidArgument names the bad field.
StatusOr<DesirabilitySpec> ResolveDesirability(const DesirabilitySpec& spec, double observed_min, double observed_max);

// The individual desirability d in [0, 1] of value `y` under a resolved spec (limits set); 1 for goal none.
//   maximize: 0 (y < L), ((y - L) / (U - L))^w, 1 (y > U)
//   minimize: 1 (y < L), ((U - y) / (U - L))^w, 0 (y > U)
//   target:   ((y - L) / (T - L))^w1 on [L, T], ((U - y) / (U - T))^w2 on [T, U], 0 outside
//   in_range: 1 on [L, U], 0 outside
double IndividualDesirability(const DesirabilitySpec& spec, double y);

// D = (prod d_i^r_i)^(1 / sum r_i) over the responses whose goal is not none (`d`, `importance` and `goals` have the
// same length). 1 when every goal is none (nothing is asked for).
double OverallDesirability(const std::vector<double>& d, const std::vector<int>& importance,
                           const std::vector<Goal>& goals);

}  // namespace fieldtune
