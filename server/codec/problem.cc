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
    case ProblemKind::kUnauthorized: return {401, "unauthorized", "Authentication required"};
    case ProblemKind::kForbidden: return {403, "forbidden", "Role not allowed"};
    case ProblemKind::kNotFound: return {404, "not-found", "Not found"};
    case ProblemKind::kMethodNotAllowed: return {405, "method-not-allowed", "Method not allowed"};
    case ProblemKind::kStaleVersion: return {409, "stale-version", "Stale version"};
    case ProblemKind::kConflict: return {409, "conflict", "Conflict"};
    case ProblemKind::kPayloadTooLarge: return {413, "payload-too-large", "Request body too large"};
    case ProblemKind::kUnsupportedMediaType: return {415, "unsupported-media-type", "Unsupported media type"};
    case ProblemKind::kPreconditionRequired: return {428, "precondition-required", "If-Match required"};
    case ProblemKind::kRequestTimeout: return {408, "request-timeout", "Request not received in time"};
    case ProblemKind::kTooManyRequests: return {429, "too-many-requests", "Too many failed authentications"};
    case ProblemKind::kUnavailable: return {503, "unavailable", "Service unavailable"};
    case ProblemKind::kInternal: return {500, "internal", "Internal error"};
  }
  return {500, "internal", "Internal error"};
}

}  // namespace

int HttpStatus(ProblemKind kind) { return Info(kind).status; }
const char* ProblemSlug(ProblemKind kind) { return Info(kind).slug; }
const char* ProblemTitle(ProblemKind kind) { return Info(kind).title; }

Problem ProblemFromStatus(const Status& status, std::string pointer) {
  ProblemKind kind = ProblemKind::kInternal;
  switch (status.code()) {
    case StatusCode::kInvalidArgument: kind = ProblemKind::kInvalidValue; break;
    case StatusCode::kOutOfRange: kind = ProblemKind::kOutOfRange; break;
    case StatusCode::kNotFound: kind = ProblemKind::kNotFound; break;
    case StatusCode::kAlreadyExists:
    case StatusCode::kFailedPrecondition: kind = ProblemKind::kConflict; break;
    case StatusCode::kAborted: kind = ProblemKind::kStaleVersion; break;
    case StatusCode::kResourceExhausted: kind = ProblemKind::kPayloadTooLarge; break;
    case StatusCode::kUnavailable: kind = ProblemKind::kUnavailable; break;
    default: kind = ProblemKind::kInternal; break;
  }
  std::string detail = kind == ProblemKind::kInternal ? "the server could not complete the request" : status.message();
  return {kind, detail, std::move(pointer), nullptr};
}

std::string ProblemBody(const Problem& problem) {
  nlohmann::json body = nlohmann::json::object();
  if (problem.extra.is_object()) body = problem.extra;
  body["type"] = std::string("urn:fieldtune:problem:") + ProblemSlug(problem.kind);
  body["title"] = ProblemTitle(problem.kind);
  body["status"] = HttpStatus(problem.kind);
  body["detail"] = problem.detail;
  if (!problem.pointer.empty()) body["pointer"] = problem.pointer;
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
