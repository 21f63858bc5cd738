// Store against a real temporary SQLite file: a study's region, linear constraints, engineering limits
// (schema/002_constraints.sql) and factor steps (schema/005_factor_step.sql) round-trip through CreateStudy/GetStudy
// and survive a reopen, and a database written at schema version 1 is migrated in place (its studies read as cube, no
// constraints, no engineering limits, no steps).
#include <sqlite3.h>

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "schema/embedded.h"
#include "server/store/store.h"
#include "tests/unit/server/temp_store_fixture.h"

namespace fieldtune {
namespace {

constexpr double kExact = 0.0;  // values stored as REAL and read back unchanged

class StudyLimitsStoreTest : public testing::TempStoreTest {};

NewStudy ConstrainedStudy() {
  NewStudy s;
  s.name = "tea, constrained";
  s.factors = {{"omega", "omega", "rad/s", 2.62, 3.39}, {"lM", "lM", "mm", 40, 58}};
  ResponseDef r;
  r.key = "success";
  s.responses = {r};
  s.design_type = "custom";
  s.design_spec = "{}";
  s.runs = {PlannedRun{0, 1, 1, 1, {2.62, 40}, "", {}}, PlannedRun{0, 2, 2, 1, {3.39, 58}, "", {}}};
  s.limits.region = "sphere";
  s.limits.constraints = {StudyConstraint{{{"omega", 1.0}, {"lM", -0.01}}, "<=", 3.0},
                          StudyConstraint{{{"lM", 1.0}}, ">=", 38.61}};
  s.limits.engineering_low = {std::nullopt, 38.61};
  s.limits.engineering_high = {3.39, std::nullopt};
  s.limits.step = {0.01, std::nullopt};
  return s;
}

void ExpectLimits(const Study& s) {
  EXPECT_EQ(s.limits.region, "sphere");
  ASSERT_EQ(s.limits.constraints.size(), 2u);
  EXPECT_EQ(s.limits.constraints[0].op, "<=");
  EXPECT_NEAR(s.limits.constraints[0].terms.at("omega"), 1.0, kExact);
  EXPECT_NEAR(s.limits.constraints[0].terms.at("lM"), -0.01, kExact);
  EXPECT_NEAR(s.limits.constraints[0].rhs, 3.0, kExact);
  EXPECT_EQ(s.limits.constraints[1].op, ">=");
  EXPECT_EQ(s.limits.constraints[1].terms.size(), 1u);
  EXPECT_NEAR(s.limits.constraints[1].rhs, 38.61, kExact);
  ASSERT_EQ(s.limits.engineering_low.size(), 2u);
  ASSERT_EQ(s.limits.engineering_high.size(), 2u);
  EXPECT_FALSE(s.limits.engineering_low[0].has_value());
  EXPECT_NEAR(*s.limits.engineering_low[1], 38.61, kExact);
  EXPECT_NEAR(*s.limits.engineering_high[0], 3.39, kExact);
  EXPECT_FALSE(s.limits.engineering_high[1].has_value());
  ASSERT_EQ(s.limits.step.size(), 2u);
  EXPECT_NEAR(*s.limits.step[0], 0.01, kExact);
  EXPECT_FALSE(s.limits.step[1].has_value());
}

TEST_F(StudyLimitsStoreTest, RoundTripAndReopen) {
  std::int64_t id = 0;
  {
    auto store = OpenStore();
    ASSERT_NE(store, nullptr);
    StatusOr<Study> created = store->CreateStudy(ConstrainedStudy(), "admin");
    ASSERT_TRUE(created.ok()) << created.status().ToString();
    ExpectLimits(*created);
    id = created->id;
  }
  auto store = OpenStore();
  ASSERT_NE(store, nullptr);
  StatusOr<Study> read = store->GetStudy(id);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ExpectLimits(*read);
}

TEST_F(StudyLimitsStoreTest, VersionOneDatabaseIsMigrated) {
  {
    // A database as a fieldtune with only migration 001 left it, with one study and its factor.
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    const auto& migrations = schema::Migrations();
    ASSERT_GE(migrations.size(), 2u);
    ASSERT_EQ(migrations[0].version, 1);
    ASSERT_EQ(migrations[1].version, 2);
    const std::string sql = std::string(migrations[0].sql) +
                            "; INSERT INTO studies (name, created_at, updated_at) VALUES ('old', 't', 't');"
                            " INSERT INTO factors VALUES (1, 0, 'omega', 'omega', '', 2.62, 3.39);"
                            " INSERT INTO designs VALUES (1, 'custom', '{}'); PRAGMA user_version = 1;";
    char* error = nullptr;
    ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK) << (error ? error : "");
    sqlite3_close(db);
  }
  auto store = OpenStore();
  ASSERT_NE(store, nullptr);
  StatusOr<Study> old = store->GetStudy(1);
  ASSERT_TRUE(old.ok()) << old.status().ToString();
  EXPECT_EQ(old->name, "old");
  EXPECT_EQ(old->limits.region, "cube");
  EXPECT_TRUE(old->limits.constraints.empty());
  ASSERT_EQ(old->limits.engineering_low.size(), 1u);
  EXPECT_FALSE(old->limits.engineering_low[0].has_value());
  EXPECT_FALSE(old->limits.engineering_high[0].has_value());
  ASSERT_EQ(old->limits.step.size(), 1u);
  EXPECT_FALSE(old->limits.step[0].has_value());
  // And new studies with limits go into the migrated file.
  StatusOr<Study> created = store->CreateStudy(ConstrainedStudy(), "admin");
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  ExpectLimits(*created);
}

}  // namespace
}  // namespace fieldtune
