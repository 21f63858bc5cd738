// Suggestions: which trials to run next in a study (planned, confirm, augment, explore, relocate), each with its
// predicted value, uncertainty and a short explanation, and the one recommendation (the best setting under the
// study's surrogate, core/surrogate.h) the suggestions are built around. Value types and pure functions;
// deterministic for the same StudyState; thread-safe (no shared state).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/analysis.h"
#include "core/binomial_model.h"
#include "core/desirability.h"
#include "core/factor.h"
#include "core/fitted_model.h"
#include "core/point_class.h"
#include "core/region.h"
#include "core/status.h"
#include "core/surrogate.h"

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
  // > 0 when y is a success rate of this many attempts (y = proportion_scale * successes / attempts): its binomial
  // variance is part of the trial's noise. 0 for a measured value.
  int attempts = 0;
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
  // The current analysis of `trials` with the study's model; when absent Suggest fits a full quadratic itself. Its
  // terms are the surrogate's trend when it has no aliased terms (else the full quadratic).
  std::optional<Analysis> analysis;
  // The response's physical bounds (e.g. 0 and 100 for a success rate in percent): estimates and intervals stay
  // inside them (core/bounded_interval.h).
  std::optional<double> min_value, max_value;
  // Response units of a proportion of 1 for trials with attempts (100: success rates in percent).
  double proportion_scale = 100.0;
  // Each factor's resolution in natural units (core/setting_step.h; 0: none), empty for none: every suggestion but a
  // planned run is rounded to it (inside the region; see Suggest) and predicted at the rounded setting.
  std::vector<double> step;
  // The binomial (logit) surface of a success rate fitted to `trials` (core/binomial_glm.h; every trial with its
  // attempts, y in units of proportion_scale): when set it is the surrogate (Surrogate::FromBinomial) instead of the
  // Gaussian process, so the recommendation, every prediction and the acquisition come from the GLM, with intervals
  // on the logit scale inside 0..proportion_scale (min_value and max_value are then taken as 0 and the scale).
  std::optional<BinomialModel> binomial;
};

enum class SuggestionReason { kPlanned, kConfirm, kAugment, kExplore, kRelocate };
const char* SuggestionReasonName(SuggestionReason reason);  // "planned", "confirm", "augment", "explore", "relocate"

struct Suggestion {
  SuggestionReason reason = SuggestionReason::kPlanned;
  std::vector<double> coded;
  std::vector<double> actual;  // natural units
  int run_order = 0;           // planned runs: the design's run order; 0 otherwise
  // The surrogate's prediction at the point (posterior mean inside the physical bounds, its SD, CI and PI; for confirm
  // the PI is for the mean of the replicates). NaN when no surrogate is fitted or for planned runs while the quadratic
  // is not estimable.
  double predicted = 0.0;
  double se = 0.0;  // SE of the predicted mean
  double ci_low = 0.0, ci_high = 0.0, pi_low = 0.0, pi_high = 0.0;
  // explore (and a confirm chosen as the most promising run): the knowledge gradient, the expected rise of the best
  // posterior mean (the recommendation's predicted value) after this one run; 0 otherwise.
  double expected_improvement = 0.0;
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
  double lof_alpha = 0.10;           // lack of fit counts as significant below this p (reported, see quadratic_adequate)
  double min_distance = 0.15;        // coded distance: no suggestion closer than this to a pending or chosen point
  // Confirm instead of explore when the best knowledge gradient (the expected rise of the best posterior mean, the
  // answer, after one run; core/knowledge_gradient.h) is below this fraction of one run's noise SD. Only the final
  // answer counts (simple regret), so any run that can still move it is worth more than a replicate the answer does
  // not need; 1/1000 of the noise is nothing a season of trials could ever show, i.e. "no setting promises a gain".
  // (The name is kept from the expected-improvement rule this replaced.)
  double confirm_ei_fraction = 0.001;
  int halton_candidates = 256;       // space-filling candidates added to the grid of the search (core/suggest_search.h)
  double confidence = 0.95;
  // Surrogate hyperparameters of an earlier call on the same study (SuggestResult::recommendation.hyperparameters):
  // the MAP search starts there (faster; the server caches them). Those of the same surface: the Gaussian surrogate's
  // for the Gaussian surrogate, the logit surface's (logit units) with StudyState::binomial.
  std::optional<SurrogateHyperparameters> warm_start;
  int max_fit_trials = 40;           // trials the MAP search's likelihood uses (SurrogateOptions::max_fit_trials)

  // OK when usable; otherwise InvalidArgument naming the field.
  Status Validate(int k) const;
};

// Which model drove the suggestions. kLocal is no longer produced (the local trust-region model was replaced by the
// surrogate over the whole region); it stays for callers that still name it.
// kBinomial: the surrogate is StudyState::binomial's logit surface.
enum class SuggestModel { kNone, kQuadratic, kLocal, kSurrogate, kBinomial };
// "none", "quadratic", "local_gp", "surrogate", "binomial_glm"
const char* SuggestModelName(SuggestModel model);

// The best setting known now: the maximum (minimum for kMinimize) of the surrogate's posterior mean over the region.
// The posterior mean and not a lower-confidence bound: only the final recommendation counts (simple regret), and
// the setting with the highest expected response is the one that maximises the expected response of what is run
// (a lower bound would trade expected value for certainty the user can read from the CI); the flags say when it
// rests on extrapolation. Estimates, CI and PI inside the physical bounds.
struct Recommendation {
  std::vector<double> coded;   // empty when no surrogate can be fitted yet
  std::vector<double> actual;  // natural units
  double predicted = 0.0;      // posterior mean, inside the physical bounds
  double se = 0.0;             // posterior SD of the mean response
  double ci_low = 0.0, ci_high = 0.0, pi_low = 0.0, pi_high = 0.0;  // PI for the mean of m new runs
  int m = 1;
  double leverage = 0.0;       // of the surrogate's polynomial trend (the design hull's measure)
  PointFlags flags;
  std::string rule = "posterior_mean";
  std::string trend;           // the trend's model order name or "custom" (core/terms.h)
  std::string explanation;     // one short sentence
  std::optional<SurrogateHyperparameters> hyperparameters;  // of the surrogate (a warm start for the next call)
  bool empty() const { return coded.empty(); }
};

struct SuggestResult {
  std::vector<Suggestion> suggestions;  // at most `count`, in the order to run them
  SuggestModel model = SuggestModel::kNone;
  bool quadratic_adequate = false;      // estimable, no significant lack of fit, predicted R² >= 0 (reported only)
  std::string adequacy_note;            // why the quadratic is (not) trusted
  // The recommendation (see Recommendation; the same object Recommend() returns), and its setting, prediction and
  // boundary flag repeated in the older fields.
  Recommendation recommendation;
  std::vector<double> recommended_coded;
  std::vector<double> recommended_actual;
  double recommended_predicted = 0.0;
  bool recommended_on_boundary = false;
  std::optional<ConfirmationReport> confirmation;
};

// Up to `count` suggestions for `state`. Rules, in order: the design's pending runs in run order (planned); while the
// quadratic cannot be estimated, D-optimal augmentation points from a candidate grid (augment); then, from the
// study's surrogate (core/surrogate.h) over the whole region: steps along the quadratic's ridge path beyond the region
// when the recommendation is on its boundary and the engineering limits allow (relocate);
// the knowledge gradient (explore: the run whose outcome is expected to raise the best posterior mean over the
// region most, core/knowledge_gradient.h; a pick at the recommendation is a confirm; one per batch, the rest of a batch
// by the kriging believer); confirmation replicates at the recommendation once no setting promises a gain (confirm);
// further explore picks to fill the batch; and, rather than an empty answer, one more replicate at the
// recommendation. Never returns a point within options.min_distance of a pending run (other than the planned runs
// themselves) or of another suggestion; explore picks also keep that distance from every trial. With state.step, a
// suggestion's settings are the nearest multiples of the steps; when that point leaves the region (a sphere, a
// constraint; a relocation: its engineering limits), the multiples towards the design centre; when that leaves it
// too, the setting unrounded. InvalidArgument for
// bad factors, settings of the wrong size, non-finite values, negative attempts, count < 1 or bad options.
StatusOr<SuggestResult> Suggest(const StudyState& state, int count, const SuggestOptions& options = {});

// The recommendation alone (what /optimum and /suggestions both report): fits the study's surrogate and maximises
// its posterior mean over the region. The trend is the analysis' model when it has no aliased terms, else the full
// quadratic, falling back to the linear and mean models while the trials cannot estimate it; an empty
// Recommendation when not even the mean has residual df. InvalidArgument as Suggest.
StatusOr<Recommendation> Recommend(const StudyState& state, const SuggestOptions& options = {});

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
