// RFC 9457 problem details: the one error shape of the HTTP API, and the one mapping from an error kind (or a core
// Status) to an HTTP status. Value types and pure functions; thread-safe.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/status.h"

namespace fieldtune {

enum class ProblemKind {
  kMalformedJson,         // 400: not JSON, invalid UTF-8, nested too deeply
  kNonFiniteNumber,       // 400: NaN or Infinity in the body
  kUnknownField,          // 400
  kMissingField,          // 400
  kWrongType,             // 400
  kInvalidParameter,      // 400: a bad query parameter or header
  kOutOfRange,            // 422: a number outside its allowed range (or too large to represent)
  kOutsideBounds,         // 422: a response value outside its physical bounds
  kOutsideRegion,         // 422: settings outside the design region without allow_outside
  kInvalidValue,          // 422: a well-typed value that makes no sense (low >= high, duplicate keys, ...)
  kInvalidCsv,            // 422: CSV import with row errors (extension member "errors")
  kUnauthorized,          // 401
  kForbidden,             // 403
  kNotFound,              // 404
  kMethodNotAllowed,      // 405
  kStaleVersion,          // 409: If-Match of an older version
  kConflict,              // 409: already exists, or the study is archived
  kPayloadTooLarge,       // 413
  kUnsupportedMediaType,  // 415
  kPreconditionRequired,  // 428: a correction without If-Match
  kRequestTimeout,        // 408: the request did not arrive within the server's read deadline
  kTooManyRequests,       // 429: too many failed authentications from one client address (with Retry-After)
  kUnavailable,           // 503
  kInternal,              // 500: says nothing of the internals
};

struct Problem {
  ProblemKind kind = ProblemKind::kInternal;
  std::string detail;
  std::string pointer;   // JSON pointer (RFC 6901) of the offending field, or empty
  nlohmann::json extra;  // extension members (object) or null
};

// The HTTP status of every problem kind: the only such mapping in the server.
int HttpStatus(ProblemKind kind);
const char* ProblemSlug(ProblemKind kind);   // "malformed-json", ...
const char* ProblemTitle(ProblemKind kind);  // "Malformed JSON", ...

// The problem for a core/store Status that is not OK. Internal errors keep their message out of `detail`.
Problem ProblemFromStatus(const Status& status, std::string pointer = "");

// The application/problem+json body: {type, title, status, detail, pointer?, ...extra}.
std::string ProblemBody(const Problem& problem);

// Appends `key` to a JSON pointer with RFC 6901 escaping ("~" -> "~0", "/" -> "~1").
std::string JsonPointerAppend(const std::string& pointer, const std::string& key);

}  // namespace fieldtune
