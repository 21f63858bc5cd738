// The store's domain types: studies, runs, trials, tokens, audit entries and what a write changed. Plain values,
// shared by the store interface (store.h), the codecs and the live model cache. Thread-compatible (values).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/factor.h"
#include "server/base/sha256.h"

namespace fieldtune {

struct ResponseDef {
  std::string key, label, unit;
  std::string goal = "none";  // maximize, minimize, target, in_range, none
  std::optional<double> lower, upper, target;
  double weight = 1.0;
  int importance = 3;
  std::optional<double> min_value, max_value;  // physical bounds
  // "value" (a measured number) or "proportion" (a success rate recorded as successes out of attempts: every trial
  // must give counts, and the binomial surface is fitted beside the least-squares one; schema/006_response_kind.sql).
  std::string kind = "value";
};

struct PlannedRun {
  std::int64_t id = 0;
  int std_order = 0, run_order = 0, block = 1;
  std::vector<double> settings;  // natural values in factor order
  std::string status;            // "pending", "done", "excluded" (filled by ListRuns)
  std::vector<std::int64_t> trial_ids;
  std::string source = "design";  // "design" (the design's plan) or "added" (AddRun, after the design)
  std::string reason{};           // added runs: "manual" or the adopted suggestion's reason; "" for design runs
  // The work queue (schema/004_run_claims.sql): the client holding the run and the end of its lease (UTC text,
  // YYYY-MM-DDTHH:MM:SS.mmmZ). Both "" when nobody holds it; a lease past its end reads as "" (the run is free again).
  std::string claimed_by{};
  std::string lease_expires_at{};
};

// A linear constraint over the factors in natural units: sum of terms[key] * x[key] `op` rhs (op "<=" or ">=").
struct StudyConstraint {
  std::map<std::string, double> terms;  // factor key -> coefficient
  std::string op = "<=";
  double rhs = 0;
};

// The optimisation region of a study and the limits beyond it (schema/002_constraints.sql).
struct StudyLimits {
  std::string region = "cube";                              // "cube" or "sphere" (through the farthest planned run)
  std::vector<StudyConstraint> constraints;                 // in the order given
  std::vector<std::optional<double>> engineering_low;       // per factor (factor order); unset: the design's low
  std::vector<std::optional<double>> engineering_high;      // per factor; unset: the design's high
  // Per factor, its resolution in natural units (schema/005_factor_step.sql; core/setting_step.h): suggestions and
  // generated design runs are its multiples. Unset (or the vector empty): none.
  std::vector<std::optional<double>> step;
};

struct Study {
  std::int64_t id = 0;
  std::string name, notes;
  bool archived = false;
  std::string model_order = "quadratic";
  std::vector<Factor> factors;
  std::vector<ResponseDef> responses;
  std::string design_type;  // "box_behnken", "custom", ...
  std::string design_spec;  // the design request as JSON text
  std::string created_at, updated_at;
  std::vector<PlannedRun> runs;  // the runs on the sheet in run order: design, then added (status not filled)
  StudyLimits limits;
};

struct NewStudy {
  std::string name, notes, model_order = "quadratic";
  std::vector<Factor> factors;
  std::vector<ResponseDef> responses;
  std::string design_type, design_spec;
  std::vector<PlannedRun> runs;  // id, status, source and reason ignored (all design runs)
  StudyLimits limits;            // engineering_low/high empty or one per factor
};

struct StudyPatch {
  std::optional<std::string> name, notes;
  std::optional<bool> archived;
};

// A response observation: a number, or successes out of attempts (value = 100 * successes / attempts, percent).
struct ResponseValue {
  double value = 0;
  std::optional<std::int64_t> successes, attempts;

  // The observation of `successes` out of `attempts` (> 0): its value is the percentage. The one place that
  // flattens counts to a value (the JSON and CSV decoders and the store's reader all build it here).
  static ResponseValue FromCounts(std::int64_t successes, std::int64_t attempts) {
    return {100.0 * static_cast<double>(successes) / static_cast<double>(attempts), successes, attempts};
  }
};

struct TrialData {
  std::optional<std::int64_t> run_id;
  std::vector<double> settings;                  // natural values in factor order
  std::map<std::string, ResponseValue> responses;  // by response key
  bool outside = false;                          // settings outside the design region (accepted on request)
  std::string operator_name, notes;
};

// The current state of a trial: its original row folded with its corrections and exclusions.
struct Trial {
  std::int64_t id = 0;  // id of the original row; stable
  std::int64_t study_id = 0;
  int version = 1;      // 1 + the number of rows pointing at it
  std::int64_t cursor = 0;  // id of the latest row about this trial (for ?after=)
  TrialData data;
  bool excluded = false;
  std::string exclusion_reason, correction_reason;
  std::string client_id, created_by, created_at, updated_at;
};

struct NewTrial {
  TrialData data;
  std::string client_id;  // empty: no idempotency
  // An import of an export: the trial id the row had. When it is a trial of this study with the same result, the row
  // is a replay; with another result the call is refused like a reused client_id. Another study's id: a new trial.
  std::optional<std::int64_t> same_as;
  std::optional<std::string> exclusion_reason;  // stored excluded, with this reason (an export's excluded trial)
  // The work-queue client submitting it (empty: anyone): a trial for a run that another client holds an unexpired
  // lease on is then refused (FailedPrecondition), so a run taken back after an expired lease is not done twice.
  std::string claim_client;
};

// CorrectTrial's expected_version that any current version satisfies (If-Match: *).
inline constexpr int kAnyVersion = 0;

struct TrialWrite {
  Trial trial;
  bool replay = false;      // an earlier trial with the same client_id and the same request was returned instead
  bool key_reused = false;  // an earlier trial (`trial`) holds the client_id with another request: nothing stored
};

// A run added to a study's plan after the design (e.g. an adopted suggestion).
struct NewRun {
  std::vector<double> settings;  // natural values in factor order
  std::string reason;            // why: a suggestion reason ("explore", ...) or "manual"
  std::string client_id;         // empty: no idempotency
};

struct RunWrite {
  PlannedRun run;       // status "pending" when new
  bool replay = false;  // an earlier run with the same client_id was returned instead
};

// A claim on the next run of a study (Store::ClaimRun): the client's own unexpired claim, else the first free pending
// run in run order, else `fallback` added to the plan and claimed, when it was computed on the state `basis` names.
struct ClaimBasis {
  std::int64_t max_run_id = 0;    // the study's latest run row
  std::int64_t max_trial_id = 0;  // the study's latest trial row (results, corrections, exclusions)
  bool operator==(const ClaimBasis&) const = default;
};

struct ClaimRequest {
  std::string client;            // who claims: 1..200 bytes
  int lease_ms = 0;              // > 0
  std::optional<NewRun> fallback;  // the suggestion to adopt when no pending run is free (client_id ignored)
  ClaimBasis basis;              // the state `fallback` was computed on
};

enum class ClaimOutcome {
  kClaimed,         // `run` is the client's (own: it held it already; added: the fallback was adopted)
  kNeedSuggestion,  // no pending run is free and no fallback was given, or it was computed on an older state:
                    // compute one on `basis` and ask again
};

struct ClaimWrite {
  ClaimOutcome outcome = ClaimOutcome::kClaimed;
  PlannedRun run;      // status "pending", claimed_by and lease_expires_at set
  bool own = false;    // the client's claim from before (its lease unchanged)
  bool added = false;  // the fallback, added to the plan by this claim
  ClaimBasis basis;    // the state the claim saw
};

// Heartbeat and release of one run by its holder (Store::HeartbeatRun, Store::ReleaseRun).
enum class LeaseOutcome {
  kOk,            // extended (heartbeat) or given back (release)
  kHeldByOther,   // another client holds an unexpired lease on it
  kNotClaimed,    // nobody holds it (never claimed, released, or its lease expired)
  kDone,          // it has a trial
};

struct LeaseWrite {
  LeaseOutcome outcome = LeaseOutcome::kOk;
  PlannedRun run;  // the run as it is after the write (status, claimed_by and lease_expires_at filled)
};

struct TokenRecord {
  std::int64_t id = 0;
  std::string name, role, created_at;
  Sha256Digest hash{};
};

// What one committed write changed; given to the commit listener (publisher thread) before the callers return.
struct Change {
  std::int64_t study_id = 0;
  std::optional<Study> study;  // set when the study itself was created or changed
  std::vector<Trial> trials;   // new states of the trials written
};

struct StoreStats {
  std::uint64_t commits = 0, writes = 0, trials_written = 0;
  // Writes that failed for the storage's sake, by kind: full (disk or database full), io (I/O error, busy, cannot
  // open) and other (corruption, misuse, ...). A write refused for its content (not found, duplicate, ...) is none.
  std::uint64_t write_failures_full = 0, write_failures_io = 0, write_failures_other = 0;
  std::uint64_t checkpoint_failures = 0;  // WAL checkpoints that failed (harmless: the WAL keeps the pages)
  // The work queue: claims granted (new ones, not a client's own claim asked again), leases that expired (the run
  // went back to the pool), and leases held now (as of the latest write that touched a claim).
  std::uint64_t claims = 0, lease_expiries = 0;
  std::int64_t active_leases = 0;
  // Set by a write that failed for the storage's sake, cleared by the next commit: reads are served, writes may fail.
  bool degraded = false;
  std::string last_write_failure;  // the message of the latest such failure ("" when none)
};

// What one online backup wrote (Store::Backup).
struct BackupInfo {
  std::string file;          // the file name inside the backup folder (chosen by the server)
  std::string path;          // the folder joined with `file`
  std::uint64_t bytes = 0;
  std::string sha256;        // hex SHA-256 of the file
  std::int64_t studies = 0;  // counted in the backup file itself
  std::int64_t trials = 0;   // result rows (trials) in the backup file
  std::string created_at;    // UTC time of the snapshot
};

}  // namespace fieldtune
