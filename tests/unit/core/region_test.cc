// Tests for core/region: bounds, natural -> coded linear constraints, violation and boundary detection, validation.
#include "core/region.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace fieldtune {
namespace {

// Conversions are a few flops on exactly representable inputs.
constexpr double kExactTolerance = 1e-12;

// Natural factors A in [10, 20] (mid 15, half-range 5) and B in [0, 2] (mid 1, half-range 1).
std::vector<Factor> TwoFactors() { return {{"a", "a", "", 10, 20}, {"b", "b", "", 0, 2}}; }

TEST(RegionTest, BoundsOfCubeAndSphere) {
  std::vector<double> lo, hi;
  Region cube;
  RegionBounds(cube, 3, &lo, &hi);
  EXPECT_EQ(lo, (std::vector<double>{-1, -1, -1}));
  EXPECT_EQ(hi, (std::vector<double>{1, 1, 1}));
  Region sphere{RegionShape::kSphere, std::sqrt(2.0), {}};
  RegionBounds(sphere, 2, &lo, &hi);
  EXPECT_NEAR(hi[1], std::sqrt(2.0), kExactTolerance);
  EXPECT_NEAR(lo[0], -std::sqrt(2.0), kExactTolerance);
}

TEST(RegionTest, NaturalConstraintToCoded) {
  // 0.2 a + 2 b <= 6 with a = 15 + 5 cA, b = 1 + cB: 1 cA + 2 cB <= 6 - 3 - 2 = 1.
  Region region;
  region.constraints.push_back({{0.2, 2.0}, 6.0});
  const std::vector<CodedConstraint> coded = CodedConstraints(region, TwoFactors());
  ASSERT_EQ(coded.size(), 1u);
  std::printf("coded: %g cA + %g cB <= %g (expected 1, 2, 1)\n", coded[0].a[0], coded[0].a[1], coded[0].b);
  EXPECT_NEAR(coded[0].a[0], 1.0, kExactTolerance);
  EXPECT_NEAR(coded[0].a[1], 2.0, kExactTolerance);
  EXPECT_NEAR(coded[0].b, 1.0, kExactTolerance);
  // (1, 0) is on the constraint and on the face cA = 1; (0, 0) is inside; (1, 1) violates by (1 + 2 - 1) / sqrt 5.
  EXPECT_EQ(RegionViolation(region, coded, {0, 0}), 0.0);
  EXPECT_TRUE(OnRegionBoundary(region, coded, {1, 0}, 1e-9));
  EXPECT_TRUE(OnRegionBoundary(region, coded, {-0.2, 0.6}, 1e-9));  // -0.2 + 1.2 = 1: constraint active only
  EXPECT_FALSE(OnRegionBoundary(region, coded, {0, 0}, 1e-9));
  EXPECT_NEAR(RegionViolation(region, coded, {1, 1}), 2.0 / std::sqrt(5.0), kExactTolerance);
}

TEST(RegionTest, SphereViolationAndBoundary) {
  Region sphere{RegionShape::kSphere, std::sqrt(2.0), {}};
  const std::vector<CodedConstraint> none;
  EXPECT_TRUE(OnRegionBoundary(sphere, none, {1, 1}, 1e-9));     // |x| = sqrt 2
  EXPECT_FALSE(OnRegionBoundary(sphere, none, {1, 0.9}, 1e-9));  // inside, off every bound
  EXPECT_NEAR(RegionViolation(sphere, none, {1.2, 1.2}), 1.2 * std::sqrt(2.0) - std::sqrt(2.0), kExactTolerance);
  // The corner (1, 1, 1) of the cube lies outside the sphere of radius 1.
  Region unit_sphere{RegionShape::kSphere, 1.0, {}};
  EXPECT_GT(RegionViolation(unit_sphere, none, {1, 1, 1}), 0.7);
}

TEST(RegionTest, Validation) {
  const std::vector<Factor> f = TwoFactors();
  EXPECT_TRUE(ValidateRegion(Region{}, f).ok());
  EXPECT_EQ(ValidateRegion(Region{RegionShape::kSphere, 0.0, {}}, f).code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(ValidateRegion(Region{RegionShape::kSphere, NAN, {}}, f).ok());
  EXPECT_FALSE(ValidateRegion(Region{RegionShape::kCube, 1.0, {{{1.0}, 1.0}}}, f).ok());       // one coefficient
  EXPECT_FALSE(ValidateRegion(Region{RegionShape::kCube, 1.0, {{{0.0, 0.0}, 1.0}}}, f).ok());  // all zero
  EXPECT_FALSE(ValidateRegion(Region{RegionShape::kCube, 1.0, {{{1.0, INFINITY}, 1.0}}}, f).ok());
  EXPECT_EQ(*ParseRegionShape("sphere"), RegionShape::kSphere);
  EXPECT_STREQ(RegionShapeName(RegionShape::kCube), "cube");
  EXPECT_FALSE(ParseRegionShape("ball").ok());
}

TEST(RegionTest, SphereThroughTheFarthestDesignPoint) {
  // A Box-Behnken design's edge midpoints lie at sqrt(2). A rotatable CCD in 3 factors has its axial points at
  // alpha = 2^(3/4) = 1.682, inside its cube corners at sqrt(3) = 1.732: the sphere goes through the corners.
  Region bbd = SphereThrough({{0, 0, 0}, {1, 1, 0}, {-1, 0, 1}, {0, -1, -1}});
  EXPECT_EQ(bbd.shape, RegionShape::kSphere);
  EXPECT_NEAR(bbd.radius, std::sqrt(2.0), 1e-15);
  const double alpha = std::pow(2.0, 3.0 / 4.0);
  EXPECT_NEAR(SphereThrough({{alpha, 0, 0}, {0, 0, -alpha}}).radius, alpha, 1e-15);
  EXPECT_NEAR(SphereThrough({{1, 1, 1}, {alpha, 0, 0}, {0, 0, -alpha}}).radius, std::sqrt(3.0), 1e-15);
  EXPECT_EQ(SphereThrough({}).radius, 1.0) << "no points: the unit sphere";
  EXPECT_EQ(SphereThrough({{0, 0}}).radius, 1.0) << "only the centre: the unit sphere";
}

}  // namespace
}  // namespace fieldtune
