// Tests of the field simulator's ground truths: the seed surface is the paper's model, clipping, the bump and the
// logistic at hand-computed points, and the true optimum search.
#include "core/ground_truth.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

constexpr double kExactTolerance = 1e-9;
constexpr double kOptimumTolerance = 1e-6;  // FindTrueOptimum refines to 1e-6 coded

// Seed model (JIA Jiangming et al., Trans. CSAM 2022, 53(5): 86-92): phi = 40.80 + 6.625A - 3.125B - 6.25C + 9.25AB
// - 6.00AC + 13.50BC + 7.975A^2 + 6.475B^2 + 7.225C^2. Hand sums:
//   centre: 40.80;  (0, -1, -1): 40.80 + 3.125 + 6.25 + 13.50 + 6.475 + 7.225 = 77.375 (the paper's best run, 74 %);
//   (1, -1, -1): 40.80 + 6.625 + 3.125 + 6.25 - 9.25 + 6.00 + 13.50 + 21.675 = 88.725 (README: 88.7 % at this corner).
TEST(GroundTruth, SeedSurfaceIsThePapersModel) {
  EXPECT_NEAR(TrueSuccessRate(GroundTruthKind::kSeedSurface, {0, 0, 0}), 40.80, kExactTolerance);
  EXPECT_NEAR(TrueSuccessRate(GroundTruthKind::kSeedSurface, {0, -1, -1}), 77.375, kExactTolerance);
  EXPECT_NEAR(TrueSuccessRate(GroundTruthKind::kSeedSurface, {1, -1, -1}), 88.725, kExactTolerance);
}

TEST(GroundTruth, SeedOptimumIsTheUnvisitedCorner) {
  const TrueOptimum opt = FindTrueOptimum(GroundTruthKind::kSeedSurface);
  std::printf("seed optimum: expected 88.725 at (1, -1, -1), actual %.6f at (%.6f, %.6f, %.6f)\n", opt.value,
              opt.coded[0], opt.coded[1], opt.coded[2]);
  EXPECT_NEAR(opt.value, 88.725, kExactTolerance);
  EXPECT_NEAR(opt.coded[0], 1.0, kOptimumTolerance);
  EXPECT_NEAR(opt.coded[1], -1.0, kOptimumTolerance);
  EXPECT_NEAR(opt.coded[2], -1.0, kOptimumTolerance);
}

// Logistic at (1, 0.3, -1): s = -0.4 + 2.2 + 1.6 = 3.4, 20 + 73 / (1 + e^-3.4) = 90.6424310770131 (hand/calculator).
TEST(GroundTruth, LogisticAtItsTop) {
  EXPECT_NEAR(TrueSuccessRate(GroundTruthKind::kLogistic, {1, 0.3, -1}), 90.6424310770131, kExactTolerance);
  const TrueOptimum opt = FindTrueOptimum(GroundTruthKind::kLogistic);
  EXPECT_NEAR(opt.value, 90.6424310770131, kExactTolerance);
}

// Bump: base 42 + 3A + 2B - 2C - 3A^2 - 2B^2 - 5C^2 = 36 at (-1, 1, 0), plus 42 exp(-r^2 / (2 * 0.28^2)) with
// r^2 = 0.22^2 + 0.22^2 + 0.1^2 = 0.1068: 36 + 42 * 0.506063 = 57.254043705777 — half the bump at one design run,
// while the centre run (r^2 = 1.2268) sees 42 * exp(-7.82) < 0.02.
TEST(GroundTruth, BumpIsHalfSeenByOneDesignRun) {
  EXPECT_NEAR(TrueSuccessRate(GroundTruthKind::kNarrowBump, {-1, 1, 0}), 57.254043705777406, kExactTolerance);
  EXPECT_NEAR(TrueSuccessRate(GroundTruthKind::kNarrowBump, {0, 0, 0}), 42.0, 0.02);
  const TrueOptimum opt = FindTrueOptimum(GroundTruthKind::kNarrowBump);
  std::printf("bump optimum %.4f at (%.4f, %.4f, %.4f)\n", opt.value, opt.coded[0], opt.coded[1], opt.coded[2]);
  EXPECT_GT(opt.value, 57.254043705777406 + 20.0);  // far above anything the design sees
  EXPECT_LT(std::abs(opt.coded[0] + 0.78) + std::abs(opt.coded[1] - 0.78) + std::abs(opt.coded[2] - 0.10), 0.1);
}

// Ridge at (1, -1, 0): t = 0, u = sqrt(2), crest -0.25: 60 - 22 (sqrt(2) + 0.25)^2 - 9 * 0.35^2 = -2.0338 -> clipped to 0.
TEST(GroundTruth, ClipsToZeroAndHundred) {
  EXPECT_EQ(TrueSuccessRate(GroundTruthKind::kRisingRidge, {1, -1, 0}), 0.0);
  for (GroundTruthKind kind : AllGroundTruths()) {
    const TrueOptimum opt = FindTrueOptimum(kind);
    for (int i = 0; i <= 10; ++i) {
      for (int j = 0; j <= 10; ++j) {
        for (int l = 0; l <= 10; ++l) {
          const double v = TrueSuccessRate(kind, {-1 + 0.2 * i, -1 + 0.2 * j, -1 + 0.2 * l});
          ASSERT_GE(v, 0.0);
          ASSERT_LE(v, 100.0);
          ASSERT_LE(v, opt.value + kExactTolerance) << GroundTruthName(kind) << ": optimum below a grid point";
        }
      }
    }
  }
}

TEST(GroundTruth, NamesRoundTrip) {
  for (GroundTruthKind kind : AllGroundTruths()) {
    StatusOr<GroundTruthKind> parsed = ParseGroundTruth(GroundTruthName(kind));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, kind);
  }
  EXPECT_FALSE(ParseGroundTruth("quartic").ok());
}

}  // namespace
}  // namespace fieldtune
