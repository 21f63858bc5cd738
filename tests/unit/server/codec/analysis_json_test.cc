// Tests for server/analysis_json: the keys of issue 2's JSON object, NaN/Inf -> null, and values carried exactly.
#include "server/codec/analysis_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "tests/unit/server/seed_analysis_fixture.h"

namespace fieldtune {
namespace {

constexpr double kExact = 0.0;  // JSON numbers are written with round-trip precision
constexpr double kInf = std::numeric_limits<double>::infinity();

// The seed paper's printed numbers plus the parts the paper does not print, set to recognisable values.
Analysis SeedLikeAnalysis() {
  Analysis a = testing::SeedAnalysisAsPrinted();
  a.coefficients[0].std_error = 3.196;  // sqrt(MS_residual / 5 centre points) = sqrt(51.08 / 5)
  a.fit.press = kInf;                   // PRESS undefined (a leverage of 1): written as null
  a.canonical.stationary_coded = {0.1, 0.2, 0.3};
  a.canonical.stationary_actual = {3.0435, 158.0, 51.7};
  a.canonical.eigenvectors = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}};
  a.canonical.inside_region = true;
  a.diagnostics = {{1, 58, 60, -2, 0.625, -0.45, -0.42, 0.03, -0.5}};
  a.fit_summary = {{"quadratic", 1025.6, 3, 6.7, 0.018, 216.75, 3, 2.05, 0.2492, 0.883, 0.733, -0.21, 3700, false,
                    true}};
  a.aliased = {"A^3"};
  a.removed = {"B^2"};
  a.warnings = {"Predicted R² is negative."};
  return a;
}

TEST(AnalysisJsonTest, HasExactlyTheKeysOfIssue2) {
  nlohmann::json j = AnalysisToJson(SeedLikeAnalysis());
  for (const char* key : {"response", "model", "n", "factors", "terms", "coefficients", "anova", "fit", "equation",
                          "contribution", "canonical", "diagnostics", "fit_summary", "aliased", "removed",
                          "warnings"}) {
    EXPECT_TRUE(j.contains(key)) << "missing key " << key;
  }
  EXPECT_EQ(j.size(), 16u);
  auto has = [](const nlohmann::json& o, std::initializer_list<const char*> keys) {
    for (const char* k : keys) EXPECT_TRUE(o.contains(k)) << "missing " << k << " in " << o.dump();
    EXPECT_EQ(o.size(), keys.size()) << o.dump();
  };
  has(j["coefficients"][0], {"term", "estimate", "std_error", "t", "p", "ci_low", "ci_high", "vif"});
  has(j["anova"][0], {"source", "ss", "df", "ms", "f", "p"});
  has(j["fit"], {"std_dev", "mean", "cv_pct", "r2", "adj_r2", "pred_r2", "press", "adeq_precision"});
  has(j["equation"], {"coded", "actual"});
  has(j["contribution"][0], {"factor", "k", "rank"});
  has(j["canonical"], {"stationary_point", "predicted", "eigenvalues", "eigenvectors", "nature", "inside_region"});
  has(j["canonical"]["stationary_point"], {"coded", "actual"});
  has(j["diagnostics"][0], {"run", "actual", "predicted", "residual", "leverage", "student_internal",
                            "student_external", "cooks_distance", "dffits"});
  has(j["factors"][0], {"letter", "key", "label", "unit", "low", "high"});
}

TEST(AnalysisJsonTest, CarriesTheSeedNumbers) {
  nlohmann::json j = AnalysisToJson(SeedLikeAnalysis());
  EXPECT_EQ(j["response"], "success");
  EXPECT_EQ(j["n"], 17);
  EXPECT_NEAR(j["coefficients"][0]["estimate"].get<double>(), 40.80, kExact);
  EXPECT_EQ(j["anova"][0]["source"], "model");
  EXPECT_NEAR(j["anova"][0]["f"].get<double>(), 5.87, kExact);
  EXPECT_NEAR(j["anova"][0]["p"].get<double>(), 0.0146, kExact);
  EXPECT_EQ(j["anova"][0]["df"], 9);
  EXPECT_NEAR(j["fit"]["r2"].get<double>(), 0.883, kExact);
  EXPECT_NEAR(j["contribution"][0]["k"].get<double>(), 2.41, kExact);
  EXPECT_EQ(j["contribution"][1]["factor"], "theta");
  EXPECT_EQ(j["contribution"][1]["rank"], 3);
  EXPECT_EQ(j["anova"].size(), 14u);
  EXPECT_EQ(j["anova"][11]["source"], "lack_of_fit");
  EXPECT_NEAR(j["anova"][11]["p"].get<double>(), 0.2492, kExact);
  EXPECT_NEAR(j["canonical"]["eigenvalues"][2].get<double>(), -2.684, kExact);
  EXPECT_EQ(j["canonical"]["nature"], "saddle");
  EXPECT_EQ(j["factors"][0]["letter"], "A");
  EXPECT_EQ(j["fit_summary"][0]["suggested"], true);
  EXPECT_EQ(j["aliased"][0], "A^3");
  EXPECT_EQ(j["removed"][0], "B^2");
  // A round trip through text keeps the numbers (and UTF-8).
  nlohmann::json back = nlohmann::json::parse(j.dump());
  EXPECT_EQ(back, j);
  EXPECT_EQ(back["warnings"][0], "Predicted R² is negative.");
}

TEST(AnalysisJsonTest, NonFiniteNumbersBecomeNull) {
  nlohmann::json j = AnalysisToJson(SeedLikeAnalysis());
  EXPECT_TRUE(j["coefficients"][0]["vif"].is_null()) << "intercept VIF is NaN";
  EXPECT_TRUE(j["anova"][10]["f"].is_null()) << "residual row is not tested";
  EXPECT_TRUE(j["anova"][13]["ms"].is_null()) << "total row has no mean square";
  EXPECT_TRUE(j["fit"]["press"].is_null()) << "infinite PRESS (a leverage of 1)";
  EXPECT_TRUE(JsonNumber(-kInf).is_null());
  EXPECT_NEAR(JsonNumber(-0.21).get<double>(), -0.21, kExact);
  EXPECT_EQ(j.dump().find("NaN"), std::string::npos);
}

TEST(AnalysisJsonTest, CanonicalIsNullWhenNotAvailable) {
  Analysis a = SeedLikeAnalysis();
  a.canonical = CanonicalAnalysis{};
  nlohmann::json j = AnalysisToJson(a);
  ASSERT_TRUE(j.contains("canonical"));
  EXPECT_TRUE(j["canonical"].is_null());
}

TEST(AnalysisJsonTest, EmptyListsAreArraysNotNull) {
  Analysis a;
  nlohmann::json j = AnalysisToJson(a);
  for (const char* key : {"terms", "coefficients", "anova", "contribution", "diagnostics", "fit_summary", "aliased",
                          "removed", "warnings", "factors"}) {
    EXPECT_TRUE(j[key].is_array()) << key << " is " << j[key].dump();
  }
}

}  // namespace
}  // namespace fieldtune
