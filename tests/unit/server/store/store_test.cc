// Store against a real temporary SQLite file: round trip, idempotent client ids, append-only corrections and
// exclusions with versions, group commit of concurrent writers, persistence across reopen, and reads on reused
// prepared statements seeing every commit.
#include "server/store/store.h"

#include <unistd.h>

#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("fieldtune_store_test_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    path_ = (dir_ / "sub" / "t.db").string();  // the folder is created by Open
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::unique_ptr<Store> OpenStore() {
    StatusOr<std::unique_ptr<Store>> s = Store::Open(path_, Store::Options{});
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    return std::move(s).value();
  }

  static NewStudy SeedStudy() {
    NewStudy s;
    s.name = "tea";
    s.factors = {{"omega", "ω", "rad/s", 2.62, 3.39}, {"theta", "θ", "deg", 140, 170}};
    ResponseDef r;
    r.key = "success";
    r.min_value = 0;
    r.max_value = 100;
    s.responses = {r};
    s.design_type = "custom";
    s.design_spec = "{}";
    s.runs = {PlannedRun{0, 1, 2, 1, {2.62, 140}, "", {}}, PlannedRun{0, 2, 1, 1, {3.39, 170}, "", {}}};
    return s;
  }

  std::filesystem::path dir_;
  std::string path_;
};

TEST_F(StoreTest, RoundTripIdempotencyCorrectionsAndReopen) {
  std::int64_t study_id = 0, trial_id = 0;
  {
    auto store = OpenStore();
    StatusOr<Study> study = store->CreateStudy(SeedStudy(), "admin");
    ASSERT_TRUE(study.ok()) << study.status().ToString();
    study_id = study->id;
    ASSERT_EQ(study->factors.size(), 2u);
    EXPECT_EQ(study->factors[0].label, "ω");

    StatusOr<std::vector<PlannedRun>> runs = store->ListRuns(study_id);
    ASSERT_TRUE(runs.ok());
    ASSERT_EQ(runs->size(), 2u);
    EXPECT_EQ((*runs)[0].std_order, 2);  // run order first
    EXPECT_EQ((*runs)[0].status, "pending");

    NewTrial t;
    t.client_id = "phone-1";
    t.data.run_id = (*runs)[0].id;
    t.data.settings = {3.39, 170};
    t.data.responses["success"] = ResponseValue{58, 58, 100};
    StatusOr<std::vector<TrialWrite>> first = store->AddTrials(study_id, {t}, "field");
    ASSERT_TRUE(first.ok()) << first.status().ToString();
    StatusOr<std::vector<TrialWrite>> again = store->AddTrials(study_id, {t}, "field");
    ASSERT_TRUE(again.ok());
    trial_id = (*first)[0].trial.id;
    EXPECT_FALSE((*first)[0].replay);
    EXPECT_TRUE((*again)[0].replay);
    EXPECT_EQ((*again)[0].trial.id, trial_id);

    StatusOr<Trial> stale = store->CorrectTrial(study_id, trial_id, 2, t.data, "typo", "field");
    EXPECT_EQ(stale.status().code(), StatusCode::kAborted);
    TrialData fixed = t.data;
    fixed.responses["success"] = ResponseValue{62, std::nullopt, std::nullopt};
    StatusOr<Trial> corrected = store->CorrectTrial(study_id, trial_id, 1, fixed, "typo", "field");
    ASSERT_TRUE(corrected.ok()) << corrected.status().ToString();
    EXPECT_EQ(corrected->version, 2);
    StatusOr<Trial> excluded = store->SetExcluded(study_id, trial_id, true, "wet leaves", "field");
    ASSERT_TRUE(excluded.ok());
    EXPECT_EQ(excluded->version, 3);
    EXPECT_TRUE(excluded->excluded);

    EXPECT_EQ(store->AddTrials(study_id + 100, {t}, "field").status().code(), StatusCode::kNotFound);
  }
  auto store = OpenStore();  // everything survives a reopen
  std::int64_t cursor = 0;
  StatusOr<std::vector<Trial>> trials = store->ListTrials(study_id, 0, &cursor);
  ASSERT_TRUE(trials.ok());
  ASSERT_EQ(trials->size(), 1u);
  const Trial& t = (*trials)[0];
  EXPECT_EQ(t.id, trial_id);
  EXPECT_EQ(t.version, 3);
  EXPECT_TRUE(t.excluded);
  EXPECT_EQ(t.exclusion_reason, "wet leaves");
  EXPECT_EQ(t.data.responses.at("success").value, 62.0);
  EXPECT_EQ(t.cursor, cursor);
  StatusOr<std::vector<Trial>> none = store->ListTrials(study_id, cursor, &cursor);
  EXPECT_TRUE(none->empty());
  StatusOr<std::vector<PlannedRun>> runs = store->ListRuns(study_id);
  EXPECT_EQ((*runs)[0].status, "excluded");
}

TEST_F(StoreTest, ConcurrentWritersShareCommitsAndLoseNothing) {
  constexpr int kThreads = 16;
  constexpr int kPerThread = 20;
  auto store = OpenStore();
  std::int64_t study_id = store->CreateStudy(SeedStudy(), "admin")->id;
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      for (int j = 0; j < kPerThread; ++j) {
        NewTrial t;
        t.client_id = std::to_string(i) + "-" + std::to_string(j);
        t.data.settings = {3.0, 150};
        t.data.responses["success"] = ResponseValue{50, std::nullopt, std::nullopt};
        EXPECT_TRUE(store->AddTrials(study_id, {t}, "field").ok());
      }
    });
  }
  for (auto& t : threads) t.join();
  std::int64_t cursor = 0;
  EXPECT_EQ(store->ListTrials(study_id, 0, &cursor)->size(), static_cast<std::size_t>(kThreads * kPerThread));
  StoreStats stats = store->Stats();
  EXPECT_EQ(stats.trials_written, static_cast<std::uint64_t>(kThreads * kPerThread));
  // Group commit: fewer commits than writes (the study creation is one of each).
  std::printf("writes %llu in %llu commits\n", static_cast<unsigned long long>(stats.writes),
              static_cast<unsigned long long>(stats.commits));
  EXPECT_LT(stats.commits, stats.writes);
}

// Reads keep their prepared statements per connection (SqliteStore::Reader): with one read connection every read
// below reuses the previous read's statements, and each must still see every commit made since (a statement left
// unreset would hold its read transaction, and with it the snapshot of an earlier commit).
TEST_F(StoreTest, ReadsOnReusedStatementsSeeEveryCommit) {
  Store::Options options;
  options.read_connections = 1;
  StatusOr<std::unique_ptr<Store>> opened = Store::Open(path_, options);
  ASSERT_TRUE(opened.ok()) << opened.status().ToString();
  Store& store = **opened;
  const std::int64_t study_id = store.CreateStudy(SeedStudy(), "admin")->id;
  for (int i = 1; i <= 5; ++i) {
    NewTrial t;
    t.client_id = "phone-" + std::to_string(i);
    t.data.settings = {3.0, 150};
    t.data.responses["success"] = ResponseValue{50.0 + i, std::nullopt, std::nullopt};
    ASSERT_TRUE(store.AddTrials(study_id, {t}, "field").ok());
    std::int64_t cursor = 0;
    StatusOr<std::vector<Trial>> trials = store.ListTrials(study_id, 0, &cursor);
    ASSERT_TRUE(trials.ok()) << trials.status().ToString();
    ASSERT_EQ(trials->size(), static_cast<std::size_t>(i));
    EXPECT_EQ(trials->back().data.responses.at("success").value, 50.0 + i);
    StatusOr<Study> study = store.GetStudy(study_id);
    ASSERT_TRUE(study.ok()) << study.status().ToString();
    EXPECT_EQ(study->name, "tea");
  }
  std::int64_t cursor = 0;
  const std::int64_t first = store.ListTrials(study_id, 0, &cursor)->front().id;
  ASSERT_TRUE(store.SetExcluded(study_id, first, true, "wet leaves", "field").ok());
  EXPECT_TRUE(store.ListTrials(study_id, 0, &cursor)->front().excluded);
  EXPECT_EQ(store.ListStudies()->size(), 1u);
}

}  // namespace
}  // namespace fieldtune
