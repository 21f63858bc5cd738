// Suggestions: which trials to run next in a study (planned, confirm, augment, explore, relocate), each with its
// predicted value, uncertainty and a short explanation, and the recommended setting the suggestions are built around.
// Value types and pure functions; deterministic for the same StudyState; thread-safe (no shared state).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/analysis.h"
#include "core/desirability.h"
#include "core/factor.h"
#include "core/fitted_model.h"
#include "core/region.h"
#include "core/status.h"

namespace fieldtune {

// One planned run of the study's design. Done runs have a trial; the others are pending.
struct StudyRun {
  int run_order = 0;          // 1-based; planned suggestions follow it
  std::vector<double> coded;  // one coded value per factor
  bool done = false;
};

// One observed trial of the response (coded settings, value). `confirmation` marks trials run as confirmations of the
// recommended setting (they are fitted like any other trial).
struct StudyTrial {
  std::vector<double> coded;
  double y = 0.0;
  bool confirmation = false;
};

// Everything Suggest looks at. A plain value: the caller (server, simulator) builds it from the store.
struct StudyState {
  std::vector<Factor> factors;
  Region region;                              // where suggestions may go (coded cube or sphere, natural constraints)
  std::vector<StudyRun> design;               // the planned design runs with their done/pending status
  std::vector<std::vector<double>> pending;   // other runs on the sheet not yet done (e.g. accepted suggestions)
  std::vector<StudyTrial> trials;
  std::string response = "y";
  Goal goal = Goal::kMaximize;                // kMaximize or kMinimize (other goals are treated as maximize)
  // Engineering limits in coded units of the design's coding (a relocation may step outside the region up to these,
  // still obeying the region's linear constraints); empty = the region is the engineering limit.
  std::vector<double> engineering_low, engineering_high;
  // The current analysis of `trials` with the study's model; when absent Suggest fits a full quadratic itself.
  std::optional<Analysis> analysis;
};

enum class SuggestionReason { kPlanned, kConfirm, kAugment, kExplore, kRelocate };
const char* SuggestionReasonName(SuggestionReason reason);  // "planned", "confirm", "augment", "explore", "relocate"

struct Suggestion {
  SuggestionReason reason = SuggestionReason::kPlanned;
  std::vector<double> coded;
  std::vector<double> actual;  // natural units
  int run_order = 0;           // planned runs: the design's run order; 0 otherwise
  // Prediction of the model that chose the point (the quadratic, or the local model when the quadratic is
  // inadequate). NaN when no model is estimable yet.
  double predicted = 0.0;
  double se = 0.0;  // SE of the predicted mean
  double ci_low = 0.0, ci_high = 0.0, pi_low = 0.0, pi_high = 0.0;
  double expected_improvement = 0.0;  // explore (and confirm/relocate where computed); 0 otherwise
  std::string explanation;            // one short human sentence
};

// Whether the confirmation trials agree with the model: their mean against the PI for the mean of m runs.
struct ConfirmationReport {
  int m = 0;                        // confirmation trials
  double mean = 0.0;                // their mean
  double predicted = 0.0;           // model mean at their setting (fitted without them)
  double pi_low = 0.0, pi_high = 0.0;
  bool inside = false;
};

struct SuggestOptions {
  int confirm_replicates = 3;        // confirm runs suggested at the recommended setting
  double lof_alpha = 0.10;           // lack of fit counts as significant below this p
  double min_distance = 0.15;        // coded distance: no suggestion closer than this to a pending or chosen point
  double confirm_ei_fraction = 0.05; // confirm instead of explore when the best EI < this * sigma
  double trust_radius = 0.6;         // coded radius of the local model's trust region
  // Log marginal-likelihood gain of a GP on the quadratic's residuals over noise alone above which the quadratic
  // counts as inadequate (about a likelihood-ratio test at 5 % for this many parameters).
  double residual_evidence = 1.0;
  int halton_candidates = 256;       // space-filling candidates added to the 5^k grid (3^k for k > 4)
  double confidence = 0.95;
};

// Which model drove the suggestions.
enum class SuggestModel { kNone, kQuadratic, kLocal };
const char* SuggestModelName(SuggestModel model);  // "none", "quadratic", "local_gp"

struct SuggestResult {
  std::vector<Suggestion> suggestions;  // at most `count`, in the order to run them
  SuggestModel model = SuggestModel::kNone;
  bool quadratic_adequate = false;      // estimable, no significant lack of fit, predicted R² >= 0, no residual GP
  std::string adequacy_note;            // why the quadratic is (not) trusted
  // The recommended setting; empty when no model is estimable. Adequate quadratic: the maximum over the region of the
  // quadratic corrected by a GP on its residuals, searched from the quadratic's own optimum (core/optimize.h), so it
  // stays there unless the residuals near it say otherwise. Inadequate: the local model's best predicted setting in
  // its trust region.
  std::vector<double> recommended_coded;
  std::vector<double> recommended_actual;
  double recommended_predicted = 0.0;
  bool recommended_on_boundary = false;
  std::optional<ConfirmationReport> confirmation;
};

// Up to `count` suggestions for `state`. Rules, in order: the design's pending runs in run order (planned); while the
// quadratic cannot be estimated, D-optimal augmentation points from a candidate grid (augment); when the quadratic is
// adequate, expected improvement under the posterior of its coefficients (explore), confirmation replicates at its
// optimum once nothing promises a gain (confirm), and steps along the ridge path when the optimum is on the boundary
// and the engineering limits allow (relocate); when it is inadequate, expected improvement under a local
// Gaussian-process model (quadratic trend + squared-exponential residual) inside a trust region around the best
// observed setting (explore), plus one augment point when count > 1. Never returns a point within
// options.min_distance of a pending run (other than the planned runs themselves) or of another suggestion.
// InvalidArgument for bad factors, settings of the wrong size, count < 1 or bad options.
StatusOr<SuggestResult> Suggest(const StudyState& state, int count, const SuggestOptions& options = {});

// Expected improvement of a normal N(mu, sigma²) over the incumbent f_star (maximisation):
// (mu - f_star) Phi(z) + sigma phi(z), z = (mu - f_star) / sigma; max(mu - f_star, 0) when sigma = 0.
double ExpectedImprovement(double mu, double sigma, double f_star);

// Greedy D-optimal augmentation: from `candidates`, picks `count` points one at a time, each maximising det(X'X + λI)
// of the model `terms` over `existing` + the points picked so far (λ = 1e-6 regularises a singular start).
std::vector<std::vector<double>> AugmentDOptimal(const std::vector<Term>& terms,
                                                 const std::vector<std::vector<double>>& existing,
                                                 const std::vector<std::vector<double>>& candidates, int count);

// Candidate set of a study: the 5^k grid (3^k for k > 4) and `halton` Halton points over the region's box, keeping only
// points inside the region. Deterministic.
std::vector<std::vector<double>> CandidateSet(const Region& region, const std::vector<Factor>& factors, int halton);

}  // namespace fieldtune
