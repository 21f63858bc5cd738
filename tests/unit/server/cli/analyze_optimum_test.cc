// Tests of the optimum options of `fieldtune analyze` (server/cli/analyze_optimum.h): option parsing, and the JSON keys they
// add on the seed study. Expected numbers: the seed paper (JIA Jiangming et al., Trans. CSAM 2022, 53(5): 86-92,
// Table 2 in tests/data/tea_bbd_midpoint.csv) as restated in the project's seed README — the model's own maximum
// 88.7 % at the unvisited corner omega 3.39, theta 140, lM 40; the reported optimum (3.379, 152.994, 40.038)
// predicting 75.08 % under the design's own coding; Design-Expert's default limits = the observed range 30..74 %.
#include "server/cli/analyze_optimum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "core/analysis.h"
#include "server/cli/analyze_args.h"
#include "server/cli/analyze_command.h"
#include "server/cli/analyze_dataset.h"
#include "server/codec/csv_reader.h"

namespace fieldtune {
namespace {

constexpr double kExact = 1e-12;             // values copied from the option text
constexpr double kCornerTolerance = 1e-4;    // the optimiser's corner, within NLopt's tolerance of the vertex
constexpr double kOneDecimal = 0.05;         // "88.7 %" printed to one decimal
constexpr double kTwoDecimals = 0.005;       // "75.08 %" printed to two decimals
constexpr double kIdentity = 1e-9;
constexpr double kCornerPrediction = 1e-3;   // the optimiser's corner (1e-4 coded) against the exact vertex           // d = (y - L) / (U - L) recomputed from the JSON's own numbers

void ExpectNear(const char* what, double expected, double actual, double tolerance) {
  std::printf("%s: expected %.6f actual %.6f (tol %g)\n", what, expected, actual, tolerance);
  EXPECT_NEAR(actual, expected, tolerance) << what;
}

TEST(AnalyzeOptimumArgsTest, ParsesEveryGoalForm) {
  AnalyzeOptimumArgs a;
  ASSERT_TRUE(ParseAnalyzeOptimumOption("--goal", "success=maximize", &a).ok());
  ASSERT_TRUE(ParseAnalyzeOptimumOption("--goal", "cost=minimize:1:5:2.5", &a).ok());
  ASSERT_TRUE(ParseAnalyzeOptimumOption("--goal", "size=target:1:2:4:0.5:3", &a).ok());
  ASSERT_TRUE(ParseAnalyzeOptimumOption("--goal", "speed=in_range:20:30", &a).ok());
  ASSERT_TRUE(ParseAnalyzeOptimumOption("--importance", "cost=5", &a).ok());
  ASSERT_EQ(a.goals.size(), 4u);
  EXPECT_EQ(a.goals[0].second.goal, Goal::kMaximize);
  EXPECT_FALSE(a.goals[0].second.lower.has_value());
  EXPECT_FALSE(a.goals[0].second.upper.has_value());
  EXPECT_EQ(a.goals[1].second.goal, Goal::kMinimize);
  EXPECT_NEAR(*a.goals[1].second.lower, 1.0, kExact);
  EXPECT_NEAR(*a.goals[1].second.upper, 5.0, kExact);
  EXPECT_NEAR(a.goals[1].second.weight, 2.5, kExact);
  EXPECT_EQ(a.goals[2].second.goal, Goal::kTarget);
  EXPECT_NEAR(*a.goals[2].second.target, 2.0, kExact);
  EXPECT_NEAR(a.goals[2].second.weight, 0.5, kExact);
  EXPECT_NEAR(a.goals[2].second.weight_upper, 3.0, kExact);
  EXPECT_EQ(a.goals[3].second.goal, Goal::kInRange);
  EXPECT_EQ(a.importance[0], std::make_pair(std::string("cost"), 5));
  EXPECT_TRUE(a.any());
}

TEST(AnalyzeOptimumArgsTest, RejectsBadValues) {
  AnalyzeOptimumArgs a;
  for (const char* bad : {"success", "=maximize", "success=best", "success=maximize:30", "success=target:1:2",
                          "success=in_range:1", "success=none:1", "success=maximize:a:b"}) {
    Status s = ParseAnalyzeOptimumOption("--goal", bad, &a);
    std::printf("--goal %s -> %s\n", bad, s.message().c_str());
    EXPECT_FALSE(s.ok()) << bad;
  }
  ASSERT_TRUE(ParseAnalyzeOptimumOption("--goal", "success=maximize", &a).ok());
  EXPECT_FALSE(ParseAnalyzeOptimumOption("--goal", "success=minimize", &a).ok());  // given twice
  EXPECT_FALSE(ParseAnalyzeOptimumOption("--importance", "success=6", &a).ok());
  EXPECT_FALSE(ParseAnalyzeOptimumOption("--importance", "success=2.5", &a).ok());
  EXPECT_FALSE(ParseAnalyzeOptimumOption("--region", "ball", &a).ok());
  EXPECT_FALSE(ParseAnalyzeOptimumOption("--suggest", "0", &a).ok());
  EXPECT_FALSE(ParseAnalyzeOptimumOption("--suggest", "101", &a).ok());
  EXPECT_FALSE(ParseAnalyzeOptimumOption("--predict", "omega=3.38,theta", &a).ok());
  ASSERT_TRUE(ParseAnalyzeOptimumOption("--suggest", "5", &a).ok());
  EXPECT_EQ(a.suggest, 5);
  ASSERT_TRUE(ParseAnalyzeOptimumOption("--region", "sphere", &a).ok());
  EXPECT_EQ(*a.region, RegionShape::kSphere);
  EXPECT_FALSE(IsAnalyzeOptimumOption("--format"));
  EXPECT_TRUE(IsAnalyzeOptimumOption("--predict"));
}

class SeedOptimumTest : public ::testing::Test {
 protected:
  void SetUp() override {
    StatusOr<AnalyzeArgs> args = ParseAnalyzeArgs({std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd_midpoint.csv",
                                                   "--factor", "omega:2.62:3.39", "--factor", "theta:140:170",
                                                   "--factor", "lM:40:58", "--response", "success"});
    ASSERT_TRUE(args.ok()) << args.status().ToString();
    StatusOr<CsvTable> table = ReadCsvFile(args->csv_path);
    ASSERT_TRUE(table.ok()) << table.status().ToString();
    StatusOr<Dataset> data = BuildDataset(*table, *args);
    ASSERT_TRUE(data.ok()) << data.status().ToString();
    StatusOr<Analysis> analysis = Analyze(*data, args->options);
    ASSERT_TRUE(analysis.ok()) << analysis.status().ToString();
    data_ = {*data};
    analyses_ = {*analysis};
  }

  nlohmann::json Run(const std::vector<std::pair<std::string, std::string>>& options) {
    AnalyzeOptimumArgs a;
    for (const auto& [name, value] : options) {
      Status s = ParseAnalyzeOptimumOption(name, value, &a);
      EXPECT_TRUE(s.ok()) << s.ToString();
    }
    StatusOr<nlohmann::json> j = AnalyzeOptimumJson(data_, analyses_, a);
    EXPECT_TRUE(j.ok()) << j.status().ToString();
    return j.ok() ? *j : nlohmann::json();
  }

  std::vector<Dataset> data_;
  std::vector<Analysis> analyses_;
};

TEST_F(SeedOptimumTest, ModelMaximumAtTheUnvisitedCornerAndDefaultLimitsCap) {
  const nlohmann::json j = Run({{"--goal", "success=maximize"},
                                {"--predict", "omega=3.379,theta=152.994,lM=40.038"},
                                {"--suggest", "5"}});
  const nlohmann::json& best = j["optimum"]["model_optima"][0];
  EXPECT_EQ(best["response"], "success");
  EXPECT_EQ(best["goal"], "maximize");
  ExpectNear("model maximum", 88.7, best["predicted"].get<double>(), kOneDecimal);
  ExpectNear("omega", 3.39, best["settings"]["actual"]["omega"].get<double>(), kCornerTolerance);
  ExpectNear("theta", 140.0, best["settings"]["actual"]["theta"].get<double>(), kCornerTolerance);
  ExpectNear("lM", 40.0, best["settings"]["actual"]["lM"].get<double>(), kCornerTolerance);
  EXPECT_TRUE(best["flags"]["unvisited_corner"].get<bool>());
  EXPECT_TRUE(best["flags"]["outside_design_hull"].get<bool>());
  const nlohmann::json& des = j["optimum"]["desirability"];
  EXPECT_TRUE(des["capped"].get<bool>());
  ExpectNear("default lower = lowest run", 30.0, des["goals"][0]["lower"].get<double>(), kExact);
  ExpectNear("default upper = best run", 74.0, des["goals"][0]["upper"].get<double>(), kExact);

  ASSERT_EQ(j["predictions"].size(), 1u);
  ExpectNear("paper optimum", 75.08, j["predictions"][0]["predicted"].get<double>(), kTwoDecimals);
  EXPECT_LT(j["predictions"][0]["pi"][0].get<double>(), j["predictions"][0]["ci"][0].get<double>());

  ASSERT_EQ(j["suggestions"].size(), 5u);
  for (const auto& s : j["suggestions"]) {
    std::printf("suggestion %s %s\n", s["reason"].get<std::string>().c_str(), s["settings"]["actual"].dump().c_str());
    EXPECT_NE(s["reason"], "planned");  // every run of the CSV is done
    EXPECT_FALSE(s["explanation"].get<std::string>().empty());
  }
  EXPECT_EQ(j["suggest"]["response"], "success");
  // Deterministic: the same input gives the same document.
  EXPECT_EQ(j.dump(), Run({{"--goal", "success=maximize"},
                           {"--predict", "omega=3.379,theta=152.994,lM=40.038"},
                           {"--suggest", "5"}}).dump());
}

TEST_F(SeedOptimumTest, TextNamesTheCornerTheCapAndEverySuggestion) {
  const std::string text = AnalyzeOptimumText(Run({{"--goal", "success=maximize"},
                                                   {"--predict", "omega=3.379,theta=152.994,lM=40.038"},
                                                   {"--suggest", "3"}}),
                                               analyses_[0].fitted.factors);
  std::printf("%s", text.c_str());
  EXPECT_NE(text.find("success model maximize at omega 3.39, theta 140, lM 40: predicted 88.72"), std::string::npos);
  EXPECT_NE(text.find("unvisited_corner"), std::string::npos);
  EXPECT_NE(text.find("capped"), std::string::npos);
  EXPECT_NE(text.find("predicted 75.08"), std::string::npos);
  EXPECT_NE(text.find("  3. "), std::string::npos);
  EXPECT_EQ(AnalyzeOptimumText(nlohmann::json::object(), analyses_[0].fitted.factors), "");
}

TEST_F(SeedOptimumTest, UpperLimitAboveTheModelMaximumIsNotCapped) {
  const nlohmann::json j = Run({{"--goal", "success=maximize:30:90"}});
  const nlohmann::json& des = j["optimum"]["desirability"];
  EXPECT_FALSE(des["capped"].get<bool>());
  const nlohmann::json& top = des["solutions"][0];
  const double y = top["responses"][0]["predicted"].get<double>();
  ExpectNear("desirability solution = the model maximum", 88.7, y, kOneDecimal);
  ExpectNear("d = (y - 30) / (90 - 30)", (y - 30.0) / 60.0, top["desirability"].get<double>(), kIdentity);
}

TEST_F(SeedOptimumTest, PredictMustNameEveryFactorOnce) {
  AnalyzeOptimumArgs a;
  ASSERT_TRUE(ParseAnalyzeOptimumOption("--predict", "omega=3.38,theta=153", &a).ok());
  StatusOr<nlohmann::json> j = AnalyzeOptimumJson(data_, analyses_, a);
  ASSERT_FALSE(j.ok());
  std::printf("missing factor -> %s\n", j.status().message().c_str());
  EXPECT_NE(j.status().message().find("lM"), std::string::npos);
  AnalyzeOptimumArgs b;
  ASSERT_TRUE(ParseAnalyzeOptimumOption("--goal", "yield=maximize", &b).ok());
  EXPECT_FALSE(AnalyzeOptimumJson(data_, analyses_, b).ok());
}

// The command itself (RunAnalyze, as `fieldtune analyze` runs it) on the seed fixture: the JSON gains optimum,
// predictions and suggestions; bad option values are usage errors (exit 2).
TEST(AnalyzeCommandOptimumTest, SeedJsonHasOptimumPredictionsAndSuggestions) {
  const std::vector<std::string> args = {std::string(FIELDTUNE_TEST_DATA) + "/tea_bbd_midpoint.csv",
                                         "--factor", "omega:2.62:3.39", "--factor", "theta:140:170",
                                         "--factor", "lM:40:58", "--response", "success", "--format", "json",
                                         "--goal", "success=maximize", "--predict", "omega=3.379,theta=152.994,lM=40.038",
                                         "--predict=omega=3.39,theta=140,lM=40", "--suggest", "4"};
  std::ostringstream out, err;
  ASSERT_EQ(RunAnalyze(args, out, err), kExitOk) << err.str();
  const nlohmann::json j = nlohmann::json::parse(out.str());
  ExpectNear("intercept (analysis still there)", 40.80, j["coefficients"][0]["estimate"].get<double>(), kTwoDecimals);
  const nlohmann::json& best = j["optimum"]["model_optima"][0];
  ExpectNear("model maximum", 88.7, best["predicted"].get<double>(), kOneDecimal);
  EXPECT_TRUE(best["flags"]["unvisited_corner"].get<bool>());
  EXPECT_TRUE(j["optimum"]["desirability"]["capped"].get<bool>());
  ASSERT_EQ(j["predictions"].size(), 2u);
  ExpectNear("paper optimum", 75.08, j["predictions"][0]["predicted"].get<double>(), kTwoDecimals);
  ExpectNear("--predict at the corner = the model maximum", best["predicted"].get<double>(),
             j["predictions"][1]["predicted"].get<double>(), kCornerPrediction);
  EXPECT_TRUE(j["predictions"][1]["flags"]["unvisited_corner"].get<bool>());
  EXPECT_EQ(j["suggestions"].size(), 4u);

  std::ostringstream text, text_err;
  std::vector<std::string> text_args(args.begin(), args.end());
  text_args.erase(text_args.begin() + 9, text_args.begin() + 11);  // drop --format json
  ASSERT_EQ(RunAnalyze(text_args, text, text_err), kExitOk) << text_err.str();
  EXPECT_NE(text.str().find("success model maximize at omega 3.39, theta 140, lM 40"), std::string::npos);

  for (const char* bad : {"--goal=success=best", "--suggest=0", "--region=ball"}) {
    std::vector<std::string> bad_args(args.begin(), args.end());
    bad_args.push_back(bad);
    std::ostringstream o, e;
    EXPECT_EQ(RunAnalyze(bad_args, o, e), kExitUsage) << bad;
    std::printf("%s -> %s", bad, e.str().c_str());
    EXPECT_TRUE(o.str().empty());
  }
}

}  // namespace
}  // namespace fieldtune
