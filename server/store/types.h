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
};

struct PlannedRun {
  std::int64_t id = 0;
  int std_order = 0, run_order = 0, block = 1;
  std::vector<double> settings;  // natural values in factor order
  std::string status;            // "pending", "done", "excluded" (filled by ListRuns)
  std::vector<std::int64_t> trial_ids;
  std::string source = "design";  // "design" (the design's plan) or "added" (AddRun, after the design)
  std::string reason{};           // added runs: "manual" or the adopted suggestion's reason; "" for design runs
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
};

struct TrialWrite {
  Trial trial;
  bool replay = false;  // an earlier trial with the same client_id was returned instead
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
