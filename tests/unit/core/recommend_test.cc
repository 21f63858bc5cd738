// Tests of the one recommendation (core/suggest.h Recommend) and of the surrogate-driven Suggest: the same object from
// both, intervals inside [0, 100] for a success rate at the seed's 88.7 % corner, constraints and min_distance,
// confirmation once nothing promises a gain, bad options and data, determinism.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/bounded_interval.h"
#include "core/suggest.h"
#include "tests/unit/core/seed_bbd_fixture.h"

namespace fieldtune {
namespace {

using testing::SeedBbdCoded;
using testing::SeedFactors;
using testing::SeedSuccess;

// Region conditions are checked to this (the suggestion search's inside tolerance).
constexpr double kCodedTolerance = 1e-9;
// The seed model's maximum in the cube (tests/unit/core/optimize_test.cc; seed README 88.7 % at A=+1, B=-1, C=-1).
const std::vector<double> kSeedCorner = {1, -1, -1};

double Distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

// The seed study as the server sees it: 17 done Box–Behnken runs, success rates out of 100 attempts, bounds 0..100.
StudyState SeedPercentState() {
  StudyState s;
  s.factors = SeedFactors();
  s.response = "success";
  s.min_value = 0.0;
  s.max_value = 100.0;
  const auto x = SeedBbdCoded();
  const auto y = SeedSuccess();
  for (size_t i = 0; i < x.size(); ++i) {
    s.design.push_back({static_cast<int>(i) + 1, x[i], true});
    s.trials.push_back({x[i], y[i], false, 100});
  }
  return s;
}

void ExpectSameRecommendation(const Recommendation& a, const Recommendation& b) {
  EXPECT_EQ(a.coded, b.coded);
  EXPECT_EQ(a.predicted, b.predicted);
  EXPECT_EQ(a.se, b.se);
  EXPECT_EQ(a.ci_low, b.ci_low);
  EXPECT_EQ(a.ci_high, b.ci_high);
  EXPECT_EQ(a.pi_low, b.pi_low);
  EXPECT_EQ(a.pi_high, b.pi_high);
  EXPECT_EQ(a.explanation, b.explanation);
  EXPECT_EQ(a.flags.on_boundary, b.flags.on_boundary);
  EXPECT_EQ(a.flags.unvisited_corner, b.flags.unvisited_corner);
}

TEST(Recommend, IsTheObjectSuggestReports) {
  const StudyState s = SeedPercentState();
  StatusOr<Recommendation> rec = Recommend(s);
  StatusOr<SuggestResult> sug = Suggest(s, 3);
  ASSERT_TRUE(rec.ok() && sug.ok()) << rec.status().ToString() << sug.status().ToString();
  ASSERT_FALSE(rec->empty());
  std::printf("%s\n", rec->explanation.c_str());
  ExpectSameRecommendation(*rec, sug->recommendation);
  EXPECT_EQ(sug->recommended_coded, rec->coded);
  EXPECT_EQ(sug->recommended_predicted, rec->predicted);
}

TEST(Recommend, IsDeterministic) {
  const StudyState s = SeedPercentState();
  StatusOr<Recommendation> a = Recommend(s), b = Recommend(s);
  ASSERT_TRUE(a.ok() && b.ok());
  ExpectSameRecommendation(*a, *b);
  EXPECT_EQ(a->hyperparameters->length_scales, b->hyperparameters->length_scales);
  StatusOr<SuggestResult> c = Suggest(s, 5), d = Suggest(s, 5);
  ASSERT_TRUE(c.ok() && d.ok());
  ASSERT_EQ(c->suggestions.size(), d->suggestions.size());
  for (size_t i = 0; i < c->suggestions.size(); ++i) {
    EXPECT_EQ(c->suggestions[i].coded, d->suggestions[i].coded);
    EXPECT_EQ(c->suggestions[i].pi_high, d->suggestions[i].pi_high);
    EXPECT_EQ(c->suggestions[i].explanation, d->suggestions[i].explanation);
  }
}

TEST(Recommend, IntervalsStayInsideZeroToHundredAtTheSeedCorner) {
  // The seed's quadratic says 88.7 % at the unvisited corner with a PI up to 114.7 (issue 10). The surrogate puts its
  // recommendation there too; with the bounds 0..100 every interval stays inside them, and without bounds the same
  // surrogate's PI crosses 100 (so the bounds, not luck, keep it inside).
  StudyState s = SeedPercentState();
  StatusOr<Recommendation> r = Recommend(s);
  ASSERT_TRUE(r.ok() && !r->empty());
  std::printf("recommended (%.3f, %.3f, %.3f): %.2f, CI %.2f..%.2f, PI %.2f..%.2f\n", r->coded[0], r->coded[1],
              r->coded[2], r->predicted, r->ci_low, r->ci_high, r->pi_low, r->pi_high);
  EXPECT_LT(Distance(r->coded, kSeedCorner), 1e-6) << "the surrogate's maximum is the quadratic's corner";
  EXPECT_TRUE(r->flags.unvisited_corner);
  EXPECT_TRUE(r->flags.on_boundary);
  EXPECT_TRUE(r->flags.outside_design_hull);
  for (double v : {r->predicted, r->ci_low, r->ci_high, r->pi_low, r->pi_high}) {
    EXPECT_GT(v, 0.0);
    EXPECT_LT(v, 100.0);
  }
  EXPECT_LE(r->pi_low, r->ci_low);
  EXPECT_LE(r->ci_low, r->predicted);
  EXPECT_LE(r->predicted, r->ci_high);
  EXPECT_LE(r->ci_high, r->pi_high);
  s.min_value.reset();
  s.max_value.reset();
  StatusOr<Recommendation> open = Recommend(s);
  ASSERT_TRUE(open.ok());
  EXPECT_GT(open->pi_high, 100.0) << "without bounds the symmetric PI crosses 100";
  // Every suggestion's intervals stay inside too.
  StatusOr<SuggestResult> sug = Suggest(SeedPercentState(), 5);
  ASSERT_TRUE(sug.ok());
  for (const Suggestion& g : sug->suggestions) {
    EXPECT_GE(g.pi_low, 0.0);
    EXPECT_LE(g.pi_high, 100.0) << SuggestionReasonName(g.reason);
  }
}

TEST(BoundIntervals, LogitDeltaMethodAtTheSeedCorner) {
  // Least-squares prediction at the corner: 88.725, SE 8.342335, t(0.975, 7) = 2.364624252 (optimize_test, a t table).
  constexpr double kMean = 88.725, kSe = 8.342335, kT = 2.364624252;
  const BoundedEstimate b = BoundIntervals(kMean, kSe, std::sqrt(kSe * kSe + 51.078571), kT, {0.0, 100.0});
  // Identity of the construction: logit(bound / 100) = logit(0.88725) ± t * SE / (100 u (1 - u)).
  const double u = kMean / 100.0, g = std::log(u / (1 - u)), slope = 1.0 / (100.0 * u * (1 - u));
  auto logit = [](double v) { return std::log(v / (100.0 - v)); };
  constexpr double kRoundTrip = 1e-9;
  EXPECT_NEAR(logit(b.ci_high) - g, kT * kSe * slope, kRoundTrip);
  EXPECT_NEAR(g - logit(b.ci_low), kT * kSe * slope, kRoundTrip);
  EXPECT_GT(b.pi_low, 0.0);
  EXPECT_LT(b.pi_high, 100.0);
  // No bounds: the symmetric interval.
  const BoundedEstimate open = BoundIntervals(kMean, kSe, kSe, kT, {});
  EXPECT_DOUBLE_EQ(open.ci_high, kMean + kT * kSe);
  // One bound (a minimum of 0): the log scale keeps the lower end above it.
  const BoundedEstimate low = BoundIntervals(1.0, 5.0, 5.0, kT, {0.0, std::nullopt});
  EXPECT_GT(low.ci_low, 0.0);
  EXPECT_NEAR(std::log(low.ci_high) - std::log(1.0), kT * 5.0, kRoundTrip);
}

TEST(Suggest, ObeysConstraintsAndMinDistance) {
  // The seed with the cut-off corner omega + theta (coded A + B <= 1.2) and two pending runs: no suggestion outside
  // the constraint, none within min_distance of a pending run or of another suggestion.
  StudyState s = SeedPercentState();
  const Factor& a = s.factors[0];
  const Factor& b = s.factors[1];
  s.region.constraints = {LinearConstraint{{1.0 / a.HalfRange(), 1.0 / b.HalfRange(), 0.0},
                                           1.2 + a.Mid() / a.HalfRange() + b.Mid() / b.HalfRange()}};
  s.pending = {{0.5, -0.5, -1.0}, {-1.0, -1.0, -1.0}};
  SuggestOptions options;
  options.min_distance = 0.3;
  StatusOr<SuggestResult> r = Suggest(s, 6, options);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->suggestions.size(), 6u);
  EXPECT_LE(r->recommended_coded[0] + r->recommended_coded[1], 1.2 + kCodedTolerance);
  for (size_t i = 0; i < r->suggestions.size(); ++i) {
    const Suggestion& g = r->suggestions[i];
    std::printf("%s (%.3f, %.3f, %.3f)\n", SuggestionReasonName(g.reason), g.coded[0], g.coded[1], g.coded[2]);
    EXPECT_LE(g.coded[0] + g.coded[1], 1.2 + kCodedTolerance);
    for (double c : g.coded) EXPECT_LE(std::abs(c), 1.0 + kCodedTolerance);
    for (const auto& p : s.pending) EXPECT_GE(Distance(g.coded, p), options.min_distance);
    for (size_t j = 0; j < i; ++j) {
      if (g.reason == SuggestionReason::kConfirm && r->suggestions[j].reason == SuggestionReason::kConfirm) continue;
      EXPECT_GE(Distance(g.coded, r->suggestions[j].coded), options.min_distance);
    }
  }
}

TEST(Suggest, ConfirmsTheRecommendationOnceNothingPromisesAGain) {
  // With a threshold no expected improvement can reach, the batch opens with confirmation replicates at the
  // recommendation (then further explore picks fill it).
  SuggestOptions options;
  options.confirm_ei_fraction = 1e9;
  StatusOr<SuggestResult> r = Suggest(SeedPercentState(), 4, options);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->suggestions.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(r->suggestions[i].reason, SuggestionReason::kConfirm);
    EXPECT_EQ(r->suggestions[i].coded, r->recommended_coded);
  }
  EXPECT_EQ(r->suggestions[3].reason, SuggestionReason::kExplore);
}

TEST(Suggest, RejectsBadOptionsAndData) {
  const StudyState s = SeedPercentState();
  auto code = [&](const SuggestOptions& o) { return Suggest(s, 2, o).status().code(); };
  SuggestOptions o;
  o.min_distance = -1.0;
  EXPECT_EQ(code(o), StatusCode::kInvalidArgument);
  o = {};
  o.confidence = 1.5;
  EXPECT_EQ(code(o), StatusCode::kInvalidArgument);
  o = {};
  o.confirm_replicates = 0;
  EXPECT_EQ(code(o), StatusCode::kInvalidArgument);
  o = {};
  o.max_fit_trials = 1;
  EXPECT_EQ(code(o), StatusCode::kInvalidArgument);
  o = {};
  o.warm_start = SurrogateHyperparameters{{1.0, 1.0}, 1.0, 1.0};
  EXPECT_EQ(code(o), StatusCode::kInvalidArgument) << "warm start with 2 length scales for 3 factors";
  EXPECT_EQ(Recommend(s, o).status().code(), StatusCode::kInvalidArgument);
  StudyState bad = s;
  bad.trials[0].attempts = -5;
  EXPECT_EQ(Suggest(bad, 1).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Recommend(bad).status().code(), StatusCode::kInvalidArgument);
  bad = s;
  bad.min_value = 100.0;
  EXPECT_EQ(Recommend(bad).status().code(), StatusCode::kInvalidArgument) << "min_value must be below max_value";
  bad = s;
  bad.trials[2].y = std::nan("");
  EXPECT_EQ(Recommend(bad).status().code(), StatusCode::kInvalidArgument);
  bad = s;
  bad.engineering_low = {-2, -2};
  bad.engineering_high = {2, 2};
  EXPECT_EQ(Suggest(bad, 1).status().code(), StatusCode::kInvalidArgument);
}

TEST(Recommend, EmptyUntilATrendHasResidualDf) {
  // One trial cannot fit even the mean with a residual df; from k + 2 = 5 trials a linear trend can.
  StudyState s = SeedPercentState();
  s.trials.resize(1);
  StatusOr<Recommendation> one = Recommend(s);
  ASSERT_TRUE(one.ok());
  EXPECT_TRUE(one->empty());
  s = SeedPercentState();
  s.trials.resize(5);
  StatusOr<Recommendation> five = Recommend(s);
  ASSERT_TRUE(five.ok());
  ASSERT_FALSE(five->empty());
  EXPECT_EQ(five->trend, "linear");
}

}  // namespace
}  // namespace fieldtune
