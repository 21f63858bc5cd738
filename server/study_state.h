// Core inputs built from a study's live model snapshot: the responses to optimise (the study's goals, limits left unset
// so they default to the observed range) and the StudyState that Suggest looks at. Pure functions; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "core/suggest.h"
#include "server/model_cache.h"
#include "server/optimum_json.h"
#include "server/store.h"

namespace fieldtune {

// The desirability goal of a response definition (an unknown goal name is InvalidArgument naming it).
StatusOr<DesirabilitySpec> DesirabilityOf(const ResponseDef& def);

// One OptimumResponse per estimable response of `snapshot` (its fitted model, goal and observed range); the keys of
// the others go to `not_estimable`. InvalidArgument when a response's goal is unknown.
StatusOr<std::vector<OptimumResponse>> OptimumResponses(const ModelSnapshot& snapshot,
                                                        std::vector<std::string>* not_estimable);

// The response Suggest works on: the first with a maximize or minimize goal, else the first response.
const ResponseDef* SuggestResponse(const Study& study);

// Suggest's state for `response`: the design's runs (done unless pending), the active trials the snapshot was built
// from (ids up to its version) that have the response, and the snapshot's analysis when it was fitted on exactly those.
StudyState SuggestState(const ModelSnapshot& snapshot, const ResponseDef& response,
                        const std::vector<PlannedRun>& runs, const std::vector<Trial>& trials);

}  // namespace fieldtune
