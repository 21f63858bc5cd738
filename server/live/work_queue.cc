// ClaimNextRun: the store's claim, with the suggestion computed outside the writer (Suggest may take tens of
// milliseconds; the writer never waits for it) and adopted only if the study did not change meanwhile; one claim at a
// time per study computes and adopts one (SuggestionTurn).
#include "server/live/work_queue.h"

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "core/suggest.h"
#include "server/live/study_state.h"

namespace fieldtune {
namespace {

// The top suggestion for the study's snapshot, with every pending run (held or not: none is free, or the writer
// would have claimed it) moved from the plan to the pending points, so the suggestion is a new point that keeps its
// distance from the runs being done right now. The caller read the state it adopts it on (the claim's basis) before
// this takes the snapshot, so a write committed in between only makes the claim recompute: the snapshot is never older
// than the basis (a claim returns after its publication, and publications follow the commit order).
StatusOr<NewRun> SuggestRun(ModelCache& models, std::int64_t study_id) {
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

// The turn of one claim at a time per study to compute a suggestion and adopt it. Without it, every claimer that finds
// no free run runs Suggest on the same state at once, one adopts its suggestion, and the others find the state changed
// and compute again (up to kMaxClaimAttempts times): about n^2/2 suggestions for n claimers arriving together, all
// competing for the same cores, instead of n one after the other, each on the state the previous adoption left.
// Thread-safe: the map under its own lock; a turn is a plain std::mutex that guards no data.
std::shared_ptr<std::mutex> SuggestionTurn(std::int64_t study_id) {
  static std::mutex mu;
  static std::map<std::int64_t, std::shared_ptr<std::mutex>> turns;  // one per study that ever needed a suggestion
  std::lock_guard<std::mutex> lock(mu);
  std::shared_ptr<std::mutex>& turn = turns[study_id];
  if (!turn) turn = std::make_shared<std::mutex>();
  return turn;
}

}  // namespace

StatusOr<ClaimWrite> ClaimNextRun(Store& store, ModelCache& models, std::int64_t study_id, const std::string& client,
                                  int lease_ms, const std::string& actor) {
  ClaimRequest request;
  request.client = client;
  request.lease_ms = lease_ms;
  std::shared_ptr<std::mutex> turn;
  std::unique_lock<std::mutex> my_turn;  // held from the first suggestion until this claim returns
  for (int attempt = 0; attempt < kMaxClaimAttempts; ++attempt) {
    StatusOr<ClaimWrite> claim = store.ClaimRun(study_id, request, actor);
    if (!claim.ok() || claim->outcome == ClaimOutcome::kClaimed) return claim;
    if (!my_turn.owns_lock()) {
      turn = SuggestionTurn(study_id);
      my_turn = std::unique_lock<std::mutex>(*turn);
      // The state changed while this claim waited if another claim adopted its suggestion (or a run was released):
      // ask the store again for the state (or the freed run) before computing on it. Not a lost race.
      --attempt;
      continue;
    }
    StatusOr<NewRun> suggested = SuggestRun(models, study_id);
    if (!suggested.ok()) return suggested.status();
    request.basis = claim->basis;  // read by the store in this claim's write, before SuggestRun took the snapshot
    request.fallback = std::move(suggested).value();
  }
  return UnavailableError("the study changed under " + std::to_string(kMaxClaimAttempts) +
                          " claims in a row; retry the claim");
}

}  // namespace fieldtune
