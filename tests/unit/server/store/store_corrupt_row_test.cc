// Corrupt stored rows read back as an error naming the table, the row and the column — never as a silent 0 (the
// store used to turn bad JSON into 0.0 or an empty list). One test per column and kind of damage, written behind
// the store's back with a raw SQLite connection to a real file.
#include <sqlite3.h>

#include <string>

#include <gtest/gtest.h>

#include "server/store/store.h"
#include "tests/unit/server/temp_store_fixture.h"

namespace fieldtune {
namespace {

class StoreCorruptRowTest : public testing::TempStoreTest {
 protected:
  // A study with two runs and one constraint, and one trial (id trial_id_) with a correction (id correction_id_).
  void SetUp() override {
    TempStoreTest::SetUp();
    auto store = OpenStore();
    ASSERT_NE(store, nullptr);
    NewStudy s;
    s.name = "corrupt";
    s.factors = {{"a", "A", "", 0, 1}, {"b", "B", "", 0, 1}};
    ResponseDef r;
    r.key = "y";
    s.responses = {r};
    s.design_type = "custom";
    s.design_spec = "{}";
    s.runs = {PlannedRun{0, 1, 1, 1, {0, 0}, "", {}}, PlannedRun{0, 2, 2, 1, {1, 1}, "", {}}};
    s.limits.constraints = {StudyConstraint{{{"a", 1.0}, {"b", 1.0}}, "<=", 1.5}};
    StatusOr<Study> study = store->CreateStudy(s, "admin");
    ASSERT_TRUE(study.ok()) << study.status().ToString();
    study_id_ = study->id;
    run_id_ = study->runs[0].id;
    NewTrial t;
    t.data.settings = {0.5, 0.5};
    t.data.responses["y"] = ResponseValue{40, 4, 10};
    StatusOr<std::vector<TrialWrite>> w = store->AddTrials(study_id_, {t}, "field");
    ASSERT_TRUE(w.ok()) << w.status().ToString();
    trial_id_ = (*w)[0].trial.id;
    TrialData corrected = t.data;
    corrected.responses["y"] = ResponseValue{50, 5, 10};
    StatusOr<Trial> c = store->CorrectTrial(study_id_, trial_id_, 1, corrected, "typo", "field");
    ASSERT_TRUE(c.ok()) << c.status().ToString();
    correction_id_ = c->cursor;
  }

  // Runs `sql` on the database file directly (the store closed).
  void Damage(const std::string& sql) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    char* error = nullptr;
    int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
    std::string message = error ? error : "";
    sqlite3_free(error);
    ASSERT_EQ(sqlite3_close(db), SQLITE_OK);
    ASSERT_EQ(rc, SQLITE_OK) << message;
  }

  // ListTrials fails naming `table` row `row` and `column`.
  void ExpectTrialsRefused(const std::string& table, std::int64_t row, const std::string& column) {
    auto store = OpenStore();
    ASSERT_NE(store, nullptr);
    std::int64_t cursor = 0;
    StatusOr<std::vector<Trial>> trials = store->ListTrials(study_id_, 0, &cursor);
    ASSERT_FALSE(trials.ok()) << "corrupt " << table << " row read back as data";
    ExpectNames(trials.status(), table, row, column);
  }
  void ExpectStudyRefused(const std::string& table, std::int64_t row, const std::string& column) {
    auto store = OpenStore();
    ASSERT_NE(store, nullptr);
    StatusOr<Study> study = store->GetStudy(study_id_);
    ASSERT_FALSE(study.ok()) << "corrupt " << table << " row read back as data";
    ExpectNames(study.status(), table, row, column);
  }
  static void ExpectNames(const Status& s, const std::string& table, std::int64_t row, const std::string& column) {
    EXPECT_EQ(s.code(), StatusCode::kInternal) << s.ToString();
    const std::string want = table + " row " + std::to_string(row) + ", column " + column;
    EXPECT_NE(s.message().find(want), std::string::npos) << "want '" << want << "' in: " << s.message();
  }

  std::int64_t study_id_ = 0, run_id_ = 0, trial_id_ = 0, correction_id_ = 0;
};

TEST_F(StoreCorruptRowTest, IntactRowsReadBack) {
  auto store = OpenStore();
  std::int64_t cursor = 0;
  StatusOr<std::vector<Trial>> trials = store->ListTrials(study_id_, 0, &cursor);
  ASSERT_TRUE(trials.ok()) << trials.status().ToString();
  ASSERT_EQ(trials->size(), 1u);
  EXPECT_EQ((*trials)[0].data.responses.at("y").value, 50.0);  // 5 of 10, the correction
}

TEST_F(StoreCorruptRowTest, TrialSettingsNotJson) {
  Damage("UPDATE trials SET settings = '[0.5, 0.5' WHERE id = " + std::to_string(trial_id_));
  ExpectTrialsRefused("trials", trial_id_, "settings");
}

TEST_F(StoreCorruptRowTest, TrialSettingsElementNotANumber) {
  Damage("UPDATE trials SET settings = '[0.5, \"x\"]' WHERE id = " + std::to_string(trial_id_));
  ExpectTrialsRefused("trials", trial_id_, "settings");
}

TEST_F(StoreCorruptRowTest, TrialResponsesNotAnObject) {
  Damage("UPDATE trials SET responses = '[1]' WHERE id = " + std::to_string(trial_id_));
  ExpectTrialsRefused("trials", trial_id_, "responses");
}

TEST_F(StoreCorruptRowTest, TrialResponseValueNotANumber) {
  Damage("UPDATE trials SET responses = '{\"y\": \"40\"}' WHERE id = " + std::to_string(trial_id_));
  ExpectTrialsRefused("trials", trial_id_, "responses");
}

TEST_F(StoreCorruptRowTest, TrialSuccessesAboveAttempts) {
  Damage("UPDATE trials SET responses = '{\"y\": {\"successes\": 11, \"attempts\": 10}}' WHERE id = " +
         std::to_string(trial_id_));
  ExpectTrialsRefused("trials", trial_id_, "responses");
}

TEST_F(StoreCorruptRowTest, TrialAttemptsMissing) {
  Damage("UPDATE trials SET responses = '{\"y\": {\"successes\": 4}}' WHERE id = " + std::to_string(trial_id_));
  ExpectTrialsRefused("trials", trial_id_, "responses");
}

TEST_F(StoreCorruptRowTest, CorrectionResponsesNotJson) {
  Damage("UPDATE trials SET responses = 'not json' WHERE id = " + std::to_string(correction_id_));
  ExpectTrialsRefused("trials", correction_id_, "responses");
}

TEST_F(StoreCorruptRowTest, CorrectionTargetMissing) {
  Damage("PRAGMA foreign_keys = OFF; UPDATE trials SET target_id = 999999 WHERE id = " +
         std::to_string(correction_id_));
  ExpectTrialsRefused("trials", correction_id_, "target_id");
}

TEST_F(StoreCorruptRowTest, RunSettingsNotJson) {
  Damage("UPDATE runs SET settings = '{' WHERE id = " + std::to_string(run_id_));
  ExpectStudyRefused("runs", run_id_, "settings");
}

TEST_F(StoreCorruptRowTest, RunSettingsElementNotANumber) {
  Damage("UPDATE runs SET settings = '[null, 1]' WHERE id = " + std::to_string(run_id_));
  ExpectStudyRefused("runs", run_id_, "settings");
}

TEST_F(StoreCorruptRowTest, ConstraintCoefficientsNotAnObject) {
  Damage("UPDATE study_constraints SET coefficients = '[1, 1]' WHERE rowid = 1");
  ExpectStudyRefused("study_constraints", 1, "coefficients");
}

TEST_F(StoreCorruptRowTest, ConstraintCoefficientNotANumber) {
  Damage("UPDATE study_constraints SET coefficients = '{\"a\": \"one\"}' WHERE rowid = 1");
  ExpectStudyRefused("study_constraints", 1, "coefficients");
}

}  // namespace
}  // namespace fieldtune
