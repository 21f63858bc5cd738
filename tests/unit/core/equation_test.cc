// Tests for core/equation: the coded equation text and the exact expansion into natural units.
#include "core/equation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <sstream>

namespace fieldtune {
namespace {

// The natural polynomial must equal the coded one as an identity: relative to max(1, |y|). (Its terms are up to
// ~1e5 times larger than y for these factor ranges; the observed error is below 1e-11.)
constexpr double kIdentityRelative = 1e-9;
constexpr double kExact = 1e-12;

std::vector<Factor> SeedFactors() {
  return {{"omega", "omega", "rad/s", 2.62, 3.39}, {"theta", "theta", "deg", 140, 170}, {"lM", "lM", "mm", 40, 58}};
}

// Evaluates the natural polynomial by parsing its term names ("omega^2*theta").
double EvaluateActual(const Equation& eq, const std::vector<Factor>& factors,
                                         const std::vector<double>& natural) {
  std::map<std::string, double> value_of;
  for (size_t i = 0; i < factors.size(); ++i) value_of[factors[i].key] = natural[i];
  double y = 0;
  EXPECT_EQ(eq.actual_terms.size(), eq.actual_coefficients.size());
  for (size_t t = 0; t < eq.actual_terms.size(); ++t) {
    double v = eq.actual_coefficients[t];
    if (eq.actual_terms[t] != "Intercept") {
      std::stringstream ss(eq.actual_terms[t]);
      std::string part;
      while (std::getline(ss, part, '*')) {
        const size_t caret = part.find('^');
        const std::string key = part.substr(0, caret);
        const int power = caret == std::string::npos ? 1 : std::stoi(part.substr(caret + 1));
        EXPECT_TRUE(value_of.count(key)) << "unknown factor in term " << eq.actual_terms[t];
        v *= std::pow(value_of[key], power);
      }
    }
    y += v;
  }
  return y;
}

void ExpectExpansionIsAnIdentity(const std::vector<Factor>& factors, const std::vector<Term>& terms,
                                 const std::vector<double>& estimates, unsigned seed) {
  const Equation eq = BuildEquation("y", factors, terms, estimates);
  std::mt19937 rng(seed);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> natural(factors.size());
    for (size_t i = 0; i < factors.size(); ++i) {
      // Inside and somewhat outside the region.
      std::uniform_real_distribution<double> u(factors[i].ToNatural(-1.5), factors[i].ToNatural(1.5));
      natural[i] = u(rng);
    }
    const std::vector<double> coded = ToCoded(factors, natural);
    const std::vector<double> row = ModelRow(terms, coded);
    double expected = 0;
    for (size_t t = 0; t < row.size(); ++t) expected += row[t] * estimates[t];
    const double actual = EvaluateActual(eq, factors, natural);
    EXPECT_NEAR(actual, expected, kIdentityRelative * std::max(1.0, std::abs(expected)))
        << "trial " << trial << ": coded polynomial " << expected << ", natural polynomial " << actual;
  }
}

TEST(EquationTest, SeedCodedEquationInDesignExpertStyle) {
  // Seed paper (seed/README.md): 40.80 + 6.625A - 3.125B - 6.25C + 9.25AB - 6.00AC + 13.50BC + 7.975A^2
  // + 6.475B^2 + 7.225C^2; printed with 2 decimals, ties away from zero (6.625 -> 6.63, -3.125 -> -3.13).
  const std::vector<double> est = {40.80, 6.625, -3.125, -6.25, 9.25, -6.00, 13.50, 7.975, 6.475, 7.225};
  const Equation eq = BuildEquation("success", SeedFactors(), BuildTerms(ModelOrder::kQuadratic, 3), est);
  EXPECT_EQ(eq.coded,
            "success = +40.80 +6.63*A -3.13*B -6.25*C +9.25*AB -6.00*AC +13.50*BC +7.98*A^2 +6.48*B^2 +7.23*C^2");
  EXPECT_EQ(eq.actual_terms, (std::vector<std::string>{"Intercept", "omega", "theta", "lM", "omega*theta", "omega*lM",
                                                        "theta*lM", "omega^2", "theta^2", "lM^2"}));
  EXPECT_EQ(eq.actual.rfind("success = ", 0), 0u) << eq.actual;
  // Second-order natural coefficients by hand: b_ij / (h_i h_j), h = (0.385, 15, 9).
  ASSERT_EQ(eq.actual_coefficients.size(), 10u);
  EXPECT_NEAR(eq.actual_coefficients[4], 9.25 / (0.385 * 15), kExact);   // omega*theta
  EXPECT_NEAR(eq.actual_coefficients[5], -6.00 / (0.385 * 9), kExact);   // omega*lM
  EXPECT_NEAR(eq.actual_coefficients[6], 13.50 / (15 * 9), kExact);      // theta*lM
  EXPECT_NEAR(eq.actual_coefficients[7], 7.975 / (0.385 * 0.385), kExact);  // omega^2
  EXPECT_NEAR(eq.actual_coefficients[8], 6.475 / 225, kExact);           // theta^2
  EXPECT_NEAR(eq.actual_coefficients[9], 7.225 / 81, kExact);            // lM^2
  EXPECT_NE(eq.actual.find("+0.100000*theta*lM"), std::string::npos) << eq.actual;
}

TEST(EquationTest, SmallCoefficientsKeepThreeSignificantDigits) {
  const std::vector<Factor> f = {{"x", "x", "", 0, 1}};
  const Equation eq = BuildEquation("y", f, BuildTerms(ModelOrder::kQuadratic, 1), {0.0123456, -0.98765, 123.456});
  EXPECT_EQ(eq.coded, "y = +0.0123 -0.988*A +123.46*A^2");
}

TEST(EquationTest, OneFactorHandExpansion) {
  // y = 5 + 2z + 3z^2 with z = (x - 20)/10 (x from 10 to 30):
  // = 5 + 2(x/10 - 2) + 3(x^2/100 - 0.4x + 4) = 13 - 1.0x + 0.03x^2.
  const std::vector<Factor> f = {{"x", "x", "", 10, 30}};
  const Equation eq = BuildEquation("y", f, BuildTerms(ModelOrder::kQuadratic, 1), {5, 2, 3});
  ASSERT_EQ(eq.actual_coefficients.size(), 3u);
  EXPECT_EQ(eq.actual_terms, (std::vector<std::string>{"Intercept", "x", "x^2"}));
  EXPECT_NEAR(eq.actual_coefficients[0], 13.0, kExact);
  EXPECT_NEAR(eq.actual_coefficients[1], -1.0, kExact);
  EXPECT_NEAR(eq.actual_coefficients[2], 0.03, kExact);
  EXPECT_EQ(eq.actual, "y = +13.0000 -1.00000*x +0.0300000*x^2");
}

TEST(EquationTest, OneFactorCubicHandExpansion) {
  // y = z^3 with z = (x - 2)/1 (x from 1 to 3) = x^3 - 6x^2 + 12x - 8; the coded model lists only A^3, so the lower
  // monomials the expansion creates follow it, by increasing degree.
  const std::vector<Factor> f = {{"x", "x", "", 1, 3}};
  StatusOr<std::vector<Term>> terms = ParseTermList("A^3", 1);
  ASSERT_TRUE(terms.ok());
  const Equation eq = BuildEquation("y", f, *terms, {0.0, 1.0});
  EXPECT_EQ(eq.actual_terms, (std::vector<std::string>{"Intercept", "x^3", "x", "x^2"}));
  ASSERT_EQ(eq.actual_coefficients.size(), 4u);
  EXPECT_NEAR(eq.actual_coefficients[0], -8.0, kExact);
  EXPECT_NEAR(eq.actual_coefficients[1], 1.0, kExact);
  EXPECT_NEAR(eq.actual_coefficients[2], 12.0, kExact);
  EXPECT_NEAR(eq.actual_coefficients[3], -6.0, kExact);
}

TEST(EquationTest, SeedQuadraticExpansionIsAnIdentity) {
  const std::vector<double> est = {40.80, 6.625, -3.125, -6.25, 9.25, -6.00, 13.50, 7.975, 6.475, 7.225};
  ExpectExpansionIsAnIdentity(SeedFactors(), BuildTerms(ModelOrder::kQuadratic, 3), est, 1);
}

TEST(EquationTest, CubicExpansionIsAnIdentity) {
  const std::vector<Term> terms = BuildTerms(ModelOrder::kCubic, 3);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-10, 10);
  std::vector<double> est(terms.size());
  for (double& e : est) e = u(rng);
  ExpectExpansionIsAnIdentity(SeedFactors(), terms, est, 2);
}

TEST(EquationTest, NonHierarchicalExpansionIsAnIdentity) {
  StatusOr<std::vector<Term>> terms = ParseTermList("A, A^2B, BC, C^2", 3);
  ASSERT_TRUE(terms.ok());
  ExpectExpansionIsAnIdentity(SeedFactors(), *terms, {3.0, -1.5, 2.25, 0.75, -4.0}, 3);
}

}  // namespace
}  // namespace fieldtune
