// POST /studies/{id}/runs: a run appended to the plan (one click turns a suggestion into a run on the sheet).
// The settings are checked like a trial's (same decoding, same region rule and allow_outside). DELETE
// /studies/{id}/runs/{rid}: an added run that nobody ran taken off the sheet again (audited; 409 for a design run,
// a run with a trial or a claimed one).
#include <algorithm>
#include <set>
#include <string>

#include "server/codec/json_request.h"
#include "server/codec/study_json.h"
#include "server/http/routes.h"

namespace fieldtune {
namespace {

// "manual" (the default) or the reason of the suggestion that was adopted (core SuggestionReason names but planned,
// which is already on the sheet).
const std::set<std::string> kReasons = {"manual", "explore", "confirm", "augment", "relocate"};

}  // namespace

Outcome HandleAddRun(Context& ctx) {
  std::optional<std::int64_t> id = ctx.Id(0);
  std::shared_ptr<const ModelSnapshot> snapshot = id ? ctx.app.models->Get(*id) : nullptr;
  if (!snapshot) return NotFound("study " + ctx.params[0] + " does not exist");
  const Study& study = *snapshot->study;
  nlohmann::json body;
  if (auto p = ReadJsonBody(ctx, &body)) return p;
  JsonReader r(body, "");
  const nlohmann::json* settings = r.Object("settings", true);
  NewRun run;
  run.reason = "manual";
  TrialRequest check;  // the region check of a trial with these settings
  r.String("reason", &run.reason, false, 20);
  r.String("client_id", &run.client_id, false, 200);
  r.Bool("allow_outside", &check.allow_outside, false);
  r.Finish();
  std::vector<Problem> problems = r.problems();  // the top level's and the settings' problems in one answer
  if (body.is_object() && !kReasons.count(run.reason)) {
    problems.push_back(Problem{ProblemKind::kInvalidValue,
                               "reason must be manual, explore, confirm, augment or relocate", "/reason", nullptr});
  }
  if (settings) {
    JsonReader sr(*settings, "/settings");
    for (const Factor& f : study.factors) {
      double x = 0;
      sr.Number(f.key.c_str(), &x, true, -kMaxMagnitude, kMaxMagnitude);
      run.settings.push_back(x);
    }
    sr.Finish();
    problems.insert(problems.end(), sr.problems().begin(), sr.problems().end());
  }
  if (!problems.empty()) return CombineProblems(problems);
  check.has_settings = true;
  check.trial.data.settings = run.settings;
  if (auto p = ResolveTrial(study, study.runs, "", &check)) return p;
  if (run.client_id.empty()) run.client_id = ctx.req.get_header_value("Idempotency-Key").substr(0, 200);
  StatusOr<RunWrite> written = ctx.app.store->AddRun(study.id, run, ctx.who.name);
  if (!written.ok()) return ProblemFromStatus(written.status());
  PlannedRun& added = written->run;
  if (written->replay) {
    ctx.res.set_header("Idempotent-Replayed", "true");
    StatusOr<std::vector<PlannedRun>> runs = ctx.app.store->ListRuns(study.id);  // its status now
    if (!runs.ok()) return ProblemFromStatus(runs.status());
    for (const PlannedRun& now : *runs) {
      if (now.id == added.id) added = now;
    }
  }
  ctx.res.set_header("Location", std::string(kApiPrefix) + "/studies/" + std::to_string(study.id) + "/runs");
  nlohmann::json out = RunJson(study, added);
  out["study_id"] = study.id;
  out["outside_region"] = check.trial.data.outside;
  out["client_id"] = run.client_id.empty() ? nlohmann::json(nullptr) : nlohmann::json(run.client_id);
  return ReplyJson(ctx, written->replay ? 200 : 201, out);
}

Outcome HandleRemoveRun(Context& ctx) {
  std::optional<std::int64_t> id = ctx.Id(0);
  std::shared_ptr<const ModelSnapshot> snapshot = id ? ctx.app.models->Get(*id) : nullptr;
  if (!snapshot) return NotFound("study " + ctx.params[0] + " does not exist");
  const Study& study = *snapshot->study;
  // No body, or an empty object (as POST /admin/backup): a DELETE names everything in its path.
  if (!ctx.req.body.empty()) {
    nlohmann::json body;
    if (auto p = ReadJsonBody(ctx, &body)) return p;
    JsonReader r(body, "");
    if (!r.Finish()) return r.problem();
  }
  std::optional<std::int64_t> rid = ctx.Id(1);
  const std::string not_found = "run " + ctx.params[1] + " is not a run of study " + std::to_string(study.id);
  if (!rid) return NotFound(not_found);
  // The refusal names its state (a client shows its own words for each); the store checks again in its write.
  StatusOr<std::vector<PlannedRun>> runs = ctx.app.store->ListRuns(study.id);
  if (!runs.ok()) return ProblemFromStatus(runs.status());
  const auto it = std::find_if(runs->begin(), runs->end(), [&](const PlannedRun& r) { return r.id == *rid; });
  if (it == runs->end()) return NotFound(not_found);
  const char* state = study.archived              ? "archived"
                      : it->source != "added"     ? "design_run"
                      : !it->trial_ids.empty()    ? "has_trial"
                      : !it->claimed_by.empty()   ? "claimed"
                                                  : nullptr;
  StatusOr<PlannedRun> removed = ctx.app.store->RemoveRun(study.id, *rid, ctx.who.name);
  if (!removed.ok() && state != nullptr && removed.status().code() == StatusCode::kFailedPrecondition) {
    return Problem{ProblemKind::kConflict, removed.status().message(), "", {{"run_id", *rid}, {"state", state}}};
  }
  if (!removed.ok()) return ProblemFromStatus(removed.status());
  PlannedRun as_planned = std::move(removed).value();
  as_planned.status.clear();  // no status, trials or claim: it is off the sheet
  return ReplyJson(ctx, 200, {{"study_id", study.id}, {"removed", RunJson(study, as_planned)}});
}

}  // namespace fieldtune
