// Tests for core/optimize: the seed model's own maximum at the unvisited BBD corner, Design-Expert's capped
// desirability beside it, analytic constrained optima on a sphere and under linear constraints, importance weighting,
// target goals, and bitwise determinism.
#include "core/optimize.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/analysis.h"
#include "tests/unit/core/analysis_test_util.h"
#include "tests/unit/core/seed_bbd_fixture.h"

namespace fieldtune {
namespace {

using testing::ModelFromDesign;
using testing::SeedModel;
using testing::SeedSuccess;

// The seed README quotes the optimum to 1 decimal (88.7 %) and its settings to the factor limits.
constexpr double kOneDecimal = 0.05;
// Optimisers must land on analytic optima (corners, tangent points) to this accuracy in coded units.
constexpr double kLocationTolerance = 1e-6;
// ... and reach the analytic optimal value to this accuracy.
constexpr double kValueTolerance = 1e-8;
// Exact identities (leverage of the BBD corner 1.3625 = 109/80).
constexpr double kExactTolerance = 1e-12;

ResponseGoal SeedResponse(Goal goal) {
  ResponseGoal r;
  r.name = "success";
  r.model = SeedModel();
  r.desirability.goal = goal;
  const std::vector<double> y = SeedSuccess();
  r.observed_min = *std::min_element(y.begin(), y.end());  // 30 (run 3)
  r.observed_max = *std::max_element(y.begin(), y.end());  // 74 (run 9)
  return r;
}

// A rotatable CCD for k = 2 (4 factorial, 4 axial at alpha = sqrt 2, 5 centre points), natural A in [10, 20], B in [0,
// 2].
FittedModel QuadraticOnCcd(std::vector<double> beta) {
  const double a = std::sqrt(2.0);
  const std::vector<std::vector<double>> ccd = {{-1, -1}, {1, -1}, {-1, 1}, {1, 1}, {-a, 0}, {a, 0}, {0, -a},
                                                {0, a},   {0, 0},  {0, 0},  {0, 0}, {0, 0},  {0, 0}};
  return ModelFromDesign({{"a", "a", "", 10, 20}, {"b", "b", "", 0, 2}}, ccd, BuildTerms(ModelOrder::kQuadratic, 2),
                         std::move(beta), 1.0, 7);
}

ResponseGoal Named(std::string name, FittedModel model, Goal goal, double lo, double hi) {
  ResponseGoal r;
  r.name = std::move(name);
  r.model = std::move(model);
  r.desirability.goal = goal;
  r.desirability.lower = lo;
  r.desirability.upper = hi;
  return r;
}

void PrintSolution(const char* what, const Solution& s) {
  std::printf("%s: coded (", what);
  for (double c : s.coded) std::printf(" %.6f", c);
  std::printf(" ) actual (");
  for (double c : s.actual) std::printf(" %.4f", c);
  std::printf(" ) y=%.4f D=%.4f lev=%.4f flags b%d h%d c%d cap%d\n", s.responses[0].prediction.mean, s.desirability,
              s.leverage, s.flags.on_boundary, s.flags.outside_design_hull, s.flags.unvisited_corner,
              s.flags.desirability_capped);
}

// Seed README: the fitted model's true maximum inside the design box is 88.7 % at omega 3.39, theta 140, lM 40
// (coded A = +1, B = -1, C = -1), a cube corner the BBD never ran: leverage 1.3625 > the largest design leverage 0.75.
TEST(OptimizeTest, SeedModelMaximumIsTheUnvisitedCorner) {
  StatusOr<OptimizationResult> r = Optimize({SeedResponse(Goal::kMaximize)}, OptimizeOptions{});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->model_optima.size(), 1u);
  const ModelOptimum& best = r->model_optima[0];
  PrintSolution("seed model maximum", best.solution);
  EXPECT_EQ(best.response, "success");
  EXPECT_EQ(best.goal, Goal::kMaximize);
  const Prediction& p = best.solution.responses[0].prediction;
  std::printf("expected 88.7 actual %.1f (%.4f)\n", p.mean, p.mean);
  EXPECT_NEAR(p.mean, 88.7, kOneDecimal);
  EXPECT_NEAR(best.solution.coded[0], 1.0, kLocationTolerance);
  EXPECT_NEAR(best.solution.coded[1], -1.0, kLocationTolerance);
  EXPECT_NEAR(best.solution.coded[2], -1.0, kLocationTolerance);
  EXPECT_NEAR(best.solution.actual[0], 3.39, kLocationTolerance);
  EXPECT_NEAR(best.solution.actual[1], 140.0, kLocationTolerance);
  EXPECT_NEAR(best.solution.actual[2], 40.0, kLocationTolerance);
  EXPECT_NEAR(p.leverage, 1.3625, kLocationTolerance);
  EXPECT_TRUE(best.solution.flags.on_boundary);
  EXPECT_TRUE(best.solution.flags.outside_design_hull);
  EXPECT_TRUE(best.solution.flags.unvisited_corner);
  // SE, CI and PI ride along: se = sqrt(51.08 * 1.3625).
  EXPECT_NEAR(p.se_mean, std::sqrt(357.55 / 7.0 * 1.3625), 1e-6);
  EXPECT_LT(p.ci_low, p.mean);
  EXPECT_GT(p.pi_high, p.ci_high);
}

// Seed README: with Design-Expert's default limits (lower = 30, the smallest observation; upper = 74, the best) every
// point predicting above 74 scores d = 1, so the desirability answer is capped; the model's own 88.7 stands beside it.
TEST(OptimizeTest, DefaultDesirabilityLimitsAreFlaggedCapped) {
  StatusOr<OptimizationResult> r = Optimize({SeedResponse(Goal::kMaximize)}, OptimizeOptions{});
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(*r->goals[0].lower, 30.0);
  EXPECT_EQ(*r->goals[0].upper, 74.0);
  EXPECT_TRUE(r->capped);
  EXPECT_EQ(r->capped_responses, std::vector<std::string>{"success"});
  ASSERT_FALSE(r->solutions.empty());
  const Solution& top = r->solutions.front();
  PrintSolution("capped desirability", top);
  EXPECT_EQ(top.desirability, 1.0);
  EXPECT_GE(top.responses[0].prediction.mean, 74.0);
  EXPECT_TRUE(top.flags.desirability_capped);
  EXPECT_NEAR(r->model_optima[0].solution.responses[0].prediction.mean, 88.7, kOneDecimal);
  EXPECT_TRUE(r->model_optima[0].solution.flags.desirability_capped);

  // With the upper limit at 100 % nothing caps it, and the desirability optimum is the model's own corner:
  // D = (88.725 - 30) / (100 - 30) = 0.8389285714.
  ResponseGoal honest = SeedResponse(Goal::kMaximize);
  honest.desirability.upper = 100.0;
  r = Optimize({honest}, OptimizeOptions{});
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->capped);
  EXPECT_FALSE(r->solutions.front().flags.desirability_capped);
  PrintSolution("uncapped desirability", r->solutions.front());
  EXPECT_NEAR(r->solutions.front().desirability, 0.8389285714, 1e-9);
  EXPECT_NEAR(r->solutions.front().coded[0], 1.0, kLocationTolerance);
}

// y = -(x1 - 2)^2 - (x2 - 2)^2 = -8 + 4 x1 + 4 x2 - x1^2 - x2^2 on the sphere |x| <= sqrt 2 (the rotatable CCD's
// alpha): the maximum is where the ray to (2, 2) leaves the sphere, x = (1, 1), y = -2.
TEST(OptimizeTest, SphereRegionAnalyticMaximum) {
  OptimizeOptions options;
  options.region.shape = RegionShape::kSphere;
  options.region.radius = std::sqrt(2.0);
  const ResponseGoal r = Named("y", QuadraticOnCcd({-8, 4, 4, 0, -1, -1}), Goal::kMaximize, -20, 0);
  StatusOr<OptimizationResult> res = Optimize({r}, options);
  ASSERT_TRUE(res.ok()) << res.status().ToString();
  const Solution& s = res->model_optima[0].solution;
  PrintSolution("sphere maximum", s);
  EXPECT_NEAR(s.coded[0], 1.0, kLocationTolerance);
  EXPECT_NEAR(s.coded[1], 1.0, kLocationTolerance);
  EXPECT_NEAR(s.responses[0].prediction.mean, -2.0, kValueTolerance);
  EXPECT_TRUE(s.flags.on_boundary);
  EXPECT_FALSE(s.flags.unvisited_corner);  // a sphere has no corners; (1, 1) is a factorial point of the CCD
  EXPECT_FALSE(s.flags.outside_design_hull);
  EXPECT_LE(std::hypot(s.coded[0], s.coded[1]), std::sqrt(2.0) + 1e-9);
}

// The same surface on the cube with the natural constraint 0.2 a + 2 b <= 6 (coded cA + 2 cB <= 1): the projection of
// (2, 2) onto cA + 2 cB = 1 is (1, 0) (KKT: gradient (2, 4) = 2 * (1, 2)), y = -(1)^2 - (2)^2 = -5.
TEST(OptimizeTest, LinearConstraintAnalyticMaximum) {
  OptimizeOptions options;
  options.region.constraints.push_back({{0.2, 2.0}, 6.0});
  const ResponseGoal r = Named("y", QuadraticOnCcd({-8, 4, 4, 0, -1, -1}), Goal::kMaximize, -20, 0);
  StatusOr<OptimizationResult> res = Optimize({r}, options);
  ASSERT_TRUE(res.ok()) << res.status().ToString();
  const Solution& s = res->model_optima[0].solution;
  PrintSolution("constrained maximum", s);
  EXPECT_NEAR(s.coded[0], 1.0, kLocationTolerance);
  EXPECT_NEAR(s.coded[1], 0.0, kLocationTolerance);
  EXPECT_NEAR(s.actual[0], 20.0, 1e-5);
  EXPECT_NEAR(s.actual[1], 1.0, 1e-5);
  EXPECT_NEAR(s.responses[0].prediction.mean, -5.0, kValueTolerance);
  EXPECT_TRUE(s.flags.on_boundary);
  // Every desirability solution respects the constraint too.
  for (const Solution& d : res->solutions) EXPECT_LE(d.coded[0] + 2 * d.coded[1], 1.0 + 1e-7);
}

// Minimising y = (x1 - 0.3)^2 + (x2 + 0.2)^2 = 0.13 - 0.6 x1 + 0.4 x2 + x1^2 + x2^2: interior minimum (0.3, -0.2), y =
// 0.
TEST(OptimizeTest, InteriorMinimum) {
  const ResponseGoal r = Named("y", QuadraticOnCcd({0.13, -0.6, 0.4, 0, 1, 1}), Goal::kMinimize, 0, 5);
  StatusOr<OptimizationResult> res = Optimize({r}, OptimizeOptions{});
  ASSERT_TRUE(res.ok()) << res.status().ToString();
  const Solution& s = res->model_optima[0].solution;
  PrintSolution("interior minimum", s);
  EXPECT_EQ(res->model_optima[0].goal, Goal::kMinimize);
  EXPECT_NEAR(s.coded[0], 0.3, kLocationTolerance);
  EXPECT_NEAR(s.coded[1], -0.2, kLocationTolerance);
  EXPECT_NEAR(s.responses[0].prediction.mean, 0.0, kValueTolerance);
  EXPECT_FALSE(s.flags.on_boundary);
  EXPECT_FALSE(s.flags.outside_design_hull);
  EXPECT_FALSE(res->capped);  // the model's minimum 0 is not below the lower limit 0
}

// Two responses of the same linear model y = A, one maximised and one minimised over [-1, 1] (weight 1): with
// t = (A + 1) / 2, D = (t^r1 (1 - t)^r2)^(1/(r1 + r2)). Equal importances: t = 1/2, A = 0, D = 1/2. Importances (1, 3):
// maximise t (1 - t)^3 -> 1 - 4t = 0, t = 1/4, A = -1/2, D = (0.25 * 0.75^3)^(1/4) = 0.10546875^(1/4) = 0.5698768
// (check: 0.5698768^2 = 0.3247595 = sqrt 0.10546875).
TEST(OptimizeTest, ImportanceWeightsTheGeometricMean) {
  const FittedModel linear =
      ModelFromDesign({{"a", "a", "", -1, 1}, {"b", "b", "", -1, 1}}, {{-1, -1}, {1, -1}, {-1, 1}, {1, 1}, {0, 0}},
                      BuildTerms(ModelOrder::kLinear, 2), {0, 1, 0}, 1.0, 2);
  ResponseGoal up = Named("up", linear, Goal::kMaximize, -1, 1);
  ResponseGoal down = Named("down", linear, Goal::kMinimize, -1, 1);
  StatusOr<OptimizationResult> res = Optimize({up, down}, OptimizeOptions{});
  ASSERT_TRUE(res.ok()) << res.status().ToString();
  PrintSolution("equal importance", res->solutions.front());
  EXPECT_NEAR(res->solutions.front().coded[0], 0.0, kLocationTolerance);
  EXPECT_NEAR(res->solutions.front().desirability, 0.5, kValueTolerance);

  up.desirability.importance = 1;
  down.desirability.importance = 3;
  res = Optimize({up, down}, OptimizeOptions{});
  ASSERT_TRUE(res.ok());
  const Solution& s = res->solutions.front();
  PrintSolution("importance 1:3", s);
  std::printf("expected A -0.5 D %.7f actual A %.7f D %.7f\n", 0.5698768, s.coded[0], s.desirability);
  EXPECT_NEAR(s.coded[0], -0.5, kLocationTolerance);
  EXPECT_NEAR(s.desirability, std::pow(0.10546875, 0.25), kValueTolerance);
  EXPECT_NEAR(s.desirability, 0.5698768, 1e-7);
  EXPECT_NEAR(s.responses[0].desirability, 0.25, kLocationTolerance);
  EXPECT_NEAR(s.responses[1].desirability, 0.75, kLocationTolerance);
}

// A target inside the seed model's range is reached exactly (d = 1 needs y = T), from starts whose d is 0.
TEST(OptimizeTest, TargetGoalIsHit) {
  ResponseGoal r = SeedResponse(Goal::kTarget);
  r.desirability.target = 60.0;
  StatusOr<OptimizationResult> res = Optimize({r}, OptimizeOptions{});
  ASSERT_TRUE(res.ok()) << res.status().ToString();
  EXPECT_TRUE(res->model_optima.empty());  // only maximize/minimize goals have a model optimum
  const Solution& s = res->solutions.front();
  PrintSolution("target 60", s);
  EXPECT_NEAR(s.responses[0].prediction.mean, 60.0, 1e-4);
  EXPECT_NEAR(s.desirability, 1.0, 1e-5);
  EXPECT_FALSE(res->capped);
}

// Textbook optimum 1 — ChemReact (Myers, Montgomery & Anderson-Cook, RSM 3rd ed., Table 7.6; R rsm 2.10.6 and the
// Design-Expert-convention coefficients of the reference file chemreact_mmac_table7_6_ccd2_blocked.txt): Block + SO
// model, block effects averaged out; coded A = (Time - 85) / 5, B = (Temp - 175) / 5. The stationary point is a maximum
// inside the cube: x = (0.3722954, 0.3343802), Time 86.861477, Temp 176.671901 (rsm: 86.86147699, 176.67190102).
TEST(OptimizeTest, TextbookChemReactMaximumIsTheStationaryPoint) {
  const double a = 1.414;  // the axial points 77.93 / 92.07 of the data
  const std::vector<std::vector<double>> ccd = {{-1, -1}, {-1, 1}, {1, -1}, {1, 1}, {0, 0},  {0, 0}, {0, 0},
                                                {0, 0},   {0, 0},  {0, 0},  {a, 0}, {-a, 0}, {0, a}, {0, -a}};
  ResponseGoal r;
  r.name = "yield";
  r.model = ModelFromDesign({{"time", "", "min", 80, 90}, {"temp", "", "degC", 170, 180}}, ccd,
                            BuildTerms(ModelOrder::kQuadratic, 2),
                            {81.866662, 0.932541, 0.577712, 0.125000, -1.308555, -0.933442}, 0.026629, 7);
  r.desirability.goal = Goal::kMaximize;
  r.observed_min = 75.6;  // the data's range
  r.observed_max = 84.3;
  StatusOr<OptimizationResult> res = Optimize({r}, OptimizeOptions{});
  ASSERT_TRUE(res.ok()) << res.status().ToString();
  const Solution& s = res->model_optima[0].solution;
  PrintSolution("chemreact maximum", s);
  constexpr double kSixDecimalCoefficients = 1e-5;  // location error from coefficients printed to 6 decimals
  EXPECT_NEAR(s.coded[0], 0.3722954, kSixDecimalCoefficients);
  EXPECT_NEAR(s.coded[1], 0.3343802, kSixDecimalCoefficients);
  EXPECT_NEAR(s.actual[0], 86.86147699, 5 * kSixDecimalCoefficients);
  EXPECT_NEAR(s.actual[1], 176.67190102, 5 * kSixDecimalCoefficients);
  EXPECT_FALSE(s.flags.on_boundary);
  EXPECT_FALSE(s.flags.outside_design_hull);
  // The model's maximum 82.14 is below the best observation 84.3 (a block-1 centre run), so nothing is capped.
  EXPECT_FALSE(res->capped);
}

// Textbook optimum 2 — the paper helicopter (Box, Hunter & Hunter 2005, Table 12.5; R rsm 2.10.6 output in the
// reference file heli_bhh2_table12_5_ccd4_blocked.txt): ave ~ block + SO(x1..x4), block 1 coefficients. A saddle, so
// the maximum over a ball lies on its sphere, where rsm's steepest() (Hoerl ridge analysis) finds it:
//   radius 1: x = (-0.351, 0.538, 0.312, -0.700), yhat 382.675; radius 2 (the CCD's alpha): (-0.846, 1.007, 0.745,
//   -1.309), yhat 398.485.
TEST(OptimizeTest, TextbookHelicopterSphereMaximumIsTheRidgePoint) {
  std::vector<std::vector<double>> ccd;
  for (int mask = 0; mask < 16; ++mask) {
    ccd.push_back({mask & 1 ? 1.0 : -1.0, mask & 2 ? 1.0 : -1.0, mask & 4 ? 1.0 : -1.0, mask & 8 ? 1.0 : -1.0});
  }
  for (int i = 0; i < 4; ++i) {
    for (double a : {-2.0, 2.0}) {
      std::vector<double> x(4, 0.0);
      x[i] = a;
      ccd.push_back(x);
    }
  }
  for (int c = 0; c < 6; ++c) ccd.push_back({0, 0, 0, 0});
  // Intercept; x1..x4; x1x2, x1x3, x1x4, x2x3, x2x4, x3x4; x1^2..x4^2 (Design-Expert order = rsm's).
  const std::vector<double> beta = {372.8, -0.083333333, 5.083333333, 0.25,    -6.083333333, -2.875,  -3.75,  4.375,
                                    4.625, -1.5,         -2.125,      -2.0375, -1.6625,      -2.5375, -0.1625};
  ResponseGoal r;
  r.name = "ave";
  r.model = ModelFromDesign(
      {{"A", "", "", 11.8, 13.0}, {"R", "", "", 2.26, 2.78}, {"W", "", "", 1.0, 1.5}, {"L", "", "", 1.5, 2.5}}, ccd,
      BuildTerms(ModelOrder::kQuadratic, 4), beta, 9.725, 14);
  r.desirability.goal = Goal::kMaximize;
  r.observed_min = 344;
  r.observed_max = 397;
  struct Case {
    double radius;
    std::vector<double> x;
    double yhat;
  };
  constexpr double kThreeDecimals = 5e-4 + 1e-9;  // rsm prints the ridge path to 3 decimals
  constexpr double kRidgeInterpolation = 0.01;    // rsm's radius error (4.5e-4) times the slope (~18 per unit)
  for (const Case& c :
       {Case{1.0, {-0.351, 0.538, 0.312, -0.700}, 382.675}, Case{2.0, {-0.846, 1.007, 0.745, -1.309}, 398.485}}) {
    OptimizeOptions options;
    options.region.shape = RegionShape::kSphere;
    options.region.radius = c.radius;
    StatusOr<OptimizationResult> res = Optimize({r}, options);
    ASSERT_TRUE(res.ok()) << res.status().ToString();
    const Solution& s = res->model_optima[0].solution;
    PrintSolution(c.radius == 1.0 ? "heli ridge r=1" : "heli ridge r=2", s);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.coded[i], c.x[i], kThreeDecimals) << "x" << i + 1;
    // rsm's printed point for "dist 2.0" lies at radius 1.99955 (its path is interpolated), about 18 units of yhat per
    // unit of radius below the sphere: the exact maximum may exceed rsm's yhat by up to ~0.01, never fall below it.
    std::printf("radius %.1f: rsm yhat %.3f, exact maximum %.4f\n", c.radius, c.yhat, s.responses[0].prediction.mean);
    EXPECT_GE(s.responses[0].prediction.mean, c.yhat - kThreeDecimals);
    EXPECT_NEAR(s.responses[0].prediction.mean, c.yhat, kRidgeInterpolation);
    EXPECT_TRUE(s.flags.on_boundary);
  }
}

// End to end: Analyze() on the paper's Table 2 with omega's centre written as the exact midpoint 3.005
// (tests/data/tea_bbd_midpoint.csv, coded exactly 0) fills Analysis.fitted; its own maximum is the same 88.7 % corner.
TEST(OptimizeTest, AnalyzedSeedModelMaximumIsTheUnvisitedCorner) {
  const testing_util::Table table = testing_util::ReadFixture("tea_bbd_midpoint.csv");
  const Dataset data = testing_util::MakeDataset(table, testing::SeedFactors(), {"omega", "theta", "lM"}, "success");
  StatusOr<Analysis> analysis = Analyze(data, AnalysisOptions{});
  ASSERT_TRUE(analysis.ok()) << analysis.status().ToString();
  ResponseGoal r;
  r.name = "success";
  r.model = analysis->fitted;
  r.desirability.goal = Goal::kMaximize;
  r.observed_min = 30;
  r.observed_max = 74;
  StatusOr<OptimizationResult> res = Optimize({r}, OptimizeOptions{});
  ASSERT_TRUE(res.ok()) << res.status().ToString();
  const Solution& s = res->model_optima[0].solution;
  PrintSolution("analyzed seed maximum", s);
  EXPECT_NEAR(s.responses[0].prediction.mean, 88.7, kOneDecimal);
  EXPECT_NEAR(s.coded[0], 1.0, kLocationTolerance);
  EXPECT_NEAR(s.coded[1], -1.0, kLocationTolerance);
  EXPECT_NEAR(s.coded[2], -1.0, kLocationTolerance);
  EXPECT_NEAR(s.responses[0].prediction.leverage, 1.3625, 1e-9);
  EXPECT_NEAR(analysis->fitted.max_design_leverage, 0.75, 1e-9);
  EXPECT_TRUE(s.flags.unvisited_corner);
  EXPECT_TRUE(s.flags.outside_design_hull);
  EXPECT_TRUE(s.flags.on_boundary);
  EXPECT_TRUE(res->capped);
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) {
           return std::memcmp(&x, &y, sizeof(double)) == 0;
         });
}

TEST(OptimizeTest, DeterministicBitwise) {
  ResponseGoal r = SeedResponse(Goal::kMaximize);
  r.desirability.upper = 80.0;
  const StatusOr<OptimizationResult> a = Optimize({r}, OptimizeOptions{});
  const StatusOr<OptimizationResult> b = Optimize({r}, OptimizeOptions{});
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->solutions.size(), b->solutions.size());
  for (size_t i = 0; i < a->solutions.size(); ++i) {
    EXPECT_TRUE(SameBits(a->solutions[i].coded, b->solutions[i].coded)) << "solution " << i;
    EXPECT_EQ(std::memcmp(&a->solutions[i].desirability, &b->solutions[i].desirability, sizeof(double)), 0);
  }
  EXPECT_TRUE(SameBits(a->model_optima[0].solution.coded, b->model_optima[0].solution.coded));
  EXPECT_EQ(a->starts, b->starts);
  // Starts: 13 distinct design points + 64 Halton points, once for the model optimum and once for D.
  EXPECT_EQ(a->starts, 2 * (13 + 64));
}

TEST(OptimizeTest, SolutionsAreDistinctAndRanked) {
  ResponseGoal r = SeedResponse(Goal::kMaximize);
  r.desirability.upper = 80.0;
  const StatusOr<OptimizationResult> res = Optimize({r}, OptimizeOptions{});
  ASSERT_TRUE(res.ok());
  for (size_t i = 0; i < res->solutions.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      double d2 = 0;
      for (int c = 0; c < 3; ++c) d2 += std::pow(res->solutions[i].coded[c] - res->solutions[j].coded[c], 2);
      EXPECT_GE(std::sqrt(d2), 1e-3);
      EXPECT_GE(res->solutions[j].desirability, res->solutions[i].desirability - 1e-9);
    }
  }
}

TEST(OptimizeTest, RejectsBadInput) {
  EXPECT_EQ(Optimize({}, OptimizeOptions{}).status().code(), StatusCode::kInvalidArgument);
  ResponseGoal empty;
  empty.name = "y";
  EXPECT_EQ(Optimize({empty}, OptimizeOptions{}).status().code(), StatusCode::kFailedPrecondition);
  ResponseGoal no_range = SeedResponse(Goal::kMaximize);
  no_range.observed_min = NAN;
  EXPECT_EQ(Optimize({no_range}, OptimizeOptions{}).status().code(), StatusCode::kInvalidArgument);
  OptimizeOptions bad;
  bad.m = 0;
  EXPECT_FALSE(Optimize({SeedResponse(Goal::kMaximize)}, bad).ok());
  bad = OptimizeOptions{};
  bad.region.constraints.push_back({{1.0, 2.0}, 0.0});  // 2 coefficients for 3 factors
  EXPECT_FALSE(Optimize({SeedResponse(Goal::kMaximize)}, bad).ok());
}

TEST(OptimizeTest, HaltonPointsAreTheRadicalInverses) {
  // Index 1..3 in bases 2 and 3: (1/2, 1/3), (1/4, 2/3), (3/4, 1/9).
  const std::vector<std::vector<double>> h = HaltonPoints(2, 3, 1);
  ASSERT_EQ(h.size(), 3u);
  EXPECT_NEAR(h[0][0], 0.5, kExactTolerance);
  EXPECT_NEAR(h[0][1], 1.0 / 3.0, kExactTolerance);
  EXPECT_NEAR(h[1][0], 0.25, kExactTolerance);
  EXPECT_NEAR(h[1][1], 2.0 / 3.0, kExactTolerance);
  EXPECT_NEAR(h[2][0], 0.75, kExactTolerance);
  EXPECT_NEAR(h[2][1], 1.0 / 9.0, kExactTolerance);
}

}  // namespace
}  // namespace fieldtune
