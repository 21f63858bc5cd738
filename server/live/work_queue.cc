// ClaimNextRun: the store's claim, with the suggestion computed outside the writer (Suggest may take tens of
// milliseconds; the writer never waits for it) and adopted only if the study did not change meanwhile.
#include "server/live/work_queue.h"

#include <algorithm>
#include <optional>

#include "core/suggest.h"
#include "server/live/study_state.h"

namespace fieldtune {
namespace {

// The top suggestion for the study's snapshot, with every pending run (held or not: none is free, or the writer
// would have claimed it) moved from the plan to the pending points, so the suggestion is a new point that keeps its
// distance from the runs being done right now; and the state (`basis`) the store held when it was computed (read
// before the snapshot, so a write committed in between only makes the claim recompute).
StatusOr<NewRun> SuggestRun(Store& store, ModelCache& models, std::int64_t study_id, ClaimBasis* basis) {
  StatusOr<std::vector<PlannedRun>> runs = store.ListRuns(study_id);
  if (!runs.ok()) return runs.status();
  std::int64_t cursor = 0;
  StatusOr<std::vector<Trial>> trials = store.ListTrials(study_id, 0, &cursor);
  if (!trials.ok()) return trials.status();
  basis->max_trial_id = cursor;
  basis->max_run_id = 0;
  for (const PlannedRun& r : *runs) basis->max_run_id = std::max(basis->max_run_id, r.id);
  std::shared_ptr<const ModelSnapshot> snapshot = models.Get(study_id);
  if (!snapshot) return NotFoundError("study " + std::to_string(study_id) + " does not exist");
  StatusOr<StudySuggestionTarget> target = SuggestionTargetOf(*snapshot->study);
  if (!target.ok()) return target.status();
  if (target->responses.empty()) {
    return FailedPreconditionError("no pending run is free and study " + std::to_string(study_id) +
                                   " has no response to suggest a run for");
  }
  // As GET /suggestions without ?family=: a proportion's logit surface once it can be fitted, else the Gaussian
  // process.
  std::optional<BinomialFamily> family;
  StatusOr<StudyState> state = DefaultTargetState(*snapshot, *target, &family);
  if (!state.ok()) return state.status();
  std::vector<StudyRun> design;
  for (const StudyRun& r : state->design) {
    if (r.done) {
      design.push_back(r);
    } else {
      state->pending.push_back(r.coded);  // a pending point, never a planned suggestion
    }
  }
  state->design = std::move(design);
  StatusOr<SuggestResult> result = Suggest(*state, 1);
  if (!result.ok()) return result.status();
  if (result->suggestions.empty()) {
    return FailedPreconditionError("no pending run is free and no run can be suggested for study " +
                                   std::to_string(study_id));
  }
  const Suggestion& top = result->suggestions.front();
  NewRun run;
  run.settings = top.actual;
  run.reason = SuggestionReasonName(top.reason);
  return run;
}

}  // namespace

StatusOr<ClaimWrite> ClaimNextRun(Store& store, ModelCache& models, std::int64_t study_id, const std::string& client,
                                  int lease_ms, const std::string& actor) {
  ClaimRequest request;
  request.client = client;
  request.lease_ms = lease_ms;
  for (int attempt = 0; attempt < kMaxClaimAttempts; ++attempt) {
    StatusOr<ClaimWrite> claim = store.ClaimRun(study_id, request, actor);
    if (!claim.ok() || claim->outcome == ClaimOutcome::kClaimed) return claim;
    StatusOr<NewRun> suggested = SuggestRun(store, models, study_id, &request.basis);
    if (!suggested.ok()) return suggested.status();
    request.fallback = std::move(suggested).value();
  }
  return UnavailableError("the study changed under " + std::to_string(kMaxClaimAttempts) +
                          " claims in a row; retry the claim");
}

}  // namespace fieldtune
