// POST/GET /studies, GET/PATCH /studies/{id}, GET /studies/{id}/runs, POST /designs:preview.
#include "server/codec/json_request.h"
#include "server/codec/study_json.h"
#include "server/http/paging.h"
#include "server/http/routes.h"

namespace fieldtune {

Outcome HandleCreateStudy(Context& ctx) {
  nlohmann::json body;
  if (auto p = ReadJsonBody(ctx, &body)) return p;
  NewStudy study;
  if (auto p = DecodeNewStudy(body, &study)) return p;
  StatusOr<Study> created = ctx.app.store->CreateStudy(study, ctx.who.name);
  if (!created.ok()) return ProblemFromStatus(created.status());
  nlohmann::json out = StudyJson(*created);
  out["runs"] = nlohmann::json::array();
  for (const PlannedRun& r : created->runs) out["runs"].push_back(RunJson(*created, r));
  ctx.res.set_header("Location", std::string(kApiPrefix) + "/studies/" + std::to_string(created->id));
  return ReplyJson(ctx, 201, out);
}

// The runs POST /studies would store for the same factors and design, from the same decoder; nothing stored.
Outcome HandlePreviewDesign(Context& ctx) {
  nlohmann::json body;
  if (auto p = ReadJsonBody(ctx, &body)) return p;
  DesignPreview preview;
  if (auto p = DecodeDesignPreview(body, &preview)) return p;
  return ReplyJson(ctx, 200, DesignPreviewJson(preview));
}

Outcome HandleListStudies(Context& ctx) {
  bool include_archived = false;
  if (auto p = BoolParam(ctx, "archived", false, &include_archived)) return p;
  const std::string scope = include_archived ? "studies/archived=true" : "studies/archived=false";
  PageRequest page;
  if (auto p = ParsePage(ctx, scope, &page)) return p;
  StatusOr<std::vector<Study>> studies = ctx.app.store->ListStudies();
  if (!studies.ok()) return ProblemFromStatus(studies.status());
  std::vector<const Study*> listed;  // in id order
  std::vector<std::int64_t> ids;
  for (const Study& s : *studies) {
    if (s.archived && !include_archived) continue;
    listed.push_back(&s);
    ids.push_back(s.id);
  }
  std::size_t first = 0, last = 0;
  std::string next = CutPage(page, scope, ids, &first, &last);
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = first; i < last; ++i) out.push_back(StudyJson(*listed[i]));
  return ReplyJson(ctx, 200, {{"studies", out}, {"next_page_token", next}});
}

Outcome HandleGetStudy(Context& ctx) {
  std::optional<std::int64_t> id = ctx.Id(0);
  if (!id) return NotFound("study " + ctx.params[0] + " does not exist");
  StatusOr<Study> study = ctx.app.store->GetStudy(*id);
  if (!study.ok()) return ProblemFromStatus(study.status());
  nlohmann::json out = StudyJson(*study);
  if (auto snapshot = ctx.app.models->Get(*id)) {
    out["model_version"] = snapshot->version;
    out["active_trials"] = snapshot->active_trials;
  }
  return ReplyJson(ctx, 200, out);
}

Outcome HandlePatchStudy(Context& ctx) {
  std::optional<std::int64_t> id = ctx.Id(0);
  if (!id) return NotFound("study " + ctx.params[0] + " does not exist");
  nlohmann::json body;
  if (auto p = ReadJsonBody(ctx, &body)) return p;
  JsonReader r(body, "");
  StudyPatch patch;
  std::string name, notes;
  bool archived = false;
  if (r.String("name", &name, false, 200) && body.contains("name")) patch.name = name;
  if (r.String("notes", &notes, false) && body.contains("notes")) patch.notes = notes;
  if (r.Bool("archived", &archived, false) && body.contains("archived")) patch.archived = archived;
  if (!r.Finish()) return r.problem();
  if (patch.name && patch.name->empty()) {
    return Problem{ProblemKind::kInvalidValue, "name must not be empty", "/name", nullptr};
  }
  StatusOr<Study> updated = ctx.app.store->UpdateStudy(*id, patch, ctx.who.name);
  if (!updated.ok()) return ProblemFromStatus(updated.status());
  return ReplyJson(ctx, 200, StudyJson(*updated));
}

Outcome HandleListRuns(Context& ctx) {
  std::optional<std::int64_t> id = ctx.Id(0);
  if (!id) return NotFound("study " + ctx.params[0] + " does not exist");
  StatusOr<Study> study = ctx.app.store->GetStudy(*id);
  if (!study.ok()) return ProblemFromStatus(study.status());
  StatusOr<std::vector<PlannedRun>> runs = ctx.app.store->ListRuns(*id);
  if (!runs.ok()) return ProblemFromStatus(runs.status());
  nlohmann::json out = nlohmann::json::array();
  for (const PlannedRun& r : *runs) out.push_back(RunJson(*study, r));
  return ReplyJson(ctx, 200, {{"study_id", *id}, {"runs", out}});
}

}  // namespace fieldtune
