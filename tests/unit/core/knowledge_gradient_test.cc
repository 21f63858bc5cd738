// Tests of core/knowledge_gradient: E[max_i (a_i + b_i Z)] - max_i a_i against the closed form for two lines (the
// expected improvement of their difference), against numerical integration over Z for several lines, and the
// identities that dominated lines and a common shift change nothing.
#include "core/knowledge_gradient.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/suggest.h"

namespace fieldtune {
namespace {

// The closed form and the envelope are exact algebra; they differ by rounding only.
constexpr double kExactTolerance = 1e-12;
// Trapezoid rule on [-12, 12] with 240001 points: the integrand is smooth and the tails beyond 12 SDs are < 1e-30,
// so the quadrature error is far below this.
constexpr double kQuadratureTolerance = 1e-9;

double ByQuadrature(const std::vector<double>& a, const std::vector<double>& b) {
  constexpr int kPoints = 240001;
  constexpr double kLimit = 12.0;
  const double h = 2.0 * kLimit / (kPoints - 1);
  double sum = 0.0;
  for (int i = 0; i < kPoints; ++i) {
    const double z = -kLimit + h * i;
    double best = -INFINITY;
    for (size_t j = 0; j < a.size(); ++j) best = std::max(best, a[j] + b[j] * z);
    const double w = (i == 0 || i == kPoints - 1) ? 0.5 : 1.0;
    sum += w * best * std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi);
  }
  return sum * h - *std::max_element(a.begin(), a.end());
}

TEST(DiscreteKnowledgeGradient, TwoLinesAreTheExpectedImprovementOfTheirDifference) {
  // max(a1 + b1 Z, a2 + b2 Z) = a2 + max(d + (b1 - b2) Z, 0) with d = a1 - a2: E = a2 + EI(d, |b1 - b2|, 0).
  for (const auto& [a1, b1, a2, b2] : std::vector<std::array<double, 4>>{
           {1.0, 0.5, 0.0, 2.0}, {0.0, 1.0, 0.3, -1.0}, {5.0, 0.1, 4.0, 0.1 + 3.0}, {-2.0, 0.0, -2.0, 1.0}}) {
    const double expected = a2 + ExpectedImprovement(a1 - a2, std::abs(b1 - b2), 0.0) - std::max(a1, a2);
    EXPECT_NEAR(DiscreteKnowledgeGradient({a1, a2}, {b1, b2}), expected, kExactTolerance);
  }
}

TEST(DiscreteKnowledgeGradient, ManyLinesMatchNumericalIntegration) {
  const std::vector<double> a = {0.0, 0.4, -0.2, 0.1, -1.5, 0.35};
  const std::vector<double> b = {0.0, 0.3, 1.1, -0.8, 2.0, 0.3};  // two equal slopes: only the higher counts
  EXPECT_NEAR(DiscreteKnowledgeGradient(a, b), ByQuadrature(a, b), kQuadratureTolerance);
}

TEST(DiscreteKnowledgeGradient, DominatedLinesAndShiftsChangeNothing) {
  const std::vector<double> a = {0.0, 0.5, -0.3};
  const std::vector<double> b = {1.0, -0.5, 0.2};
  const double kg = DiscreteKnowledgeGradient(a, b);
  EXPECT_GT(kg, 0.0);
  // A line below the others everywhere in practice (100 below with the same slope as one of them) adds nothing.
  EXPECT_NEAR(DiscreteKnowledgeGradient({0.0, 0.5, -0.3, -100.0}, {1.0, -0.5, 0.2, 1.0}), kg, kExactTolerance);
  // Adding c to every a and every b shifts max_i(a_i + b_i Z) by c + cZ, whose mean is c: the gain is unchanged.
  EXPECT_NEAR(DiscreteKnowledgeGradient({7.0, 7.5, 6.7}, {3.0, 1.5, 2.2}), kg, kExactTolerance);
  // Parallel lines never cross: no gain. One line or none: no gain.
  EXPECT_EQ(DiscreteKnowledgeGradient({1.0, 2.0}, {0.5, 0.5}), 0.0);
  EXPECT_EQ(DiscreteKnowledgeGradient({1.0}, {3.0}), 0.0);
  EXPECT_EQ(DiscreteKnowledgeGradient({}, {}), 0.0);
}

}  // namespace
}  // namespace fieldtune
