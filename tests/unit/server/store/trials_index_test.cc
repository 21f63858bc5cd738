// trials_by_target is partial (schema/007_trials_by_target_partial.sql): against a real temporary SQLite file, a
// store's database holds only the rows with a target in it (a correction and an exclusion, not the two results),
// and the store's lookup of a trial's later corrections still goes through it (EXPLAIN QUERY PLAN).
#include <sqlite3.h>

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/unit/server/temp_store_fixture.h"

namespace fieldtune {
namespace {

class TrialsIndexTest : public testing::TempStoreTest {
 protected:
  // Column `column` of every row `sql` returns, as text.
  std::vector<std::string> Column(const std::string& sql, int column = 0) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    sqlite3_stmt* stmt = nullptr;
    std::vector<std::string> out;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      const unsigned char* text = sqlite3_column_text(stmt, column);
      out.push_back(text ? reinterpret_cast<const char*>(text) : "");
    }
    sqlite3_finalize(stmt);
    sqlite3_close(db);
    return out;
  }
};

TEST_F(TrialsIndexTest, OnlyRowsWithATargetAndTheHistoryQueryUsesIt) {
  std::int64_t study_id = 0, first_id = 0;
  {
    std::unique_ptr<Store> store = OpenStore();
    ASSERT_NE(store, nullptr);
    NewStudy s;
    s.name = "index";
    s.factors = {{"omega", "", "", 2.62, 3.39}};
    ResponseDef r;
    r.key = "success";
    s.responses = {r};
    s.design_type = "custom";
    s.design_spec = "{}";
    s.runs = {PlannedRun{0, 1, 1, 1, {2.62}, "", {}}, PlannedRun{0, 2, 2, 1, {3.39}, "", {}}};
    StatusOr<Study> study = store->CreateStudy(s, "admin");
    ASSERT_TRUE(study.ok()) << study.status().ToString();
    study_id = study->id;
    std::vector<NewTrial> trials(2);
    for (int i = 0; i < 2; ++i) {
      trials[i].client_id = "c" + std::to_string(i);
      trials[i].data.settings = {i == 0 ? 2.62 : 3.39};
      trials[i].data.responses["success"] = ResponseValue{50.0 + i, std::nullopt, std::nullopt};
    }
    StatusOr<std::vector<TrialWrite>> written = store->AddTrials(study_id, trials, "field");
    ASSERT_TRUE(written.ok()) << written.status().ToString();
    first_id = (*written)[0].trial.id;
    TrialData fixed = trials[0].data;
    fixed.responses["success"] = ResponseValue{55.0, std::nullopt, std::nullopt};
    ASSERT_TRUE(store->CorrectTrial(study_id, first_id, 1, fixed, "typo", "field").ok());
    ASSERT_TRUE(store->SetExcluded(study_id, first_id, true, "wet leaves", "field").ok());
  }
  const std::vector<std::string> sql = Column("SELECT sql FROM sqlite_master WHERE name = 'trials_by_target'");
  ASSERT_EQ(sql.size(), 1u);
  EXPECT_NE(sql[0].find("WHERE target_id IS NOT NULL"), std::string::npos) << sql[0];
  // 4 trial rows (2 results, a correction, an exclusion); the index holds the 2 with a target.
  EXPECT_EQ(Column("SELECT count(*) FROM trials")[0], "4");
  EXPECT_EQ(Column("SELECT count(*) FROM trials INDEXED BY trials_by_target WHERE target_id IS NOT NULL")[0], "2");
  // The store's lookups by target (server/store/store_claims.cc: a later correction of a trial) still go through it:
  // "target_id = ?" implies the index's "target_id IS NOT NULL".
  const std::string id = std::to_string(first_id);
  std::string plan;
  for (const std::string& row : Column("EXPLAIN QUERY PLAN SELECT 1 FROM trials c WHERE c.kind = 'correction' AND "
                                       "c.target_id = coalesce(NULL, " + id + ") AND c.id > 0",
                                       3)) {  // the plan's detail column
    plan += row + "\n";
  }
  EXPECT_NE(plan.find("USING INDEX trials_by_target"), std::string::npos) << plan;
  EXPECT_EQ(Column("SELECT count(*) FROM trials WHERE target_id = " + id)[0], "2");
}

}  // namespace
}  // namespace fieldtune
