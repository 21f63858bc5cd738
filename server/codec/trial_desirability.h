// The overall desirability D of observed trials under several responses' goals: the response Suggest explores when
// two or more responses have goals (GET /studies/{id}/suggestions and `fieldtune analyze --suggest`). Pure; thread-safe.
#pragma once

#include <optional>
#include <vector>

#include "core/desirability.h"
#include "core/status.h"

namespace fieldtune {

// values[r][i] is response r's value at trial i (every trial has every response; goals[r] is response r's goal).
// Unset limits default to the observed range of the response over these trials (Design-Expert's defaults, as the
// optimum uses); D per trial is the importance-weighted geometric mean of the individual d (core/desirability.h).
// nullopt when a response needs a default limit but its values do not spread yet (fewer than two distinct values);
// InvalidArgument (naming the response index) for inconsistent limits or sizes.
StatusOr<std::optional<std::vector<double>>> TrialDesirability(const std::vector<DesirabilitySpec>& goals,
                                                               const std::vector<std::vector<double>>& values);

}  // namespace fieldtune
