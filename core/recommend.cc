// The study's surrogate and its one recommendation: the posterior mean's maximum over the region, with SE, CI and PI
// inside the physical bounds and the honesty flags (core/suggest.h Recommend, core/recommend_internal.h).
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/bounded_interval.h"
#include "core/recommend_internal.h"

namespace fieldtune {
namespace suggest_internal {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
// The most factors Suggest and Recommend accept: a quadratic in 20 factors has 231 terms, already more runs than a
// field season holds.
constexpr size_t kMaxFactors = 20;

std::string Format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c);
  return buf;
}

std::string TrendName(const std::vector<Term>& trend, int k) {
  for (ModelOrder order : {ModelOrder::kMean, ModelOrder::kLinear, ModelOrder::kTwoFactorInteraction,
                           ModelOrder::kQuadratic, ModelOrder::kCubic}) {
    if (BuildTerms(order, k) == trend) return ModelOrderName(order);
  }
  return "custom";
}

double Sign(const StudyState& state) { return state.goal == Goal::kMinimize ? -1.0 : 1.0; }

}  // namespace

std::string SettingText(const std::vector<Factor>& factors, const Point& actual) {
  std::string s;
  for (size_t i = 0; i < factors.size(); ++i) {
    if (i > 0) s += ", ";
    s += factors[i].key + " " + Format("%.4g", actual[i]);
  }
  return s;
}

Status ValidateStudy(const StudyState& state, const SuggestOptions& options) {
  FIELDTUNE_RETURN_IF_ERROR(ValidateFactors(state.factors));
  FIELDTUNE_RETURN_IF_ERROR(ValidateRegion(state.region, state.factors));
  if (state.factors.size() > kMaxFactors) return InvalidArgumentError("suggest: at most 20 factors");
  const size_t k = state.factors.size();
  FIELDTUNE_RETURN_IF_ERROR(options.Validate(static_cast<int>(k)));
  auto bad_size = [k](const Point& x) { return x.size() != k; };
  for (const StudyRun& r : state.design) {
    if (bad_size(r.coded)) {
      return InvalidArgumentError("suggest: design run " + std::to_string(r.run_order) + " needs " +
                                  std::to_string(k) + " coded settings");
    }
  }
  for (const Point& p : state.pending) {
    if (bad_size(p)) return InvalidArgumentError("suggest: a pending run has the wrong number of settings");
  }
  for (const StudyTrial& t : state.trials) {
    if (bad_size(t.coded) || !std::isfinite(t.y)) {
      return InvalidArgumentError("suggest: a trial has the wrong number of settings or a non-finite value");
    }
    if (t.attempts < 0) return InvalidArgumentError("suggest: a trial's attempts must be >= 0");
  }
  if ((state.min_value && !std::isfinite(*state.min_value)) || (state.max_value && !std::isfinite(*state.max_value)) ||
      (state.min_value && state.max_value && !(*state.min_value < *state.max_value))) {
    return InvalidArgumentError("suggest: min_value and max_value must be finite with min_value < max_value");
  }
  if (!(state.proportion_scale > 0.0) || !std::isfinite(state.proportion_scale)) {
    return InvalidArgumentError("suggest: proportion_scale must be finite and > 0");
  }
  if (state.engineering_low.size() != state.engineering_high.size() ||
      (!state.engineering_low.empty() && state.engineering_low.size() != k)) {
    return InvalidArgumentError("suggest: engineering_low and engineering_high need one value per factor each");
  }
  if (!state.step.empty() && state.step.size() != k) return InvalidArgumentError("suggest: step needs one value per factor");
  for (double step : state.step) {
    if (!std::isfinite(step) || step < 0.0) return InvalidArgumentError("suggest: a step must be finite and >= 0");
  }
  return Status::Ok();
}

std::vector<Term> StudyTrend(const StudyState& state) {
  const int k = static_cast<int>(state.factors.size());
  if (state.analysis && state.analysis->aliased.empty() && !state.analysis->fitted.terms.empty() &&
      static_cast<int>(state.analysis->fitted.terms.front().powers.size()) == k) {
    return state.analysis->fitted.terms;
  }
  return BuildTerms(ModelOrder::kQuadratic, k);
}

std::optional<Surrogate> FitStudySurrogate(const StudyState& state, const SuggestOptions& options,
                                           const std::vector<Term>& trend, std::string* trend_name) {
  const int k = static_cast<int>(state.factors.size());
  std::vector<SurrogateTrial> trials;
  for (const StudyTrial& t : state.trials) trials.push_back({t.coded, t.y, t.attempts});
  SurrogateOptions so;
  so.proportion_scale = state.proportion_scale;
  so.confidence = options.confidence;
  so.warm_start = options.warm_start;
  so.max_fit_trials = options.max_fit_trials;
  if (state.binomial) {
    // The logit surface the caller fitted to these trials, with its own terms: no smaller trend to fall back to (an
    // unusable model is the caller's to report, not silently a Gaussian process). A warm start is the latent's
    // hyperparameters of an earlier recommendation on this surface (logit units).
    StatusOr<Surrogate> s = Surrogate::FromBinomial(*state.binomial, trials, so);
    if (!s.ok()) return std::nullopt;
    *trend_name = std::string(state.binomial->quasi ? "quasi-binomial" : "binomial") + " logit " +
                  TrendName(state.binomial->terms, k) + " surface";
    return std::move(s).value();
  }
  // A smaller trend while the trials cannot estimate the study's: a recommendation exists from k + 2 trials on.
  for (const std::vector<Term>& terms :
       {trend, BuildTerms(ModelOrder::kLinear, k), BuildTerms(ModelOrder::kMean, k)}) {
    StatusOr<Surrogate> s = Surrogate::Fit(terms, trials, so);
    if (s.ok()) {
      *trend_name = TrendName(terms, k);
      return std::move(s).value();
    }
  }
  return std::nullopt;
}

Recommendation EstimateAt(const Surrogate& surrogate, const StudyState& state, const Point& x, int m) {
  Recommendation r;
  r.coded = x;
  r.actual = ToNatural(state.factors, x);
  r.m = m;
  const SurrogatePrediction p = surrogate.Predict(x, m, -1);
  // The logit surface's intervals are its own (on the logit scale): BoundIntervals between 0 and the scale gives
  // exactly those, logit(mean) -+ q se(eta).
  const PhysicalBounds bounds = surrogate.logit() ? PhysicalBounds{0.0, state.proportion_scale}
                                                  : PhysicalBounds{state.min_value, state.max_value};
  const BoundedEstimate b = BoundIntervals(p.mean, p.se, p.se_pred, surrogate.quantile(), bounds);
  r.predicted = b.mean;
  r.se = p.se;
  r.ci_low = b.ci_low;
  r.ci_high = b.ci_high;
  r.pi_low = b.pi_low;
  r.pi_high = b.pi_high;
  r.leverage = p.leverage;
  std::vector<std::vector<double>> runs;
  for (const StudyTrial& t : state.trials) runs.push_back(t.coded);
  const PointClassifier classifier(state.region, state.factors, std::move(runs), surrogate.max_leverage());
  r.flags = classifier.Classify(x, p.leverage);
  return r;
}

Recommendation RecommendFrom(const Surrogate& surrogate, const StudyState& state, const SuggestOptions& options,
                             const std::string& trend_name) {
  const RegionTest region(state.region, state.factors);
  const double sign = Sign(state);
  std::vector<Point> starts = SearchCandidates(state.region, state.factors, options.halton_candidates);
  for (const StudyTrial& t : state.trials) {
    if (region.Inside(t.coded)) starts.push_back(t.coded);
  }
  // The best setting by the response's posterior mean: what it gives on average (on the logit surface the expected
  // rate, not the rate at the latent mean, which an unvisited corner with a wide latent interval can inflate).
  auto objective = [&](const Point& x) { return region.Inside(x) ? sign * surrogate.ExpectedMean(x) : kNegInf; };
  const std::optional<Point> best = Maximise(objective, starts, region.Half());
  if (!best) return {};
  Recommendation r = EstimateAt(surrogate, state, *best, 1);
  r.trend = trend_name;
  const double level = 100.0 * options.confidence;
  r.hyperparameters = surrogate.hyperparameters();  // the next call's warm start (either surface's own)
  if (surrogate.logit()) {
    r.rule = "rate_posterior_mean";
    r.explanation = "Best setting under the " + trend_name + " plus a Matérn residual on the logit scale (fitted to " +
                    std::to_string(surrogate.trials().size()) + " trials' successes out of attempts): " +
                    SettingText(state.factors, r.actual) + Format(", predicted %.4g (%.3g %% CI ", r.predicted, level) +
                    Format("%.4g–%.4g, on the logit scale).", r.ci_low, r.ci_high);
  } else {
    r.explanation = "Best setting under the surrogate (posterior mean of the " + trend_name +
                    " trend plus a Matérn residual, fitted to " + std::to_string(surrogate.trials().size()) +
                    " trials): " + SettingText(state.factors, r.actual) +
                    Format(", predicted %.4g (%.3g %% CI ", r.predicted, level) +
                    Format("%.4g–%.4g).", r.ci_low, r.ci_high);
  }
  if (r.flags.unvisited_corner) {
    r.explanation += " It is a corner of the region that no run visited.";
  } else if (r.flags.outside_design_hull) {
    r.explanation += " It lies outside the design's hull: less certain than any run.";
  }
  if (r.flags.extrapolated) r.explanation += " It is farther from every run than the runs are from each other.";
  if (r.flags.on_boundary) r.explanation += " It lies on the region's boundary.";
  return r;
}

}  // namespace suggest_internal

StatusOr<Recommendation> Recommend(const StudyState& state, const SuggestOptions& options) {
  FIELDTUNE_RETURN_IF_ERROR(suggest_internal::ValidateStudy(state, options));
  std::string trend_name;
  const std::optional<Surrogate> surrogate =
      suggest_internal::FitStudySurrogate(state, options, suggest_internal::StudyTrend(state), &trend_name);
  if (!surrogate) return Recommendation{};
  return suggest_internal::RecommendFrom(*surrogate, state, options, trend_name);
}

}  // namespace fieldtune
