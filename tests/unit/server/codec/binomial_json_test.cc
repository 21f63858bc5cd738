// Tests for server/codec/binomial_json: the JSON of a binomial fit (keys, NaN as null, nulls for what is not there)
// and the sentence on which analysis to read.
#include "server/codec/binomial_json.h"

#include <gtest/gtest.h>

#include "tests/unit/core/seed_binomial_fixture.h"

namespace fieldtune {
namespace {

BinomialAnalysis Fit(BinomialFamily family, const BinomialDataset& d) {
  BinomialGlmOptions options;
  options.family = family;
  StatusOr<BinomialAnalysis> a = FitBinomialGlm(d, options);
  EXPECT_TRUE(a.ok()) << a.status().ToString();
  return *a;
}

TEST(BinomialJsonTest, SeedQuasiBinomialHasEverySection) {
  const BinomialAnalysis a = Fit(BinomialFamily::kQuasiBinomial, testing::SeedBinomialDataset());
  const nlohmann::json j = BinomialAnalysisToJson(a);
  for (const char* key : {"response", "family", "link", "model", "n", "attempts", "successes", "terms", "aliased",
                          "coefficients", "deviance_table", "lack_of_fit", "fit", "contribution", "optimum",
                          "separation", "runs", "warnings", "read_me"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["family"], "quasibinomial");
  EXPECT_EQ(j["coefficients"].size(), a.coefficients.size());
  EXPECT_EQ(j["deviance_table"].size(), 9u);
  EXPECT_EQ(j["runs"].size(), 17u);
  EXPECT_TRUE(j["fit"]["aic"].is_null()) << "no AIC for a quasi family (NaN becomes null)";
  EXPECT_EQ(j["fit"]["dispersion"].get<double>(), a.fit.dispersion);
  EXPECT_EQ(j["deviance_table"][0]["f_p"].get<double>(), a.deviance_table[0].f_p);
  EXPECT_TRUE(j["lack_of_fit"].is_object()) << "five centre replicates";
  EXPECT_TRUE(j["optimum"].is_object());
  EXPECT_FALSE(j["separation"]["detected"].get<bool>());
  EXPECT_NE(j["read_me"].get<std::string>().find("6.01 times"), std::string::npos) << j["read_me"];
}

TEST(BinomialJsonTest, BinomialFamilyWithoutReplicatesOrOptimum) {
  BinomialDataset d;
  d.factors = {{"x", "", "", -1, 1}};
  d.response = "rate";
  d.runs = {{{-1}, 10, 50, 1}, {{0}, 25, 50, 2}, {{1}, 30, 50, 3}, {{0.5}, 28, 50, 4}};
  BinomialGlmOptions options;
  options.family = BinomialFamily::kBinomial;
  options.model.order = ModelOrder::kLinear;
  options.optimum = false;
  StatusOr<BinomialAnalysis> a = FitBinomialGlm(d, options);
  ASSERT_TRUE(a.ok());
  const nlohmann::json j = BinomialAnalysisToJson(*a);
  EXPECT_TRUE(j["lack_of_fit"].is_null());
  EXPECT_TRUE(j["optimum"].is_null());
  EXPECT_TRUE(j["fit"]["aic"].is_number());
  EXPECT_TRUE(j["deviance_table"][0]["f_p"].is_null()) << "no F test under the binomial family";
}

}  // namespace
}  // namespace fieldtune
