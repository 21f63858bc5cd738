// Regression test for a tests/fuzz/csv_import_fuzz finding: POST /studies/{id}/import stored settings and response
// values beyond +-1e15 (e.g. 1e20), which the JSON trial decoder of POST /trials refuses as too large. The import
// must refuse them too (422 invalid-csv naming the column) and store nothing; 1e15 itself stays accepted.
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "server/codec/study_json.h"
#include "server/http/routes.h"

namespace fieldtune {
namespace {

// The seed study's factors (JIA et al. 2022, Table 2 ranges) with a bounded and an unbounded response.
constexpr const char* kStudyJson = R"json({"name": "tea", "design": {"type": "box_behnken", "centre_points": 5},
  "factors": [{"key": "omega", "low": 2.62, "high": 3.39}, {"key": "theta", "low": 140, "high": 170},
              {"key": "lM", "low": 40, "high": 58}],
  "responses": [{"key": "success", "min_value": 0, "max_value": 100}, {"key": "damage"}]})json";

class CsvImportMagnitudeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "fieldtune-csv-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    StatusOr<std::unique_ptr<Store>> opened = Store::Open((dir_ / "t.db").string(), Store::Options{});
    ASSERT_TRUE(opened.ok()) << opened.status().message();
    store_ = std::move(opened).value();
    store_->SetCommitListener([this](const std::vector<Change>& changes) { models_.Apply(changes); });
    NewStudy request;
    ASSERT_FALSE(DecodeNewStudy(nlohmann::json::parse(kStudyJson), &request).has_value());
    StatusOr<Study> study = store_->CreateStudy(request, "test");
    ASSERT_TRUE(study.ok()) << study.status().message();
    id_ = study->id;
    if (!models_.Get(id_)) models_.Load(*study, {});
    app_.store = store_.get();
    app_.models = &models_;
    app_.auth = &auth_;
    app_.metrics = &metrics_;
  }
  void TearDown() override {
    store_.reset();
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

  // POSTs `csv` to the import handler; returns the status and the body (problem+json or the reply).
  int Import(const std::string& csv, bool allow_outside, nlohmann::json* body) {
    httplib::Request req;
    req.method = "POST";
    req.headers.emplace("Content-Type", "text/csv");
    if (allow_outside) req.params.emplace("allow_outside", "true");
    req.body = csv;
    httplib::Response res;
    Context ctx{app_, req, res, Principal{Role::kField, "test"}, {std::to_string(id_)}};
    if (Outcome problem = HandleImportCsv(ctx)) WriteProblem(res, *problem);
    *body = nlohmann::json::parse(res.body);
    return res.status;
  }

  int StoredTrials() {
    std::int64_t cursor = 0;
    return static_cast<int>(store_->ListTrials(id_, 0, &cursor)->size());
  }

  std::filesystem::path dir_;
  Metrics metrics_;
  ModelCache models_{&metrics_};
  Auth auth_;
  std::unique_ptr<Store> store_;
  App app_;
  std::int64_t id_ = 0;
};

constexpr int kUnprocessable = 422;  // RFC 9110: invalid-csv
constexpr int kCreated = 201;

TEST_F(CsvImportMagnitudeTest, ResponseBeyondTheApiLimitIsRefused) {
  nlohmann::json body;
  EXPECT_EQ(Import("std,damage\n3,1e20\n", false, &body), kUnprocessable) << body.dump();
  ASSERT_EQ(body["errors"].size(), 1u) << body.dump();
  EXPECT_EQ(body["errors"][0]["column"], "damage");
  EXPECT_EQ(body["errors"][0]["row"], 1);
  EXPECT_EQ(StoredTrials(), 0);
}

TEST_F(CsvImportMagnitudeTest, SettingBeyondTheApiLimitIsRefusedEvenOutsideAllowed) {
  nlohmann::json body;
  EXPECT_EQ(Import("omega,theta,lM,damage\n-1e20,155,49,1.5\n", true, &body), kUnprocessable) << body.dump();
  ASSERT_EQ(body["errors"].size(), 1u) << body.dump();
  EXPECT_EQ(body["errors"][0]["column"], "omega");
  EXPECT_EQ(StoredTrials(), 0);
}

TEST_F(CsvImportMagnitudeTest, TheLimitItselfIsAccepted) {
  nlohmann::json body;
  EXPECT_EQ(Import("std,damage\n3,1e15\n4,-1e15\n", false, &body), kCreated) << body.dump();
  EXPECT_EQ(body["imported"], 2);
  EXPECT_EQ(StoredTrials(), 2);
}

}  // namespace
}  // namespace fieldtune
