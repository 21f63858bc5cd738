// BASELINE ONLY (benchmarks): a frozen copy of core/suggest.cc as of main fd50ed4, before the surrogate (issue 10):
// expected improvement under the quadratic's coefficient posterior, a local GP inside a trust region after lack of
// fit. Kept so tests/bench/suggest_bench.cc can report today's cost against the old algorithm in the same run. Not
// used by the product; do not fix or extend it.
#include "tests/bench/baseline_suggest_v1.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>

#include <Eigen/Dense>

#include "core/optimize.h"
#include "core/quadratic_surface.h"
#include "core/terms.h"

namespace fieldtune::baseline_v1 {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr double kInsideTolerance = 1e-9;   // region violation still counted as inside
constexpr double kSameSetting = 1e-6;       // coded distance below which two settings are the same
constexpr double kBoundaryTolerance = 1e-4; // coded distance for "on the boundary"
constexpr double kDOptimalRidge = 1e-6;     // lambda in det(X'X + lambda I)
constexpr int kRefineStarts = 3;            // best candidates refined by pattern search
constexpr double kRefineStep = 0.125;       // initial pattern-search step (coded)
constexpr double kRefineMinStep = 1e-3;
// Length-scales the local model may choose (coded units): it is local by construction, so no global smoothness.
constexpr double kLengthScales[] = {0.2, 0.3, 0.45};
constexpr size_t kMaxGpTrials = 64;

using Point = std::vector<double>;

double Distance(const Point& a, const Point& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

double NormalPdf(double z) { return std::exp(-0.5 * z * z) / std::sqrt(2.0 * std::numbers::pi); }
double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); }

// Radical inverse of `index` in base `base` (Halton's sequence).
double RadicalInverse(int index, int base) {
  double result = 0.0, f = 1.0 / base;
  for (int i = index; i > 0; i /= base, f /= base) result += f * (i % base);
  return result;
}

constexpr int kPrimes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71};

// The region's membership test, with the constraints converted once.
class RegionTest {
 public:
  RegionTest(const Region& region, const std::vector<Factor>& factors)
      : region_(region), constraints_(CodedConstraints(region, factors)) {}
  bool Inside(const Point& x) const { return RegionViolation(region_, constraints_, x) <= kInsideTolerance; }
  bool OnBoundary(const Point& x) const { return OnRegionBoundary(region_, constraints_, x, kBoundaryTolerance); }
  double Half() const { return region_.shape == RegionShape::kSphere ? region_.radius : 1.0; }
  // The linear constraints alone (engineering limits too: a relocation beyond the cube or sphere still obeys them).
  bool SatisfiesConstraints(const Point& x) const {
    for (const CodedConstraint& c : constraints_) {
      double lhs = 0.0, norm = 0.0;
      for (size_t i = 0; i < x.size(); ++i) {
        lhs += c.a[i] * x[i];
        norm += c.a[i] * c.a[i];
      }
      if (lhs - c.b > kInsideTolerance * std::sqrt(norm)) return false;
    }
    return true;
  }

 private:
  const Region& region_;
  std::vector<CodedConstraint> constraints_;
};

// Maximises `objective` from `start` by a coordinate pattern search with a shrinking step, staying inside the box
// [-half, half]^k; `objective` returns -inf where a point is not allowed.
Point PatternSearch(const std::function<double(const Point&)>& objective, Point x, double half) {
  double fx = objective(x);
  for (double step = kRefineStep; step >= kRefineMinStep; step *= 0.5) {
    bool improved = true;
    while (improved) {
      improved = false;
      for (size_t d = 0; d < x.size(); ++d) {
        for (double sign : {1.0, -1.0}) {
          Point y = x;
          y[d] = std::clamp(y[d] + sign * step, -half, half);
          if (y[d] == x[d]) continue;
          const double fy = objective(y);
          if (fy > fx + 1e-12) {
            x = std::move(y);
            fx = fy;
            improved = true;
          }
        }
      }
    }
  }
  return x;
}

// Maximises `objective` over `candidates` then refines the best few by pattern search. Empty when nothing is allowed.
// This is the suggestion module's own small optimiser (candidates + pattern search); it can be swapped for
// core/optimize.h's NLopt multi-start once the objective is expressible there.
std::optional<Point> Maximise(const std::function<double(const Point&)>& objective, const std::vector<Point>& candidates,
                              double half) {
  std::vector<std::pair<double, int>> scored;
  for (int i = 0; i < static_cast<int>(candidates.size()); ++i) {
    const double f = objective(candidates[i]);
    if (f > kNegInf) scored.emplace_back(f, i);
  }
  if (scored.empty()) return std::nullopt;
  // Stable, deterministic order: value descending, then candidate index.
  std::sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  Point best;
  double best_f = kNegInf;
  for (int s = 0; s < std::min<int>(kRefineStarts, scored.size()); ++s) {
    Point x = PatternSearch(objective, candidates[scored[s].second], half);
    const double f = objective(x);
    if (f > best_f + 1e-12) {
      best_f = f;
      best = std::move(x);
    }
  }
  return best;
}

Eigen::VectorXd RowVector(const std::vector<Term>& terms, const Point& x) {
  const std::vector<double> row = ModelRow(terms, x);
  return Eigen::Map<const Eigen::VectorXd>(row.data(), static_cast<Eigen::Index>(row.size()));
}

// The quadratic model in Eigen form, with a covariance that a batch's believer points update.
struct QuadraticPosterior {
  const FittedModel* model = nullptr;
  Eigen::VectorXd beta;
  Eigen::MatrixXd xtx_inv;
  double sign = 1.0;  // +1 maximise, -1 minimise: works on sign * y

  explicit QuadraticPosterior(const FittedModel& m, double s) : model(&m), sign(s) {
    const int p = static_cast<int>(m.terms.size());
    beta.resize(p);
    xtx_inv.resize(p, p);
    for (int i = 0; i < p; ++i) {
      beta(i) = m.beta[i];
      for (int j = 0; j < p; ++j) xtx_inv(i, j) = m.xtx_inv[i][j];
    }
  }
  double Mean(const Point& x) const { return sign * RowVector(model->terms, x).dot(beta); }
  double Sd(const Point& x) const {
    const Eigen::VectorXd f = RowVector(model->terms, x);
    return std::sqrt(std::max(0.0, model->sigma2 * f.dot(xtx_inv * f)));
  }
  // Kriging believer: the point is observed at its predicted mean, so only the covariance shrinks (Sherman–Morrison).
  void Believe(const Point& x) {
    const Eigen::VectorXd f = RowVector(model->terms, x);
    const Eigen::VectorXd u = xtx_inv * f;
    xtx_inv -= (u * u.transpose()) / (1.0 + f.dot(u));
  }
};

// A Gaussian process on the residuals of the quadratic trend: squared-exponential kernel, noise from pure error (or
// the residual mean square), length-scale and signal variance chosen by marginal likelihood on a fixed grid.
class LocalGp {
 public:
  LocalGp(const QuadraticPosterior& trend, std::vector<Point> x, std::vector<double> y_signed, double noise)
      : trend_(trend), x_(std::move(x)), noise_(noise) {
    for (size_t i = 0; i < x_.size(); ++i) r_.push_back(y_signed[i] - trend_.Mean(x_[i]));
    double best = kNegInf;
    for (double ell : kLengthScales) {
      for (double ratio : {0.25, 1.0, 4.0, 16.0}) {
        ell_ = ell;
        tau2_ = ratio * noise_;
        Factorise();
        const double lml = LogMarginal();
        if (lml > best + 1e-12) {
          best = lml;
          best_ell_ = ell;
          best_tau2_ = tau2_;
        }
      }
    }
    tau2_ = 0.0;
    Factorise();
    evidence_ = best - LogMarginal();
    ell_ = best_ell_;
    tau2_ = best_tau2_;
    Factorise();
  }
  // Log marginal likelihood of the chosen GP minus that of noise alone: evidence of structure the trend misses.
  double evidence() const { return evidence_; }

  double Mean(const Point& x) const { return trend_.Mean(x) + Kvec(x).dot(alpha_); }
  double Sd(const Point& x) const {
    const Eigen::VectorXd k = Kvec(x);
    const double v = tau2_ - k.dot(llt_.solve(k));
    const double trend_sd = trend_.Sd(x);
    return std::sqrt(std::max(0.0, v) + trend_sd * trend_sd);
  }
  // Kriging believer: the point joins the data with its predicted residual.
  void Believe(const Point& x) {
    const double residual = Kvec(x).dot(alpha_);
    x_.push_back(x);
    r_.push_back(residual);
    Factorise();
  }
  double length_scale() const { return ell_; }
  double signal_variance() const { return tau2_; }

 private:
  double Kernel(const Point& a, const Point& b) const {
    const double d = Distance(a, b);
    return tau2_ * std::exp(-0.5 * d * d / (ell_ * ell_));
  }
  Eigen::VectorXd Kvec(const Point& x) const {
    Eigen::VectorXd k(x_.size());
    for (size_t i = 0; i < x_.size(); ++i) k(i) = Kernel(x, x_[i]);
    return k;
  }
  void Factorise() {
    const int n = static_cast<int>(x_.size());
    Eigen::MatrixXd k(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) k(i, j) = Kernel(x_[i], x_[j]);
      k(i, i) += noise_;
    }
    llt_.compute(k);
    const Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(r_.data(), n);
    alpha_ = llt_.solve(r);
    log_det_ = 0.0;
    const Eigen::MatrixXd l = llt_.matrixL();
    for (int i = 0; i < n; ++i) log_det_ += 2.0 * std::log(l(i, i));
  }
  double LogMarginal() const {
    const Eigen::VectorXd r = Eigen::Map<const Eigen::VectorXd>(r_.data(), static_cast<Eigen::Index>(r_.size()));
    return -0.5 * r.dot(alpha_) - 0.5 * log_det_;
  }

  const QuadraticPosterior& trend_;
  std::vector<Point> x_;
  std::vector<double> r_;
  double noise_ = 1.0;
  double ell_ = 0.5, tau2_ = 1.0, best_ell_ = 0.5, best_tau2_ = 1.0;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd alpha_;
  double log_det_ = 0.0;
  double evidence_ = 0.0;
};

std::string Format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c);
  return buf;
}

std::string SettingText(const std::vector<Factor>& factors, const Point& actual) {
  std::string s;
  for (size_t i = 0; i < factors.size(); ++i) {
    if (i > 0) s += ", ";
    s += factors[i].key + " " + Format("%.4g", actual[i]);
  }
  return s;
}

const AnovaRow* FindRow(const Analysis& a, const std::string& source) {
  for (const AnovaRow& row : a.anova) {
    if (row.source == source) return &row;
  }
  return nullptr;
}

// Fits the full quadratic to `trials` (no diagnostics beyond what predicted R² needs).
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

// Everything the rules share.
struct Context {
  const StudyState& state;
  const BaselineOptions& options;
  RegionTest region;
  std::vector<Point> candidates;
  std::vector<Point> blocked;  // pending runs and points already suggested
  double sign = 1.0;
  SuggestResult result;

  Context(const StudyState& s, const BaselineOptions& o)
      : state(s), options(o), region(s.region, s.factors),
        candidates(BaselineCandidateSet(s.region, s.factors, o.halton_candidates)) {
    sign = s.goal == Goal::kMinimize ? -1.0 : 1.0;
  }
  bool Free(const Point& x) const {
    for (const Point& b : blocked) {
      if (Distance(x, b) < options.min_distance) return false;
    }
    return true;
  }
  // Explore picks new settings: replicating an observed one is the job of confirm.
  bool Unobserved(const Point& x) const {
    for (const StudyTrial& t : state.trials) {
      if (Distance(x, t.coded) < options.min_distance) return false;
    }
    return true;
  }
  Suggestion Make(SuggestionReason reason, const Point& coded) const {
    Suggestion s;
    s.reason = reason;
    s.coded = coded;
    s.actual = ToNatural(state.factors, coded);
    s.predicted = s.se = s.ci_low = s.ci_high = s.pi_low = s.pi_high = kNaN;
    return s;
  }
};

void FillPrediction(const FittedModel& model, double confidence, Suggestion* s) {
  const Prediction p = Predict(model, s->coded, 1, confidence);
  s->predicted = p.mean;
  s->se = p.se_mean;
  s->ci_low = p.ci_low;
  s->ci_high = p.ci_high;
  s->pi_low = p.pi_low;
  s->pi_high = p.pi_high;
}

void AddAugment(Context* ctx, const std::vector<Term>& terms, int slots, const std::string& why) {
  std::vector<Point> existing;
  for (const StudyTrial& t : ctx->state.trials) existing.push_back(t.coded);
  for (const Point& b : ctx->blocked) existing.push_back(b);
  std::vector<Point> free;
  for (const Point& c : ctx->candidates) {
    if (ctx->Free(c)) free.push_back(c);
  }
  // Picks one at a time so every pick also respects the distance to the previous picks.
  for (int i = 0; i < slots; ++i) {
    const std::vector<Point> pick = BaselineAugmentDOptimal(terms, existing, free, 1);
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

// Confirmation trials: their mean against the PI for the mean of m at their setting, from a fit without them.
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

// The best observed setting under `mean` (the incumbent of expected improvement).
double Incumbent(const StudyState& state, const std::function<double(const Point&)>& mean, Point* where) {
  double best = kNegInf;
  for (const StudyTrial& t : state.trials) {
    const double m = mean(t.coded);
    if (m > best) {
      best = m;
      if (where != nullptr) *where = t.coded;
    }
  }
  return best;
}

// Relocation along the ridge path beyond the region, inside the engineering limits. Returns the points added.
int AddRelocate(Context* ctx, const FittedModel& model, const Point& optimum, int slots) {
  const StudyState& st = ctx->state;
  const int k = static_cast<int>(st.factors.size());
  if (slots <= 0 || st.engineering_low.size() != static_cast<size_t>(k) ||
      st.engineering_high.size() != static_cast<size_t>(k)) {
    return 0;
  }
  StatusOr<QuadraticSurface> surface = SurfaceFromCoefficients(model.terms, model.beta);
  if (!surface.ok()) return 0;
  double radius = 0.0;
  for (double c : optimum) radius += c * c;
  radius = std::sqrt(radius);
  std::vector<double> radii;
  for (int i = 1; i <= slots; ++i) radii.push_back(radius * (1.0 + 0.25 * i));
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
    FillPrediction(model, ctx->options.confidence, &s);
    s.explanation = "The optimum lies on the region's boundary and the engineering limits allow more: step along the "
                    "ridge path to radius " + Format("%.2f", pp.dist) + " at " + SettingText(st.factors, s.actual) +
                    "; centre a new design on the better of these steps.";
    ctx->result.suggestions.push_back(s);
    ctx->blocked.push_back(pp.coded);
    ++added;
  }
  return added;
}

// Expected-improvement picks from a model (mean, sd, believer update) over `allowed` candidates.
template <typename Model>
void AddExplore(Context* ctx, Model* model, const std::function<bool(const Point&)>& allowed, int slots,
                const std::string& what, const FittedModel& fitted, double min_ei_for_pick) {
  Point incumbent_at;
  const double f_star = Incumbent(ctx->state, [&](const Point& x) { return model->Mean(x); }, &incumbent_at);
  for (int i = 0; i < slots; ++i) {
    auto ei = [&](const Point& x) {
      if (!allowed(x) || !ctx->Free(x) || !ctx->Unobserved(x)) return kNegInf;
      return BaselineExpectedImprovement(model->Mean(x), model->Sd(x), f_star);
    };
    std::optional<Point> best = Maximise(ei, ctx->candidates, ctx->region.Half());
    if (!best) break;
    const double value = ei(*best);
    if (value < min_ei_for_pick) break;
    Suggestion s = ctx->Make(SuggestionReason::kExplore, *best);
    s.predicted = ctx->sign * model->Mean(*best);
    s.se = model->Sd(*best);
    const Prediction p = Predict(fitted, *best, 1, ctx->options.confidence);
    const double t = p.se_mean > 0 ? (p.ci_high - p.mean) / p.se_mean : kNaN;
    const double noise_sd = std::sqrt(fitted.sigma2);
    s.ci_low = s.predicted - t * s.se;
    s.ci_high = s.predicted + t * s.se;
    s.pi_low = s.predicted - t * std::sqrt(s.se * s.se + noise_sd * noise_sd);
    s.pi_high = s.predicted + t * std::sqrt(s.se * s.se + noise_sd * noise_sd);
    s.expected_improvement = value;
    s.explanation = "Expected improvement " + Format("%.3g", value) + " over the best predicted observed value " +
                    Format("%.4g", ctx->sign * f_star) + " under " + what + ": " +
                    SettingText(ctx->state.factors, s.actual) + " (predicted " + Format("%.4g ± %.2g", s.predicted, s.se) +
                    ").";
    ctx->result.suggestions.push_back(s);
    ctx->blocked.push_back(*best);
    model->Believe(*best);
  }
}

// The quadratic's own optimum over the region, by core/optimize.h (NLopt multi-start); the candidate search when the
// optimiser fails.
std::optional<Point> QuadraticOptimum(const Context& ctx, const FittedModel& model, const QuadraticPosterior& posterior) {
  ResponseGoal goal;
  goal.name = ctx.state.response;
  goal.model = model;
  goal.desirability.goal = ctx.sign > 0 ? Goal::kMaximize : Goal::kMinimize;
  OptimizeOptions options;
  options.region = ctx.state.region;
  options.confidence = ctx.options.confidence;
  StatusOr<std::vector<Solution>> solutions = OptimizeModel({goal}, 0, ctx.sign > 0, options);
  if (solutions.ok() && !solutions->empty()) return solutions->front().coded;
  auto mean = [&](const Point& x) { return ctx.region.Inside(x) ? posterior.Mean(x) : kNegInf; };
  return Maximise(mean, ctx.candidates, ctx.region.Half());
}

void SetRecommendation(Context* ctx, const Point& x, double predicted_signed) {
  ctx->result.recommended_coded = x;
  ctx->result.recommended_actual = ToNatural(ctx->state.factors, x);
  ctx->result.recommended_predicted = ctx->sign * predicted_signed;
  ctx->result.recommended_on_boundary = ctx->region.OnBoundary(x);
}

}  // namespace

const char* BaselineSuggestionReasonName(SuggestionReason reason) {
  switch (reason) {
    case SuggestionReason::kPlanned: return "planned";
    case SuggestionReason::kConfirm: return "confirm";
    case SuggestionReason::kAugment: return "augment";
    case SuggestionReason::kExplore: return "explore";
    case SuggestionReason::kRelocate: return "relocate";
  }
  return "unknown";
}

const char* BaselineSuggestModelName(SuggestModel model) {
  switch (model) {
    case SuggestModel::kNone: return "none";
    case SuggestModel::kQuadratic: return "quadratic";
    case SuggestModel::kLocal: return "local_gp";
    case SuggestModel::kSurrogate: return "surrogate";  // not produced by this version
    case SuggestModel::kBinomial: return "binomial_glm";  // nor this
  }
  return "unknown";
}

double BaselineExpectedImprovement(double mu, double sigma, double f_star) {
  if (!(sigma > 0.0)) return std::max(mu - f_star, 0.0);
  const double z = (mu - f_star) / sigma;
  return (mu - f_star) * NormalCdf(z) + sigma * NormalPdf(z);
}

std::vector<std::vector<double>> BaselineAugmentDOptimal(const std::vector<Term>& terms,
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

std::vector<std::vector<double>> BaselineCandidateSet(const Region& region, const std::vector<Factor>& factors, int halton) {
  const int k = static_cast<int>(factors.size());
  const RegionTest test(region, factors);
  const double half = test.Half();
  const int levels = k <= 4 ? 5 : 3;
  std::vector<Point> out;
  long total = 1;
  for (int i = 0; i < k; ++i) total *= levels;
  for (long idx = 0; idx < total; ++idx) {
    Point x(k);
    long rest = idx;
    for (int i = 0; i < k; ++i) {
      x[i] = half * (-1.0 + 2.0 * static_cast<double>(rest % levels) / (levels - 1));
      rest /= levels;
    }
    if (test.Inside(x)) out.push_back(std::move(x));
  }
  for (int h = 1; h <= halton; ++h) {
    Point x(k);
    for (int i = 0; i < k; ++i) x[i] = half * (2.0 * RadicalInverse(h, kPrimes[i % 20]) - 1.0);
    if (test.Inside(x)) out.push_back(std::move(x));
  }
  return out;
}

StatusOr<SuggestResult> BaselineSuggest(const StudyState& state, int count, const BaselineOptions& options) {
  FIELDTUNE_RETURN_IF_ERROR(ValidateFactors(state.factors));
  FIELDTUNE_RETURN_IF_ERROR(ValidateRegion(state.region, state.factors));
  if (count < 1) return InvalidArgumentError("suggest: count must be >= 1");
  if (state.factors.size() > 20) return InvalidArgumentError("suggest: at most 20 factors");
  if (!(options.min_distance >= 0.0) || !(options.trust_radius > 0.0) || options.confirm_replicates < 1 ||
      options.halton_candidates < 0 || !(options.confidence > 0.0 && options.confidence < 1.0)) {
    return InvalidArgumentError("suggest: bad options (min_distance >= 0, trust_radius > 0, confirm_replicates >= 1, "
                                "halton_candidates >= 0, confidence in (0, 1))");
  }
  const size_t k = state.factors.size();
  auto bad_size = [k](const Point& x) { return x.size() != k; };
  for (const StudyRun& r : state.design) {
    if (bad_size(r.coded)) return InvalidArgumentError("suggest: design run " + std::to_string(r.run_order) +
                                                       " needs " + std::to_string(k) + " coded settings");
  }
  for (const Point& p : state.pending) {
    if (bad_size(p)) return InvalidArgumentError("suggest: a pending run has the wrong number of settings");
  }
  for (const StudyTrial& t : state.trials) {
    if (bad_size(t.coded) || !std::isfinite(t.y)) {
      return InvalidArgumentError("suggest: a trial has the wrong number of settings or a non-finite value");
    }
  }

  Context ctx(state, options);
  for (const Point& p : state.pending) ctx.blocked.push_back(p);
  for (const StudyRun& r : state.design) {
    if (!r.done) ctx.blocked.push_back(r.coded);
  }
  ctx.result.confirmation = ReportConfirmation(state, options.confidence);

  // The quadratic fitted to all trials.
  std::optional<Analysis> fit = state.analysis;
  if (!fit && !state.trials.empty()) {
    StatusOr<Analysis> a = FitQuadratic(state, state.trials);
    if (a.ok()) fit = std::move(a).value();
  }
  const bool estimable = fit && Estimable(*fit);

  // 1. Planned runs in run order.
  std::vector<const StudyRun*> planned;
  for (const StudyRun& r : state.design) {
    if (!r.done) planned.push_back(&r);
  }
  std::stable_sort(planned.begin(), planned.end(),
                   [](const StudyRun* a, const StudyRun* b) { return a->run_order < b->run_order; });
  for (const StudyRun* r : planned) {
    if (static_cast<int>(ctx.result.suggestions.size()) >= count) break;
    Suggestion s = ctx.Make(SuggestionReason::kPlanned, r->coded);
    s.run_order = r->run_order;
    if (estimable) FillPrediction(fit->fitted, options.confidence, &s);
    s.explanation = "Planned design run " + std::to_string(r->run_order) + " of " +
                    std::to_string(state.design.size()) + ", not done yet.";
    ctx.result.suggestions.push_back(s);
  }
  int slots = count - static_cast<int>(ctx.result.suggestions.size());
  if (!planned.empty() && !estimable) {  // finish the design before anything else
    ctx.result.adequacy_note = "Design runs are pending and the quadratic is not estimable yet.";
    return ctx.result;
  }

  const std::vector<Term> quadratic = BuildTerms(ModelOrder::kQuadratic, static_cast<int>(k));
  if (!estimable) {
    ctx.result.adequacy_note = fit ? "The quadratic model cannot be estimated from the trials so far (aliased terms "
                                     "or no residual degrees of freedom)."
                                   : "No model can be fitted yet.";
    AddAugment(&ctx, quadratic, slots, "The quadratic model is not estimable yet:");
    return ctx.result;
  }

  const FittedModel& model = fit->fitted;
  const AnovaRow* lof = FindRow(*fit, "lack_of_fit");
  const double lof_p = lof != nullptr ? lof->p : kNaN;
  const double pred_r2 = fit->fit.pred_r2;
  const bool lof_significant = std::isfinite(lof_p) && lof_p < options.lof_alpha;
  const bool pred_negative = std::isfinite(pred_r2) && pred_r2 < 0.0;

  // The GP on the quadratic's residuals: strong evidence for it over noise alone is lack of fit too (a narrow bump or
  // a bent ridge the classical test, with its few pure-error df, does not see).
  QuadraticPosterior posterior(model, ctx.sign);
  const AnovaRow* pure = FindRow(*fit, "pure_error");
  const double noise = pure != nullptr && pure->df >= 2 && pure->ms > 0 ? pure->ms : model.sigma2;
  // The GP sees at most kMaxGpTrials trials, the nearest to the best observed setting under the quadratic (ties by
  // trial order), so a large study costs O(kMaxGpTrials^3) here and not O(n^3).
  Point best_seen;
  Incumbent(state, [&](const Point& x) { return posterior.Mean(x); }, &best_seen);
  std::vector<std::pair<double, int>> order;
  for (int i = 0; i < static_cast<int>(state.trials.size()); ++i) {
    order.emplace_back(Distance(state.trials[i].coded, best_seen), i);
  }
  std::stable_sort(order.begin(), order.end());
  if (order.size() > kMaxGpTrials) order.resize(kMaxGpTrials);
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
  std::vector<Point> xs;
  std::vector<double> ys;
  for (const auto& [dist, i] : order) {
    xs.push_back(state.trials[i].coded);
    ys.push_back(ctx.sign * state.trials[i].y);
  }
  LocalGp gp(posterior, xs, ys, noise);
  const bool residual_structure = gp.evidence() > options.residual_evidence;
  ctx.result.quadratic_adequate = !lof_significant && !pred_negative && !residual_structure;
  ctx.result.adequacy_note = Format("Lack of fit p = %.3g, predicted R² = %.3g, ", lof_p, pred_r2) +
                             Format("residual-structure evidence %.2f: ", gp.evidence()) +
                             (ctx.result.quadratic_adequate ? "the quadratic is adequate."
                                                            : "the quadratic is inadequate; a local model is used.");

  auto inside = [&](const Point& x) { return ctx.region.Inside(x); };

  if (ctx.result.quadratic_adequate) {
    ctx.result.model = SuggestModel::kQuadratic;
    const std::optional<Point> quadratic_opt = QuadraticOptimum(ctx, model, posterior);
    if (!quadratic_opt) return InternalError("suggest: no candidate inside the region");
    // The recommendation: the quadratic corrected by the residual GP (it stays at the quadratic's optimum unless the
    // residuals near it say otherwise), searched from the candidates and the quadratic's own optimum.
    std::vector<Point> starts = ctx.candidates;
    starts.push_back(*quadratic_opt);
    auto corrected = [&](const Point& x) { return inside(x) ? gp.Mean(x) : kNegInf; };
    const std::optional<Point> opt = Maximise(corrected, starts, ctx.region.Half());
    SetRecommendation(&ctx, *opt, gp.Mean(*opt));
    if (slots <= 0) return ctx.result;

    // 5. Relocate when the optimum is on the boundary and the engineering limits reach further.
    if (ctx.result.recommended_on_boundary) slots -= AddRelocate(&ctx, model, *opt, std::min(slots, 2));

    // 4. Explore by expected improvement; 2. confirm when nothing promises a gain.
    const double sigma = std::sqrt(model.sigma2);
    const size_t before = ctx.result.suggestions.size();
    AddExplore(&ctx, &posterior, inside, slots, "the quadratic's coefficient posterior", model,
               options.confirm_ei_fraction * sigma);
    slots -= static_cast<int>(ctx.result.suggestions.size() - before);
    if (slots > 0) {
      // Replicates stay on the setting of earlier confirmations when the recommendation has not moved away from it.
      Point at = *opt;
      for (const StudyTrial& t : state.trials) {
        if (t.confirmation && Distance(t.coded, *opt) < options.min_distance) at = t.coded;
      }
      int already = 0;
      for (const StudyTrial& t : state.trials) already += t.confirmation && Distance(t.coded, at) < kSameSetting;
      for (const Point& p : state.pending) already += Distance(p, at) < kSameSetting;
      const int want = std::min(slots, std::max(0, options.confirm_replicates - already));
      for (int i = 0; i < want; ++i) {
        Suggestion s = ctx.Make(SuggestionReason::kConfirm, at);
        const Prediction p = Predict(model, at, want, options.confidence);
        FillPrediction(model, options.confidence, &s);
        s.pi_low = p.pi_low;
        s.pi_high = p.pi_high;
        s.explanation = "Confirmation replicate " + std::to_string(already + i + 1) + " of " +
                        std::to_string(options.confirm_replicates) + " at the recommended optimum " +
                        SettingText(state.factors, s.actual) + Format(": their mean should fall in the %.4g–%.4g "
                        "prediction interval for the mean of %.0f runs.", p.pi_low, p.pi_high, want);
        ctx.result.suggestions.push_back(s);
      }
      slots -= want;
    }
    // Confirmations are in hand and nothing promises much: the best EI picks fill the batch.
    if (slots > 0) AddExplore(&ctx, &posterior, inside, slots, "the quadratic's coefficient posterior", model, 0.0);
    return ctx.result;
  }

  // 3 + 4. Inadequate quadratic: a local GP model in a trust region around the best observed setting.
  ctx.result.model = SuggestModel::kLocal;
  Point centre;
  Incumbent(state, [&](const Point& x) { return gp.Mean(x); }, &centre);
  auto in_trust = [&](const Point& x) { return inside(x) && Distance(x, centre) <= options.trust_radius + 1e-12; };
  std::vector<Point> local = ctx.candidates;
  const int kk = static_cast<int>(k);
  for (int h = 1; h <= options.halton_candidates; ++h) {
    Point x(k);
    for (int i = 0; i < kk; ++i) x[i] = centre[i] + options.trust_radius * (2.0 * RadicalInverse(h, kPrimes[i % 20]) - 1.0);
    if (in_trust(x)) local.push_back(std::move(x));
  }
  local.push_back(centre);
  auto gp_mean = [&](const Point& x) { return in_trust(x) ? gp.Mean(x) : kNegInf; };
  const std::optional<Point> rec = Maximise(gp_mean, local, ctx.region.Half());
  SetRecommendation(&ctx, rec ? *rec : centre, gp.Mean(rec ? *rec : centre));
  ctx.result.adequacy_note += Format(" Local model: length-scale %.2f, signal SD %.3g, trust radius %.2f.",
                                     gp.length_scale(), std::sqrt(gp.signal_variance()), options.trust_radius);
  if (slots <= 0) return ctx.result;
  const int explore_slots = slots > 1 ? slots - 1 : slots;
  std::swap(ctx.candidates, local);
  AddExplore(&ctx, &gp, in_trust, explore_slots, "the local Gaussian-process model (the quadratic is inadequate)",
             model, 0.0);
  std::swap(ctx.candidates, local);
  slots = count - static_cast<int>(ctx.result.suggestions.size());
  if (slots > 0) {
    // A cubic-augmented model shows where the quadratic's misfit is least known.
    AddAugment(&ctx, BuildTerms(ModelOrder::kCubic, kk), slots, "The quadratic is inadequate:");
  }
  return ctx.result;
}

}  // namespace fieldtune::baseline_v1
