// The suggestion rules (core/suggest_rules.h): planned runs, D-optimal augmentation, ridge relocation, expected
// improvement under the surrogate with the kriging believer, confirmation replicates, and the confirmation report.
#include "core/suggest_rules.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/quadratic_surface.h"

namespace fieldtune::suggest_internal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr double kSameSetting = 1e-6;  // coded distance below which two settings are the same
// Ridge steps at 1.25, 1.5, ... times the recommendation's radius: a quarter of the radius per step keeps each step
// within about one design spacing of the last, where the quadratic's extrapolation is still worth a run.
constexpr double kRelocateStep = 0.25;

std::string Format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c);
  return buf;
}

const AnovaRow* FindRow(const Analysis& a, const std::string& source) {
  for (const AnovaRow& row : a.anova) {
    if (row.source == source) return &row;
  }
  return nullptr;
}

}  // namespace

Context::Context(const StudyState& s, const SuggestOptions& o)
    : state(s), options(o), region(s.region, s.factors), sign(s.goal == Goal::kMinimize ? -1.0 : 1.0) {}

bool Context::Free(const Point& x) const {
  return std::none_of(blocked.begin(), blocked.end(),
                      [&](const Point& b) { return Distance(x, b) < options.min_distance; });
}

bool Context::Unobserved(const Point& x) const {
  return std::none_of(state.trials.begin(), state.trials.end(),
                      [&](const StudyTrial& t) { return Distance(x, t.coded) < options.min_distance; });
}

Suggestion Context::Make(SuggestionReason reason, const Point& coded) const {
  Suggestion s;
  s.reason = reason;
  s.coded = coded;
  s.actual = ToNatural(state.factors, coded);
  s.predicted = s.se = s.ci_low = s.ci_high = s.pi_low = s.pi_high = kNaN;
  return s;
}

void FillFrom(const Recommendation& estimate, Suggestion* s) {
  s->predicted = estimate.predicted;
  s->se = estimate.se;
  s->ci_low = estimate.ci_low;
  s->ci_high = estimate.ci_high;
  s->pi_low = estimate.pi_low;
  s->pi_high = estimate.pi_high;
}

void AddPlanned(Context* ctx, const Surrogate* surrogate, int count) {
  std::vector<const StudyRun*> planned;
  for (const StudyRun& r : ctx->state.design) {
    if (!r.done) planned.push_back(&r);
  }
  std::stable_sort(planned.begin(), planned.end(),
                   [](const StudyRun* a, const StudyRun* b) { return a->run_order < b->run_order; });
  for (const StudyRun* r : planned) {
    if (ctx->Slots(count) <= 0) break;
    Suggestion s = ctx->Make(SuggestionReason::kPlanned, r->coded);
    s.run_order = r->run_order;
    if (surrogate != nullptr) FillFrom(EstimateAt(*surrogate, ctx->state, r->coded, 1), &s);
    s.explanation = "Planned design run " + std::to_string(r->run_order) + " of " +
                    std::to_string(ctx->state.design.size()) + ", not done yet.";
    ctx->result.suggestions.push_back(s);
  }
}

void AddAugment(Context* ctx, const std::vector<Term>& terms, int slots, const std::string& why) {
  std::vector<Point> existing;
  for (const StudyTrial& t : ctx->state.trials) existing.push_back(t.coded);
  for (const Point& b : ctx->blocked) existing.push_back(b);
  std::vector<Point> free;
  for (const Point& c : CandidateSet(ctx->state.region, ctx->state.factors, ctx->options.halton_candidates)) {
    if (ctx->Free(c)) free.push_back(c);
  }
  // One at a time, so every pick also keeps min_distance from the previous picks.
  for (int i = 0; i < slots; ++i) {
    const std::vector<Point> pick = AugmentDOptimal(terms, existing, free, 1);
    if (pick.empty()) break;
    Suggestion s = ctx->Make(SuggestionReason::kAugment, pick[0]);
    s.explanation = why + " D-optimal point for the " + std::to_string(terms.size()) + "-term model at " +
                    SettingText(ctx->state.factors, s.actual) + ".";
    ctx->result.suggestions.push_back(s);
    ctx->blocked.push_back(pick[0]);
    existing.push_back(pick[0]);
    std::erase_if(free, [&](const Point& c) { return Distance(c, pick[0]) < ctx->options.min_distance; });
  }
}

int AddRelocate(Context* ctx, const FittedModel& quadratic, const Surrogate& surrogate, int slots) {
  const StudyState& st = ctx->state;
  const Recommendation& rec = ctx->result.recommendation;
  const int k = static_cast<int>(st.factors.size());
  if (slots <= 0 || rec.empty() || !rec.flags.on_boundary || st.engineering_low.size() != static_cast<size_t>(k)) {
    return 0;
  }
  StatusOr<QuadraticSurface> surface = SurfaceFromCoefficients(quadratic.terms, quadratic.beta);
  if (!surface.ok()) return 0;
  double radius = 0.0;
  for (double c : rec.coded) radius += c * c;
  radius = std::sqrt(radius);
  std::vector<double> radii;
  for (int i = 1; i <= slots; ++i) radii.push_back(radius * (1.0 + kRelocateStep * i));
  StatusOr<std::vector<PathPoint>> path = RidgeAnalysis(*surface, st.factors, radii, ctx->sign > 0);
  if (!path.ok()) return 0;
  int added = 0;
  for (const PathPoint& pp : *path) {
    bool allowed = !ctx->region.Inside(pp.coded) && ctx->region.SatisfiesConstraints(pp.coded);
    for (int i = 0; i < k; ++i) {
      allowed = allowed && pp.coded[i] >= st.engineering_low[i] - kInsideTolerance &&
                pp.coded[i] <= st.engineering_high[i] + kInsideTolerance;
    }
    if (!allowed || !ctx->Free(pp.coded)) continue;
    Suggestion s = ctx->Make(SuggestionReason::kRelocate, pp.coded);
    FillFrom(EstimateAt(surrogate, st, pp.coded, 1), &s);
    s.explanation = "The recommendation lies on the region's boundary and the engineering limits allow more: step "
                    "along the quadratic's ridge path to radius " + Format("%.2f", pp.dist) + " at " +
                    SettingText(st.factors, s.actual) + "; centre a new design on the better of these steps.";
    ctx->result.suggestions.push_back(s);
    ctx->blocked.push_back(pp.coded);
    ++added;
  }
  return added;
}

Surrogate AddExplore(Context* ctx, Surrogate surrogate, int slots, double min_ei) {
  const Recommendation& rec = ctx->result.recommendation;
  if (rec.empty() || slots <= 0) return surrogate;
  // The incumbent is the best posterior mean over the region (the recommendation's), not the best observed value:
  // with noisy trials the best observation is biased upwards, and under simple regret a run only pays if it can
  // move the recommendation.
  const double f_star = ctx->sign * surrogate.Mean(rec.coded);
  const std::vector<Point> candidates =
      SearchCandidates(ctx->state.region, ctx->state.factors, ctx->options.halton_candidates);
  std::vector<double> candidate_means;
  surrogate.Sd(candidates, &candidate_means);
  for (int i = 0; i < slots; ++i) {
    auto ei = [&](const Point& x) {
      if (!ctx->region.Inside(x) || !ctx->Free(x) || !ctx->Unobserved(x)) return kNegInf;
      double mean = 0.0, sd = 0.0;
      surrogate.MeanSd(x, &mean, &sd);
      return ExpectedImprovement(ctx->sign * mean, sd, f_star);
    };
    // The candidates' EI in one batch (one triangular solve for all their SDs; their means do not change under the
    // believer), then the refinement point by point.
    std::vector<Point> allowed;
    std::vector<int> where;
    for (int c = 0; c < static_cast<int>(candidates.size()); ++c) {
      if (ctx->Free(candidates[c]) && ctx->Unobserved(candidates[c])) {
        allowed.push_back(candidates[c]);
        where.push_back(c);
      }
    }
    std::vector<double> scores(candidates.size(), kNegInf);
    const std::vector<double> sd = surrogate.Sd(allowed);
    for (size_t a = 0; a < allowed.size(); ++a) {
      scores[where[a]] = ExpectedImprovement(ctx->sign * candidate_means[where[a]], sd[a], f_star);
    }
    const std::optional<Point> best = Maximise(ei, candidates, ctx->region.Half(), &scores);
    if (!best) break;
    const double value = ei(*best);
    if (value < min_ei) break;
    if (Distance(*best, rec.coded) < ctx->options.min_distance) {
      // The most promising run is at the recommendation itself (typically a setting no run has visited): that run
      // is a confirmation, not a new setting.
      const int added = AddConfirm(ctx, surrogate, 1, value);
      if (added == 0) break;
      for (int r = 0; r < added; ++r) surrogate = surrogate.Believe(rec.coded);
      continue;
    }
    Suggestion s = ctx->Make(SuggestionReason::kExplore, *best);
    FillFrom(EstimateAt(surrogate, ctx->state, *best, 1), &s);
    s.expected_improvement = value;
    s.explanation = "Expected improvement " + Format("%.3g", value) + " over the recommendation's predicted " +
                    Format("%.4g", ctx->sign * f_star) + " under the surrogate, at " +
                    SettingText(ctx->state.factors, s.actual) +
                    Format(" (predicted %.4g, SD %.2g): ", s.predicted, s.se) +
                    (ctx->sign * surrogate.Mean(*best) >= f_star - s.se
                         ? "it may well beat the recommendation."
                         : "little is known there, and what is not known could beat the recommendation.");
    ctx->result.suggestions.push_back(s);
    ctx->blocked.push_back(*best);
    surrogate = surrogate.Believe(*best);
  }
  return surrogate;
}

int AddConfirm(Context* ctx, const Surrogate& surrogate, int slots, double expected_improvement) {
  const StudyState& state = ctx->state;
  const Recommendation& rec = ctx->result.recommendation;
  if (rec.empty() || slots <= 0) return 0;
  // Replicates stay on the setting of earlier confirmations when the recommendation has not moved away from it.
  Point at = rec.coded;
  for (const StudyTrial& t : state.trials) {
    if (t.confirmation && Distance(t.coded, rec.coded) < ctx->options.min_distance) at = t.coded;
  }
  int already = 0;
  for (const StudyTrial& t : state.trials) already += t.confirmation && Distance(t.coded, at) < kSameSetting;
  for (const Point& p : state.pending) already += Distance(p, at) < kSameSetting;
  for (const Suggestion& g : ctx->result.suggestions) {
    already += g.reason == SuggestionReason::kConfirm && Distance(g.coded, at) < kSameSetting;
  }
  // Replicates may coincide with each other and with pending runs at the same setting, nothing else may be near.
  const bool free = std::none_of(ctx->blocked.begin(), ctx->blocked.end(), [&](const Point& b) {
    const double d = Distance(b, at);
    return d >= kSameSetting && d < ctx->options.min_distance;
  });
  const int want = free ? std::min(slots, std::max(0, ctx->options.confirm_replicates - already)) : 0;
  if (want <= 0) return 0;
  const Recommendation one = EstimateAt(surrogate, state, at, 1);
  const Recommendation mean_of = EstimateAt(surrogate, state, at, already + want);
  for (int i = 0; i < want; ++i) {
    Suggestion s = ctx->Make(SuggestionReason::kConfirm, at);
    FillFrom(one, &s);
    s.pi_low = mean_of.pi_low;
    s.pi_high = mean_of.pi_high;
    s.expected_improvement = expected_improvement;
    s.explanation = "Confirmation replicate " + std::to_string(already + i + 1) + " of " +
                    std::to_string(ctx->options.confirm_replicates) + " at the recommended setting " +
                    SettingText(state.factors, s.actual) +
                    (expected_improvement > 0.0
                         ? Format(": the run that promises most (expected improvement %.3g) is the recommendation "
                                  "itself", expected_improvement)
                         : std::string(": no other setting promises a gain")) +
                    Format("; the mean of %.0f runs there should fall in %.4g–%.4g.", already + want, mean_of.pi_low,
                           mean_of.pi_high);
    ctx->result.suggestions.push_back(s);
  }
  if (std::none_of(ctx->blocked.begin(), ctx->blocked.end(), [&](const Point& b) { return Distance(b, at) < kSameSetting; })) {
    ctx->blocked.push_back(at);
  }
  return want;
}

StatusOr<Analysis> FitQuadratic(const StudyState& state, const std::vector<StudyTrial>& trials) {
  Dataset data;
  data.factors = state.factors;
  data.response = state.response;
  int run = 0;
  for (const StudyTrial& t : trials) data.runs.push_back({t.coded, 0, t.y, ++run});
  AnalysisOptions options;
  options.model.order = ModelOrder::kQuadratic;
  options.fit_summary = false;
  return Analyze(data, options);
}

bool Estimable(const Analysis& a) {
  return a.aliased.empty() && !a.fitted.empty() && a.fitted.df_residual > 0 && a.fitted.sigma2 > 0.0;
}

std::optional<ConfirmationReport> ReportConfirmation(const StudyState& state, double confidence) {
  std::vector<StudyTrial> confirm, others;
  for (const StudyTrial& t : state.trials) (t.confirmation ? confirm : others).push_back(t);
  if (confirm.empty()) return std::nullopt;
  const Point at = confirm.back().coded;
  std::vector<double> ys;
  for (const StudyTrial& t : confirm) {
    if (Distance(t.coded, at) < kSameSetting) ys.push_back(t.y);
  }
  StatusOr<Analysis> fit = FitQuadratic(state, others);
  if (!fit.ok() || !Estimable(*fit)) return std::nullopt;
  ConfirmationReport r;
  r.m = static_cast<int>(ys.size());
  for (double y : ys) r.mean += y / r.m;
  const Prediction p = Predict(fit->fitted, at, r.m, confidence);
  r.predicted = p.mean;
  r.pi_low = p.pi_low;
  r.pi_high = p.pi_high;
  r.inside = r.mean >= p.pi_low && r.mean <= p.pi_high;
  return r;
}

std::string AdequacyNote(const Analysis& fit, const SuggestOptions& options, bool* adequate) {
  const AnovaRow* lof = FindRow(fit, "lack_of_fit");
  const double lof_p = lof != nullptr ? lof->p : kNaN;
  const double pred_r2 = fit.fit.pred_r2;
  const bool lof_significant = std::isfinite(lof_p) && lof_p < options.lof_alpha;
  const bool pred_negative = std::isfinite(pred_r2) && pred_r2 < 0.0;
  *adequate = !lof_significant && !pred_negative;
  return Format("Lack of fit p = %.3g, predicted R² = %.3g: ", lof_p, pred_r2) +
         (*adequate ? "the quadratic is adequate." : "the quadratic is inadequate.");
}

}  // namespace fieldtune::suggest_internal
