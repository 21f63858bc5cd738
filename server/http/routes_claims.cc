// The work queue: POST /studies/{id}/runs:claim, POST …/runs/{rid}:heartbeat and :release. A client (a crew's phone,
// a rig's controller, `fieldtune tune`) claims the next run for a lease, heartbeats while it runs it, and completes
// the claim with a trial for the run (POST /trials) or gives it back; an expired lease returns the run to the pool.
#include <string>

#include "server/codec/claim_json.h"
#include "server/http/routes.h"
#include "server/live/work_queue.h"

namespace fieldtune {
namespace {

// 409 claim-conflict: the run is not the client's to heartbeat or release; `claim` says whose it is.
Problem ClaimConflict(const PlannedRun& run, LeaseOutcome outcome, const std::string& client) {
  std::string detail = "run " + std::to_string(run.id) + " ";
  const char* state = "";
  switch (outcome) {
    case LeaseOutcome::kHeldByOther:
      detail += "is claimed by '" + run.claimed_by + "' until " + run.lease_expires_at + ", not by '" + client + "'";
      state = "claimed_by_other";
      break;
    case LeaseOutcome::kNotClaimed:
      detail += "is not claimed (never claimed, released, or its lease expired): claim it again";
      state = "not_claimed";
      break;
    case LeaseOutcome::kDone:
      detail += "has a trial: its claim is complete";
      state = "done";
      break;
    case LeaseOutcome::kOk: break;
  }
  nlohmann::json extra = {{"run_id", run.id},
                          {"state", state},
                          {"claimed_by", run.claimed_by.empty() ? nlohmann::json(nullptr) : nlohmann::json(run.claimed_by)}};
  return Problem{ProblemKind::kClaimConflict, detail, "", extra};
}

// :heartbeat (with_lease) and :release.
Outcome LeaseCall(Context& ctx, bool heartbeat) {
  std::shared_ptr<const Study> study;
  if (auto p = LoadStudy(ctx, &study)) return p;
  std::optional<std::int64_t> rid = ctx.Id(1);
  if (!rid) return NotFound("run " + ctx.params[1] + " is not a run of study " + std::to_string(study->id));
  nlohmann::json body;
  if (auto p = ReadJsonBody(ctx, &body)) return p;
  LeaseRequest request;
  if (auto p = DecodeLeaseRequest(body, heartbeat, &request)) return p;
  StatusOr<LeaseWrite> written =
      heartbeat ? ctx.app.store->HeartbeatRun(study->id, *rid, request.client, request.lease_ms(), ctx.who.name)
                : ctx.app.store->ReleaseRun(study->id, *rid, request.client, ctx.who.name);
  if (!written.ok()) return ProblemFromStatus(written.status());
  if (written->outcome != LeaseOutcome::kOk) return ClaimConflict(written->run, written->outcome, request.client);
  return ReplyJson(ctx, 200, ClaimedRunJson(*study, written->run, std::nullopt, std::nullopt));
}

}  // namespace

Outcome HandleClaimRun(Context& ctx) {
  std::shared_ptr<const Study> study;
  if (auto p = LoadStudy(ctx, &study)) return p;
  nlohmann::json body;
  if (auto p = ReadJsonBody(ctx, &body)) return p;
  LeaseRequest request;
  if (auto p = DecodeLeaseRequest(body, true, &request)) return p;
  StatusOr<ClaimWrite> claim =
      ClaimNextRun(*ctx.app.store, *ctx.app.models, study->id, request.client, request.lease_ms(), ctx.who.name);
  if (!claim.ok()) return ProblemFromStatus(claim.status());
  // The study as the claim left it (an adopted suggestion is in the snapshot's plan once the claim returned).
  std::shared_ptr<const ModelSnapshot> now = ctx.app.models->Get(study->id);
  const Study& current = now ? *now->study : *study;
  return ReplyJson(ctx, claim->own ? 200 : 201, ClaimedRunJson(current, claim->run, claim->own, claim->added));
}

Outcome HandleHeartbeatRun(Context& ctx) { return LeaseCall(ctx, true); }
Outcome HandleReleaseRun(Context& ctx) { return LeaseCall(ctx, false); }

}  // namespace fieldtune
