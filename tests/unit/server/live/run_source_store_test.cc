// Where a run came from (schema/003_run_source.sql) against a real temporary SQLite file: a database written at
// schema version 2 is migrated in place (its design runs read source "design", a run added before the migration is
// recognised by its run.create audit entry), AddRun stores source "added" with its reason across a reopen, the column
// refuses other sources, and Suggest's state takes the added runs as pending points, never as design runs.
#include <sqlite3.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "schema/embedded.h"
#include "server/live/study_state.h"
#include "server/store/migrations.h"
#include "server/store/store.h"
#include "tests/unit/server/temp_store_fixture.h"

namespace fieldtune {
namespace {

constexpr double kCodingTol = 1e-12;  // coded = (x - centre) / half-range written out here vs Factor::ToCoded

class RunSourceStoreTest : public testing::TempStoreTest {
 protected:
  // PRAGMA user_version of the file (-1 when it cannot be read).
  int UserVersion() {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    sqlite3_stmt* stmt = nullptr;
    int version = -1;
    if (sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &stmt, nullptr) == SQLITE_OK &&
        sqlite3_step(stmt) == SQLITE_ROW) {
      version = sqlite3_column_int(stmt, 0);
    }
    sqlite3_finalize(stmt);
    sqlite3_close(db);
    return version;
  }

  // Runs `sql` on the file directly; the SQLite result code.
  int Exec(const std::string& sql, std::string* error_text = nullptr) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    char* error = nullptr;
    const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
    if (error_text && error) *error_text = error;
    sqlite3_free(error);
    sqlite3_close(db);
    return rc;
  }

  // A database as a fieldtune at schema version 2 left it: one study (omega 2.62..3.39, lM 40..58), two design runs
  // and a third run added by POST /runs (reason explore) with its run.create audit entry.
  void WriteVersionTwoDatabase() {
    const auto& migrations = schema::Migrations();
    ASSERT_GE(migrations.size(), 3u);
    ASSERT_EQ(migrations[1].version, 2);
    ASSERT_EQ(migrations[2].version, 3);
    const std::string sql =
        std::string(migrations[0].sql) + ";" + migrations[1].sql +
        "; INSERT INTO studies (name, created_at, updated_at) VALUES ('old', 't', 't');"
        " INSERT INTO factors (study_id, position, key, label, unit, low, high) VALUES"
        "   (1, 0, 'omega', 'omega', '', 2.62, 3.39), (1, 1, 'lM', 'lM', '', 40, 58);"
        " INSERT INTO responses (study_id, position, key, label, unit, goal) VALUES"
        "   (1, 0, 'success', 'success', '', 'maximize');"
        " INSERT INTO designs VALUES (1, 'custom', '{}');"
        " INSERT INTO runs (study_id, std_order, run_order, block, settings) VALUES"
        "   (1, 1, 1, 1, '[2.62,40]'), (1, 2, 2, 1, '[3.39,58]'), (1, 3, 3, 1, '[3.0,49]');"
        " INSERT INTO audit_log (at, actor, action, study_id, detail) VALUES"
        "   ('t', 'admin', 'study.create', 1, '{\"name\":\"old\"}'),"
        "   ('t', 'field', 'run.create', 1, '{\"run\":3,\"run_order\":3,\"reason\":\"explore\",\"client_id\":\"a\"}');"
        " PRAGMA user_version = 2;";
    std::string error;
    ASSERT_EQ(Exec(sql, &error), SQLITE_OK) << error;
  }

};

struct SourceReason {
  std::string source, reason;
  bool operator==(const SourceReason& o) const { return source == o.source && reason == o.reason; }
};

std::vector<SourceReason> SourcesOf(const std::vector<PlannedRun>& runs) {
  std::vector<SourceReason> out;
  for (const PlannedRun& r : runs) out.push_back({r.source, r.reason});
  return out;
}

void PrintSources(const char* what, const std::vector<PlannedRun>& runs) {
  std::printf("%s:", what);
  for (const PlannedRun& r : runs) std::printf(" run %d %s '%s'", r.run_order, r.source.c_str(), r.reason.c_str());
  std::printf("\n");
}

TEST_F(RunSourceStoreTest, VersionTwoDatabaseIsMigratedAndAddedRunsKeepTheirSource) {
  WriteVersionTwoDatabase();
  std::int64_t added_id = 0;
  {
    auto store = OpenStore();
    ASSERT_NE(store, nullptr);
    StatusOr<std::vector<PlannedRun>> runs = store->ListRuns(1);
    ASSERT_TRUE(runs.ok()) << runs.status().ToString();
    PrintSources("migrated", *runs);
    const std::vector<SourceReason> migrated = {{"design", ""}, {"design", ""}, {"added", "explore"}};
    EXPECT_EQ(SourcesOf(*runs), migrated);

    NewRun run;
    run.settings = {3.2, 45};
    run.reason = "confirm";
    run.client_id = "b";
    StatusOr<RunWrite> written = store->AddRun(1, run, "field");
    ASSERT_TRUE(written.ok()) << written.status().ToString();
    EXPECT_EQ(written->run.source, "added");
    EXPECT_EQ(written->run.reason, "confirm");
    EXPECT_EQ(written->run.run_order, 4);
    added_id = written->run.id;
  }
  std::printf("user_version after the migration: %d (latest %d)\n", UserVersion(), LatestSchemaVersion());
  EXPECT_EQ(UserVersion(), 3);
  EXPECT_EQ(LatestSchemaVersion(), 3);
  auto store = OpenStore();
  ASSERT_NE(store, nullptr);
  StatusOr<Study> study = store->GetStudy(1);
  ASSERT_TRUE(study.ok()) << study.status().ToString();
  PrintSources("reopened", study->runs);
  const std::vector<SourceReason> reopened = {
      {"design", ""}, {"design", ""}, {"added", "explore"}, {"added", "confirm"}};
  EXPECT_EQ(SourcesOf(study->runs), reopened);
  EXPECT_EQ(study->runs.back().id, added_id);
  // The schema refuses any other source.
  std::string error;
  EXPECT_EQ(Exec("UPDATE runs SET source = 'manual' WHERE id = 1", &error), SQLITE_CONSTRAINT) << error;
  std::printf("source 'manual' refused: %s\n", error.c_str());
}

TEST_F(RunSourceStoreTest, SuggestStateTakesAddedRunsAsPendingPointsNotDesignRuns) {
  WriteVersionTwoDatabase();
  auto store = OpenStore();
  ASSERT_NE(store, nullptr);
  NewRun run;
  run.settings = {3.2, 45};
  run.reason = "confirm";
  ASSERT_TRUE(store->AddRun(1, run, "field").ok());
  // A trial for the design run 2 and one for the added run 3: those are done, run 1 and the added run 4 pending.
  StatusOr<std::vector<PlannedRun>> runs = store->ListRuns(1);
  ASSERT_TRUE(runs.ok()) << runs.status().ToString();
  ASSERT_EQ(runs->size(), 4u);
  std::vector<NewTrial> trials(2);
  trials[0].data.run_id = (*runs)[1].id;
  trials[0].data.settings = (*runs)[1].settings;
  trials[1].data.run_id = (*runs)[2].id;
  trials[1].data.settings = (*runs)[2].settings;
  for (NewTrial& t : trials) t.data.responses["success"] = ResponseValue{50, std::nullopt, std::nullopt};
  ASSERT_TRUE(store->AddTrials(1, trials, "field").ok());
  runs = store->ListRuns(1);
  ASSERT_TRUE(runs.ok());
  StatusOr<Study> study = store->GetStudy(1);
  ASSERT_TRUE(study.ok());

  ModelSnapshot snapshot;
  snapshot.study_id = 1;
  snapshot.study = std::make_shared<const Study>(*study);
  const StudyState state = SuggestState(snapshot, study->responses[0], *runs, {});
  // The design: runs 1 (pending) and 2 (done), at the corners coded -1,-1 and +1,+1.
  ASSERT_EQ(state.design.size(), 2u);
  EXPECT_EQ(state.design[0].run_order, 1);
  EXPECT_FALSE(state.design[0].done);
  EXPECT_EQ(state.design[1].run_order, 2);
  EXPECT_TRUE(state.design[1].done);
  EXPECT_NEAR(state.design[0].coded[0], -1.0, kCodingTol);
  EXPECT_NEAR(state.design[1].coded[1], 1.0, kCodingTol);
  // Pending: only the added run 4 at 3.2, 45 = coded ((3.2 - 3.005) / 0.385, (45 - 49) / 9); done run 3 is not there.
  ASSERT_EQ(state.pending.size(), 1u);
  const double expect_omega = (3.2 - (2.62 + 3.39) / 2) / ((3.39 - 2.62) / 2), expect_lm = (45.0 - 49.0) / 9.0;
  std::printf("design corners coded: run 1 omega %.17g (expected -1), run 2 lM %.17g (expected 1)\n",
              state.design[0].coded[0], state.design[1].coded[1]);
  std::printf("pending coded: expected (%.6f, %.6f), got (%.6f, %.6f)\n", expect_omega, expect_lm, state.pending[0][0],
              state.pending[0][1]);
  EXPECT_NEAR(state.pending[0][0], expect_omega, kCodingTol);
  EXPECT_NEAR(state.pending[0][1], expect_lm, kCodingTol);
}

}  // namespace
}  // namespace fieldtune
