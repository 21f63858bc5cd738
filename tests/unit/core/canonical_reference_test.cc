// Canonical analysis and canonical paths against R rsm 2.10.6 (reference datasets ChemReact, heli, codata).
// Eigenvectors are compared up to sign: R's eigen() (LAPACK dsyevr) follows no sign rule we can reproduce (even a
// reference-LAPACK dsyevr call flips heli's third eigenvector relative to R's print), so each test aligns the sign
// of our eigenvector with R's before comparing, and a canonical path then runs in R's direction.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/quadratic_surface.h"
#include "tests/unit/core/reference_surfaces.h"

namespace fieldtune {
namespace {

using testing_surfaces::kPrinted3dp;
using testing_surfaces::Round3;
using testing_surfaces::RsmPathRow;

// rsm prints stationary points and eigen-decompositions to 10 significant digits, but the coefficients it was fed
// here are printed to 9 decimals; their rounding moves the results by up to ~1e-8.
constexpr double kRsmTenDigits = 1e-7;
// codata's true stationary point sits at 1/0.187 scale: coefficient rounding (5e-9) is amplified ~100x.
constexpr double kRsmFarStationary = 1e-6;
constexpr double kIdentity = 1e-9;

double SignAgainst(const std::vector<double>& ours, const std::vector<double>& theirs) {
  double dot = 0;
  for (size_t i = 0; i < ours.size(); ++i) dot += ours[i] * theirs[i];
  return dot < 0 ? -1.0 : 1.0;
}

void ExpectVectorNear(const std::vector<double>& actual, const std::vector<double>& expected, double tol,
                      const std::string& what) {
  ASSERT_EQ(actual.size(), expected.size()) << what;
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_NEAR(actual[i], expected[i], tol) << what << "[" << i << "]: expected " << expected[i] << ", got "
                                             << actual[i];
  }
}

// Our eigenvector j, sign-aligned to R's column, equals R's column.
void ExpectEigenvectorsUpToSign(const CanonicalAnalysis& can, const std::vector<std::vector<double>>& r_columns,
                                double tol) {
  ASSERT_EQ(can.eigenvectors.size(), r_columns.size());
  for (size_t j = 0; j < r_columns.size(); ++j) {
    std::vector<double> v = can.eigenvectors[j];
    const double s = SignAgainst(v, r_columns[j]);
    for (double& x : v) x *= s;
    ExpectVectorNear(v, r_columns[j], tol, "eigenvector " + std::to_string(j));
  }
}

// Compares our canonical path with rsm's printed table: coordinates to 3 dp, and rsm's yhat (the surface at the
// coordinates rounded to 3 dp, itself rounded to 3 dp), natural units to the printed decimals of each factor.
void ExpectPathMatches(const QuadraticSurface& surface, const std::vector<Factor>& factors,
                       const std::vector<PathPoint>& path, const std::vector<RsmPathRow>& table,
                       const std::vector<std::vector<double>>& natural, const std::vector<int>& natural_decimals) {
  ASSERT_EQ(path.size(), table.size());
  for (size_t r = 0; r < table.size(); ++r) {
    const std::string row = "row dist=" + std::to_string(table[r].dist);
    ExpectVectorNear(path[r].coded, table[r].coded, kPrinted3dp, row + " coded");
    const std::vector<double> rounded = Round3(path[r].coded);
    EXPECT_NEAR(surface.Evaluate(rounded), table[r].yhat, kPrinted3dp) << row << " yhat";
    EXPECT_NEAR(path[r].predicted, surface.Evaluate(path[r].coded), kIdentity) << row;
    for (size_t i = 0; i < factors.size(); ++i) {
      EXPECT_NEAR(path[r].actual[i], factors[i].ToNatural(path[r].coded[i]), kIdentity) << row;
      const double printed_tol = 0.5 * std::pow(10.0, -natural_decimals[i]) + 1e-9;
      EXPECT_NEAR(factors[i].ToNatural(rounded[i]), natural[r][i], printed_tol) << row << " natural " << i;
    }
  }
}

std::vector<double> Dists() {
  std::vector<double> d;
  for (int i = -10; i <= 10; ++i) d.push_back(0.5 * i);
  return d;
}

TEST(CanonicalReferenceTest, ChemReactStationaryPointIsAMaximum) {
  // reference/chemreact_mmac_table7_6_ccd2_blocked.txt, "Yield ~ Block + SO(x1,x2)", rsm canonical output.
  const QuadraticSurface s = testing_surfaces::ChemReactSurface();
  StatusOr<CanonicalAnalysis> can = Canonical(s, testing_surfaces::ChemReactFactors(), 0.0);
  ASSERT_TRUE(can.ok()) << can.status().ToString();
  ExpectVectorNear(can->stationary_coded, {0.3722953975, 0.3343802034}, kRsmTenDigits, "xs coded");
  ExpectVectorNear(can->stationary_actual, {86.86147699, 176.67190102}, 5 * kRsmTenDigits, "xs actual");
  ExpectVectorNear(can->eigenvalues, {-0.923302713, -1.318694893}, kRsmTenDigits, "eigenvalues");
  ExpectEigenvectorsUpToSign(*can, {{-0.1601375264, -0.9870947131}, {-0.9870947131, 0.1601375264}}, kRsmTenDigits);
  EXPECT_EQ(can->nature, "maximum");
  EXPECT_TRUE(can->inside_region);
  // Textbook identity (Myers, Montgomery & Anderson-Cook, eq. 6.9): y_s = b0 + x_s'b / 2.
  const double ys = s.b0 + 0.5 * (s.b[0] * can->stationary_coded[0] + s.b[1] * can->stationary_coded[1]);
  EXPECT_NEAR(can->predicted, ys, kIdentity);
}

TEST(CanonicalReferenceTest, HeliIsASaddle) {
  // reference/heli_bhh2_table12_5_ccd4_blocked.txt, "ave ~ block + SO(x1..x4)", rsm canonical output.
  StatusOr<CanonicalAnalysis> can = Canonical(testing_surfaces::HeliSurface(), testing_surfaces::HeliFactors(), 0.0);
  ASSERT_TRUE(can.ok()) << can.status().ToString();
  ExpectVectorNear(can->stationary_coded, {0.8607107091, -0.3307115249, -0.8394866242, -0.1161465147}, kRsmTenDigits,
                   "xs coded");
  ExpectVectorNear(can->stationary_actual, {12.916426425, 2.434015004, 1.040128344, 1.941926743}, kRsmTenDigits,
                   "xs actual");
  ExpectVectorNear(can->eigenvalues, {3.258222318, -1.198323899, -3.807935270, -4.651963149}, kRsmTenDigits,
                   "eigenvalues");
  ExpectEigenvectorsUpToSign(*can,
                             {{0.5177048300, -0.4504231243, -0.4517231500, 0.5701288572},
                              {0.04099357672, 0.58176201780, 0.37582194607, 0.72015994485},
                              {-0.7608370853, -0.5056033844, 0.1219894104, 0.3880859841},
                              {-0.38913772018, 0.45059647290, -0.79988914503, 0.07557783409}},
                             kRsmTenDigits);
  EXPECT_EQ(can->nature, "saddle");
  EXPECT_TRUE(can->inside_region);
}

TEST(CanonicalReferenceTest, HeliCanonicalPathAlongTheLargestEigenvalue) {
  // reference/heli_bhh2_table12_5_ccd4_blocked.txt: canonical.path(heli.rsm, dist = seq(-5, 5, .5)) — the default
  // direction (descent = FALSE) is the first eigenvector, eigenvalue 3.258.
  const QuadraticSurface s = testing_surfaces::HeliSurface();
  const std::vector<Factor> f = testing_surfaces::HeliFactors();
  StatusOr<CanonicalAnalysis> can = Canonical(s, f, 0.1);
  ASSERT_TRUE(can.ok());
  const double sign = SignAgainst(can->eigenvectors[0], {0.5177048300, -0.4504231243, -0.4517231500, 0.5701288572});
  std::vector<double> dists = Dists();
  for (double& d : dists) d *= sign;
  StatusOr<std::vector<PathPoint>> path = CanonicalPath(s, f, dists, /*ascent=*/true, 0.1);
  ASSERT_TRUE(path.ok()) << path.status().ToString();
  const std::vector<RsmPathRow> table = {
      {-5.0, {-1.728, 1.921, 1.419, -2.967}, 453.627}, {-4.5, {-1.469, 1.696, 1.193, -2.682}, 438.150},
      {-4.0, {-1.210, 1.471, 0.967, -2.397}, 424.302}, {-3.5, {-0.951, 1.246, 0.742, -2.112}, 412.094},
      {-3.0, {-0.692, 1.021, 0.516, -1.827}, 401.504}, {-2.5, {-0.434, 0.795, 0.290, -1.541}, 392.534},
      {-2.0, {-0.175, 0.570, 0.064, -1.256}, 385.203}, {-1.5, {0.084, 0.345, -0.162, -0.971}, 379.502},
      {-1.0, {0.343, 0.120, -0.388, -0.686}, 375.429}, {-0.5, {0.602, -0.105, -0.614, -0.401}, 372.986},
      {0.0, {0.861, -0.331, -0.839, -0.116}, 372.172},  {0.5, {1.120, -0.556, -1.065, 0.169}, 372.987},
      {1.0, {1.378, -0.781, -1.291, 0.454}, 375.428},   {1.5, {1.637, -1.006, -1.517, 0.739}, 379.499},
      {2.0, {1.896, -1.232, -1.743, 1.024}, 385.206},   {2.5, {2.155, -1.457, -1.969, 1.309}, 392.538},
      {3.0, {2.414, -1.682, -2.195, 1.594}, 401.498},   {3.5, {2.673, -1.907, -2.421, 1.879}, 412.088},
      {4.0, {2.932, -2.132, -2.646, 2.164}, 424.295},   {4.5, {3.190, -2.358, -2.872, 2.449}, 438.140},
      {5.0, {3.449, -2.583, -3.098, 2.734}, 453.615},
  };
  // Natural units as printed (A, R, W, L): a few rows, the rest follow from the coded check and the coding.
  const std::vector<std::vector<double>> natural = {
      {11.3632, 3.01946, 1.60475, 0.5165}, {11.5186, 2.96096, 1.54825, 0.6590}, {11.6740, 2.90246, 1.49175, 0.8015},
      {11.8294, 2.84396, 1.43550, 0.9440}, {11.9848, 2.78546, 1.37900, 1.0865}, {12.1396, 2.72670, 1.32250, 1.2295},
      {12.2950, 2.66820, 1.26600, 1.3720}, {12.4504, 2.60970, 1.20950, 1.5145}, {12.6058, 2.55120, 1.15300, 1.6570},
      {12.7612, 2.49270, 1.09650, 1.7995}, {12.9166, 2.43394, 1.04025, 1.9420}, {13.0720, 2.37544, 0.98375, 2.0845},
      {13.2268, 2.31694, 0.92725, 2.2270}, {13.3822, 2.25844, 0.87075, 2.3695}, {13.5376, 2.19968, 0.81425, 2.5120},
      {13.6930, 2.14118, 0.75775, 2.6545}, {13.8484, 2.08268, 0.70125, 2.7970}, {14.0038, 2.02418, 0.64475, 2.9395},
      {14.1592, 1.96568, 0.58850, 3.0820}, {14.3140, 1.90692, 0.53200, 3.2245}, {14.4694, 1.84842, 0.47550, 3.3670},
  };
  ExpectPathMatches(s, f, *path, table, natural, {4, 5, 5, 4});
}

TEST(CanonicalReferenceTest, CodataThresholdAltersTheStationaryPoint) {
  // reference/codata_bhh2_table10_17_rising_ridge.txt: canonical(CO.rsm) with rsm's default threshold (0.1 of the
  // largest |eigenvalue|): "Near-stationary-ridge situation detected -- stationary point altered".
  StatusOr<CanonicalAnalysis> can =
      Canonical(testing_surfaces::CodataSurface(), testing_surfaces::CodataFactors(), 0.1);
  ASSERT_TRUE(can.ok()) << can.status().ToString();
  ExpectVectorNear(can->stationary_coded, {-0.06302657620, -0.05997463316}, kRsmTenDigits, "xs coded");
  ExpectVectorNear(can->eigenvalues, {0.0, -8.886832768}, kRsmTenDigits, "eigenvalues");
  ExpectEigenvectorsUpToSign(*can, {{0.6893496683, -0.7244287645}, {-0.7244287645, -0.6893496683}}, kRsmTenDigits);
  EXPECT_EQ(can->nature, "stationary_ridge");
  EXPECT_TRUE(can->inside_region);
}

TEST(CanonicalReferenceTest, CodataTrueStationaryPointIsFarOutside) {
  // reference/codata_bhh2_table10_17_rising_ridge.txt: canonical(CO.rsm, threshold = 0) and the summary's
  // "Stationary point in original units: Ethanol -1.281386504, A.F.ratio 30.441493158".
  StatusOr<CanonicalAnalysis> can =
      Canonical(testing_surfaces::CodataSurface(), testing_surfaces::CodataFactors(), 0.0);
  ASSERT_TRUE(can.ok()) << can.status().ToString();
  ExpectVectorNear(can->stationary_coded, {-14.81386504, 15.44149316}, kRsmFarStationary, "xs coded");
  ExpectVectorNear(can->stationary_actual, {-1.281386504, 30.441493158}, kRsmFarStationary, "xs actual");
  ExpectVectorNear(can->eigenvalues, {0.1868327677, -8.8868327677}, kRsmTenDigits, "eigenvalues");
  EXPECT_EQ(can->nature, "saddle");
  EXPECT_FALSE(can->inside_region);
}

TEST(CanonicalReferenceTest, CodataCanonicalPathsWithAndWithoutThreshold) {
  // reference/codata_bhh2_table10_17_rising_ridge.txt: canonical.path(CO.rsm) (default threshold, altered
  // stationary point) and canonical.path(CO.rsm, threshold = 0); both along the first eigenvector.
  const QuadraticSurface s = testing_surfaces::CodataSurface();
  const std::vector<Factor> f = testing_surfaces::CodataFactors();
  StatusOr<CanonicalAnalysis> can = Canonical(s, f, 0.1);
  ASSERT_TRUE(can.ok());
  const double sign = SignAgainst(can->eigenvectors[0], {0.6893496683, -0.7244287645});
  std::vector<double> dists = Dists();
  for (double& d : dists) d *= sign;

  const std::vector<RsmPathRow> altered = {
      {-5.0, {-3.510, 3.562}, 43.392},  {-4.5, {-3.165, 3.200}, 46.503},  {-4.0, {-2.820, 2.838}, 49.708},
      {-3.5, {-2.476, 2.476}, 53.001},  {-3.0, {-2.131, 2.113}, 56.397},  {-2.5, {-1.786, 1.751}, 59.881},
      {-2.0, {-1.442, 1.389}, 63.454},  {-1.5, {-1.097, 1.027}, 67.126},  {-1.0, {-0.752, 0.664}, 70.896},
      {-0.5, {-0.408, 0.302}, 74.749},  {0.0, {-0.063, -0.060}, 78.701},  {0.5, {0.282, -0.422}, 82.746},
      {1.0, {0.626, -0.784}, 86.879},   {1.5, {0.971, -1.147}, 91.117},   {2.0, {1.316, -1.509}, 95.443},
      {2.5, {1.660, -1.871}, 99.855},   {3.0, {2.005, -2.233}, 104.368},  {3.5, {2.350, -2.595}, 108.973},
      {4.0, {2.694, -2.958}, 113.673},  {4.5, {3.039, -3.320}, 118.465},  {5.0, {3.384, -3.682}, 123.351},
  };
  const std::vector<std::vector<double>> altered_natural = {
      {-0.1510, 18.562}, {-0.1165, 18.200}, {-0.0820, 17.838}, {-0.0476, 17.476}, {-0.0131, 17.113},
      {0.0214, 16.751},  {0.0558, 16.389},  {0.0903, 16.027},  {0.1248, 15.664},  {0.1592, 15.302},
      {0.1937, 14.940},  {0.2282, 14.578},  {0.2626, 14.216},  {0.2971, 13.853},  {0.3316, 13.491},
      {0.3660, 13.129},  {0.4005, 12.767},  {0.4350, 12.405},  {0.4694, 12.042},  {0.5039, 11.680},
      {0.5384, 11.318},
  };
  StatusOr<std::vector<PathPoint>> path = CanonicalPath(s, f, dists, true, 0.1);
  ASSERT_TRUE(path.ok()) << path.status().ToString();
  ExpectPathMatches(s, f, *path, altered, altered_natural, {4, 3});

  const std::vector<RsmPathRow> true_point = {
      {-5.0, {-18.261, 19.064}, -2.175}, {-4.5, {-17.916, 18.701}, -3.064}, {-4.0, {-17.571, 18.339}, -3.858},
      {-3.5, {-17.227, 17.977}, -4.558}, {-3.0, {-16.882, 17.615}, -5.165}, {-2.5, {-16.537, 17.253}, -5.679},
      {-2.0, {-16.193, 16.890}, -6.100}, {-1.5, {-15.848, 16.528}, -6.427}, {-1.0, {-15.503, 16.166}, -6.660},
      {-0.5, {-15.159, 15.804}, -6.800}, {0.0, {-14.814, 15.441}, -6.847},  {0.5, {-14.469, 15.079}, -6.800},
      {1.0, {-14.125, 14.717}, -6.660},  {1.5, {-13.780, 14.355}, -6.427},  {2.0, {-13.435, 13.993}, -6.100},
      {2.5, {-13.090, 13.630}, -5.679},  {3.0, {-12.746, 13.268}, -5.165},  {3.5, {-12.401, 12.906}, -4.558},
      {4.0, {-12.056, 12.544}, -3.857},  {4.5, {-11.712, 12.182}, -3.064},  {5.0, {-11.367, 11.819}, -2.175},
  };
  const std::vector<std::vector<double>> true_natural = {
      {-1.6261, 34.064}, {-1.5916, 33.701}, {-1.5571, 33.339}, {-1.5227, 32.977}, {-1.4882, 32.615},
      {-1.4537, 32.253}, {-1.4193, 31.890}, {-1.3848, 31.528}, {-1.3503, 31.166}, {-1.3159, 30.804},
      {-1.2814, 30.441}, {-1.2469, 30.079}, {-1.2125, 29.717}, {-1.1780, 29.355}, {-1.1435, 28.993},
      {-1.1090, 28.630}, {-1.0746, 28.268}, {-1.0401, 27.906}, {-1.0056, 27.544}, {-0.9712, 27.182},
      {-0.9367, 26.819},
  };
  StatusOr<std::vector<PathPoint>> path0 = CanonicalPath(s, f, dists, true, 0.0);
  ASSERT_TRUE(path0.ok()) << path0.status().ToString();
  ExpectPathMatches(s, f, *path0, true_point, true_natural, {4, 3});
}

TEST(CanonicalReferenceTest, ChemReactTwoFactorInteractionSaddle) {
  // reference/chemreact_mmac_table7_6_ccd2_blocked.txt, first block only, "Yield ~ FO(x1,x2) + TWI(x1,x2)":
  // stationary point (-5, -7), in original units Time 60, Temp 140; eigenvalues 0.0625, -0.0625.
  StatusOr<QuadraticSurface> s =
      SurfaceFromCoefficients(BuildTerms(ModelOrder::kTwoFactorInteraction, 2), {82.81428571, 0.875, 0.625, 0.125});
  ASSERT_TRUE(s.ok());
  StatusOr<CanonicalAnalysis> can = Canonical(*s, testing_surfaces::ChemReactFactors(), 0.0);
  ASSERT_TRUE(can.ok()) << can.status().ToString();
  ExpectVectorNear(can->stationary_coded, {-5, -7}, kIdentity, "xs coded");
  ExpectVectorNear(can->stationary_actual, {60, 140}, kIdentity, "xs actual");
  ExpectVectorNear(can->eigenvalues, {0.0625, -0.0625}, kIdentity, "eigenvalues");
  ExpectEigenvectorsUpToSign(*can, {{0.7071067812, 0.7071067812}, {-0.7071067812, 0.7071067812}}, kRsmTenDigits);
  EXPECT_EQ(can->nature, "saddle");
  EXPECT_FALSE(can->inside_region);
}

}  // namespace
}  // namespace fieldtune
