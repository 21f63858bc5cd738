// Tests of the field simulator's ground-truth families: the seed surface is the paper's model (hand sums), each random
// family has the shape its construction promises (the quadratic's optimum at the drawn corner/edge/face/interior by
// the KKT argument in ground_truth.cc, peak parameters in the issue's ranges, the cliff's best setting before its
// threshold), every surface stays in [0, 100] with its true optimum above every grid point, and surfaces are
// deterministic from (family, seed).
#include "core/ground_truth.h"

#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

namespace fieldtune {
namespace {

constexpr double kExactTolerance = 1e-9;
constexpr double kOptimumTolerance = 1e-5;  // FindTrueOptimum refines to 1e-6 coded; a boundary test needs a margin
constexpr int kSeeds = 40;                  // random surfaces checked per family

// Seed model (JIA Jiangming et al., Trans. CSAM 2022, 53(5): 86-92): phi = 40.80 + 6.625A - 3.125B - 6.25C + 9.25AB
// - 6.00AC + 13.50BC + 7.975A^2 + 6.475B^2 + 7.225C^2. Hand sums:
//   centre: 40.80;  (0, -1, -1): 40.80 + 3.125 + 6.25 + 13.50 + 6.475 + 7.225 = 77.375 (the paper's best run, 74 %);
//   (1, -1, -1): 40.80 + 6.625 + 3.125 + 6.25 - 9.25 + 6.00 + 13.50 + 21.675 = 88.725 (README: 88.7 % at this corner).
TEST(GroundTruth, SeedSurfaceIsThePapersModel) {
  for (uint64_t seed : {1, 2, 99}) {  // the seed family ignores the seed
    const GroundTruth t = MakeGroundTruth(GroundTruthFamily::kSeed, seed);
    EXPECT_NEAR(TrueSuccessRate(t, {0, 0, 0}), 40.80, kExactTolerance);
    EXPECT_NEAR(TrueSuccessRate(t, {0, -1, -1}), 77.375, kExactTolerance);
    EXPECT_NEAR(TrueSuccessRate(t, {1, -1, -1}), 88.725, kExactTolerance);
  }
}

TEST(GroundTruth, SeedOptimumIsTheUnvisitedCorner) {
  const TrueOptimum opt = FindTrueOptimum(MakeGroundTruth(GroundTruthFamily::kSeed, 1));
  std::printf("seed optimum: expected 88.725 at (1, -1, -1), actual %.6f at (%.6f, %.6f, %.6f)\n", opt.value,
              opt.coded[0], opt.coded[1], opt.coded[2]);
  EXPECT_NEAR(opt.value, 88.725, kExactTolerance);
  EXPECT_NEAR(opt.coded[0], 1.0, kOptimumTolerance);
  EXPECT_NEAR(opt.coded[1], -1.0, kOptimumTolerance);
  EXPECT_NEAR(opt.coded[2], -1.0, kOptimumTolerance);
}

int CoordinatesOnTheBoundary(const std::vector<double>& x) {
  int n = 0;
  for (double c : x) n += std::abs(std::abs(c) - 1.0) < kOptimumTolerance;
  return n;
}

// The construction puts the maximum at a corner (3 coordinates at +-1), an edge (2), a face (1) or inside (0), with
// 70-95 % there and the worst corner 30-60 points lower; the grid search must find exactly that shape.
TEST(GroundTruth, QuadraticOptimumWhereTheShapeSays) {
  int kinds[4] = {};
  for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const GroundTruth t = MakeGroundTruth(GroundTruthFamily::kQuadratic, seed);
    const TrueOptimum opt = FindTrueOptimum(t);
    int expected = -1;
    if (t.shape == "optimum at a corner") expected = 3;
    if (t.shape == "optimum on an edge") expected = 2;
    if (t.shape == "optimum on a face") expected = 1;
    if (t.shape == "optimum inside the cube") expected = 0;
    ASSERT_GE(expected, 0) << t.shape;
    ++kinds[expected];
    EXPECT_EQ(CoordinatesOnTheBoundary(opt.coded), expected)
        << "seed " << seed << " " << t.shape << " at " << opt.coded[0] << " " << opt.coded[1] << " " << opt.coded[2];
    EXPECT_GE(opt.value, 70.0 - kExactTolerance);
    EXPECT_LE(opt.value, 95.0 + kExactTolerance);
    double worst = 100;
    for (int c = 0; c < 8; ++c) {
      worst = std::min(worst, TrueSuccessRate(t, {c & 1 ? 1.0 : -1.0, c & 2 ? 1.0 : -1.0, c & 4 ? 1.0 : -1.0}));
    }
    EXPECT_GE(opt.value - worst, 30.0 - 1e-6) << "seed " << seed;
    EXPECT_LE(opt.value - worst, 60.0 + 1e-6) << "seed " << seed;
  }
  for (int k = 0; k < 4; ++k) EXPECT_GT(kinds[k], 0) << "no quadratic with " << k << " coordinates on the boundary";
}

// At a peak's centre the surface is the plane plus the full height plus the other peak's tail (an exact identity of
// the formula in ground_truth.h when nothing is clipped); parameters within the issue's ranges.
TEST(GroundTruth, PeaksInTheIssuesRanges) {
  int two = 0;
  for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const GroundTruth t = MakeGroundTruth(GroundTruthFamily::kPeaks, seed);
    ASSERT_GE(t.peaks.size(), 1u);
    ASSERT_LE(t.peaks.size(), 2u);
    two += t.peaks.size() == 2;
    for (const GaussianPeak& p : t.peaks) {
      EXPECT_GE(p.sigma, 0.2);
      EXPECT_LE(p.sigma, 0.5);
      EXPECT_GE(p.height, 10.0);
      EXPECT_LE(p.height, 40.0);
      double v = t.constant;
      for (int i = 0; i < kGroundTruthFactors; ++i) v += t.linear[i] * p.centre[i];
      for (const GaussianPeak& q : t.peaks) {
        double r2 = 0;
        for (int i = 0; i < kGroundTruthFactors; ++i) r2 += (p.centre[i] - q.centre[i]) * (p.centre[i] - q.centre[i]);
        v += q.height * std::exp(-r2 / (2 * q.sigma * q.sigma));
      }
      EXPECT_NEAR(TrueSuccessRate(t, p.centre), std::min(v, 100.0), kExactTolerance);
    }
  }
  EXPECT_GT(two, 0);
  EXPECT_LT(two, kSeeds);
}

// The plateau stays between its floor and ceiling; the cliff's best setting lies before the threshold, and the
// surface just beyond it is lower than just before it by most of the drop.
TEST(GroundTruth, PlateauAndCliffShapes) {
  for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const GroundTruth p = MakeGroundTruth(GroundTruthFamily::kPlateau, seed);
    const TrueOptimum top = FindTrueOptimum(p);
    EXPECT_LT(top.value, p.ceiling);
    EXPECT_GT(TrueSuccessRate(p, {-1, -1, -1}), p.floor);

    const GroundTruth c = MakeGroundTruth(GroundTruthFamily::kCliff, seed);
    ASSERT_GE(c.cliff_factor, 0);
    const TrueOptimum best = FindTrueOptimum(c);
    EXPECT_LT(c.cliff_sign * best.coded[c.cliff_factor], c.cliff_threshold) << "seed " << seed;
    std::vector<double> before = best.coded, beyond = best.coded;
    before[c.cliff_factor] = c.cliff_sign * (c.cliff_threshold - 0.15);
    beyond[c.cliff_factor] = c.cliff_sign * (c.cliff_threshold + 0.15);
    // 0.15 is 5 logistic widths: logistic(5) - logistic(-5) = 0.98661 of the drop, less a rise of at most 20 points per
    // coded unit over 0.3 (6 points); clipping at 0 beyond leaves the whole value before.
    const double fall = TrueSuccessRate(c, before) - TrueSuccessRate(c, beyond);
    EXPECT_GT(fall, std::min(0.9866 * c.cliff_drop - 6.0, TrueSuccessRate(c, before)) - 1e-6) << "seed " << seed;
  }
}

// The ridge at the origin: s(0) = constant - width * offset^2 (along = across = 0).
TEST(GroundTruth, RidgeAtTheOrigin) {
  for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const GroundTruth t = MakeGroundTruth(GroundTruthFamily::kRidge, seed);
    double dot = 0;
    for (int i = 0; i < kGroundTruthFactors; ++i) dot += t.ridge_along[i] * t.ridge_across[i];
    EXPECT_NEAR(dot, 0.0, 1e-12);
    const double expected = t.constant - t.ridge_width * t.ridge_offset * t.ridge_offset;
    EXPECT_NEAR(TrueSuccessRate(t, {0, 0, 0}), std::clamp(expected, 0.0, 100.0), kExactTolerance);
  }
}

TEST(GroundTruth, InZeroToHundredAndBelowTheOptimum) {
  for (GroundTruthFamily family : AllGroundTruthFamilies()) {
    for (uint64_t seed = 1; seed <= 10; ++seed) {
      const GroundTruth t = MakeGroundTruth(family, seed);
      const TrueOptimum opt = FindTrueOptimum(t);
      for (int i = 0; i <= 10; ++i) {
        for (int j = 0; j <= 10; ++j) {
          for (int l = 0; l <= 10; ++l) {
            const double v = TrueSuccessRate(t, {-1 + 0.2 * i, -1 + 0.2 * j, -1 + 0.2 * l});
            ASSERT_GE(v, 0.0);
            ASSERT_LE(v, 100.0);
            ASSERT_LE(v, opt.value + kExactTolerance) << GroundTruthFamilyName(family) << " seed " << seed;
          }
        }
      }
    }
  }
}

TEST(GroundTruth, DeterministicFromFamilyAndSeed) {
  const std::vector<double> x = {0.3, -0.2, 0.7};
  for (GroundTruthFamily family : AllGroundTruthFamilies()) {
    EXPECT_EQ(TrueSuccessRate(MakeGroundTruth(family, 7), x), TrueSuccessRate(MakeGroundTruth(family, 7), x));
    if (family != GroundTruthFamily::kSeed) {
      EXPECT_NE(TrueSuccessRate(MakeGroundTruth(family, 7), x), TrueSuccessRate(MakeGroundTruth(family, 8), x))
          << GroundTruthFamilyName(family);
    }
  }
}

TEST(GroundTruth, NamesRoundTrip) {
  for (GroundTruthFamily family : AllGroundTruthFamilies()) {
    StatusOr<GroundTruthFamily> parsed = ParseGroundTruthFamily(GroundTruthFamilyName(family));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, family);
  }
  EXPECT_FALSE(ParseGroundTruthFamily("quartic").ok());
}

}  // namespace
}  // namespace fieldtune
