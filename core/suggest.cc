// Suggest: the rules of core/suggest_rules.h in order around the study's one recommendation (core/recommend.cc);
// also the options check, the reason and model names, expected improvement and greedy D-optimal augmentation.
#include "core/suggest.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>

#include "core/suggest_rules.h"

namespace fieldtune {
namespace {

using suggest_internal::Context;
using suggest_internal::Point;

constexpr double kDOptimalRidge = 1e-6;  // lambda in det(X'X + lambda I): regularises a singular start only
// Relocation steps asked for at most: two steps along the ridge say whether it keeps rising; more would spend the
// batch on the quadratic's extrapolation.
constexpr int kMaxRelocations = 2;

double NormalPdf(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi); }
double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }

Eigen::VectorXd RowVector(const std::vector<Term>& terms, const Point& x) {
  const std::vector<double> row = ModelRow(terms, x);
  return Eigen::Map<const Eigen::VectorXd>(row.data(), static_cast<Eigen::Index>(row.size()));
}

void SetRecommendation(Context* ctx, Recommendation rec) {
  SuggestResult& r = ctx->result;
  r.recommendation = std::move(rec);
  r.recommended_coded = r.recommendation.coded;
  r.recommended_actual = r.recommendation.actual;
  r.recommended_predicted = r.recommendation.empty() ? 0.0 : r.recommendation.predicted;
  r.recommended_on_boundary = r.recommendation.flags.on_boundary;
}

}  // namespace

Status SuggestOptions::Validate(int k) const {
  (void)k;
  if (confirm_replicates < 1) return InvalidArgumentError("suggest: confirm_replicates must be >= 1");
  if (!(lof_alpha > 0.0 && lof_alpha < 1.0)) return InvalidArgumentError("suggest: lof_alpha must be in (0, 1)");
  if (!(min_distance >= 0.0) || !std::isfinite(min_distance)) {
    return InvalidArgumentError("suggest: min_distance must be finite and >= 0");
  }
  if (!(confirm_ei_fraction >= 0.0) || !std::isfinite(confirm_ei_fraction)) {
    return InvalidArgumentError("suggest: confirm_ei_fraction must be finite and >= 0");
  }
  if (halton_candidates < 0) return InvalidArgumentError("suggest: halton_candidates must be >= 0");
  if (!(confidence > 0.0 && confidence < 1.0)) return InvalidArgumentError("suggest: confidence must be in (0, 1)");
  if (max_fit_trials < 2) return InvalidArgumentError("suggest: max_fit_trials must be >= 2");
  if (warm_start) {
    SurrogateOptions so;
    so.warm_start = warm_start;
    Status s = so.Validate(k);
    if (!s.ok()) return InvalidArgumentError("suggest: " + s.message());
  }
  return Status::Ok();
}

const char* SuggestionReasonName(SuggestionReason reason) {
  switch (reason) {
    case SuggestionReason::kPlanned: return "planned";
    case SuggestionReason::kConfirm: return "confirm";
    case SuggestionReason::kAugment: return "augment";
    case SuggestionReason::kExplore: return "explore";
    case SuggestionReason::kRelocate: return "relocate";
  }
  return "unknown";
}

const char* SuggestModelName(SuggestModel model) {
  switch (model) {
    case SuggestModel::kNone: return "none";
    case SuggestModel::kQuadratic: return "quadratic";
    case SuggestModel::kLocal: return "local_gp";
    case SuggestModel::kSurrogate: return "surrogate";
    case SuggestModel::kBinomial: return "binomial_glm";
  }
  return "unknown";
}

double ExpectedImprovement(double mu, double sigma, double f_star) {
  if (!(sigma > 0.0)) return std::max(mu - f_star, 0.0);
  const double z = (mu - f_star) / sigma;
  return (mu - f_star) * NormalCdf(z) + sigma * NormalPdf(z);
}

std::vector<std::vector<double>> AugmentDOptimal(const std::vector<Term>& terms,
                                                 const std::vector<std::vector<double>>& existing,
                                                 const std::vector<std::vector<double>>& candidates, int count) {
  const int p = static_cast<int>(terms.size());
  Eigen::MatrixXd m = kDOptimalRidge * Eigen::MatrixXd::Identity(p, p);
  for (const Point& x : existing) {
    const Eigen::VectorXd f = RowVector(terms, x);
    m += f * f.transpose();
  }
  Eigen::MatrixXd inv = m.ldlt().solve(Eigen::MatrixXd::Identity(p, p));
  std::vector<Point> picked;
  for (int i = 0; i < count; ++i) {
    // det(M + f f') = det(M) (1 + f' M^-1 f): the best pick maximises f' M^-1 f; ties go to the first candidate.
    int best = -1;
    double best_gain = -1.0;
    for (int c = 0; c < static_cast<int>(candidates.size()); ++c) {
      const Eigen::VectorXd f = RowVector(terms, candidates[c]);
      const double gain = f.dot(inv * f);
      if (gain > best_gain * (1.0 + 1e-12)) {
        best_gain = gain;
        best = c;
      }
    }
    if (best < 0) break;
    picked.push_back(candidates[best]);
    const Eigen::VectorXd f = RowVector(terms, candidates[best]);
    const Eigen::VectorXd u = inv * f;
    inv -= (u * u.transpose()) / (1.0 + f.dot(u));
  }
  return picked;
}

StatusOr<SuggestResult> Suggest(const StudyState& state, int count, const SuggestOptions& options) {
  if (count < 1) return InvalidArgumentError("suggest: count must be >= 1");
  FIELDTUNE_RETURN_IF_ERROR(suggest_internal::ValidateStudy(state, options));
  Context ctx(state, options);
  for (const Point& p : state.pending) ctx.blocked.push_back(p);
  for (const StudyRun& r : state.design) {
    if (!r.done) ctx.blocked.push_back(r.coded);
  }
  ctx.result.confirmation = suggest_internal::ReportConfirmation(state, options.confidence);

  // The quadratic fitted to all trials: whether it is estimable decides augmentation, and it is reported.
  std::optional<Analysis> fit = state.analysis;
  if (!fit && !state.trials.empty()) {
    StatusOr<Analysis> a = suggest_internal::FitQuadratic(state, state.trials);
    if (a.ok()) fit = std::move(a).value();
  }
  const bool estimable = fit && suggest_internal::Estimable(*fit);

  // The surrogate and the recommendation, exactly as Recommend() computes them.
  std::string trend_name;
  std::optional<Surrogate> surrogate =
      suggest_internal::FitStudySurrogate(state, options, suggest_internal::StudyTrend(state), &trend_name);
  if (surrogate) SetRecommendation(&ctx, suggest_internal::RecommendFrom(*surrogate, state, options, trend_name));

  // Planned runs first, in run order; the design is finished before anything else while the quadratic cannot be
  // estimated.
  suggest_internal::AddPlanned(&ctx, estimable && surrogate ? &*surrogate : nullptr, count);
  const bool planned_pending = std::any_of(state.design.begin(), state.design.end(), [](const StudyRun& r) {
    return !r.done;
  });
  if (planned_pending && !estimable) {
    ctx.result.adequacy_note = "Design runs are pending and the quadratic is not estimable yet.";
    return ctx.result;
  }
  if (!estimable) {
    ctx.result.adequacy_note = fit ? "The quadratic model cannot be estimated from the trials so far (aliased terms "
                                     "or no residual degrees of freedom)."
                                   : "No model can be fitted yet.";
    suggest_internal::AddAugment(&ctx, BuildTerms(ModelOrder::kQuadratic, static_cast<int>(state.factors.size())),
                                 ctx.Slots(count), "The quadratic model is not estimable yet:");
    return ctx.result;
  }
  ctx.result.adequacy_note = suggest_internal::AdequacyNote(*fit, options, &ctx.result.quadratic_adequate);
  if (!surrogate || ctx.result.recommendation.empty()) return InternalError("suggest: no surrogate for an estimable quadratic");
  ctx.result.model = surrogate->logit() ? SuggestModel::kBinomial : SuggestModel::kSurrogate;
  const SurrogateHyperparameters& h = surrogate->hyperparameters();
  const SurrogatePrediction at_rec = surrogate->Predict(ctx.result.recommendation.coded, 1, -1);
  const double noise_sd = std::sqrt(std::max(0.0, at_rec.se_pred * at_rec.se_pred - at_rec.se * at_rec.se));
  char buf[256];
  if (surrogate->logit()) {
    std::snprintf(buf, sizeof(buf),
                  " Surrogate: the %s, residual SD %.3g on the logit scale, dispersion %.3g, one run's SD %.3g at the "
                  "recommendation.",
                  trend_name.c_str(), h.amplitude, h.noise * h.noise, noise_sd);
  } else {
    std::snprintf(buf, sizeof(buf), " Surrogate: %s trend, residual SD %.3g, noise SD %.3g at the recommendation.",
                  trend_name.c_str(), h.amplitude, noise_sd);
  }
  ctx.result.adequacy_note += buf;
  if (ctx.Slots(count) <= 0) return ctx.result;

  // Relocate when the recommendation is on the boundary and the engineering limits reach further; explore while some
  // setting promises a gain; confirm once none does; explore again to fill the batch.
  suggest_internal::AddRelocate(&ctx, fit->fitted, *surrogate, std::min(ctx.Slots(count), kMaxRelocations));
  Surrogate believed =
      suggest_internal::AddExplore(&ctx, *surrogate, ctx.Slots(count), options.confirm_ei_fraction * noise_sd);
  const Point rec_at = ctx.result.recommendation.coded;
  const int confirms = suggest_internal::AddConfirm(&ctx, *surrogate, ctx.Slots(count));
  for (int i = 0; i < confirms; ++i) believed = believed.Believe(rec_at);
  suggest_internal::AddExplore(&ctx, std::move(believed), ctx.Slots(count), 0.0);
  // Never an empty answer while the recommendation is free: one more replicate there is still worth a run (it
  // sharpens the one number the user takes away) when every other setting is blocked or promises nothing.
  if (ctx.result.suggestions.empty()) suggest_internal::AddConfirm(&ctx, *surrogate, 1, 0.0, true);
  return ctx.result;
}

}  // namespace fieldtune
