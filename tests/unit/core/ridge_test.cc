// Hoerl ridge analysis and steepest ascent against R rsm 2.10.6 steepest() and an independent Hoerl computation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/quadratic_surface.h"
#include "tests/unit/core/reference_surfaces.h"

namespace fieldtune {
namespace {

using testing_surfaces::kPrinted3dp;
using testing_surfaces::kPrinted4dp;
using testing_surfaces::Round3;
using testing_surfaces::RsmPathRow;

constexpr double kIdentity = 1e-9;
// rsm prints the steepest-ascent direction to 10 significant digits.
constexpr double kRsmTenDigits = 1e-9;

double Norm(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

std::vector<double> DistsOf(const std::vector<RsmPathRow>& table) {
  std::vector<double> d;
  for (const RsmPathRow& r : table) d.push_back(r.dist);
  return d;
}

// rsm's steepest(): coordinates printed to 3 dp; yhat is the surface at those rounded coordinates, to 3 dp.
void ExpectSteepestMatches(const QuadraticSurface& s, const std::vector<PathPoint>& path,
                           const std::vector<RsmPathRow>& table) {
  ASSERT_EQ(path.size(), table.size());
  for (size_t r = 0; r < table.size(); ++r) {
    const std::string row = "radius " + std::to_string(table[r].dist);
    ASSERT_EQ(path[r].coded.size(), table[r].coded.size());
    for (size_t i = 0; i < table[r].coded.size(); ++i) {
      EXPECT_NEAR(path[r].coded[i], table[r].coded[i], kPrinted3dp)
          << row << " x" << i + 1 << ": expected " << table[r].coded[i] << ", got " << path[r].coded[i];
    }
    EXPECT_NEAR(s.Evaluate(Round3(path[r].coded)), table[r].yhat, kPrinted3dp) << row << " yhat";
    EXPECT_NEAR(Norm(path[r].coded), table[r].dist, kIdentity) << row << " lies on its sphere";
    EXPECT_NEAR(path[r].predicted, s.Evaluate(path[r].coded), kIdentity) << row;
  }
}

// The ridge point is the constrained maximum: no point of the sphere (sampled) is higher.
void ExpectConstrainedMaximum2d(const QuadraticSurface& s, const PathPoint& p) {
  const double r = Norm(p.coded);
  for (int i = 0; i < 3600; ++i) {
    const double a = 2 * std::numbers::pi * i / 3600;
    EXPECT_LE(s.Evaluate({r * std::cos(a), r * std::sin(a)}), p.predicted + kIdentity) << "angle " << a;
  }
}

TEST(RidgeTest, HeliSteepestAscentFromRidgeAnalysis) {
  // reference/heli_bhh2_table12_5_ccd4_blocked.txt, "Path of steepest ascent from ridge analysis" (steepest(heli.rsm,
  // dist = seq(0, 3, .5))); yhat includes rsm's block-1 intercept 372.8.
  const std::vector<RsmPathRow> table = {
      {0.0, {0.000, 0.000, 0.000, 0.000}, 372.800},   {0.5, {-0.127, 0.288, 0.116, -0.371}, 377.106},
      {1.0, {-0.351, 0.538, 0.312, -0.700}, 382.675}, {1.5, {-0.595, 0.775, 0.526, -1.009}, 389.783},
      {2.0, {-0.846, 1.007, 0.745, -1.309}, 398.485}, {2.5, {-1.101, 1.237, 0.966, -1.605}, 408.819},
      {3.0, {-1.356, 1.465, 1.189, -1.897}, 420.740},
  };
  const QuadraticSurface s = testing_surfaces::HeliSurface();
  StatusOr<std::vector<PathPoint>> path = RidgeAnalysis(s, testing_surfaces::HeliFactors(), DistsOf(table), true);
  ASSERT_TRUE(path.ok()) << path.status().ToString();
  ExpectSteepestMatches(s, *path, table);
  // Natural units of the last row as printed: A 11.5864, R 2.90090, W 1.54725, L 1.0515 (from the rounded coded).
  const std::vector<Factor> f = testing_surfaces::HeliFactors();
  const std::vector<double> last = Round3(path->back().coded);
  EXPECT_NEAR(f[0].ToNatural(last[0]), 11.5864, kPrinted4dp);
  EXPECT_NEAR(f[1].ToNatural(last[1]), 2.90090, kPrinted4dp);
  EXPECT_NEAR(f[2].ToNatural(last[2]), 1.54725, kPrinted4dp);
  EXPECT_NEAR(f[3].ToNatural(last[3]), 1.0515, kPrinted4dp);
}

TEST(RidgeTest, CodataSteepestAscentFromRidgeAnalysis) {
  // reference/codata_bhh2_table10_17_rising_ridge.txt, steepest(CO.rsm) (dist 0..5 by 0.5).
  const std::vector<RsmPathRow> table = {
      {0.0, {0.000, 0.000}, 78.633},  {0.5, {0.311, -0.392}, 82.716},  {1.0, {0.645, -0.764}, 86.860},
      {1.5, {0.985, -1.131}, 91.097}, {2.0, {1.327, -1.496}, 95.424},  {2.5, {1.670, -1.860}, 99.844},
      {3.0, {2.014, -2.224}, 104.363}, {3.5, {2.357, -2.587}, 108.963}, {4.0, {2.701, -2.950}, 113.663},
      {4.5, {3.045, -3.313}, 118.456}, {5.0, {3.390, -3.676}, 123.349},
  };
  const QuadraticSurface s = testing_surfaces::CodataSurface();
  StatusOr<std::vector<PathPoint>> path = RidgeAnalysis(s, testing_surfaces::CodataFactors(), DistsOf(table), true);
  ASSERT_TRUE(path.ok()) << path.status().ToString();
  ExpectSteepestMatches(s, *path, table);
  for (const PathPoint& p : *path) ExpectConstrainedMaximum2d(s, p);
}

TEST(RidgeTest, CodataHoerlRidgeToFourDecimals) {
  // reference/codata_bhh2_table10_17_rising_ridge.txt, "independent Hoerl ridge" (numpy), x and yhat to 4 decimals.
  struct Row {
    double r, x1, x2, yhat;
  };
  const std::vector<Row> rows = {{0.0, 0.0, 0.0, 78.6333},        {0.5, 0.3105, -0.3919, 82.7129},
                                 {1.0, 0.6453, -0.7639, 86.8617},   {1.5, 0.9853, -1.131, 91.0983},
                                 {2.0, 1.3273, -1.4961, 95.4262},   {2.5, 1.6702, -1.8602, 99.8465},
                                 {3.0, 2.0136, -2.2238, 104.3596}};
  std::vector<double> radii;
  for (const Row& r : rows) radii.push_back(r.r);
  const QuadraticSurface s = testing_surfaces::CodataSurface();
  StatusOr<std::vector<PathPoint>> path = RidgeAnalysis(s, testing_surfaces::CodataFactors(), radii, true);
  ASSERT_TRUE(path.ok()) << path.status().ToString();
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_NEAR((*path)[i].coded[0], rows[i].x1, kPrinted4dp) << "R=" << rows[i].r;
    EXPECT_NEAR((*path)[i].coded[1], rows[i].x2, kPrinted4dp) << "R=" << rows[i].r;
    EXPECT_NEAR((*path)[i].predicted, rows[i].yhat, kPrinted4dp) << "R=" << rows[i].r;
  }
}

TEST(RidgeTest, RidgeDescentIsTheConstrainedMinimum) {
  // Exact property of Hoerl's descent ridge on codata: each point minimises the surface on its circle.
  const QuadraticSurface s = testing_surfaces::CodataSurface();
  StatusOr<std::vector<PathPoint>> path =
      RidgeAnalysis(s, testing_surfaces::CodataFactors(), {0.5, 1.0, 2.0, 3.0}, /*ascent=*/false);
  ASSERT_TRUE(path.ok());
  QuadraticSurface negated = s;
  negated.b0 = -s.b0;
  for (double& v : negated.b) v = -v;
  for (auto& row : negated.B) {
    for (double& v : row) v = -v;
  }
  for (PathPoint p : *path) {
    EXPECT_NEAR(Norm(p.coded), p.dist, kIdentity);
    p.predicted = -p.predicted;
    ExpectConstrainedMaximum2d(negated, p);
  }
}

TEST(RidgeTest, HardCaseWithNoLinearPartFollowsTheTopEigenvector) {
  // y = x1^2 - x2^2 (b = 0): on every circle the maximum is at x = (+-r, 0), value r^2; the minimum at (0, +-r).
  StatusOr<QuadraticSurface> s = SurfaceFromCoefficients(BuildTerms(ModelOrder::kQuadratic, 2), {0, 0, 0, 0, 1, -1});
  ASSERT_TRUE(s.ok());
  std::vector<Factor> f = {{"a", "a", "", -1, 1}, {"b", "b", "", -1, 1}};
  StatusOr<std::vector<PathPoint>> up = RidgeAnalysis(*s, f, {0.0, 1.0, 2.0}, true);
  ASSERT_TRUE(up.ok());
  EXPECT_NEAR((*up)[1].predicted, 1.0, kIdentity);
  EXPECT_NEAR((*up)[2].predicted, 4.0, kIdentity);
  EXPECT_NEAR(std::abs((*up)[2].coded[0]), 2.0, kIdentity);
  StatusOr<std::vector<PathPoint>> down = RidgeAnalysis(*s, f, {2.0}, false);
  ASSERT_TRUE(down.ok());
  EXPECT_NEAR((*down)[0].predicted, -4.0, kIdentity);
}

TEST(RidgeTest, ChemReactFirstOrderSteepestAscent) {
  // reference/chemreact_mmac_table7_6_ccd2_blocked.txt, block 1, "Yield ~ FO(x1, x2)": direction of steepest ascent
  // (0.8137334712, 0.5812381937); increment in original units Time 4.068667356, Temp 2.906190969; path
  // dist 0, .5, 1 -> (0, 0) 82.814, (0.407, 0.291) 83.352, (0.814, 0.581) 83.890.
  StatusOr<QuadraticSurface> s = SurfaceFromCoefficients(BuildTerms(ModelOrder::kLinear, 2), {82.81428571, 0.875, 0.625});
  ASSERT_TRUE(s.ok());
  const std::vector<double> d = SteepestDirection(*s, true);
  EXPECT_NEAR(d[0], 0.8137334712, kRsmTenDigits);
  EXPECT_NEAR(d[1], 0.5812381937, kRsmTenDigits);
  const std::vector<Factor> f = testing_surfaces::ChemReactFactors();
  EXPECT_NEAR(f[0].HalfRange() * d[0], 4.068667356, 5 * kRsmTenDigits);
  EXPECT_NEAR(f[1].HalfRange() * d[1], 2.906190969, 5 * kRsmTenDigits);
  const std::vector<double> down = SteepestDirection(*s, false);
  EXPECT_NEAR(down[0], -0.8137334712, kRsmTenDigits);

  const std::vector<RsmPathRow> table = {
      {0.0, {0.000, 0.000}, 82.814}, {0.5, {0.407, 0.291}, 83.352}, {1.0, {0.814, 0.581}, 83.890}};
  StatusOr<std::vector<PathPoint>> path = RidgeAnalysis(*s, f, DistsOf(table), true);
  ASSERT_TRUE(path.ok()) << path.status().ToString();
  ExpectSteepestMatches(*s, *path, table);
  // Natural units as printed: Time 87.035, Temp 176.455 at dist 0.5 (from the rounded coded values).
  EXPECT_NEAR(f[0].ToNatural(Round3((*path)[1].coded[0])), 87.035, kPrinted3dp);
  EXPECT_NEAR(f[1].ToNatural(Round3((*path)[1].coded[1])), 176.455, kPrinted3dp);
}

TEST(RidgeTest, RejectsNegativeRadiusAndWrongFactorCount) {
  const QuadraticSurface s = testing_surfaces::CodataSurface();
  EXPECT_FALSE(RidgeAnalysis(s, testing_surfaces::CodataFactors(), {-1.0}, true).ok());
  EXPECT_FALSE(RidgeAnalysis(s, testing_surfaces::HeliFactors(), {1.0}, true).ok());
}

}  // namespace
}  // namespace fieldtune
