// Optimisation over the region: each response model's own maximum or minimum, and the Derringer–Suich overall
// desirability, by multi-start local search (NLopt SLSQP) from the design points and a fixed Halton set. Deterministic
// for the same input. Every solution carries its settings, predictions with SE/CI/PI, desirability and honesty flags.
// Value types and pure functions; thread-safe (no shared state).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "core/desirability.h"
#include "core/fitted_model.h"
#include "core/region.h"
#include "core/status.h"

namespace fieldtune {

// One response to optimise: its fitted model (all responses share the factors), its goal, and the observed range that
// unset desirability limits default to.
struct ResponseGoal {
  std::string name;
  FittedModel model;
  DesirabilitySpec desirability;
  double observed_min = std::numeric_limits<double>::quiet_NaN();
  double observed_max = std::numeric_limits<double>::quiet_NaN();
};

struct OptimizeOptions {
  Region region;
  int low_discrepancy_starts = 64;   // Halton points added to the design points as starts
  int low_discrepancy_skip = 1;      // first Halton index used (the fixed "seed" of the set)
  int max_solutions = 10;            // distinct desirability solutions kept, best first
  double merge_distance = 1e-3;      // coded distance below which two local optima are the same solution
  double boundary_tolerance = 1e-6;  // coded distance within which a region condition counts as active
  int max_evaluations = 500;         // per local search
  int m = 1;                         // new runs averaged in the prediction interval
  double confidence = 0.95;          // for the CI and PI

  // OK when the options and the region are usable for `factors`; otherwise InvalidArgument naming the field.
  Status Validate(const std::vector<Factor>& factors) const;
};

struct SolutionFlags {
  bool on_boundary = false;          // a cube face, the sphere or a linear constraint is active
  bool outside_design_hull = false;  // leverage above the largest design leverage: less certain than any run
  bool unvisited_corner = false;     // outside the hull at a cube vertex the design never ran (e.g. a BBD corner)
  bool desirability_capped = false;  // a maximize (minimize) limit lies below (above) what the model reaches
  bool extrapolated = false;         // far from every run (core/point_class.h)
};

// One response's predicted value and desirability at a solution.
struct SolutionResponse {
  std::string response;
  Prediction prediction;      // mean, SE, CI and PI (mean of m runs) at the solution
  double desirability = 1.0;  // individual d of this response (1 for goal none)
};

struct Solution {
  std::vector<double> coded;
  std::vector<double> actual;            // natural units
  std::vector<SolutionResponse> responses;  // one per input response, in input order
  double desirability = 0.0;             // overall D
  double leverage = 0.0;                 // largest leverage over the response models
  SolutionFlags flags;
};

// A response model's own optimum, found without desirability.
struct ModelOptimum {
  std::string response;
  Goal goal = Goal::kMaximize;  // kMaximize or kMinimize: the direction searched
  Solution solution;
};

struct OptimizationResult {
  std::vector<ModelOptimum> model_optima;  // one per response whose goal is maximize or minimize
  std::vector<Solution> solutions;         // desirability solutions, distinct, best first (empty if no goals)
  std::vector<DesirabilitySpec> goals;     // the resolved goals (limits filled from the observed range)
  bool capped = false;                     // some goal's limit caps it below what its model reaches
  std::vector<std::string> capped_responses;
  int starts = 0;         // local searches run (over all problems)
  int failed_starts = 0;  // local searches NLopt could not complete (ignored)
};

// Optimises `responses` over `options.region`: the model optimum of every maximize/minimize response, then the overall
// desirability. InvalidArgument for empty input, mismatched factors, bad goals or options; FailedPrecondition when a
// model is empty; Internal when every local search failed.
StatusOr<OptimizationResult> Optimize(const std::vector<ResponseGoal>& responses, const OptimizeOptions& options);

// The distinct local optima of one response model (responses[index]) alone, best first: its maximum (`maximize`) or
// minimum over the region. Solutions carry predictions and desirability of every response under the resolved goals;
// flags.desirability_capped is not evaluated here (false): Optimize() decides it against every goal.
StatusOr<std::vector<Solution>> OptimizeModel(const std::vector<ResponseGoal>& responses, int index, bool maximize,
                                              const OptimizeOptions& options);

// The first `count` points of the Halton sequence in [0, 1)^k from index `skip` (bases: the first k primes).
std::vector<std::vector<double>> HaltonPoints(int k, int count, int skip);

}  // namespace fieldtune
