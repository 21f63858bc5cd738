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

// What the suggestions work on (core/suggestion_target.h, the rule `fieldtune analyze --suggest` follows too): the
// responses with goals when two or more have one (their overall desirability), else the one response Suggest works
// on. Empty `responses` for a study without responses; InvalidArgument for an unknown goal name.
struct StudySuggestionTarget {
  bool desirability = false;
  std::vector<const ResponseDef*> responses;
};
StatusOr<StudySuggestionTarget> SuggestionTargetOf(const Study& study);

// The study's planned runs with their status and trial ids from the snapshot's trials, as Store::ListRuns gives them
// for the same trials ("done" with an active trial, "excluded" with only excluded ones, else "pending").
std::vector<PlannedRun> RunsWithStatus(const ModelSnapshot& snapshot);

// Suggest's state for `response`, from the snapshot alone (what GET /suggestions answers from, consistent with
// GET /model of the same version): the study's region and engineering limits (coded; a factor without a limit keeps
// the region's bound), the design's runs (done unless pending, RunsWithStatus), the pending added runs (source
// "added") as pending points, the snapshot's active trials that have the response (the ones its model was fitted
// on; those of runs added as "confirm" suggestions marked as confirmations), and its complete analysis.
StudyState SuggestState(const ModelSnapshot& snapshot, const ResponseDef& response);

// Suggest's state on the overall desirability of several responses (GET /suggestions when two or more responses have
// goals), from the snapshot alone: the region, limits and design runs as SuggestState; response "desirability",
// maximised; one trial per active trial that has every response of `goals`, its y the overall D
// (core/trial_desirability.h: the importance-weighted geometric mean of each response's d under its goal,
// unset limits = the observed range of the response over these trials, as /optimum). No trials (only planned runs and
// augmentation) while some response has no range yet. InvalidArgument when a goal is unknown or its limits are
// inconsistent.
StatusOr<StudyState> DesirabilitySuggestState(const ModelSnapshot& snapshot,
                                              const std::vector<const ResponseDef*>& goals);

// Suggest's (and Recommend's) state for `target`: DesirabilitySuggestState over its responses, or SuggestState of its
// one response (physical bounds and attempts included). InvalidArgument for a target without responses.
StatusOr<StudyState> TargetState(const ModelSnapshot& snapshot, const StudySuggestionTarget& target);

// The same state with `family`'s logit surface of the target's one response as the surrogate (StudyState::binomial,
// the fit GET /model?family= serves for this version). InvalidArgument for a desirability target (no binomial
// surface of an overall desirability); FailedPrecondition with the reason when the surface cannot be used (trials not
// all counts, too few of them, no dispersion estimate).
StatusOr<StudyState> TargetState(const ModelSnapshot& snapshot, const StudySuggestionTarget& target,
                                 BinomialFamily family);

// The family the suggestions of `target` use without ?family=: the default family of its one response in `snapshot`
// (ResponseModel::default_family, DefaultFamily in server/live/binomial_surface.h), nullopt (least squares and the
// Gaussian-process surrogate) for a desirability target.
std::optional<BinomialFamily> DefaultTargetFamily(const ModelSnapshot& snapshot, const StudySuggestionTarget& target);

// The family GET /model and /optimum use for response `key` of `snapshot` without ?family=: its
// ResponseModel::default_family (nullopt for a key the snapshot does not have).
std::optional<BinomialFamily> DefaultResponseFamily(const ModelSnapshot& snapshot, const std::string& key);

// The state the suggestions and the recommendation of `target` use without ?family= (GET /suggestions, GET /optimum's
// `recommended`, the claim queue's fallback run): TargetState with DefaultTargetFamily while that surface can be
// fitted, else the Gaussian-process surrogate's TargetState. *family is the family used (nullopt: Gaussian);
// *fallback_detail, when not null, gets why the default family's surface could not be used (empty when it was).
StatusOr<StudyState> DefaultTargetState(const ModelSnapshot& snapshot, const StudySuggestionTarget& target,
                                        std::optional<BinomialFamily>* family, std::string* fallback_detail = nullptr);

}  // namespace fieldtune
