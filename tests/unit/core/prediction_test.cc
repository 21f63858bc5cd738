// Tests for Predict (core/prediction.cc): prediction variance identities of the 3-factor BBD, R rsm's varfcn table,
// CI/PI widths from the textbook t quantile, and the seed paper's reported optimum under its two codings.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/fitted_model.h"
#include "tests/unit/core/seed_bbd_fixture.h"

namespace fieldtune {
namespace {

using testing::SeedModel;

// Exact identities (rational numbers) up to floating-point noise of a 10x10 inverse.
constexpr double kExactTolerance = 1e-12;
// rsm's varfcn table prints 9 decimals.
constexpr double kVarfcnTableTolerance = 5e-9;
// t(0.975, 7) = 2.364624 from textbook tables (6 decimals).
constexpr double kTQuantile975Df7 = 2.364624;
constexpr double kTTableTolerance = 5e-7;
// The paper's predictions are quoted to 2 decimals.
constexpr double kTwoDecimals = 0.005;

// Source: the reference file design_evaluation_power_bbd_varfcn.txt, SOURCE 3 (3-factor BBD, 5 centre points, full
// quadratic): v(x) = x'(X'X)^-1 x.
TEST(PredictionTest, BbdLeverageIdentities) {
  const FittedModel model = SeedModel();
  struct Case {
    std::vector<double> x;
    double v;
  };
  for (const Case& c : {Case{{0, 0, 0}, 0.2}, Case{{1, 0, 0}, 0.3625}, Case{{1, 1, 0}, 0.75}, Case{{1, 1, 1}, 1.3625},
                        Case{{1, -1, -1}, 1.3625}}) {
    const Prediction p = Predict(model, c.x);
    std::printf("v(%g,%g,%g): expected %.10f actual %.10f\n", c.x[0], c.x[1], c.x[2], c.v, p.leverage);
    EXPECT_NEAR(p.leverage, c.v, kExactTolerance);
    EXPECT_NEAR(p.se_mean, std::sqrt(model.sigma2 * c.v), kExactTolerance);
  }
  // Design leverages: 0.75 at the 12 edge points (the largest), 0.2 at the centre.
  EXPECT_NEAR(model.max_design_leverage, 0.75, kExactTolerance);
}

// Source: R rsm 2.10.6 varfcn(bbd(3, n0 = 5), ~SO(x1, x2, x3), dist = seq(0, 1.5, .25)): N * v(x) along directions
// (1,0,0), (1,1,0)/sqrt2 and (1,1,1)/sqrt3 (reference file SOURCE 2).
TEST(PredictionTest, ScaledPredictionVarianceMatchesRsmVarfcn) {
  const FittedModel model = SeedModel();
  struct Case {
    int dir;
    double dist;
    double vf;
  };
  const double s2 = std::sqrt(2.0), s3 = std::sqrt(3.0);
  for (const Case& c :
       {Case{1, 0.0, 3.400000000}, Case{1, 0.5, 3.333593750}, Case{1, 1.0, 6.162500000}, Case{1, 1.5, 20.971093750},
        Case{2, 0.5, 3.267187500}, Case{2, 1.0, 5.100000000}, Case{2, 1.5, 15.592187500}, Case{3, 0.5, 3.245052083},
        Case{3, 1.0, 4.745833333}, Case{3, 1.25, 7.806331380}}) {
    std::vector<double> x = {c.dist, 0, 0};
    if (c.dir == 2) x = {c.dist / s2, c.dist / s2, 0};
    if (c.dir == 3) x = {c.dist / s3, c.dist / s3, c.dist / s3};
    const double vf = model.n * Predict(model, x).leverage;
    std::printf("dir %d dist %.2f: expected N*v %.9f actual %.9f\n", c.dir, c.dist, c.vf, vf);
    EXPECT_NEAR(vf, c.vf, kVarfcnTableTolerance);
  }
}

// CI = mean -/+ t * sqrt(sigma2 v), PI for the mean of m runs = mean -/+ t * sqrt(sigma2 (1/m + v)), t = t(0.975, 7).
TEST(PredictionTest, IntervalsUseStudentTOnResidualDf) {
  const FittedModel model = SeedModel();
  const double sigma2 = 357.55 / 7.0;
  // Centre: mean = intercept 40.80, v = 0.2.
  const Prediction centre = Predict(model, {0, 0, 0});
  EXPECT_NEAR(centre.mean, 40.80, kExactTolerance);
  const double ci_half = (centre.ci_high - centre.ci_low) / 2.0;
  const double t_ci = ci_half / std::sqrt(sigma2 * 0.2);
  std::printf("t from CI: expected %.6f actual %.9f\n", kTQuantile975Df7, t_ci);
  EXPECT_NEAR(t_ci, kTQuantile975Df7, kTTableTolerance);
  EXPECT_NEAR(centre.mean - centre.ci_low, ci_half, kExactTolerance);
  // One new run: se_pred = sqrt(sigma2 * 1.2).
  EXPECT_NEAR(centre.se_pred, std::sqrt(sigma2 * 1.2), kExactTolerance);
  const double t_pi = (centre.pi_high - centre.pi_low) / 2.0 / std::sqrt(sigma2 * 1.2);
  EXPECT_NEAR(t_pi, kTQuantile975Df7, kTTableTolerance);
  // Mean of m = 3 confirmation runs at the unvisited corner (1, -1, -1): v = 1.3625, mean = 88.725 (sum of the
  // coefficients with signs: 40.80 + 6.625 + 3.125 + 6.25 - 9.25 - 6.00 - 13.50 + 7.975 + 6.475 + 7.225).
  const Prediction corner = Predict(model, {1, -1, -1}, 3);
  EXPECT_NEAR(corner.mean, 88.725, 1e-10);
  EXPECT_EQ(corner.m, 3);
  EXPECT_NEAR(corner.se_pred, std::sqrt(sigma2 * (1.0 / 3.0 + 1.3625)), kExactTolerance);
  const double t_pi3 = (corner.pi_high - corner.mean) / corner.se_pred;
  std::printf("corner PI(m=3): [%.3f, %.3f], t expected %.6f actual %.9f\n", corner.pi_low, corner.pi_high,
              kTQuantile975Df7, t_pi3);
  EXPECT_NEAR(t_pi3, kTQuantile975Df7, kTTableTolerance);
}

TEST(PredictionTest, IntervalsAreNanWithoutResidualDf) {
  FittedModel model = SeedModel();
  model.df_residual = 0;
  const Prediction p = Predict(model, {0, 0, 0});
  EXPECT_NEAR(p.mean, 40.80, kExactTolerance);
  EXPECT_TRUE(std::isnan(p.ci_low) && std::isnan(p.pi_high));
}

// Seed README: the paper's reported optimum (lM 40.038 mm, theta 152.994 deg, omega 3.379 rad/s) predicts 75.08 %
// under the design's own coding (omega centre 3.005, half-range 0.385) and the printed 75.43 % only when omega is coded
// about 3.00 with the same half-range. B = (theta - 155) / 15, C = (lM - 49) / 9 in both.
TEST(PredictionTest, PaperOptimumUnderBothOmegaCodings) {
  const FittedModel design_coding = SeedModel();
  const std::vector<double> natural = {3.379, 152.994, 40.038};
  const double own = Predict(design_coding, ToCoded(design_coding.factors, natural)).mean;

  FittedModel paper_coding = SeedModel();
  paper_coding.factors[0].low = 3.00 - 0.385;
  paper_coding.factors[0].high = 3.00 + 0.385;
  const double printed = Predict(paper_coding, ToCoded(paper_coding.factors, natural)).mean;

  std::printf(
      "paper optimum: design coding expected 75.08 actual %.4f; centre-3.00 coding expected 75.43 actual %.4f\n", own,
      printed);
  EXPECT_NEAR(design_coding.factors[0].Mid(), 3.005, 1e-12);
  EXPECT_NEAR(own, 75.08, kTwoDecimals);
  EXPECT_NEAR(printed, 75.43, kTwoDecimals);
}

}  // namespace
}  // namespace fieldtune
