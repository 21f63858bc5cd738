// The optimum, prediction and suggestion options of `fieldtune analyze` (--goal, --importance, --region, --predict,
// --suggest) and the JSON keys they add (optimum, predictions, suggestions; encoded by server/optimum_json, the same
// fields as the HTTP API). Pure functions on value types; thread-safe.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/analysis.h"
#include "core/desirability.h"
#include "core/factor.h"
#include "core/region.h"
#include "core/status.h"

namespace fieldtune {

// One --constraint: sum of coefficient * factor `op` rhs in natural units ("omega+0.01*theta<=4.9").
struct ConstraintSpec {
  std::vector<std::pair<std::string, double>> terms;  // factor key, coefficient (a key may repeat: summed)
  bool at_least = false;                              // ">=" (else "<=")
  double rhs = 0.0;
};

struct AnalyzeOptimumArgs {
  std::vector<std::pair<std::string, DesirabilitySpec>> goals;  // --goal, by response key, in order given
  std::vector<std::pair<std::string, int>> importance;          // --importance
  std::optional<RegionShape> region;                            // --region; the cube when not given
  std::vector<std::vector<std::pair<std::string, double>>> predict;  // --predict: factor key = natural value
  int suggest = 0;                                              // --suggest N (0: none)
  std::vector<ConstraintSpec> constraints;                      // --constraint (repeatable)

  bool any() const {
    return !goals.empty() || region.has_value() || !predict.empty() || suggest > 0 || !constraints.empty();
  }
};

// Usage lines of these options (ending with a newline).
const char* AnalyzeOptimumUsage();

// True for the option names this group parses (each takes a value).
bool IsAnalyzeOptimumOption(const std::string& name);

// Parses one option of the group into `out`. Goals: NAME=maximize[:LOW:HIGH[:WEIGHT]], NAME=minimize[...],
// NAME=target:LOW:TARGET:HIGH[:WEIGHT[:WEIGHT_UPPER]], NAME=in_range:LOW:HIGH, NAME=none; --importance NAME=N (1-5);
// --region cube|sphere; --predict KEY=VALUE,KEY=VALUE... (repeatable); --suggest N (1-100); --constraint
// "[COEF*]KEY +|- [COEF*]KEY ... <=|>= RHS" (repeatable; spaces allowed). InvalidArgument (one line naming the option)
// on a bad value or a response given twice.
Status ParseAnalyzeOptimumOption(const std::string& name, const std::string& value, AnalyzeOptimumArgs* out);

// The keys to add to the analysis JSON: "optimum" (when a goal, --region or --constraint is given; the model optimum
// of each maximize/minimize response and the desirability over the region, unset limits = the observed range),
// "predictions" (one per --predict and response, with m = 1) and "suggestions" plus "suggest" (Suggest on the data's
// runs for the first maximize/minimize response, else the first; with two or more responses with goals, on each
// run's overall desirability D, response "desirability", as GET /suggestions). `data[i]` is the dataset
// `analyses[i]` was fitted on (the same CSV rows for every response).
// The region (optimum and suggestions) is intersected with the --constraint half-spaces.
// InvalidArgument for a goal or importance naming no response, a --predict that does not give every factor once, or
// a --constraint naming no factor or excluding the design centre;
// the core's status when Optimize or Suggest fails.
StatusOr<nlohmann::json> AnalyzeOptimumJson(const std::vector<Dataset>& data, const std::vector<Analysis>& analyses,
                                            const AnalyzeOptimumArgs& args);

// A plain-text rendering of AnalyzeOptimumJson's keys for `--format text`, settings in `factors` order (several lines
// ending with a newline; empty when `extra` has none of them).
std::string AnalyzeOptimumText(const nlohmann::json& extra, const std::vector<Factor>& factors);

}  // namespace fieldtune
