// The work queue's claim (POST /studies/{id}/runs:claim): the next run for a client, atomically in the store — its
// own unexpired claim, else the first free pending run in run order, else the top suggestion for the study as it is
// (every pending run, claimed ones included, kept as a pending point), adopted as an added run and claimed.
// Thread-safe (the store and the model cache are).
#pragma once

#include <cstdint>
#include <string>

#include "core/status.h"
#include "server/live/model_cache.h"
#include "server/store/store.h"

namespace fieldtune {

// How often a claim recomputes its suggestion when other writes (a trial, another adopted suggestion) changed the
// study between the suggestion and its adoption, before it gives up with Unavailable (retry later).
inline constexpr int kMaxClaimAttempts = 8;

// Claims for `client` with a lease of `lease_ms`. NotFound for a missing study, FailedPrecondition when it is
// archived or when nothing can be suggested (no response), Unavailable after kMaxClaimAttempts lost races.
StatusOr<ClaimWrite> ClaimNextRun(Store& store, ModelCache& models, std::int64_t study_id, const std::string& client,
                                  int lease_ms, const std::string& actor);

}  // namespace fieldtune
