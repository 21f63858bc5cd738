// JSON of the work queue: the bodies of POST /studies/{id}/runs:claim, …/runs/{rid}:heartbeat and :release, and the
// claimed run they answer. Pure functions; thread-safe.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "server/codec/problem.h"
#include "server/store/types.h"

namespace fieldtune {

inline constexpr double kDefaultLeaseSeconds = 60;
inline constexpr double kMinLeaseSeconds = 0.5, kMaxLeaseSeconds = 86400;

struct LeaseRequest {
  std::string client;                        // 1..200 bytes
  double lease_seconds = kDefaultLeaseSeconds;  // kMinLeaseSeconds..kMaxLeaseSeconds (release: not read)
  int lease_ms() const { return static_cast<int>(lease_seconds * 1000.0 + 0.5); }
};

// Decodes {client, lease_seconds?} (`with_lease` false: {client} alone, for :release). Problems: missing-field
// (/client), wrong-type, invalid-value (an empty client), out-of-range (/lease_seconds), unknown-field.
std::optional<Problem> DecodeLeaseRequest(const nlohmann::json& body, bool with_lease, LeaseRequest* out);

// A run as GET /studies/{id}/runs lists it (RunJson), with the study id and, for a claim, `own` (the client held it
// already) and `added` (a suggestion adopted for it; `reason` says which rule).
nlohmann::json ClaimedRunJson(const Study& study, const PlannedRun& run, std::optional<bool> own,
                              std::optional<bool> added);

}  // namespace fieldtune
