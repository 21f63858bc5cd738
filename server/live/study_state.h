// Core inputs built from a study's live model snapshot: the responses to optimise (the study's goals, limits left unset
// so they default to the observed range) and the StudyState that Suggest looks at. Pure functions; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/status.h"
#include "core/suggest.h"
#include "server/codec/optimum_json.h"
#include "server/live/model_cache.h"
#include "server/store/types.h"

namespace fieldtune {

// The desirability goal of a response definition (an unknown goal name is InvalidArgument naming it).
StatusOr<DesirabilitySpec> DesirabilityOf(const ResponseDef& def);

// One ResponseGoal per estimable response of `snapshot` (its fitted model, goal and observed range); the keys of
// the others go to `not_estimable`. InvalidArgument when a response's goal is unknown.
StatusOr<std::vector<ResponseGoal>> OptimumResponses(const ModelSnapshot& snapshot,
                                                        std::vector<std::string>* not_estimable);

// The study's region: its shape (the sphere through the farthest planned run, as SphereThrough) and its linear
// constraints in the core's form.
Region StudyRegion(const Study& study);

// The region of `shape` (instead of the study's own) with the study's constraints.
Region StudyRegion(const Study& study, RegionShape shape);

// The response Suggest works on: the first with a maximize or minimize goal, else the first response.
const ResponseDef* SuggestResponse(const Study& study);

// Suggest's state for `response`: the study's region and engineering limits (coded; a factor without a limit keeps
// the region's bound), the design's runs (done unless pending), the pending added runs (source "added") as pending
// points, the active trials the snapshot was built from (ids up to its version) that have the response, and the
// snapshot's analysis when it was fitted on exactly those.
StudyState SuggestState(const ModelSnapshot& snapshot, const ResponseDef& response,
                        const std::vector<PlannedRun>& runs, const std::vector<Trial>& trials);

// The responses whose goal is not none, in study order.
std::vector<const ResponseDef*> GoalResponses(const Study& study);

// Suggest's state on the overall desirability of several responses (GET /suggestions when two or more responses have
// goals): the region, limits and design runs as SuggestState; response "desirability", maximised; one trial per
// active trial that has every response of `goals`, its y the overall D (server/codec/trial_desirability.h: the
// importance-weighted geometric mean of each response's d under its goal, unset limits = the observed range of the
// response over these trials, as /optimum). No trials (only planned runs and augmentation) while some response has no
// range yet. InvalidArgument when a goal is unknown or its limits are inconsistent.
StatusOr<StudyState> DesirabilitySuggestState(const ModelSnapshot& snapshot, const std::vector<const ResponseDef*>& goals,
                                              const std::vector<PlannedRun>& runs, const std::vector<Trial>& trials);

}  // namespace fieldtune
