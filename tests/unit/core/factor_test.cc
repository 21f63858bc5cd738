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

TEST(FactorTest, ValidationNamesTheBadFactor) {
  std::vector<Factor> factors = {{"a", "", "", 0, 1}, {"b", "", "", 5, 5}};
  Status s = ValidateFactors(factors);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("'b'"), std::string::npos);
  EXPECT_TRUE(ValidateFactors({{"a", "", "", 0, 1}}).ok());
}

}  // namespace
}  // namespace fieldtune
