// Tests for core/factor: coding identities and validation.
#include "core/factor.h"

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

constexpr double kExact = 1e-12;

TEST(FactorTest, CodesSeedOmegaAboutItsMidpoint) {
  // Seed paper (tests/data/tea_bbd.csv): omega 2.62..3.39, midpoint 3.005, half-range 0.385.
  Factor omega{"omega", "omega", "rad/s", 2.62, 3.39};
  EXPECT_NEAR(omega.ToCoded(2.62), -1.0, kExact);
  EXPECT_NEAR(omega.ToCoded(3.39), 1.0, kExact);
  EXPECT_NEAR(omega.ToCoded(3.005), 0.0, kExact);
  EXPECT_NEAR(omega.ToCoded(3.00), -0.005 / 0.385, kExact);
  EXPECT_NEAR(omega.ToNatural(omega.ToCoded(3.1234)), 3.1234, kExact);
}

// Issue 13: the transform is exact at the limits and the centre (the seed study's omega: 2.62 .. 3.39 rad/s, where
// mid + half-range is 3.3899999999999997).
TEST(FactorTest, LimitsAndCentreAreExact) {
  Factor omega{"omega", "omega", "rad/s", 2.62, 3.39};
  EXPECT_NE(omega.Mid() + omega.HalfRange(), 3.39);  // why the special case exists
  EXPECT_EQ(omega.ToNatural(1.0), 3.39);
  EXPECT_EQ(omega.ToNatural(-1.0), 2.62);
  EXPECT_EQ(omega.ToNatural(0.0), omega.Mid());
  EXPECT_EQ(omega.ToCoded(3.39), 1.0);
  EXPECT_EQ(omega.ToCoded(2.62), -1.0);
  EXPECT_EQ(omega.ToCoded(omega.Mid()), 0.0);
  EXPECT_NEAR(omega.ToCoded(omega.ToNatural(0.5)), 0.5, 1e-15);
}

TEST(FactorTest, ValidationNamesTheBadFactor) {
  std::vector<Factor> factors = {{"a", "", "", 0, 1}, {"b", "", "", 5, 5}};
  Status s = ValidateFactors(factors);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("'b'"), std::string::npos);
  EXPECT_TRUE(ValidateFactors({{"a", "", "", 0, 1}}).ok());
}

}  // namespace
}  // namespace fieldtune
