// Problem kinds, their HTTP statuses and the problem+json body.
#include "server/codec/problem.h"

namespace fieldtune {
namespace {

struct KindInfo {
  int status;
  const char* slug;
  const char* title;
};

KindInfo Info(ProblemKind kind) {
  switch (kind) {
    case ProblemKind::kMalformedJson: return {400, "malformed-json", "Malformed JSON"};
    case ProblemKind::kNonFiniteNumber: return {400, "non-finite-number", "NaN and Infinity are not allowed"};
    case ProblemKind::kUnknownField: return {400, "unknown-field", "Unknown field"};
    case ProblemKind::kMissingField: return {400, "missing-field", "Missing field"};
    case ProblemKind::kWrongType: return {400, "wrong-type", "Wrong type"};
    case ProblemKind::kInvalidParameter: return {400, "invalid-parameter", "Invalid parameter"};
    case ProblemKind::kOutOfRange: return {422, "out-of-range", "Value out of range"};
    case ProblemKind::kOutsideBounds: return {422, "outside-physical-bounds", "Response outside its physical bounds"};
    case ProblemKind::kOutsideRegion: return {422, "outside-region", "Settings outside the design region"};
    case ProblemKind::kInvalidValue: return {422, "invalid-value", "Invalid value"};
    case ProblemKind::kInvalidCsv: return {422, "invalid-csv", "CSV rows rejected"};
    case ProblemKind::kIdempotencyKeyReused:
      return {422, "idempotency-key-reused", "Idempotency key reused with another request"};
    case ProblemKind::kUnauthorized: return {401, "unauthorized", "Authentication required"};
    case ProblemKind::kForbidden: return {403, "forbidden", "Role not allowed"};
    case ProblemKind::kNotFound: return {404, "not-found", "Not found"};
    case ProblemKind::kMethodNotAllowed: return {405, "method-not-allowed", "Method not allowed"};
    case ProblemKind::kStaleVersion: return {412, "stale-version", "Precondition failed: stale version"};
    case ProblemKind::kConflict: return {409, "conflict", "Conflict"};
    case ProblemKind::kClaimConflict: return {409, "claim-conflict", "Run not held by this client"};
    case ProblemKind::kPayloadTooLarge: return {413, "payload-too-large", "Request body too large"};
    case ProblemKind::kUnsupportedMediaType: return {415, "unsupported-media-type", "Unsupported media type"};
    case ProblemKind::kPreconditionRequired: return {428, "precondition-required", "If-Match required"};
    case ProblemKind::kRequestTimeout: return {408, "request-timeout", "Request not received in time"};
    case ProblemKind::kTooManyRequests: return {429, "too-many-requests", "Too many failed authentications"};
    case ProblemKind::kUnavailable: return {503, "unavailable", "Service unavailable"};
    case ProblemKind::kStorageUnavailable: return {503, "storage-unavailable", "Storage unavailable"};
    case ProblemKind::kInsufficientStorage: return {507, "insufficient-storage", "Insufficient storage"};
    case ProblemKind::kInternal: return {500, "internal", "Internal error"};
  }
  return {500, "internal", "Internal error"};
}

}  // namespace

int HttpStatus(ProblemKind kind) { return Info(kind).status; }
const char* ProblemSlug(ProblemKind kind) { return Info(kind).slug; }
const char* ProblemTitle(ProblemKind kind) { return Info(kind).title; }

Problem IdempotencyKeyReused(const std::string& client_id, std::int64_t trial_id) {
  return {ProblemKind::kIdempotencyKeyReused,
          "client_id (or Idempotency-Key) '" + client_id + "' was used for trial " + std::to_string(trial_id) +
              " with another request; nothing was stored (send a new key for a new result, PUT to correct it)",
          "/client_id", nlohmann::json{{"trial_id", trial_id}}};
}

namespace {

nlohmann::json ErrorItem(const Problem& p) {
  return {{"pointer", p.pointer}, {"detail", p.detail},
          {"type", std::string("urn:fieldtune:problem:") + ProblemSlug(p.kind)}};
}

void AppendErrors(const Problem& p, nlohmann::json* errors) {
  if (p.extra.is_object() && p.extra.contains("errors") && p.extra["errors"].is_array()) {
    for (const nlohmann::json& item : p.extra["errors"]) errors->push_back(item);
  } else {
    errors->push_back(ErrorItem(p));
  }
}

}  // namespace

Problem CombineProblems(const std::vector<Problem>& problems) {
  std::size_t first = 0;
  for (std::size_t i = 0; i < problems.size(); ++i) {
    if (HttpStatus(problems[i].kind) == 400) {
      first = i;
      break;
    }
  }
  Problem out = problems[first];
  if (problems.size() == 1) return out;
  nlohmann::json errors = nlohmann::json::array();
  AppendErrors(out, &errors);
  for (std::size_t i = 0; i < problems.size(); ++i) {
    if (i != first) AppendErrors(problems[i], &errors);
  }
  if (!out.extra.is_object()) out.extra = nlohmann::json::object();
  out.extra["errors"] = std::move(errors);
  return out;
}

Problem ProblemFromStatus(const Status& status, std::string pointer) {
  ProblemKind kind = ProblemKind::kInternal;
  switch (status.code()) {
    case StatusCode::kInvalidArgument: kind = ProblemKind::kInvalidValue; break;
    case StatusCode::kOutOfRange: kind = ProblemKind::kOutOfRange; break;
    case StatusCode::kNotFound: kind = ProblemKind::kNotFound; break;
    case StatusCode::kAlreadyExists:
    case StatusCode::kFailedPrecondition: kind = ProblemKind::kConflict; break;
    case StatusCode::kAborted: kind = ProblemKind::kStaleVersion; break;
    case StatusCode::kResourceExhausted: kind = ProblemKind::kInsufficientStorage; break;
    case StatusCode::kUnavailable:
      kind = status.message().rfind("storage unavailable", 0) == 0 ? ProblemKind::kStorageUnavailable
                                                                   : ProblemKind::kUnavailable;
      break;
    default: kind = ProblemKind::kInternal; break;
  }
  std::string detail = kind == ProblemKind::kInternal ? "the server could not complete the request" : status.message();
  return {kind, detail, std::move(pointer), nullptr};
}

int RetryAfterSeconds(ProblemKind kind) {
  return kind == ProblemKind::kStorageUnavailable || kind == ProblemKind::kInsufficientStorage
             ? kStorageRetryAfterSeconds
             : 0;
}

std::string ProblemBody(const Problem& problem) {
  nlohmann::json body = nlohmann::json::object();
  if (problem.extra.is_object()) body = problem.extra;
  body["type"] = std::string("urn:fieldtune:problem:") + ProblemSlug(problem.kind);
  body["title"] = ProblemTitle(problem.kind);
  body["status"] = HttpStatus(problem.kind);
  body["detail"] = problem.detail;
  if (!problem.pointer.empty()) {
    body["pointer"] = problem.pointer;
    if (!body.contains("errors")) body["errors"] = nlohmann::json::array({ErrorItem(problem)});
  }
  return body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string JsonPointerAppend(const std::string& pointer, const std::string& key) {
  std::string out = pointer + "/";
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace fieldtune
