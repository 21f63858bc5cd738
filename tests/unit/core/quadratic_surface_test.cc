// Tests for core/quadratic_surface: building the surface, and canonical analysis of the seed model.
#include "core/quadratic_surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace fieldtune {
namespace {

// Eigenvalues printed to 3 decimals in the seed issue ("13.875, 10.484, -2.684").
constexpr double kThreeDecimals = 5e-4;
// Identities computed in double precision.
constexpr double kIdentity = 1e-10;

// Seed paper (seed/README.md, "Published analysis"): coded model
// 40.80 + 6.625A - 3.125B - 6.25C + 9.25AB - 6.00AC + 13.50BC + 7.975A^2 + 6.475B^2 + 7.225C^2.
const std::vector<double> kSeedEstimates = {40.80, 6.625, -3.125, -6.25, 9.25, -6.00, 13.50, 7.975, 6.475, 7.225};

std::vector<Factor> SeedFactors() {
  return {{"omega", "omega", "rad/s", 2.62, 3.39}, {"theta", "theta", "deg", 140, 170}, {"lM", "lM", "mm", 40, 58}};
}

QuadraticSurface SeedSurface() {
  StatusOr<QuadraticSurface> s = SurfaceFromCoefficients(BuildTerms(ModelOrder::kQuadratic, 3), kSeedEstimates);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  return *s;
}

TEST(QuadraticSurfaceTest, BuildsBAndBFromCodedCoefficients) {
  QuadraticSurface s = SeedSurface();
  ASSERT_EQ(s.k(), 3);
  EXPECT_TRUE(s.has_second_order);
  EXPECT_DOUBLE_EQ(s.b0, 40.80);
  EXPECT_DOUBLE_EQ(s.b[0], 6.625);
  EXPECT_DOUBLE_EQ(s.B[0][0], 7.975);
  EXPECT_DOUBLE_EQ(s.B[0][1], 9.25 / 2);
  EXPECT_DOUBLE_EQ(s.B[1][0], 9.25 / 2);
  EXPECT_DOUBLE_EQ(s.B[1][2], 13.50 / 2);
  // Evaluate equals the model row times the coefficients at an arbitrary point.
  const std::vector<double> x = {0.3, -0.7, 0.9};
  std::vector<double> row = ModelRow(BuildTerms(ModelOrder::kQuadratic, 3), x);
  double expected = 0;
  for (size_t i = 0; i < row.size(); ++i) expected += row[i] * kSeedEstimates[i];
  EXPECT_NEAR(s.Evaluate(x), expected, kIdentity);
}

TEST(QuadraticSurfaceTest, RejectsCubicTermsAndSizeMismatch) {
  EXPECT_FALSE(SurfaceFromCoefficients(BuildTerms(ModelOrder::kCubic, 2),
                                       std::vector<double>(BuildTerms(ModelOrder::kCubic, 2).size(), 1.0))
                   .ok());
  EXPECT_FALSE(SurfaceFromCoefficients(BuildTerms(ModelOrder::kQuadratic, 2), {1.0, 2.0}).ok());
}

TEST(QuadraticSurfaceTest, SeedModelIsASaddle) {
  // Issue 2, "Must show": the canonical analysis of the seed model says saddle, eigenvalues 13.875, 10.484, -2.684.
  StatusOr<CanonicalAnalysis> can = Canonical(SeedSurface(), SeedFactors(), 0.0);
  ASSERT_TRUE(can.ok()) << can.status().ToString();
  EXPECT_TRUE(can->available);
  EXPECT_EQ(can->nature, "saddle");
  const std::vector<double> expected = {13.875, 10.484, -2.684};
  ASSERT_EQ(can->eigenvalues.size(), 3u);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(can->eigenvalues[j], expected[j], kThreeDecimals) << "eigenvalue " << j;
  }
}

TEST(QuadraticSurfaceTest, StationaryPointIsWhereTheGradientVanishes) {
  QuadraticSurface s = SeedSurface();
  StatusOr<CanonicalAnalysis> can = Canonical(s, SeedFactors(), 0.0);
  ASSERT_TRUE(can.ok());
  const std::vector<double>& xs = can->stationary_coded;
  // Gradient b + 2 B x_s = 0.
  for (int i = 0; i < 3; ++i) {
    double g = s.b[i];
    for (int j = 0; j < 3; ++j) g += 2 * s.B[i][j] * xs[j];
    EXPECT_NEAR(g, 0.0, kIdentity) << "gradient component " << i;
  }
  EXPECT_NEAR(can->predicted, s.Evaluate(xs), kIdentity);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(can->stationary_actual[i], SeedFactors()[i].ToNatural(xs[i]), kIdentity);
  }
  bool inside = true;
  for (double x : xs) inside = inside && std::abs(x) <= 1;
  EXPECT_EQ(can->inside_region, inside);
  // Eigenvectors: B v = lambda v, unit length.
  for (int j = 0; j < 3; ++j) {
    const std::vector<double>& v = can->eigenvectors[j];
    double norm2 = 0;
    for (int i = 0; i < 3; ++i) {
      double bv = 0;
      for (int l = 0; l < 3; ++l) bv += s.B[i][l] * v[l];
      EXPECT_NEAR(bv, can->eigenvalues[j] * v[i], kIdentity);
      norm2 += v[i] * v[i];
    }
    EXPECT_NEAR(norm2, 1.0, kIdentity);
  }
}

TEST(QuadraticSurfaceTest, FirstOrderSurfaceHasNoCanonicalAnalysis) {
  StatusOr<QuadraticSurface> s = SurfaceFromCoefficients(BuildTerms(ModelOrder::kLinear, 2), {1.0, 2.0, 3.0});
  ASSERT_TRUE(s.ok());
  EXPECT_FALSE(s->has_second_order);
  std::vector<Factor> factors = {{"a", "a", "", 0, 1}, {"b", "b", "", 0, 1}};
  StatusOr<CanonicalAnalysis> can = Canonical(*s, factors, 0.0);
  ASSERT_TRUE(can.ok());
  EXPECT_FALSE(can->available);
  EXPECT_FALSE(Canonical(*s, {factors[0]}, 0.0).ok());  // factor count must match
}

TEST(QuadraticSurfaceTest, NatureOfDefiniteSurfaces) {
  std::vector<Factor> factors = {{"a", "a", "", -1, 1}, {"b", "b", "", -1, 1}};
  std::vector<Term> terms = BuildTerms(ModelOrder::kQuadratic, 2);  // 1, A, B, AB, A^2, B^2
  StatusOr<CanonicalAnalysis> max = Canonical(*SurfaceFromCoefficients(terms, {5, 1, 1, 0, -1, -2}), factors, 0.0);
  ASSERT_TRUE(max.ok());
  EXPECT_EQ(max->nature, "maximum");
  // x_s = -1/2 B^-1 b = (0.5, 0.25): inside the cube.
  EXPECT_NEAR(max->stationary_coded[0], 0.5, kIdentity);
  EXPECT_NEAR(max->stationary_coded[1], 0.25, kIdentity);
  EXPECT_TRUE(max->inside_region);
  StatusOr<CanonicalAnalysis> min = Canonical(*SurfaceFromCoefficients(terms, {5, 4, 0, 0, 1, 2}), factors, 0.0);
  ASSERT_TRUE(min.ok());
  EXPECT_EQ(min->nature, "minimum");
  EXPECT_NEAR(min->stationary_coded[0], -2.0, kIdentity);  // outside the cube
  EXPECT_FALSE(min->inside_region);
}

TEST(QuadraticSurfaceTest, CanonicalFormReproducesTheSurface) {
  // Canonical form (Myers, Montgomery & Anderson-Cook, sec. 6.3): y = y_s + sum_j lambda_j w_j^2, w = V'(x - x_s).
  QuadraticSurface s = SeedSurface();
  StatusOr<CanonicalAnalysis> can = Canonical(s, SeedFactors(), 0.0);
  ASSERT_TRUE(can.ok());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int trial = 0; trial < 100; ++trial) {
    const std::vector<double> x = {u(rng), u(rng), u(rng)};
    double y = can->predicted;
    for (int j = 0; j < 3; ++j) {
      double w = 0;
      for (int i = 0; i < 3; ++i) w += can->eigenvectors[j][i] * (x[i] - can->stationary_coded[i]);
      y += can->eigenvalues[j] * w * w;
    }
    EXPECT_NEAR(y, s.Evaluate(x), kIdentity * 100) << "trial " << trial;
  }
}

TEST(QuadraticSurfaceTest, CanonicalPathRisesOrFallsAsLambdaTimesDistanceSquared) {
  // Along eigenvector j from the stationary point, y = y_s + lambda_j d^2: ascent uses the largest eigenvalue,
  // descent the smallest (rsm::canonical.path's `which` default).
  QuadraticSurface s = SeedSurface();
  StatusOr<CanonicalAnalysis> can = Canonical(s, SeedFactors(), 0.0);
  ASSERT_TRUE(can.ok());
  const std::vector<double> dists = {-2, -0.5, 0, 1, 3};
  for (bool ascent : {true, false}) {
    StatusOr<std::vector<PathPoint>> path = CanonicalPath(s, SeedFactors(), dists, ascent, 0.0);
    ASSERT_TRUE(path.ok()) << path.status().ToString();
    const double lambda = can->eigenvalues[ascent ? 0 : 2];
    for (size_t r = 0; r < dists.size(); ++r) {
      EXPECT_EQ((*path)[r].dist, dists[r]);
      EXPECT_NEAR((*path)[r].predicted, can->predicted + lambda * dists[r] * dists[r], kIdentity * 100)
          << (ascent ? "ascent" : "descent") << " d=" << dists[r];
    }
  }
}

TEST(QuadraticSurfaceTest, RejectsBadThresholdAndNonFiniteSurfaces) {
  QuadraticSurface s = SeedSurface();
  EXPECT_FALSE(Canonical(s, SeedFactors(), -0.1).ok());
  EXPECT_FALSE(Canonical(s, SeedFactors(), 1.0).ok());
  s.B[0][1] = std::nan("");
  EXPECT_FALSE(Canonical(s, SeedFactors(), 0.0).ok());
  EXPECT_FALSE(RidgeAnalysis(s, SeedFactors(), {1.0}, true).ok());
  EXPECT_FALSE(SurfaceFromCoefficients(BuildTerms(ModelOrder::kLinear, 1), {1.0, std::nan("")}).ok());
}

}  // namespace
}  // namespace fieldtune
