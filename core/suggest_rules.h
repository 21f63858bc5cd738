// Private to core/suggest*.cc: the state the suggestion rules share (a Context) and the rules themselves — planned,
// augment, relocate, explore, confirm — each appending suggestions with their explanation. Not thread-safe (a Context
// belongs to one Suggest call).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/analysis.h"
#include "core/recommend_internal.h"
#include "core/suggest.h"
#include "core/suggest_search.h"
#include "core/surrogate.h"

namespace fieldtune::suggest_internal {

struct Context {
  const StudyState& state;
  const SuggestOptions& options;
  RegionTest region;
  std::vector<Point> blocked;  // pending runs and points already suggested
  double sign = 1.0;           // +1 maximise, -1 minimise
  SuggestResult result;

  Context(const StudyState& s, const SuggestOptions& o);
  int Slots(int count) const { return count - static_cast<int>(result.suggestions.size()); }
  // Not within min_distance of a pending run or an earlier suggestion.
  bool Free(const Point& x) const;
  // Not within min_distance of a trial: explore picks new settings, replicating one is the job of confirm.
  bool Unobserved(const Point& x) const;
  // A suggestion at `coded` with predictions NaN (filled by the rule, at the suggestion's `coded`): every reason but
  // kPlanned rounded to the factors' steps (Snap).
  Suggestion Make(SuggestionReason reason, const Point& coded) const;
  // `coded` rounded to the factors' steps (state.step) as Suggest says: the nearest multiples, else the multiples
  // towards the centre, while inside the region (`beyond_region`: a relocation, inside the constraints and the
  // engineering limits instead); else `coded` itself. `natural`, when given, gets the rounded natural settings.
  Point Snap(const Point& coded, bool beyond_region, std::vector<double>* natural = nullptr) const;
};

// Copies an estimate's prediction, SE, CI and PI into `s`.
void FillFrom(const Recommendation& estimate, Suggestion* s);

// The design's pending runs in run order, up to `count`; predictions from `surrogate` when given.
void AddPlanned(Context* ctx, const Surrogate* surrogate, int count);

// Up to `slots` greedy D-optimal points for `terms` among the free candidates; `why` opens each explanation.
void AddAugment(Context* ctx, const std::vector<Term>& terms, int slots, const std::string& why);

// Steps along the quadratic's ridge path beyond the region, inside the engineering limits and the linear constraints,
// when the recommendation is on the region's boundary. Returns the number added (at most `slots`).
int AddRelocate(Context* ctx, const FittedModel& quadratic, const Surrogate& surrogate, int slots);

// Knowledge-gradient picks over the region (core/knowledge_gradient.h: the expected rise of the best posterior mean
// over the candidates, the trials' settings and the recommendation after one run there), one at a time with the
// kriging believer, while the best gain is at least `min_gain`; a pick at the recommendation is a confirmation.
// Returns the surrogate after the believed picks.
Surrogate AddExplore(Context* ctx, Surrogate surrogate, int slots, double min_gain);

// Confirmation replicates at the recommendation (or at earlier confirmations near it), up to confirm_replicates in
// all (trials, pending runs and earlier suggestions there count), none when another run or suggestion lies within
// min_distance of it. `expected_improvement` > 0 when the recommendation itself is the most promising run. Returns
// the number added.
// With `beyond_replicates` the count of confirm_replicates is no limit (the last resort of a batch that would
// otherwise be empty).
int AddConfirm(Context* ctx, const Surrogate& surrogate, int slots, double expected_improvement = 0.0,
               bool beyond_replicates = false);

// Confirmation trials: their mean against the PI for the mean of m at their setting, from a quadratic fit without
// them.
std::optional<ConfirmationReport> ReportConfirmation(const StudyState& state, double confidence);

// The full quadratic fitted to `trials` (no diagnostics beyond predicted R²).
StatusOr<Analysis> FitQuadratic(const StudyState& state, const std::vector<StudyTrial>& trials);
bool Estimable(const Analysis& a);

// The lack-of-fit and predicted-R² verdict on the quadratic (*adequate), as a sentence. Reported only: the surrogate
// drives the suggestions whatever the verdict.
std::string AdequacyNote(const Analysis& fit, const SuggestOptions& options, bool* adequate);

}  // namespace fieldtune::suggest_internal
