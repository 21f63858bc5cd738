// SqliteStore's work queue: ClaimRun, HeartbeatRun, ReleaseRun and the expiry of leases (the lease thread). Each is
// one write on the writer thread, so two claims never see the same free run: the second runs after the first
// committed (or inside the same group transaction, after its savepoint).
#include <sqlite3.h>

#include <chrono>

#include <nlohmann/json.hpp>

#include "server/store/sqlite_store.h"
#include "server/store/store_sql.h"
#include "server/store/store_tx.h"

namespace fieldtune {
namespace {

using nlohmann::json;
using store_sql::Stmt;
using Clock = std::chrono::system_clock;

// A run is pending while no trial's current data row names it (its result row, or its latest correction).
constexpr const char* kHasTrial =
    "EXISTS (SELECT 1 FROM trials t WHERE t.run_id = r.id AND t.kind IN ('result', 'correction') AND NOT EXISTS "
    "(SELECT 1 FROM trials c WHERE c.kind = 'correction' AND c.target_id = coalesce(t.target_id, t.id) AND c.id > t.id))";

std::int64_t EpochMs(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count();
}

// Ends every lease of `study_id` (every study when 0) that is past `now`: the run goes back to the pool, audited
// "run.lease_expired" with the client that held it.
Status ExpireDue(sqlite3* db, std::int64_t study_id, const std::string& now, LeaseDelta* delta) {
  struct Due {
    std::int64_t run, study;
    std::string client, until;
  };
  std::vector<Due> due;
  {
    Stmt q(db,
           study_id > 0 ? "SELECT id, study_id, claimed_by, lease_expires_at FROM runs WHERE lease_expires_at IS NOT NULL "
                          "AND lease_expires_at <= ?1 AND study_id = ?2 ORDER BY id"
                        : "SELECT id, study_id, claimed_by, lease_expires_at FROM runs INDEXED BY runs_by_lease WHERE lease_expires_at IS NOT NULL "
                          "AND lease_expires_at <= ?1 ORDER BY id");
    q.Bind(1, now);
    if (study_id > 0) q.Bind(2, study_id);
    while (q.Step()) due.push_back({q.Int(0), q.Int(1), q.Text(2), q.Text(3)});
    FIELDTUNE_RETURN_IF_ERROR(q.status());
  }
  for (const Due& d : due) {
    Stmt up(db, "UPDATE runs SET claimed_by = NULL, lease_expires_at = NULL WHERE id = ?1");
    up.Bind(1, d.run);
    FIELDTUNE_RETURN_IF_ERROR(up.Run());
    FIELDTUNE_RETURN_IF_ERROR(store_tx::Audit(db, "fieldtune", "run.lease_expired", d.study,
                                              json{{"run", d.run}, {"client", d.client}, {"lease_expires_at", d.until}}.dump()));
  }
  if (!due.empty()) delta->touched = true;
  delta->expiries += due.size();
  delta->active -= static_cast<std::int64_t>(due.size());
  return Status::Ok();
}

// The earliest lease end over every study (ms since the epoch; 0 when none is held), and how many are held.
Status LeaseSummary(sqlite3* db, std::int64_t* active, std::int64_t* due_ms) {
  Stmt q(db, "SELECT count(*), min(lease_expires_at) FROM runs INDEXED BY runs_by_lease WHERE lease_expires_at IS NOT NULL");
  if (!q.Step()) {
    FIELDTUNE_RETURN_IF_ERROR(q.status());
    return InternalError("cannot count leases");
  }
  *active = q.Int(0);
  *due_ms = 0;
  if (!q.IsNull(1)) {
    // Text YYYY-MM-DDTHH:MM:SS.mmmZ back to ms since the epoch.
    std::tm tm{};
    int ms = 0;
    const std::string text = q.Text(1);
    if (std::sscanf(text.c_str(), "%d-%d-%dT%d:%d:%d.%dZ", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour, &tm.tm_min,
                    &tm.tm_sec, &ms) != 7) {
      return InternalError("corrupt row: runs, column lease_expires_at: '" + text + "' is not a UTC time");
    }
    tm.tm_year -= 1900;
    tm.tm_mon -= 1;
    *due_ms = static_cast<std::int64_t>(timegm(&tm)) * 1000 + ms;
  }
  return Status::Ok();
}

// The run `run_id` of the study with its status ("done" when a trial names it, excluded or not; else "pending") and
// its claim, or NotFound. One row, not the study's plan.
StatusOr<PlannedRun> LoadRun(sqlite3* db, std::int64_t study_id, std::int64_t run_id) {
  StatusOr<PlannedRun> run = store_tx::LoadRunRow(db, study_id, run_id);
  if (!run.ok()) return run.status();
  Stmt q(db, (std::string("SELECT ") + kHasTrial + " FROM runs r WHERE r.id = ?1").c_str());
  q.Bind(1, run_id);
  if (!q.Step()) {
    FIELDTUNE_RETURN_IF_ERROR(q.status());
    return InternalError("run " + std::to_string(run_id) + " vanished");
  }
  run->status = q.Int(0) ? "done" : "pending";
  return run;
}

Status SetClaim(sqlite3* db, std::int64_t run_id, const std::string& client, const std::string& until) {
  Stmt up(db, "UPDATE runs SET claimed_by = ?2, lease_expires_at = ?3 WHERE id = ?1");
  up.Bind(1, run_id).Bind(2, client).Bind(3, until);
  return up.Run();
}

StatusOr<ClaimBasis> BasisOf(sqlite3* db, std::int64_t study_id) {
  ClaimBasis basis;
  Stmt q(db,
         "SELECT (SELECT coalesce(max(id), 0) FROM runs WHERE study_id = ?1), "
         "(SELECT coalesce(max(id), 0) FROM trials WHERE study_id = ?1)");
  q.Bind(1, study_id);
  if (!q.Step()) {
    FIELDTUNE_RETURN_IF_ERROR(q.status());
    return InternalError("cannot read the claim basis");
  }
  basis.max_run_id = q.Int(0);
  basis.max_trial_id = q.Int(1);
  return basis;
}

}  // namespace

Status SqliteStore::LoadLeaseState() {
  std::int64_t active = 0, due_ms = 0;
  FIELDTUNE_RETURN_IF_ERROR(LeaseSummary(writer_db_, &active, &due_ms));
  MutexLock lock(&queue_mu_);
  stats_.active_leases = active;
  lease_due_ms_ = due_ms;
  return Status::Ok();
}

StatusOr<ClaimWrite> SqliteStore::ClaimRun(std::int64_t study_id, const ClaimRequest& request, const std::string& actor) {
  ClaimWrite out;
  Status s = Submit([&](Tx& tx) -> Status {
    out = ClaimWrite{};
    const Clock::time_point now = Clock::now();
    const std::string now_text = store_tx::UtcText(now);
    const Clock::time_point until = now + std::chrono::milliseconds(request.lease_ms);
    const std::string until_text = store_tx::UtcText(until);
    FIELDTUNE_RETURN_IF_ERROR(store_tx::CheckStudyWritable(tx.db, study_id));
    FIELDTUNE_RETURN_IF_ERROR(ExpireDue(tx.db, study_id, now_text, &tx.leases));
    // 1. The client's own claim (its lease is what it was: a heartbeat extends it).
    {
      Stmt q(tx.db, "SELECT id FROM runs WHERE study_id = ?1 AND claimed_by = ?2 ORDER BY run_order, id LIMIT 1");
      q.Bind(1, study_id).Bind(2, request.client);
      if (q.Step()) {
        StatusOr<PlannedRun> run = LoadRun(tx.db, study_id, q.Int(0));
        if (!run.ok()) return run.status();
        out.run = std::move(run).value();
        out.own = true;
        StatusOr<ClaimBasis> basis = BasisOf(tx.db, study_id);
        if (!basis.ok()) return basis.status();
        out.basis = *basis;
        return Status::Ok();
      }
      FIELDTUNE_RETURN_IF_ERROR(q.status());
    }
    // 2. The first free pending run in run order (design runs, then added ones after them).
    std::int64_t run_id = 0;
    {
      Stmt q(tx.db, (std::string("SELECT r.id FROM runs r WHERE r.study_id = ?1 AND r.claimed_by IS NULL AND NOT ") +
                     kHasTrial + " ORDER BY r.run_order, r.id LIMIT 1")
                        .c_str());
      q.Bind(1, study_id);
      if (q.Step()) run_id = q.Int(0);
      FIELDTUNE_RETURN_IF_ERROR(q.status());
    }
    StatusOr<ClaimBasis> basis = BasisOf(tx.db, study_id);
    if (!basis.ok()) return basis.status();
    out.basis = *basis;
    json detail = json::object();
    if (run_id == 0) {
      // 3. The suggestion the caller computed, when it saw this very state; else ask for one.
      if (!request.fallback || !(request.basis == *basis)) {
        out.outcome = ClaimOutcome::kNeedSuggestion;
        return Status::Ok();
      }
      // The rare path (the plan is done or all held): the whole study, for its plan and the snapshot's change.
      StatusOr<Study> study = store_tx::LoadStudy(tx.db, study_id);
      if (!study.ok()) return study.status();
      PlannedRun added;
      added.settings = request.fallback->settings;
      added.source = "added";
      added.reason = request.fallback->reason;
      for (const PlannedRun& r : study->runs) {
        added.std_order = std::max(added.std_order, r.std_order);
        added.run_order = std::max(added.run_order, r.run_order);
      }
      added.std_order += 1;
      added.run_order += 1;
      added.block = study->runs.empty() ? 1 : study->runs.back().block;
      Stmt ins(tx.db,
               "INSERT INTO runs (study_id, std_order, run_order, block, settings, source, reason) "
               "VALUES (?1, ?2, ?3, ?4, ?5, 'added', ?6)");
      ins.Bind(1, study_id).Bind(2, added.std_order).Bind(3, added.run_order).Bind(4, added.block)
          .Bind(5, json(added.settings).dump()).Bind(6, added.reason);
      FIELDTUNE_RETURN_IF_ERROR(ins.Run());
      run_id = sqlite3_last_insert_rowid(tx.db);
      FIELDTUNE_RETURN_IF_ERROR(store_tx::Audit(
          tx.db, actor, "run.create", study_id,
          json{{"run", run_id}, {"run_order", added.run_order}, {"reason", added.reason}, {"claimed_by", request.client}}
              .dump()));
      added.id = run_id;
      study->runs.push_back(added);
      tx.changes.push_back({study_id, std::move(study).value(), {}});  // the snapshot's plan gains the run
      out.added = true;
      out.basis.max_run_id = run_id;
    }
    FIELDTUNE_RETURN_IF_ERROR(SetClaim(tx.db, run_id, request.client, until_text));
    detail = {{"run", run_id}, {"client", request.client}, {"lease_expires_at", until_text}};
    FIELDTUNE_RETURN_IF_ERROR(store_tx::Audit(tx.db, actor, "run.claim", study_id, detail.dump()));
    StatusOr<PlannedRun> run = LoadRun(tx.db, study_id, run_id);
    if (!run.ok()) return run.status();
    out.run = std::move(run).value();
    tx.leases.touched = true;
    tx.leases.claims += 1;
    tx.leases.active += 1;
    tx.leases.due_ms = EpochMs(until);
    return Status::Ok();
  });
  if (!s.ok()) return s;
  return out;
}

namespace {

// The holder check shared by heartbeat and release: kOk when `client` holds an unexpired lease on `run`.
LeaseOutcome HolderOutcome(const PlannedRun& run, const std::string& client) {
  if (run.status != "pending") return LeaseOutcome::kDone;
  if (run.claimed_by.empty()) return LeaseOutcome::kNotClaimed;
  if (run.claimed_by != client) return LeaseOutcome::kHeldByOther;
  return LeaseOutcome::kOk;
}

}  // namespace

StatusOr<LeaseWrite> SqliteStore::HeartbeatRun(std::int64_t study_id, std::int64_t run_id, const std::string& client,
                                               int lease_ms, const std::string& actor) {
  (void)actor;  // heartbeats are not audited: the lease's end is on the run, and they come every few seconds
  LeaseWrite out;
  Status s = Submit([&](Tx& tx) -> Status {
    out = LeaseWrite{};
    const Clock::time_point now = Clock::now();
    FIELDTUNE_RETURN_IF_ERROR(ExpireDue(tx.db, study_id, store_tx::UtcText(now), &tx.leases));
    StatusOr<PlannedRun> run = LoadRun(tx.db, study_id, run_id);
    if (!run.ok()) return run.status();
    out.outcome = HolderOutcome(*run, client);
    if (out.outcome == LeaseOutcome::kOk) {
      const Clock::time_point until = now + std::chrono::milliseconds(lease_ms);
      FIELDTUNE_RETURN_IF_ERROR(SetClaim(tx.db, run_id, client, store_tx::UtcText(until)));
      run->lease_expires_at = store_tx::UtcText(until);
      tx.leases.touched = true;
      tx.leases.due_ms = EpochMs(until);
    }
    out.run = std::move(run).value();
    return Status::Ok();
  });
  if (!s.ok()) return s;
  return out;
}

StatusOr<LeaseWrite> SqliteStore::ReleaseRun(std::int64_t study_id, std::int64_t run_id, const std::string& client,
                                             const std::string& actor) {
  LeaseWrite out;
  Status s = Submit([&](Tx& tx) -> Status {
    out = LeaseWrite{};
    FIELDTUNE_RETURN_IF_ERROR(ExpireDue(tx.db, study_id, store_tx::UtcText(Clock::now()), &tx.leases));
    StatusOr<PlannedRun> run = LoadRun(tx.db, study_id, run_id);
    if (!run.ok()) return run.status();
    out.outcome = HolderOutcome(*run, client);
    if (out.outcome == LeaseOutcome::kOk) {
      Stmt up(tx.db, "UPDATE runs SET claimed_by = NULL, lease_expires_at = NULL WHERE id = ?1");
      up.Bind(1, run_id);
      FIELDTUNE_RETURN_IF_ERROR(up.Run());
      FIELDTUNE_RETURN_IF_ERROR(
          store_tx::Audit(tx.db, actor, "run.release", study_id, json{{"run", run_id}, {"client", client}}.dump()));
      run->claimed_by.clear();
      run->lease_expires_at.clear();
      tx.leases.touched = true;
      tx.leases.active -= 1;
    }
    out.run = std::move(run).value();
    return Status::Ok();
  });
  if (!s.ok()) return s;
  return out;
}

Status SqliteStore::ExpireLeases() {
  return Submit([&](Tx& tx) -> Status {
    FIELDTUNE_RETURN_IF_ERROR(ExpireDue(tx.db, 0, store_tx::UtcText(Clock::now()), &tx.leases));
    std::int64_t active = 0, due_ms = 0;
    FIELDTUNE_RETURN_IF_ERROR(LeaseSummary(tx.db, &active, &due_ms));
    tx.leases.touched = true;
    tx.leases.due_ms = due_ms;
    tx.leases.due_exact = true;
    return Status::Ok();
  });
}

void SqliteStore::LeaseLoop() {
  constexpr auto kLongestWait = std::chrono::milliseconds(1000);  // also re-checks after a failed sweep
  for (;;) {
    {
      MutexLock lock(&queue_mu_);
      for (;;) {
        if (stopping_) return;
        const std::int64_t now_ms = EpochMs(Clock::now());
        if (lease_due_ms_ > 0 && lease_due_ms_ <= now_ms) break;
        auto wait = kLongestWait;
        if (lease_due_ms_ > 0) wait = std::min(wait, std::chrono::milliseconds(lease_due_ms_ - now_ms + 1));
        lease_cv_.WaitFor(&queue_mu_, wait);
      }
    }
    // A failed sweep (a storage fault) leaves lease_due_ms_ as it was: the next pass tries again after kLongestWait.
    if (!ExpireLeases().ok()) {
      MutexLock lock(&queue_mu_);
      if (!stopping_) lease_cv_.WaitFor(&queue_mu_, kLongestWait);
    }
  }
}

}  // namespace fieldtune
