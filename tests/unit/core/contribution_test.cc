// Tests for core/contribution: the seed paper's contribution rates and the rule's edge cases.
#include "core/contribution.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace fieldtune {
namespace {

// The paper prints K to 2 decimals by truncation: B's K from its own F values is 1.9477, printed 1.94
// (A 2.4117 -> 2.41, C 2.3917 -> 2.39). So the computed K lies in [published, published + 0.01).
constexpr double kPaperTruncatedTwoDecimals = 0.01;
constexpr double kExact = 1e-12;

std::vector<AnovaRow> Rows(const std::vector<std::pair<std::string, double>>& f_values) {
  std::vector<AnovaRow> rows;
  rows.push_back({"model", 2698.45, 9, 299.83, 5.87, 0.0146});
  for (const auto& [source, f] : f_values) rows.push_back({source, 0, 1, 0, f, 0});
  rows.push_back({"residual", 357.55, 7, 51.08, std::numeric_limits<double>::quiet_NaN(), 0});
  return rows;
}

TEST(ContributionTest, SeedPaperRatesAndRanking) {
  // Seed paper (seed/README.md, ANOVA table F column): A 6.87, B 1.53, C 6.12, AB 6.70, AC 2.82, BC 14.27,
  // A^2 5.24, B^2 3.46, C^2 4.30 -> published K: A 2.41, B 1.94, C 2.39; ranking omega > l_M > theta.
  const std::vector<Factor> factors = {
      {"omega", "omega", "rad/s", 2.62, 3.39}, {"theta", "theta", "deg", 140, 170}, {"lM", "lM", "mm", 40, 58}};
  const std::vector<AnovaRow> anova = Rows({{"A", 6.87}, {"B", 1.53}, {"C", 6.12}, {"AB", 6.70}, {"AC", 2.82},
                                            {"BC", 14.27}, {"A^2", 5.24}, {"B^2", 3.46}, {"C^2", 4.30}});
  std::vector<Contribution> k = ContributionRates(factors, BuildTerms(ModelOrder::kQuadratic, 3), anova);
  ASSERT_EQ(k.size(), 3u);
  const std::vector<std::string> keys = {"omega", "theta", "lM"};
  const std::vector<double> published = {2.41, 1.94, 2.39};
  const std::vector<int> ranks = {1, 3, 2};
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(k[j].factor, keys[j]);
    EXPECT_GE(k[j].k, published[j]) << keys[j] << ": published " << published[j] << ", computed " << k[j].k;
    EXPECT_LT(k[j].k, published[j] + kPaperTruncatedTwoDecimals)
        << keys[j] << ": published " << published[j] << ", computed " << k[j].k;
    EXPECT_EQ(k[j].rank, ranks[j]) << keys[j];
  }
}

TEST(ContributionTest, HandComputedTwoFactorCase) {
  // F: A 2 (delta 0.5), B 0.5 (< 1: 0), AB 4 (0.75, half to each), B^2 1 (delta 0); A^2 has no ANOVA row (0).
  // K_A = 0.5 + 0.375 + 0 = 0.875; K_B = 0 + 0.375 + 0 = 0.375.
  const std::vector<Factor> factors = {{"a", "a", "", 0, 1}, {"b", "b", "", 0, 1}};
  std::vector<Contribution> k = ContributionRates(factors, BuildTerms(ModelOrder::kQuadratic, 2),
                                                  Rows({{"A", 2.0}, {"B", 0.5}, {"AB", 4.0}, {"B^2", 1.0}}));
  ASSERT_EQ(k.size(), 2u);
  EXPECT_NEAR(k[0].k, 0.875, kExact);
  EXPECT_NEAR(k[1].k, 0.375, kExact);
  EXPECT_EQ(k[0].rank, 1);
  EXPECT_EQ(k[1].rank, 2);
}

TEST(ContributionTest, IgnoresCubicTermsAndTermsOutsideTheModel) {
  // A^2B (degree 3) and an ANOVA row for a term not in the model do not count; NaN F counts 0.
  const std::vector<Factor> factors = {{"a", "a", "", 0, 1}, {"b", "b", "", 0, 1}};
  StatusOr<std::vector<Term>> terms = ParseTermList("A, B, A^2B", 2);
  ASSERT_TRUE(terms.ok());
  std::vector<Contribution> k = ContributionRates(
      factors, *terms,
      Rows({{"A", 4.0}, {"B", std::numeric_limits<double>::quiet_NaN()}, {"A^2B", 10.0}, {"AB", 10.0}}));
  EXPECT_NEAR(k[0].k, 0.75, kExact);
  EXPECT_NEAR(k[1].k, 0.0, kExact);
}

TEST(ContributionTest, EqualRatesShareARank) {
  const std::vector<Factor> factors = {{"a", "a", "", 0, 1}, {"b", "b", "", 0, 1}, {"c", "c", "", 0, 1}};
  std::vector<Contribution> k = ContributionRates(factors, BuildTerms(ModelOrder::kLinear, 3),
                                                  Rows({{"A", 2.0}, {"B", 2.0}, {"C", 5.0}}));
  EXPECT_EQ(k[2].rank, 1);
  EXPECT_EQ(k[0].rank, 2);
  EXPECT_EQ(k[1].rank, 2);
}

}  // namespace
}  // namespace fieldtune
