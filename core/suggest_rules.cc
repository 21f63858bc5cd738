// The suggestion rules (core/suggest_rules.h): planned runs, D-optimal augmentation, ridge relocation, the knowledge
// gradient under the surrogate with the kriging believer, confirmation replicates, and the confirmation report.
#include "core/suggest_rules.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "core/knowledge_gradient.h"
#include "core/quadratic_surface.h"
#include "core/setting_step.h"

namespace fieldtune::suggest_internal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr double kSameSetting = 1e-6;  // coded distance below which two settings are the same
// Ridge steps at 1.25, 1.5, ... times the recommendation's radius: a quarter of the radius per step keeps each step
// within about one design spacing of the last, where the quadratic's extrapolation is still worth a run.
constexpr double kRelocateStep = 0.25;
// See AddExplore: settings this many posterior SDs below the best mean cannot become the best after one run.
constexpr double kPlausibleSds = 3.0;
constexpr double kInvSqrtTwoPi = 0.3989422804014327;  // phi(0)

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

Point Context::Snap(const Point& coded, bool beyond_region, std::vector<double>* natural) const {
  const std::vector<double> exact = ToNatural(state.factors, coded);
  if (natural != nullptr) *natural = exact;
  if (state.step.empty()) return coded;
  const size_t k = state.factors.size();
  auto allowed = [&](const Point& c) {
    if (!beyond_region) return region.Inside(c);
    bool ok = region.SatisfiesConstraints(c);
    for (size_t i = 0; ok && i < k && i < state.engineering_low.size(); ++i) {
      ok = c[i] >= state.engineering_low[i] - kInsideTolerance && c[i] <= state.engineering_high[i] + kInsideTolerance;
    }
    return ok;
  };
  std::vector<double> nearest = exact, inward = exact;
  for (size_t i = 0; i < k; ++i) {
    const double step = state.step[i];
    if (!(step > 0.0)) continue;
    nearest[i] = RoundToStep(exact[i], step);
    // The other neighbour on the grid when the nearest moved away from the centre.
    const double mid = state.factors[i].Mid();
    inward[i] = std::abs(nearest[i] - mid) > std::abs(exact[i] - mid)
                    ? RoundToStep(nearest[i] + (nearest[i] > exact[i] ? -step : step), step)
                    : nearest[i];
  }
  for (const std::vector<double>* candidate : {&nearest, &inward}) {
    Point c = ToCoded(state.factors, *candidate);
    if (allowed(c)) {
      if (natural != nullptr) *natural = *candidate;
      return c;
    }
  }
  return coded;
}

Suggestion Context::Make(SuggestionReason reason, const Point& coded) const {
  Suggestion s;
  s.reason = reason;
  if (reason == SuggestionReason::kPlanned) {
    s.coded = coded;
    s.actual = ToNatural(state.factors, coded);
  } else {
    s.coded = Snap(coded, reason == SuggestionReason::kRelocate, &s.actual);
  }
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
    ctx->blocked.push_back(s.coded);
    existing.push_back(s.coded);
    std::erase_if(free, [&](const Point& c) {
      return Distance(c, pick[0]) < ctx->options.min_distance || Distance(c, s.coded) < ctx->options.min_distance;
    });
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
    if (!ctx->Free(s.coded)) continue;
    FillFrom(EstimateAt(surrogate, st, s.coded, 1), &s);
    s.explanation = "The recommendation lies on the region's boundary and the engineering limits allow more: step "
                    "along the quadratic's ridge path to radius " + Format("%.2f", pp.dist) + " at " +
                    SettingText(st.factors, s.actual) + "; centre a new design on the better of these steps.";
    ctx->result.suggestions.push_back(s);
    ctx->blocked.push_back(s.coded);
    ++added;
  }
  return added;
}

Surrogate AddExplore(Context* ctx, Surrogate surrogate, int slots, double min_gain) {
  const Recommendation& rec = ctx->result.recommendation;
  if (rec.empty() || slots <= 0) return surrogate;
  // Where the best can move to: the candidates (grid + Halton over the whole region), the trials' settings and the
  // recommendation itself. Runs are chosen among the allowed candidates and the recommendation (a confirmation).
  // With factor steps the pick is made among the unrounded candidates and then rounded (Make), as every rule does.
  const std::vector<Point> candidates =
      SearchCandidates(ctx->state.region, ctx->state.factors, ctx->options.halton_candidates);
  std::vector<Point> set = candidates;
  for (const StudyTrial& t : ctx->state.trials) {
    if (ctx->region.Inside(t.coded)) set.push_back(t.coded);
  }
  set.push_back(rec.coded);
  const size_t rec_index = set.size() - 1;
  // Set once the recommendation cannot take another confirmation: explore then looks beyond min_distance of it.
  bool avoid_recommendation = false;
  auto allowed_at = [&](const Point& x) {
    return ctx->Free(x) && ctx->Unobserved(x) &&
           !(avoid_recommendation && Distance(x, rec.coded) < ctx->options.min_distance);
  };
  std::vector<bool> excluded(set.size(), false);  // candidates whose rounded setting is not allowed
  for (int i = 0; i < slots;) {
    // One cross-covariance of the whole set with the trials serves the SDs, the means and the covariances below.
    const SetPosterior posterior = surrogate.OnSet(set);
    const std::vector<double>& mean = posterior.mean();
    const std::vector<double>& sd = posterior.sd();
    const size_t m = set.size();
    double best_mean = kNegInf;
    for (size_t a = 0; a < m; ++a) best_mean = std::max(best_mean, ctx->sign * mean[a]);
    // The settings that can plausibly become the best after one run: one run moves a setting's mean by at most its
    // posterior SD times a standard normal, so a setting more than kPlausibleSds SDs below the best mean overtakes it
    // with probability below 0.14 % and adds nothing visible to the expectation.
    std::vector<size_t> plausible;
    for (size_t a = 0; a < m; ++a) {
      if (ctx->sign * mean[a] + kPlausibleSds * sd[a] >= best_mean) plausible.push_back(a);
    }
    // The runs to weigh: the allowed candidates, and the recommendation (a confirmation) unless it is avoided.
    std::vector<size_t> runs;
    for (size_t c = 0; c < m; ++c) {
      const bool allowed =
          c == rec_index ? !avoid_recommendation : c < candidates.size() && !excluded[c] && allowed_at(set[c]);
      if (allowed) runs.push_back(c);
    }
    const std::vector<double> cov = posterior.Covariance(plausible, runs);  // plausible x runs
    size_t best = m;
    double best_gain = kNegInf;
    // Each run's lines: the plausible settings' means and their slopes, the covariance with the run's outcome over
    // the SD of that outcome (and the run's own setting when it is not plausible).
    const size_t np = plausible.size();
    std::vector<double> slopes(runs.size() * (np + 1));
    std::vector<bool> own_line(runs.size(), false);
    std::vector<std::pair<double, size_t>> bound(runs.size());  // (an upper bound on the run's gain, r)
    for (size_t r = 0; r < runs.size(); ++r) {
      const size_t c = runs[r];
      const double denominator = std::sqrt(sd[c] * sd[c] + surrogate.RunVarianceAtMean(mean[c]));
      double* b = &slopes[r * (np + 1)];
      double lo = 0.0, hi = 0.0;
      bool has_c = false;
      for (size_t q = 0; q < np; ++q) {
        b[q] = ctx->sign * cov[q * runs.size() + r] / denominator;
        lo = q == 0 ? b[q] : std::min(lo, b[q]);
        hi = q == 0 ? b[q] : std::max(hi, b[q]);
        has_c = has_c || plausible[q] == c;
      }
      if (!has_c) {  // the run's own setting is always one the best can move to
        own_line[r] = true;
        b[np] = ctx->sign * sd[c] * sd[c] / denominator;
        lo = np == 0 ? b[np] : std::min(lo, b[np]);
        hi = np == 0 ? b[np] : std::max(hi, b[np]);
      }
      // E[max_i (a_i + b_i Z)] - max_i a_i <= E[max(b_max Z, b_min Z)] = (b_max - b_min) phi(0): the gain cannot
      // exceed it, so runs whose bound is below the best gain so far need no envelope (the same pick, found sooner).
      bound[r] = {denominator > 0.0 ? kInvSqrtTwoPi * (hi - lo) : kNegInf, r};
    }
    std::stable_sort(bound.begin(), bound.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    std::vector<double> lines_a, lines_b;
    for (const auto& [limit, r] : bound) {
      if (limit == kNegInf || !(limit >= best_gain * (1.0 - 1e-12))) break;
      const size_t c = runs[r];
      lines_a.clear();
      lines_b.clear();
      const double* b = &slopes[r * (np + 1)];
      for (size_t q = 0; q < np; ++q) {
        lines_a.push_back(ctx->sign * mean[plausible[q]]);
        lines_b.push_back(b[q]);
      }
      if (own_line[r]) {
        lines_a.push_back(ctx->sign * mean[c]);
        lines_b.push_back(b[np]);
      }
      const double gain = DiscreteKnowledgeGradient(lines_a, lines_b);
      // The largest gain; equal gains (to rounding) go to the earlier candidate, as in a scan in candidate order.
      const bool tie = best < m && std::abs(gain - best_gain) <= 1e-12 * std::abs(best_gain) + 1e-300;
      if (tie ? c < best : gain > best_gain) {
        best_gain = gain;
        best = c;
      }
    }
    if (best == m || best_gain < min_gain) break;
    if (best == rec_index || Distance(set[best], rec.coded) < ctx->options.min_distance) {
      // The most promising run is at the recommendation itself: that run is a confirmation, not a new setting.
      const int added = AddConfirm(ctx, surrogate, 1, best_gain);
      if (added == 0) {
        avoid_recommendation = true;  // replicates are done or blocked there: the next best elsewhere
        continue;
      }
      for (int r = 0; r < added; ++r) surrogate = surrogate.Believe(rec.coded);
      i += added;
      // One replicate per batch from here: the rest of the batch goes to other settings (a batch is run before its
      // results are known, and replicates beyond one are the confirm rule's, once nothing promises a gain).
      avoid_recommendation = true;
      continue;
    }
    Suggestion s = ctx->Make(SuggestionReason::kExplore, set[best]);
    if (!allowed_at(s.coded)) {
      // Rounded to the factors' steps onto a pending run, a trial or another pick: the next best instead (the
      // candidate is out of the runs from now on).
      excluded[best] = true;
      continue;
    }
    FillFrom(EstimateAt(surrogate, ctx->state, s.coded, 1), &s);
    s.expected_improvement = best_gain;
    s.explanation = "One run at " + SettingText(ctx->state.factors, s.actual) +
                    Format(" (predicted %.4g, SD %.2g) is expected to raise the best predicted value, now %.4g at the "
                           "recommendation, by ",
                           s.predicted, s.se, ctx->sign * best_mean) +
                    Format("%.3g (knowledge gradient under the surrogate): ", best_gain) +
                    (ctx->sign * surrogate.Mean(s.coded) >= best_mean - s.se
                         ? "it may well beat the recommendation."
                         : "little is known there, and what is not known could beat the recommendation.");
    ctx->result.suggestions.push_back(s);
    ctx->blocked.push_back(s.coded);
    surrogate = surrogate.Believe(s.coded);
    ++i;
  }
  return surrogate;
}

int AddConfirm(Context* ctx, const Surrogate& surrogate, int slots, double expected_improvement,
               bool beyond_replicates) {
  const StudyState& state = ctx->state;
  const Recommendation& rec = ctx->result.recommendation;
  if (rec.empty() || slots <= 0) return 0;
  // Replicates stay on the setting of earlier confirmations when the recommendation has not moved away from it.
  Point at = ctx->Snap(rec.coded, false);
  for (const StudyTrial& t : state.trials) {
    if (t.confirmation && Distance(t.coded, rec.coded) < ctx->options.min_distance) at = t.coded;
  }
  int already = 0;
  for (const StudyTrial& t : state.trials) already += t.confirmation && Distance(t.coded, at) < kSameSetting;
  for (const Point& p : state.pending) already += Distance(p, at) < kSameSetting;
  for (const Suggestion& g : ctx->result.suggestions) {
    already += g.reason == SuggestionReason::kConfirm && Distance(g.coded, at) < kSameSetting;
  }
  // Replicates may coincide with each other (this batch's confirms); nothing else may be within min_distance, not even
  // a pending run at the same setting (it is counted above, and more replicates wait until it is done).
  bool free = true;
  for (const Point& b : ctx->blocked) {
    if (Distance(b, at) >= ctx->options.min_distance) continue;
    const bool batch_confirm = std::any_of(ctx->result.suggestions.begin(), ctx->result.suggestions.end(),
                                           [&](const Suggestion& g) {
                                             return g.reason == SuggestionReason::kConfirm &&
                                                    Distance(g.coded, b) < kSameSetting;
                                           });
    free = free && batch_confirm;
  }
  const int want =
      !free ? 0 : beyond_replicates ? slots : std::min(slots, std::max(0, ctx->options.confirm_replicates - already));
  if (want <= 0) return 0;
  const Recommendation one = EstimateAt(surrogate, state, at, 1);
  const Recommendation mean_of = EstimateAt(surrogate, state, at, already + want);
  for (int i = 0; i < want; ++i) {
    Suggestion s = ctx->Make(SuggestionReason::kConfirm, at);
    FillFrom(one, &s);
    s.pi_low = mean_of.pi_low;
    s.pi_high = mean_of.pi_high;
    s.expected_improvement = expected_improvement;
    const int number = already + i + 1;
    s.explanation = (number <= ctx->options.confirm_replicates
                         ? "Confirmation replicate " + std::to_string(number) + " of " +
                               std::to_string(ctx->options.confirm_replicates)
                         : "Replicate " + std::to_string(number) + " (beyond the " +
                               std::to_string(ctx->options.confirm_replicates) + " confirmations)") +
                    " at the recommended setting " +
                    SettingText(state.factors, s.actual) +
                    (expected_improvement > 0.0
                         ? Format(": the run that promises most (knowledge gradient %.3g) is the recommendation "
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
