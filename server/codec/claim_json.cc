// The work queue's request bodies and answers.
#include "server/codec/claim_json.h"

#include "server/codec/json_request.h"
#include "server/codec/study_json.h"

namespace fieldtune {

std::optional<Problem> DecodeLeaseRequest(const nlohmann::json& body, bool with_lease, LeaseRequest* out) {
  JsonReader r(body, "");
  r.String("client", &out->client, true, 200);
  if (with_lease) r.Number("lease_seconds", &out->lease_seconds, false, kMinLeaseSeconds, kMaxLeaseSeconds);
  if (!r.Finish()) return r.problem();
  if (out->client.empty()) return Problem{ProblemKind::kInvalidValue, "client must not be empty", "/client", nullptr};
  return std::nullopt;
}

nlohmann::json ClaimedRunJson(const Study& study, const PlannedRun& run, std::optional<bool> own,
                              std::optional<bool> added) {
  nlohmann::json out = RunJson(study, run);
  out["study_id"] = study.id;
  if (own) out["own"] = *own;
  if (added) out["added"] = *added;
  return out;
}

}  // namespace fieldtune
