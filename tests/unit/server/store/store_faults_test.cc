// Storage faults against the real SQLite engine, injected by the fault VFS (server/store/fault_vfs.h) under a real
// temporary file: an fsync or write failing inside a group commit fails only the writes it hit, every caller learns
// exactly whether its write is stored, the commit listener hears of exactly the committed writes, a full disk gives
// ResourceExhausted with nothing half-written and recovers without reopening, reads go on; and the SQLite result
// codes map to their own Status codes (409 only for a real duplicate).
#include <sqlite3.h>

#include <atomic>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "server/store/fault_vfs.h"
#include "server/store/store.h"
#include "server/store/store_sql.h"
#include "tests/unit/server/temp_store_fixture.h"

namespace fieldtune {
namespace {

class StoreFaultsTest : public testing::TempStoreTest {
 protected:
  void SetUp() override {
    TempStoreTest::SetUp();
    control_ = (dir_ / "faults.txt").string();
    Control("");
    ASSERT_TRUE(RegisterFaultVfs(control_).ok());
    Store::Options options;
    options.vfs = kFaultVfsName;
    StatusOr<std::unique_ptr<Store>> s = Store::Open(path_, options);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    store_ = std::move(s).value();
    store_->SetCommitListener([this](const std::vector<Change>& changes) {
      std::lock_guard<std::mutex> lock(heard_mu_);
      for (const Change& c : changes) {
        for (const Trial& t : c.trials) heard_[t.client_id] += 1;
      }
    });
    NewStudy study;
    study.name = "faults";
    study.factors = {{"a", "A", "", 0, 1}};
    ResponseDef r;
    r.key = "y";
    study.responses = {r};
    study.design_type = "custom";
    study.design_spec = "{}";
    StatusOr<Study> created = store_->CreateStudy(study, "admin");
    ASSERT_TRUE(created.ok()) << created.status().ToString();
    study_id_ = created->id;
  }
  void TearDown() override {
    Control("");
    store_.reset();
    TempStoreTest::TearDown();
  }

  // Replaces the control file (the VFS re-reads it within 10 ms; the pause makes sure of it).
  void Control(const std::string& text) {
    {
      std::ofstream out(control_ + ".tmp");
      out << text;
    }
    std::filesystem::rename(control_ + ".tmp", control_);
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }

  Status Add(const std::string& client_id, const std::string& notes = "") {
    NewTrial t;
    t.client_id = client_id;
    t.data.settings = {0.5};
    t.data.responses["y"] = ResponseValue{1.0, std::nullopt, std::nullopt};
    t.data.notes = notes;
    return store_->AddTrials(study_id_, {t}, "field").status();
  }

  std::map<std::string, int> Stored() {
    std::int64_t cursor = 0;
    StatusOr<std::vector<Trial>> trials = store_->ListTrials(study_id_, 0, &cursor);
    EXPECT_TRUE(trials.ok()) << trials.status().ToString();
    std::map<std::string, int> out;
    if (trials.ok()) {
      for (const Trial& t : *trials) out[t.client_id] += 1;
    }
    return out;
  }

  std::string control_;
  std::unique_ptr<Store> store_;
  std::int64_t study_id_ = 0;
  std::mutex heard_mu_;
  std::map<std::string, int> heard_;
};

TEST_F(StoreFaultsTest, FailedFsyncFailsTheWriteAloneAndTheNextOneCommits) {
  Control("fail_sync_at 1\n");
  Status failed = Add("first");
  EXPECT_EQ(failed.code(), StatusCode::kUnavailable) << failed.ToString();
  EXPECT_TRUE(store_->Stats().degraded);
  EXPECT_EQ(store_->Stats().write_failures_io, 1u);
  EXPECT_EQ(Stored().count("first"), 0u) << "a write reported failed is visible";
  Control("");
  EXPECT_TRUE(Add("first").ok());  // the retry stores it (once)
  EXPECT_FALSE(store_->Stats().degraded);
  EXPECT_EQ(Stored(), (std::map<std::string, int>{{"first", 1}}));
  std::lock_guard<std::mutex> lock(heard_mu_);
  EXPECT_EQ(heard_, (std::map<std::string, int>{{"first", 1}}));
}

// The bug of issue 14: one failing write of a group commit made later writes commit on their own (in autocommit)
// while their callers were told the commit failed, and the model cache never heard of them.
TEST_F(StoreFaultsTest, RandomWriteAndFsyncFaultsInGroupCommitsFailOnlyTheWritesTheyHit) {
  constexpr int kThreads = 8, kWritesPerThread = 40;
  Control("seed 7\nwrite_error mixed\nwrite_probability 0.02\nsync_probability 0.1\n");
  std::mutex mu;
  std::map<std::string, Status> result;
  std::vector<std::thread> threads;
  for (int w = 0; w < kThreads; ++w) {
    threads.emplace_back([&, w] {
      for (int i = 0; i < kWritesPerThread; ++i) {
        std::string id = "w";  // appended: a literal + std::string here draws GCC 12's false -Wrestrict
        id += std::to_string(w);
        id += '-';
        id += std::to_string(i);
        Status s = Add(id);
        std::lock_guard<std::mutex> lock(mu);
        result[id] = s;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  Control("");
  FaultVfsCounts faults = FaultVfsCountsNow();
  std::map<std::string, int> stored = Stored();
  int ok = 0, full = 0, io = 0;
  for (const auto& [id, s] : result) {
    if (s.ok()) {
      ++ok;
      EXPECT_EQ(stored[id], 1) << id << " acknowledged but stored " << stored[id] << " times";
    } else {
      EXPECT_TRUE(s.code() == StatusCode::kResourceExhausted || s.code() == StatusCode::kUnavailable) << s.ToString();
      (s.code() == StatusCode::kResourceExhausted ? full : io) += 1;
      EXPECT_EQ(stored.count(id), 0u) << id << " reported failed (" << s.ToString() << ") but stored";
    }
  }
  {
    std::lock_guard<std::mutex> lock(heard_mu_);
    std::map<std::string, int> acked;
    for (const auto& [id, s] : result) {
      if (s.ok()) acked[id] = 1;
    }
    EXPECT_EQ(heard_, acked) << "the commit listener must hear of exactly the acknowledged writes";
  }
  StoreStats stats = store_->Stats();
  std::printf("  %d writes: %d acknowledged, %d failed full, %d failed io; injected %llu write + %llu fsync faults; "
              "%llu commits\n",
              kThreads * kWritesPerThread, ok, full, io, static_cast<unsigned long long>(faults.write_faults),
              static_cast<unsigned long long>(faults.sync_faults), static_cast<unsigned long long>(stats.commits));
  EXPECT_GT(full + io, 0) << "no fault hit a write: the test proved nothing";
  EXPECT_GT(ok, 0);
  EXPECT_EQ(stats.write_failures_full + stats.write_failures_io >= static_cast<std::uint64_t>(full + io), true);
}

TEST_F(StoreFaultsTest, FullDiskRefusesGrowthWithNothingHalfWrittenAndRecoversWithoutReopening) {
  ASSERT_TRUE(Add("before").ok());
  // Cap the database at the pages it has: a write that needs a new page fails as on a full disk.
  std::int64_t pages = 0;
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open_v2(path_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    {
      store_sql::Stmt q(db, "PRAGMA page_count");
      EXPECT_TRUE(q.Step());
      pages = q.Int(0);
    }
    ASSERT_EQ(sqlite3_close(db), SQLITE_OK);
    ASSERT_GT(pages, 0);
  }
  Control("cap_pages " + std::to_string(pages) + "\n");
  const std::string big(20000, 'n');  // a trial that cannot fit in the pages there are
  Status full = Add("big", big);
  EXPECT_EQ(full.code(), StatusCode::kResourceExhausted) << full.ToString();
  EXPECT_TRUE(store_->Stats().degraded);
  EXPECT_GE(store_->Stats().write_failures_full, 1u);
  std::map<std::string, int> stored = Stored();  // reads go on
  EXPECT_EQ(stored, (std::map<std::string, int>{{"before", 1}})) << "nothing of the refused write may be stored";
  Control("");
  EXPECT_TRUE(Add("big", big).ok());
  EXPECT_FALSE(store_->Stats().degraded);
  EXPECT_EQ(Stored(), (std::map<std::string, int>{{"before", 1}, {"big", 1}}));
}

TEST_F(StoreFaultsTest, ReadFaultFailsTheReadAsUnavailableAndTheNextReadWorks) {
  ASSERT_TRUE(Add("r").ok());
  Control("fail_read_at 1\n");
  StatusOr<std::vector<Study>> failed = store_->ListStudies();
  // The read may be served from the connection's page cache; then no read reached the file and nothing failed.
  if (!failed.ok()) {
    EXPECT_EQ(failed.status().code(), StatusCode::kUnavailable) << failed.status().ToString();
  }
  Control("");
  StatusOr<std::vector<Study>> again = store_->ListStudies();
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(again->size(), 1u);
}

TEST(SqliteErrorTest, EachResultCodeMapsToItsOwnStatus) {
  using store_sql::SqliteError;
  EXPECT_EQ(SqliteError(SQLITE_CONSTRAINT_UNIQUE, "m").code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(SqliteError(SQLITE_CONSTRAINT_PRIMARYKEY, "m").code(), StatusCode::kAlreadyExists);
  EXPECT_EQ(SqliteError(SQLITE_CONSTRAINT_FOREIGNKEY, "m").code(), StatusCode::kNotFound);
  EXPECT_EQ(SqliteError(SQLITE_CONSTRAINT_CHECK, "m").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(SqliteError(SQLITE_CONSTRAINT_NOTNULL, "m").code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(SqliteError(SQLITE_FULL, "m").code(), StatusCode::kResourceExhausted);
  EXPECT_EQ(SqliteError(SQLITE_IOERR_FSYNC, "m").code(), StatusCode::kUnavailable);
  EXPECT_EQ(SqliteError(SQLITE_IOERR_WRITE, "m").code(), StatusCode::kUnavailable);
  EXPECT_EQ(SqliteError(SQLITE_BUSY, "m").code(), StatusCode::kUnavailable);
  EXPECT_EQ(SqliteError(SQLITE_CORRUPT, "m").code(), StatusCode::kInternal);
}

class StoreConstraintTest : public testing::TempStoreTest {};

TEST_F(StoreConstraintTest, DuplicateIsAlreadyExistsAndCheckIsInvalidArgument) {
  auto store = OpenStore();
  Sha256Digest hash{};
  hash[0] = 1;
  ASSERT_TRUE(store->CreateToken("a", "admin", hash, "t").ok());
  EXPECT_EQ(store->CreateToken("b", "admin", hash, "t").status().code(), StatusCode::kAlreadyExists);  // UNIQUE hash
  hash[0] = 2;
  Status check = store->CreateToken("c", "superuser", hash, "t").status();  // CHECK (role IN (...))
  EXPECT_EQ(check.code(), StatusCode::kInvalidArgument) << check.ToString();
  EXPECT_FALSE(store->Stats().degraded) << "a refused value is not a storage fault";
}

}  // namespace
}  // namespace fieldtune
