// The live model cache (server/live/model_cache.h) on the seed study (tests/data/tea_bbd_midpoint.csv, JIA et al.
// 2022, Table 2): each snapshot answers from the trials its models were fitted on — a correction committed after a
// snapshot was taken never pairs the corrected value with that snapshot's model (the /suggestions bug of issue 11) —
// the incremental refit after exclusions and corrections equals core's Analyze() of the same trials, and the
// complete analysis (run statistics, diagnostics) is Analyze's, computed on first use; each snapshot's default family
// (server/live/binomial_surface.h DefaultFamily) follows the kinds of its own trials (the seed's rates as counts out of
// 100): the implied proportion turns to least squares exactly when its logit surface can no longer be fitted.
#include "server/live/model_cache.h"

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/analyze.h"
#include "server/live/study_state.h"
#include "tests/unit/core/analysis_test_util.h"

namespace fieldtune {
namespace {

// The incremental fit (Givens updates) against one Householder QR of the same least squares problem: round-off,
// relative to max(1, |value|).
constexpr double kIdentityTolerance = 1e-9;
constexpr int kCorrectedTrial = 5;
constexpr double kCorrection = 10.0;
constexpr int kAttempts = 100;       // the seed's rates as counts out of 100 (they are whole percentages)
constexpr int kPlainTrial = 4;       // the trial corrected to a plain number
constexpr double kPlainValue = 61.0;  // its number (a percentage, as a value response takes it)

Study SeedStudy() {
  Study s;
  s.id = 1;
  s.factors = {{"omega", "omega", "rad/s", 2.62, 3.39}, {"theta", "theta", "deg", 140, 170}, {"lM", "lM", "mm", 40, 58}};
  ResponseDef r;
  r.key = "success";
  r.goal = "maximize";
  s.responses = {r};
  return s;
}

std::vector<Trial> SeedTrials() {
  const testing_util::Table t = testing_util::ReadFixture("tea_bbd_midpoint.csv");
  std::vector<Trial> out;
  for (size_t i = 0; i < t.rows.size(); ++i) {
    Trial trial;
    trial.id = static_cast<std::int64_t>(i) + 1;
    trial.study_id = 1;
    trial.cursor = trial.id;
    trial.data.settings = {t.Number(i, "omega"), t.Number(i, "theta"), t.Number(i, "lM")};
    trial.data.responses["success"] = ResponseValue{t.Number(i, "success"), std::nullopt, std::nullopt};
    out.push_back(trial);
  }
  return out;
}

// The same trials with each rate given as round(rate) successes out of kAttempts.
std::vector<Trial> AsCounts(std::vector<Trial> trials) {
  for (Trial& t : trials) {
    ResponseValue& v = t.data.responses.at("success");
    v = ResponseValue::FromCounts(static_cast<int>(std::lround(v.value)), kAttempts);
  }
  return trials;
}

// A later state of `trial` (a correction or an exclusion row): version + 1, cursor = `row`.
Trial Amended(Trial trial, std::int64_t row) {
  trial.version += 1;
  trial.cursor = row;
  return trial;
}

void ExpectSameCoefficients(const Analysis& a, const Analysis& b) {
  ASSERT_EQ(a.coefficients.size(), b.coefficients.size());
  for (size_t i = 0; i < a.coefficients.size(); ++i) {
    EXPECT_EQ(a.coefficients[i].term, b.coefficients[i].term);
    EXPECT_NEAR(a.coefficients[i].estimate, b.coefficients[i].estimate,
                kIdentityTolerance * std::max(1.0, std::fabs(b.coefficients[i].estimate)))
        << b.coefficients[i].term;
  }
}

// Bit-identical (the complete analysis is Analyze's own), NaN (undefined, e.g. PRESS at leverage 1) matching NaN.
void ExpectIdentical(const std::string& what, double actual, double expected) {
  if (std::isnan(expected)) {
    EXPECT_TRUE(std::isnan(actual)) << what << ": expected NaN, actual " << actual;
  } else {
    EXPECT_EQ(actual, expected) << what;
  }
}

double ValueOf(const std::vector<Trial>& trials, std::int64_t id) {
  for (const Trial& t : trials) {
    if (t.id == id) return t.data.responses.at("success").value;
  }
  ADD_FAILURE() << "no trial " << id;
  return 0;
}

// Suggest's trial values and the diagnostics' actual values of the same snapshot, by coded settings order.
void ExpectSuggestSeesTheModelsData(const ModelSnapshot& snapshot, double expected_value_of_corrected) {
  const ResponseModel* m = snapshot.Find("success");
  ASSERT_NE(m, nullptr);
  ASSERT_TRUE(m->estimable);
  const Analysis* full = m->Full();
  ASSERT_NE(full, nullptr);
  const StudyState state = SuggestState(snapshot, snapshot.study->responses[0]);
  ASSERT_EQ(state.trials.size(), full->diagnostics.size());
  for (size_t i = 0; i < state.trials.size(); ++i) {
    EXPECT_EQ(state.trials[i].y, full->diagnostics[i].actual) << "trial " << full->diagnostics[i].run;
    if (full->diagnostics[i].run == kCorrectedTrial) {
      EXPECT_EQ(state.trials[i].y, expected_value_of_corrected);
    }
  }
  ASSERT_TRUE(state.analysis.has_value());
  ExpectSameCoefficients(*state.analysis, *full);
}

TEST(ModelCacheTest, SuggestionsAfterACorrectionSeeTheDataTheModelWasFittedOn) {
  const Study study = SeedStudy();
  std::vector<Trial> trials = SeedTrials();
  ModelCache cache(nullptr);
  cache.Load(study, trials);
  std::shared_ptr<const ModelSnapshot> before = cache.Get(1);
  ASSERT_NE(before, nullptr);
  const double original = ValueOf(trials, kCorrectedTrial);

  // The correction commits after `before` was taken (a reader still holds it, as GET /suggestions did while it
  // re-read the trials with SQL).
  Trial corrected = Amended(trials[kCorrectedTrial - 1], 18);
  corrected.data.responses["success"].value = original + kCorrection;
  cache.Apply({Change{1, std::nullopt, {corrected}}});
  std::shared_ptr<const ModelSnapshot> after = cache.Get(1);
  ASSERT_EQ(after->version, 18);

  ExpectSuggestSeesTheModelsData(*before, original);
  ExpectSuggestSeesTheModelsData(*after, original + kCorrection);
  EXPECT_EQ(before->trials[kCorrectedTrial - 1].data.responses.at("success").value, original);
  EXPECT_EQ(after->trials[kCorrectedTrial - 1].data.responses.at("success").value, original + kCorrection);
}

TEST(ModelCacheTest, RefitAfterExclusionCorrectionAndInclusionIsAnalyzeOfTheSameTrials) {
  const Study study = SeedStudy();
  std::vector<Trial> trials = SeedTrials();
  ModelCache cache(nullptr);
  cache.Load(study, trials);
  std::int64_t row = 17;
  // Exclude trial 3, correct trial 5, correct trial 9's settings, include trial 3 again: one commit each.
  Trial excluded = Amended(trials[2], ++row);
  excluded.excluded = true;
  Trial corrected = Amended(trials[4], ++row);
  corrected.data.responses["success"].value += kCorrection;
  Trial moved = Amended(trials[8], ++row);
  moved.data.settings = {3.1, 150, 45};
  Trial included = Amended(excluded, ++row);
  included.excluded = false;
  std::map<std::int64_t, Trial> current;
  for (const Trial& t : trials) current[t.id] = t;
  for (const Trial& change : {excluded, corrected, moved, included}) {
    cache.Apply({Change{1, std::nullopt, {change}}});
    current[change.id] = change;
    std::shared_ptr<const ModelSnapshot> s = cache.Get(1);
    ASSERT_EQ(s->version, change.cursor);
    Dataset data;
    data.factors = study.factors;
    data.response = "success";
    for (const auto& [id, t] : current) {
      if (std::optional<Observation> o = TrialObservation(study, t, "success")) data.runs.push_back(*o);
    }
    StatusOr<Analysis> expected = Analyze(data, AnalysisOptions{});
    ASSERT_TRUE(expected.ok());
    const ResponseModel* m = s->Find("success");
    ASSERT_TRUE(m && m->estimable);
    EXPECT_EQ(m->n, static_cast<int>(data.runs.size()));
    EXPECT_EQ(s->active_trials, static_cast<int>(data.runs.size()));
    const Analysis* incremental = m->Incremental();  // the O(p^3) refit
    ASSERT_NE(incremental, nullptr);
    ExpectSameCoefficients(*incremental, *expected);
    EXPECT_NEAR(incremental->fit.r2, expected->fit.r2, kIdentityTolerance);
    EXPECT_TRUE(std::isnan(incremental->fit.press));  // not computed at publication
    const Analysis* full = m->Full();               // computed now, from the snapshot's trials
    ExpectSameCoefficients(*full, *expected);
    ExpectIdentical("PRESS", full->fit.press, expected->fit.press);
    ExpectIdentical("pred R2", full->fit.pred_r2, expected->fit.pred_r2);
    ASSERT_EQ(full->diagnostics.size(), expected->diagnostics.size());
    for (size_t i = 0; i < full->diagnostics.size(); ++i) {
      EXPECT_EQ(full->diagnostics[i].run, expected->diagnostics[i].run);
      ExpectIdentical("Cook's distance", full->diagnostics[i].cooks_distance, expected->diagnostics[i].cooks_distance);
    }
  }
}

// The incremental analysis waits until after the writers' answers (Settle), and it is still the analysis of its own
// version when nobody asked for it before the next change: the next Apply settles it before changing the live state.
TEST(ModelCacheTest, IncrementalAnalysisOfAVersionAskedForAfterLaterChangesIsItsOwn) {
  const Study study = SeedStudy();
  std::vector<Trial> trials = SeedTrials();
  ModelCache cache(nullptr);
  cache.Load(study, {trials.begin(), trials.end() - 1});  // 16 of the 17 runs
  std::shared_ptr<const ModelSnapshot> sixteen = cache.Get(1);
  cache.Apply({Change{1, std::nullopt, {trials.back()}}});
  std::shared_ptr<const ModelSnapshot> seventeen = cache.Get(1);
  Trial excluded = Amended(trials[0], 18);
  excluded.excluded = true;
  cache.Apply({Change{1, std::nullopt, {excluded}}});
  cache.Settle();
  std::vector<Observation> runs;
  for (const Trial& t : trials) runs.push_back(*TrialObservation(study, t, "success"));
  // Each snapshot with the runs it was fitted on: runs[first .. last).
  const struct {
    std::shared_ptr<const ModelSnapshot> snapshot;
    int first, last;
  } versions[] = {{sixteen, 0, 16}, {seventeen, 0, 17}, {cache.Get(1), 1, 17}};
  for (const auto& v : versions) {
    Dataset data;
    data.factors = study.factors;
    data.response = "success";
    data.runs.assign(runs.begin() + v.first, runs.begin() + v.last);
    StatusOr<Analysis> expected = Analyze(data, AnalysisOptions{});
    ASSERT_TRUE(expected.ok());
    const ResponseModel* m = v.snapshot->Find("success");
    ASSERT_TRUE(m && m->estimable);
    const Analysis* incremental = m->Incremental();
    ASSERT_NE(incremental, nullptr);
    EXPECT_EQ(incremental->n, v.last - v.first);
    ExpectSameCoefficients(*incremental, *expected);
  }
}

TEST(ModelCacheTest, BodiesLeaveDiagnosticsOutUnlessAsked) {
  ModelCache cache(nullptr);
  cache.Load(SeedStudy(), SeedTrials());
  const ResponseModel* m = cache.Get(1)->Find("success");
  ASSERT_NE(m, nullptr);
  const nlohmann::json plain = nlohmann::json::parse(m->Body(false));
  const nlohmann::json with = nlohmann::json::parse(m->Body(true));
  EXPECT_TRUE(plain["diagnostics"].is_null());
  ASSERT_EQ(with["diagnostics"].size(), 17u);
  EXPECT_EQ(with["diagnostics"][16]["run"], 17);
  nlohmann::json rest = with;
  rest["diagnostics"] = nullptr;
  EXPECT_EQ(rest, plain);  // everything else the same
  EXPECT_NE(m->Etag(true, false), m->Etag(false, false));
  EXPECT_NE(m->Etag(false, true), m->Etag(false, false));
  EXPECT_FALSE(m->GzipBody(false).empty());
  EXPECT_EQ(static_cast<unsigned char>(m->GzipBody(false)[0]), 0x1f);  // gzip magic (RFC 1952)
  EXPECT_EQ(static_cast<unsigned char>(m->GzipBody(false)[1]), 0x8b);
}

TEST(ModelCacheTest, DefaultFamilyWithoutTrialsIsLeastSquares) {
  ModelCache cache(nullptr);
  cache.Load(SeedStudy(), {});
  std::shared_ptr<const ModelSnapshot> s = cache.Get(1);
  ASSERT_NE(s, nullptr);
  const ResponseModel* m = s->Find("success");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->kinds.counts, 0);
  EXPECT_EQ(m->kinds.numbers, 0);
  EXPECT_EQ(m->default_family, std::nullopt);
  EXPECT_EQ(DefaultResponseFamily(*s, "success"), std::nullopt);
}

// The snapshot's default follows the trials of its own version, and whenever it is the logit surface that surface
// can be fitted on the same version (and when it is not, the surface cannot).
TEST(ModelCacheTest, ImpliedDefaultFamilyFollowsTheVersionsTrials) {
  const Study study = SeedStudy();
  const std::vector<Trial> trials = AsCounts(SeedTrials());
  ModelCache cache(nullptr);
  cache.Load(study, trials);
  std::shared_ptr<const ModelSnapshot> counts = cache.Get(1);
  const ResponseModel* m = counts->Find("success");
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->kinds.counts, 17);
  EXPECT_EQ(m->kinds.numbers, 0);
  EXPECT_EQ(m->default_family, BinomialFamily::kQuasiBinomial);
  EXPECT_NE(m->Binomial(BinomialFamily::kQuasiBinomial), nullptr);
  StatusOr<StudySuggestionTarget> target = SuggestionTargetOf(*counts->study);
  ASSERT_TRUE(target.ok());
  EXPECT_EQ(DefaultTargetFamily(*counts, *target), BinomialFamily::kQuasiBinomial);
  std::optional<BinomialFamily> used;
  std::string fallback;
  StatusOr<StudyState> state = DefaultTargetState(*counts, *target, &used, &fallback);
  ASSERT_TRUE(state.ok()) << state.status().ToString();
  EXPECT_EQ(used, BinomialFamily::kQuasiBinomial);
  EXPECT_TRUE(fallback.empty()) << fallback;
  EXPECT_TRUE(state->binomial.has_value());

  // One trial corrected to a plain number: least squares, and the logit surface of this version cannot be fitted.
  Trial plain = Amended(trials[kPlainTrial - 1], 18);
  plain.data.responses["success"] = ResponseValue{kPlainValue, std::nullopt, std::nullopt};
  cache.Apply({Change{1, std::nullopt, {plain}}});
  std::shared_ptr<const ModelSnapshot> mixed = cache.Get(1);
  m = mixed->Find("success");
  EXPECT_EQ(m->kinds.counts, 16);
  EXPECT_EQ(m->kinds.numbers, 1);
  EXPECT_EQ(m->default_family, std::nullopt);
  EXPECT_EQ(m->Binomial(BinomialFamily::kQuasiBinomial), nullptr);
  EXPECT_EQ(DefaultTargetFamily(*mixed, *target), std::nullopt);
  // The earlier version keeps its own default.
  EXPECT_EQ(counts->Find("success")->default_family, BinomialFamily::kQuasiBinomial);

  // That trial excluded: every active trial is a count again.
  Trial excluded = Amended(plain, 19);
  excluded.excluded = true;
  cache.Apply({Change{1, std::nullopt, {excluded}}});
  m = cache.Get(1)->Find("success");
  EXPECT_EQ(m->kinds.counts, 16);
  EXPECT_EQ(m->kinds.numbers, 0);
  EXPECT_EQ(m->default_family, BinomialFamily::kQuasiBinomial);
  EXPECT_NE(m->Binomial(BinomialFamily::kQuasiBinomial), nullptr);

  // Included again and corrected back to a count, in one commit: 17 counts.
  Trial back = Amended(excluded, 20);
  back.excluded = false;
  back.data.responses["success"] = trials[kPlainTrial - 1].data.responses.at("success");
  cache.Apply({Change{1, std::nullopt, {back}}});
  m = cache.Get(1)->Find("success");
  EXPECT_EQ(m->kinds.counts, 17);
  EXPECT_EQ(m->kinds.numbers, 0);
  EXPECT_EQ(m->default_family, BinomialFamily::kQuasiBinomial);
}

// A study whose responses change (SetStudy rebuilds the fits) recounts the kinds from every trial: the same counts
// as one built incrementally.
TEST(ModelCacheTest, ValueKindsAreRecountedWhenTheResponsesChange) {
  Study study = SeedStudy();
  ModelCache cache(nullptr);
  cache.Load(study, AsCounts(SeedTrials()));
  ResponseDef force;
  force.key = "force";
  study.responses.push_back(force);
  cache.Apply({Change{1, study, {}}});
  std::shared_ptr<const ModelSnapshot> s = cache.Get(1);
  EXPECT_EQ(s->Find("success")->kinds.counts, 17);
  EXPECT_EQ(s->Find("success")->default_family, BinomialFamily::kQuasiBinomial);
  EXPECT_EQ(s->Find("force")->kinds.counts, 0);
  EXPECT_EQ(s->Find("force")->default_family, std::nullopt);
}

// A declared proportion is the logit surface before its first trial (GET /suggestions falls back to the Gaussian
// surrogate then, DefaultTargetState).
TEST(ModelCacheTest, DeclaredProportionDefaultsToTheQuasiBinomialBeforeAnyTrial) {
  Study study = SeedStudy();
  study.responses[0].kind = "proportion";
  ModelCache cache(nullptr);
  cache.Load(study, {});
  EXPECT_EQ(cache.Get(1)->Find("success")->default_family, BinomialFamily::kQuasiBinomial);
}

}  // namespace
}  // namespace fieldtune
