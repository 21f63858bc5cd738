// RFC 9457 problem details: the one error shape of the HTTP API, and the one mapping from an error kind (or a core
// Status) to an HTTP status. Value types and pure functions; thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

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
  kIdempotencyKeyReused,  // 422: a client_id / Idempotency-Key already stored with another request ("trial_id")
  kUnauthorized,          // 401
  kForbidden,             // 403
  kNotFound,              // 404
  kMethodNotAllowed,      // 405
  kStaleVersion,          // 412: If-Match names no current version (RFC 9110 section 13.1.1)
  kConflict,              // 409: a real duplicate (already exists), or the study is archived
  kClaimConflict,         // 409: a heartbeat or release of a run the client does not hold (extension: run_id, state,
                          //      claimed_by)
  kPayloadTooLarge,       // 413
  kUnsupportedMediaType,  // 415
  kPreconditionRequired,  // 428: a correction without If-Match
  kRequestTimeout,        // 408: the request did not arrive within the server's read deadline
  kTooManyRequests,       // 429: too many failed authentications from one client address (with Retry-After)
  kUnavailable,           // 503: shutting down, busy, or a feature switched off
  kStorageUnavailable,    // 503 with Retry-After: an I/O error of the storage failed this write (reads go on)
  kInsufficientStorage,   // 507 with Retry-After: the disk or database is full; nothing of the write was stored
  kInternal,              // 500: says nothing of the internals
};

struct Problem {
  ProblemKind kind = ProblemKind::kInternal;
  std::string detail;
  std::string pointer;   // JSON pointer (RFC 6901) of the offending field, or empty
  nlohmann::json extra;  // extension members (object) or null
};

// Seconds a client is asked to wait (Retry-After) before retrying a write that failed for the storage's sake.
inline constexpr int kStorageRetryAfterSeconds = 2;

// The HTTP status of every problem kind: the only such mapping in the server.
int HttpStatus(ProblemKind kind);
const char* ProblemSlug(ProblemKind kind);   // "malformed-json", ...
const char* ProblemTitle(ProblemKind kind);  // "Malformed JSON", ...

// The problem for a core/store Status that is not OK. Internal errors keep their message out of `detail`.
//   InvalidArgument -> invalid-value (422; also a CHECK / NOT NULL constraint the schema refused)
//   NotFound -> not-found (404; also a FOREIGN KEY constraint: the row referred to does not exist)
//   AlreadyExists -> conflict (409: a real duplicate, a UNIQUE constraint); FailedPrecondition -> conflict (409)
//   ResourceExhausted -> insufficient-storage (507: disk or database full)
//   Unavailable -> storage-unavailable (503) when its message starts with "storage unavailable", else unavailable
// (Retry-After on both storage kinds: RetryAfterSeconds).
Problem ProblemFromStatus(const Status& status, std::string pointer = "");

// The Retry-After seconds for a problem kind, or 0 when the kind carries none.
int RetryAfterSeconds(ProblemKind kind);

// The application/problem+json body: {type, title, status, detail, pointer?, errors?, ...extra}. A problem with a
// pointer and no `errors` of its own lists itself as the one item of `errors`, so a client reads every body error
// from `errors` whatever their number.
std::string ProblemBody(const Problem& problem);

// Several problems of one request as one problem (issue 13: every body error in one answer). Its kind, detail,
// pointer and extension members are those of the first problem of status 400 (the body's shape: not JSON, a wrong
// type, an unknown or missing field) when there is one, else of the first problem (422: a well-formed but invalid
// value); `errors` lists every problem as {pointer, detail, type}, that one first, then the others in the order
// found (a problem that already lists errors contributes its list). `problems` must not be empty.
Problem CombineProblems(const std::vector<Problem>& problems);

// The answer to a client_id / Idempotency-Key already stored with another request: 422 idempotency-key-reused
// naming the first trial (extension member trial_id); nothing was stored.
Problem IdempotencyKeyReused(const std::string& client_id, std::int64_t trial_id);

// Appends `key` to a JSON pointer with RFC 6901 escaping ("~" -> "~0", "/" -> "~1").
std::string JsonPointerAppend(const std::string& pointer, const std::string& key);

}  // namespace fieldtune
