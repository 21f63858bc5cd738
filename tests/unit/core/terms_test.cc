// Tests for core/terms: names, standard lists (Design-Expert order), parsing and hierarchy.
#include "core/terms.h"

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

std::vector<std::string> Names(const std::vector<Term>& terms) {
  std::vector<std::string> out;
  for (const Term& t : terms) out.push_back(t.Name());
  return out;
}

TEST(TermsTest, QuadraticThreeFactorsInDesignExpertOrder) {
  EXPECT_EQ(Names(BuildTerms(ModelOrder::kQuadratic, 3)),
            (std::vector<std::string>{"Intercept", "A", "B", "C", "AB", "AC", "BC", "A^2", "B^2", "C^2"}));
}

TEST(TermsTest, CubicThreeFactorsInDesignExpertOrder) {
  // Design-Expert's cubic listing: ABC, A^2B, A^2C, AB^2, AC^2, B^2C, BC^2, A^3, B^3, C^3 after the quadratic.
  std::vector<std::string> names = Names(BuildTerms(ModelOrder::kCubic, 3));
  std::vector<std::string> cubic(names.begin() + 10, names.end());
  EXPECT_EQ(cubic, (std::vector<std::string>{"ABC", "A^2B", "A^2C", "AB^2", "AC^2", "B^2C", "BC^2", "A^3", "B^3",
                                             "C^3"}));
}

TEST(TermsTest, TermCountsFollowBinomialFormulas) {
  // Quadratic in k factors has (k+1)(k+2)/2 terms; 8 factors -> 45.
  EXPECT_EQ(BuildTerms(ModelOrder::kQuadratic, 8).size(), 45u);
  EXPECT_EQ(BuildTerms(ModelOrder::kTwoFactorInteraction, 4).size(), 11u);
  // Full cubic in k factors has C(k+3, 3) terms; k = 3 -> 20.
  EXPECT_EQ(BuildTerms(ModelOrder::kCubic, 3).size(), 20u);
}

TEST(TermsTest, ParseRoundTripsNames) {
  for (const char* name : {"A", "AB", "A^2", "A^2B", "ABC", "C^3"}) {
    StatusOr<Term> t = ParseTerm(name, 3);
    ASSERT_TRUE(t.ok()) << name;
    EXPECT_EQ(t->Name(), name);
  }
  EXPECT_FALSE(ParseTerm("D", 3).ok());
  EXPECT_FALSE(ParseTerm("A^", 3).ok());
}

TEST(TermsTest, TermListPutsInterceptFirstAndRejectsDuplicates) {
  StatusOr<std::vector<Term>> terms = ParseTermList("A, B, AB", 2);
  ASSERT_TRUE(terms.ok());
  EXPECT_EQ(Names(*terms), (std::vector<std::string>{"Intercept", "A", "B", "AB"}));
  EXPECT_FALSE(ParseTermList("A, A", 2).ok());
}

TEST(TermsTest, HierarchyAddsParents) {
  StatusOr<std::vector<Term>> terms = ParseTermList("A^2B", 2);
  ASSERT_TRUE(terms.ok());
  std::vector<std::string> names = Names(MakeHierarchical(*terms));
  for (const char* needed : {"Intercept", "A", "B", "AB", "A^2", "A^2B"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), needed), names.end()) << needed;
  }
}

TEST(TermsTest, ModelRowEvaluatesMonomials) {
  std::vector<Term> terms = BuildTerms(ModelOrder::kQuadratic, 2);
  std::vector<double> row = ModelRow(terms, {2.0, -3.0});
  EXPECT_EQ(row, (std::vector<double>{1, 2, -3, -6, 4, 9}));
}

}  // namespace
}  // namespace fieldtune
