// Tests of Suggest: planned order, determinism, pending runs, batch spread, confirmation PI, D-optimal augmentation,
// the EI formula, relocation and the surrogate's exploration of the seed data.
#include "core/suggest.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/analysis.h"
#include "tests/unit/core/seed_bbd_fixture.h"

namespace fieldtune {
namespace {

using testing::SeedBbdCoded;
using testing::SeedFactors;
using testing::SeedSuccess;

constexpr double kExactTolerance = 1e-12;
// Standard normal table values (Abramowitz & Stegun 26.1, 15 digits): Phi(1), phi(1), Phi(-0.25), phi(-0.25).
constexpr double kPhi1 = 0.841344746068543, kPdf1 = 0.241970724519143;
constexpr double kPhiM025 = 0.401293674317076, kPdfM025 = 0.386668116802849;
constexpr double kTableTolerance = 1e-14;
// Student t quantile t(0.975, 7) from a t table (2.364624252).
constexpr double kT975Df7 = 2.364624252;
constexpr double kTQuantileTolerance = 1e-8;
// The seed README's predicted value at the paper's optimum under the design's own coding, printed to 2 decimals.
constexpr double kPaperOptimumPredicted = 75.08;
constexpr double kPrintedTwoDecimals = 0.005;
// Sign flips change rounding in the last bits of the fits and searches.
constexpr double kSignTolerance = 1e-6;

double Distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

// The seed study with all 17 Box–Behnken runs done (the paper's Table 2).
StudyState SeedState() {
  StudyState s;
  s.factors = SeedFactors();
  s.response = "success";
  const auto x = SeedBbdCoded();
  const auto y = SeedSuccess();
  for (size_t i = 0; i < x.size(); ++i) {
    s.design.push_back({static_cast<int>(i) + 1, x[i], true});
    s.trials.push_back({x[i], y[i], false});
  }
  return s;
}

// The paper's optimum (l_M 40.038 mm, theta 152.994 deg, omega 3.379 rad/s) in the design's coding.
std::vector<double> PaperOptimumCoded() {
  return ToCoded(SeedFactors(), {3.379, 152.994, 40.038});
}

int Rank(const std::vector<Term>& terms, const std::vector<std::vector<double>>& points) {
  Eigen::MatrixXd x(points.size(), terms.size());
  for (size_t r = 0; r < points.size(); ++r) {
    const auto row = ModelRow(terms, points[r]);
    for (size_t c = 0; c < row.size(); ++c) x(r, c) = row[c];
  }
  return static_cast<int>(Eigen::FullPivLU<Eigen::MatrixXd>(x).rank());
}

TEST(ExpectedImprovement, MatchesHandComputedValues) {
  // mu = 2, sigma = 1, f* = 1: z = 1, EI = 1 * Phi(1) + 1 * phi(1).
  const double ei1 = ExpectedImprovement(2.0, 1.0, 1.0);
  std::printf("EI(2, 1, 1): expected %.15f actual %.15f\n", kPhi1 + kPdf1, ei1);
  EXPECT_NEAR(ei1, kPhi1 + kPdf1, kTableTolerance);
  // mu = 0.5, sigma = 2, f* = 1: z = -0.25, EI = -0.5 * Phi(-0.25) + 2 * phi(-0.25).
  const double ei2 = ExpectedImprovement(0.5, 2.0, 1.0);
  std::printf("EI(0.5, 2, 1): expected %.15f actual %.15f\n", -0.5 * kPhiM025 + 2 * kPdfM025, ei2);
  EXPECT_NEAR(ei2, -0.5 * kPhiM025 + 2 * kPdfM025, kTableTolerance);
  // sigma = 0: the plain improvement.
  EXPECT_EQ(ExpectedImprovement(3.0, 0.0, 1.0), 2.0);
  EXPECT_EQ(ExpectedImprovement(0.0, 0.0, 1.0), 0.0);
}

TEST(Suggest, PlannedRunsComeInRunOrderAndSkipDoneRuns) {
  StudyState s;
  s.factors = SeedFactors();
  const auto x = SeedBbdCoded();
  // Run order reversed against the standard order; the first five runs in run order are done.
  for (size_t i = 0; i < x.size(); ++i) {
    const int run_order = static_cast<int>(x.size() - i);
    s.design.push_back({run_order, x[i], run_order <= 5});
    if (run_order <= 5) s.trials.push_back({x[i], SeedSuccess()[i], false});
  }
  StatusOr<SuggestResult> r = Suggest(s, 4);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->suggestions.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    const Suggestion& g = r->suggestions[i];
    EXPECT_EQ(g.reason, SuggestionReason::kPlanned);
    EXPECT_EQ(g.run_order, 6 + i) << "expected run order " << 6 + i << " actual " << g.run_order;
    EXPECT_EQ(g.coded, x[x.size() - (6 + i)]);
    EXPECT_TRUE(std::isnan(g.predicted)) << "no model is estimable from 5 runs";
  }
  // Asking for more than remain gives the 12 pending runs and nothing else while the model is not estimable.
  r = Suggest(s, 20);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->suggestions.size(), 12u);
}

TEST(Suggest, IsDeterministicForTheSameState) {
  const StudyState s = SeedState();
  StatusOr<SuggestResult> a = Suggest(s, 5);
  StatusOr<SuggestResult> b = Suggest(s, 5);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->suggestions.size(), 5u);
  ASSERT_EQ(a->suggestions.size(), b->suggestions.size());
  for (size_t i = 0; i < a->suggestions.size(); ++i) {
    EXPECT_EQ(a->suggestions[i].coded, b->suggestions[i].coded);
    EXPECT_EQ(a->suggestions[i].reason, b->suggestions[i].reason);
    EXPECT_EQ(a->suggestions[i].explanation, b->suggestions[i].explanation);
  }
  EXPECT_EQ(a->recommended_coded, b->recommended_coded);
}

TEST(Suggest, SeedDataIsExploredUnderTheSurrogate) {
  // The seed's predicted R² is negative (README: about -0.21), so the quadratic is reported inadequate; the
  // surrogate (issue 10: no longer a local model in a trust region) drives the exploration either way.
  StatusOr<SuggestResult> r = Suggest(SeedState(), 3);
  ASSERT_TRUE(r.ok());
  std::printf("seed: %s\n", r->adequacy_note.c_str());
  EXPECT_FALSE(r->quadratic_adequate);
  EXPECT_EQ(r->model, SuggestModel::kSurrogate);
  ASSERT_FALSE(r->suggestions.empty());
  // The most promising run is the unvisited corner the surrogate recommends, so the batch opens with a
  // confirmation there that carries its expected improvement (before issue 10: an explore pick in a trust region).
  EXPECT_EQ(r->suggestions.front().reason, SuggestionReason::kConfirm);
  EXPECT_EQ(r->suggestions.front().coded, r->recommended_coded);
  EXPECT_GT(r->suggestions.front().expected_improvement, 0.0);
  EXPECT_TRUE(std::any_of(r->suggestions.begin(), r->suggestions.end(),
                          [](const Suggestion& g) { return g.reason == SuggestionReason::kExplore; }));
}

TEST(Suggest, NeverDuplicatesAPendingRun) {
  StudyState s = SeedState();
  const SuggestOptions options;
  StatusOr<SuggestResult> first = Suggest(s, 1, options);
  ASSERT_TRUE(first.ok());
  ASSERT_EQ(first->suggestions.size(), 1u);
  s.pending.push_back(first->suggestions[0].coded);
  StatusOr<SuggestResult> second = Suggest(s, 4, options);
  ASSERT_TRUE(second.ok());
  ASSERT_FALSE(second->suggestions.empty());
  for (const Suggestion& g : second->suggestions) {
    const double d = Distance(g.coded, s.pending[0]);
    EXPECT_GE(d, options.min_distance) << "suggestion at distance " << d << " of the pending run";
  }
}

// Every two suggestions of a batch are min_distance apart, except confirmation replicates at the recommended setting,
// which coincide by design (Suggest's contract).
TEST(Suggest, BatchIsSpreadOut) {
  const SuggestOptions options;
  StatusOr<SuggestResult> r = Suggest(SeedState(), 5, options);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->suggestions.size(), 5u);
  int explore = 0;
  for (size_t i = 0; i < r->suggestions.size(); ++i) {
    const Suggestion& a = r->suggestions[i];
    std::printf("%s (%.3f, %.3f, %.3f) gain %.4g\n", SuggestionReasonName(a.reason), a.coded[0], a.coded[1], a.coded[2],
                a.expected_improvement);
    explore += a.reason == SuggestionReason::kExplore;
    for (size_t j = i + 1; j < r->suggestions.size(); ++j) {
      const Suggestion& b = r->suggestions[j];
      const double d = Distance(a.coded, b.coded);
      std::printf("pair %zu-%zu: distance %.3f (minimum %.3f)\n", i, j, d, options.min_distance);
      if (a.reason == SuggestionReason::kConfirm && b.reason == SuggestionReason::kConfirm) {
        EXPECT_EQ(a.coded, r->recommended_coded);
        EXPECT_EQ(b.coded, r->recommended_coded);
      } else {
        EXPECT_GE(d, options.min_distance);
      }
    }
  }
  // The seed's quadratic leaves the cube's corners unvisited: most of the batch explores.
  EXPECT_GE(explore, 3);
}

TEST(Suggest, ConfirmationMeanAgainstThePredictionIntervalForTheMeanOfM) {
  StudyState s = SeedState();
  const std::vector<double> at = PaperOptimumCoded();
  // The paper's confirmation runs: 72, 74, 77 % (mean 74.33).
  for (double y : {72.0, 74.0, 77.0}) s.trials.push_back({at, y, true});
  StatusOr<SuggestResult> r = Suggest(s, 1);
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE(r->confirmation.has_value());
  const ConfirmationReport& c = *r->confirmation;

  // Hand computation: PI = yhat ± t(0.975, 7) * sqrt(MSE * (1/3 + v)), MSE = 357.55 / 7, v = x'(X'X)^-1 x on the BBD.
  const FittedModel seed = testing::SeedModel();
  const auto row = ModelRow(seed.terms, at);
  double v = 0, yhat = 0;
  for (size_t i = 0; i < row.size(); ++i) {
    yhat += row[i] * seed.beta[i];
    for (size_t j = 0; j < row.size(); ++j) v += row[i] * seed.xtx_inv[i][j] * row[j];
  }
  const double half = kT975Df7 * std::sqrt(357.55 / 7.0 * (1.0 / 3.0 + v));
  std::printf("confirm: m %d mean %.4f predicted %.4f (paper 75.08) PI [%.4f, %.4f] expected [%.4f, %.4f]\n", c.m,
              c.mean, c.predicted, c.pi_low, c.pi_high, yhat - half, yhat + half);
  EXPECT_EQ(c.m, 3);
  EXPECT_NEAR(c.mean, (72.0 + 74.0 + 77.0) / 3.0, kExactTolerance);
  EXPECT_NEAR(c.predicted, kPaperOptimumPredicted, kPrintedTwoDecimals);
  const double pi_tolerance = kTQuantileTolerance * std::sqrt(357.55 / 7.0 * (1.0 / 3.0 + v)) + 1e-9;
  EXPECT_NEAR(c.pi_low, yhat - half, pi_tolerance);
  EXPECT_NEAR(c.pi_high, yhat + half, pi_tolerance);
  EXPECT_TRUE(c.inside);

  // Three runs far below: their mean 41 lies under the interval.
  StudyState low = SeedState();
  for (double y : {40.0, 42.0, 41.0}) low.trials.push_back({at, y, true});
  r = Suggest(low, 1);
  ASSERT_TRUE(r.ok() && r->confirmation.has_value());
  std::printf("low confirm: mean %.2f PI [%.2f, %.2f]\n", r->confirmation->mean, r->confirmation->pi_low,
              r->confirmation->pi_high);
  EXPECT_LT(r->confirmation->mean, r->confirmation->pi_low);
  EXPECT_FALSE(r->confirmation->inside);
}

TEST(Suggest, AugmentMakesASingularDesignEstimable) {
  // A 2^3 factorial plus one centre run: A^2, B^2 and C^2 are the same column, so the quadratic has rank 8 of 10.
  StudyState s;
  s.factors = SeedFactors();
  std::vector<std::vector<double>> points;
  for (int i = 0; i < 8; ++i) points.push_back({i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0});
  points.push_back({0, 0, 0});
  for (size_t i = 0; i < points.size(); ++i) s.trials.push_back({points[i], 40.0 + 3.0 * i, false});
  const std::vector<Term> quadratic = BuildTerms(ModelOrder::kQuadratic, 3);
  ASSERT_EQ(Rank(quadratic, points), 8);

  StatusOr<SuggestResult> r = Suggest(s, 3);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->suggestions.size(), 3u);
  for (const Suggestion& g : r->suggestions) {
    EXPECT_EQ(g.reason, SuggestionReason::kAugment);
    points.push_back(g.coded);
  }
  const int rank = Rank(quadratic, points);
  std::printf("rank after augmentation: expected 10 actual %d\n", rank);
  EXPECT_EQ(rank, 10);
}

TEST(AugmentDOptimal, PicksTheEndsOfTheLineForAStraightLine) {
  // For y = b0 + b1 A on [-1, 1] the D-optimal 2-point design is {-1, +1} (det X'X = 4, the largest possible).
  const std::vector<Term> line = BuildTerms(ModelOrder::kLinear, 1);
  const std::vector<std::vector<double>> candidates = {{-0.5}, {-1.0}, {0.0}, {0.5}, {1.0}};
  const auto picks = AugmentDOptimal(line, {}, candidates, 2);
  ASSERT_EQ(picks.size(), 2u);
  EXPECT_EQ(picks[0], std::vector<double>{-1.0});
  EXPECT_EQ(picks[1], std::vector<double>{1.0});
  // With -1 already run, the best single addition is +1.
  const auto one = AugmentDOptimal(line, {{-1.0}}, candidates, 1);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0], std::vector<double>{1.0});
}

// A rising surface whose optimum lies beyond A = +1: y = 50 + 10A + 5B - 2A^2 - 2B^2 - 2C^2 (stationary point A = 2.5,
// B = 1.25), exact at every Box–Behnken run except the centre runs, which scatter by ±1 (pure error, no lack of fit).
StudyState RisingState() {
  StudyState s;
  s.factors = SeedFactors();
  const std::vector<double> centre_noise = {1.0, -1.0, 0.5, -0.5, 0.0};
  int c = 0;
  for (const auto& x : SeedBbdCoded()) {
    double y = 50 + 10 * x[0] + 5 * x[1] - 2 * x[0] * x[0] - 2 * x[1] * x[1] - 2 * x[2] * x[2];
    if (x == std::vector<double>{0, 0, 0}) y += centre_noise[c++];
    s.trials.push_back({x, y, false});
  }
  return s;
}

TEST(Suggest, RelocatesAlongTheRidgeWhenTheEngineeringLimitsAllow) {
  StudyState s = RisingState();
  StatusOr<SuggestResult> inside_only = Suggest(s, 3);
  ASSERT_TRUE(inside_only.ok());
  std::printf("rising: %s\n", inside_only->adequacy_note.c_str());
  ASSERT_TRUE(inside_only->quadratic_adequate);
  EXPECT_TRUE(inside_only->recommended_on_boundary);
  for (const Suggestion& g : inside_only->suggestions) EXPECT_NE(g.reason, SuggestionReason::kRelocate);

  s.engineering_low = {-2, -2, -2};
  s.engineering_high = {2, 2, 2};
  StatusOr<SuggestResult> r = Suggest(s, 3);
  ASSERT_TRUE(r.ok());
  int relocations = 0;
  for (const Suggestion& g : r->suggestions) {
    if (g.reason != SuggestionReason::kRelocate) continue;
    ++relocations;
    double largest = 0;
    for (double c : g.coded) {
      EXPECT_LE(std::abs(c), 2.0) << "inside the engineering limits";
      largest = std::max(largest, std::abs(c));
    }
    std::printf("relocate: (%.3f, %.3f, %.3f) predicted %.3f vs optimum in the cube %.3f\n", g.coded[0], g.coded[1],
                g.coded[2], g.predicted, r->recommended_predicted);
    EXPECT_GT(largest, 1.0) << "outside the design's cube";
    EXPECT_GT(g.predicted, r->recommended_predicted) << "the ridge step promises more than the cube's optimum";
  }
  EXPECT_GE(relocations, 1);
}

TEST(Suggest, RelocationsObeyTheLinearConstraints) {
  // The rising surface's cube optimum is (A, B, C) = (1, 1, 0) and its ridge path heads for (2.5, 1.25, 0). The
  // constraint A + B <= 2 (coded; written in natural units) passes through that optimum: the engineering limits +-2
  // would allow the ridge steps, but every step beyond the optimum has A + B > 2, so none may be suggested.
  constexpr double kCodedTolerance = 1e-9;  // RegionTest's inside tolerance
  StudyState s = RisingState();
  s.engineering_low = {-2, -2, -2};
  s.engineering_high = {2, 2, 2};
  auto sum_ab = [](const Suggestion& g) { return g.coded[0] + g.coded[1]; };
  StatusOr<SuggestResult> free = Suggest(s, 5);
  ASSERT_TRUE(free.ok());
  bool free_violates = false;
  for (const Suggestion& g : free->suggestions) free_violates = free_violates || sum_ab(g) > 2.0 + kCodedTolerance;
  EXPECT_TRUE(free_violates) << "without the constraint a ridge step crosses A + B = 2 (the test has teeth)";

  const Factor& a = s.factors[0];
  const Factor& b = s.factors[1];
  // (x_A - mid_A) / h_A + (x_B - mid_B) / h_B <= 2.
  s.region.constraints = {LinearConstraint{{1.0 / a.HalfRange(), 1.0 / b.HalfRange(), 0.0},
                                           2.0 + a.Mid() / a.HalfRange() + b.Mid() / b.HalfRange()}};
  StatusOr<SuggestResult> r = Suggest(s, 5);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_FALSE(r->suggestions.empty());
  for (const Suggestion& g : r->suggestions) {
    std::printf("%s (%.3f, %.3f, %.3f): A + B = %.6f\n", SuggestionReasonName(g.reason), g.coded[0], g.coded[1],
                g.coded[2], sum_ab(g));
    EXPECT_LE(sum_ab(g), 2.0 + kCodedTolerance) << SuggestionReasonName(g.reason);
  }
}

TEST(Suggest, MinimisingTheNegatedResponseGivesTheSameSettings) {
  // Identity: minimising -y is maximising y, so settings, reasons and EI agree and predictions change sign.
  const StudyState up = RisingState();
  StudyState down = up;
  down.goal = Goal::kMinimize;
  for (StudyTrial& t : down.trials) t.y = -t.y;
  StatusOr<SuggestResult> a = Suggest(up, 4);
  StatusOr<SuggestResult> b = Suggest(down, 4);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->suggestions.size(), b->suggestions.size());
  for (size_t i = 0; i < a->suggestions.size(); ++i) {
    const Suggestion& u = a->suggestions[i];
    const Suggestion& d = b->suggestions[i];
    EXPECT_EQ(u.reason, d.reason);
    for (size_t j = 0; j < u.coded.size(); ++j) EXPECT_NEAR(u.coded[j], d.coded[j], kSignTolerance);
    EXPECT_NEAR(u.predicted, -d.predicted, kSignTolerance);
    EXPECT_NEAR(u.expected_improvement, d.expected_improvement, kSignTolerance);
  }
  EXPECT_NEAR(a->recommended_predicted, -b->recommended_predicted, kSignTolerance);
}

TEST(Suggest, RejectsBadInput) {
  StudyState s = SeedState();
  EXPECT_EQ(Suggest(s, 0).status().code(), StatusCode::kInvalidArgument);
  s.trials.push_back({{0.0, 0.0}, 50.0, false});
  EXPECT_EQ(Suggest(s, 1).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace fieldtune
