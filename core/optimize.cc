// Multi-start SLSQP (NLopt C API) over the region for one model's optimum or the overall desirability.
#include "core/optimize.h"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "core/point_class.h"

namespace fieldtune {
namespace {

// Desirability search: below t = kLogFloor the log-desirability continues linearly, so a start whose d is 0 still has
// a slope towards the acceptable range (the true D is reported; this only shapes the search).
constexpr double kLogFloor = 1e-3;
// Bound values within this of a box bound are snapped onto it after a local search.
constexpr double kSnap = 1e-9;
constexpr double kFeasibilityTolerance = 1e-7;
constexpr double kConstraintTolerance = 1e-10;
// A model optimum beyond a desirability limit by more than this fraction of the limits' span caps the goal.
constexpr double kCapTolerance = 1e-9;

// A polynomial model y = sum beta_t prod x_i^p_ti with its gradient.
struct CompiledModel {
  struct Factorised {
    std::vector<std::pair<int, int>> powers;  // (factor, exponent > 0)
    double beta = 0;
  };
  std::vector<Factorised> terms;
  double intercept = 0;

  explicit CompiledModel(const FittedModel& m) {
    for (size_t t = 0; t < m.terms.size(); ++t) {
      Factorised f;
      f.beta = m.beta[t];
      for (size_t i = 0; i < m.terms[t].powers.size(); ++i) {
        if (m.terms[t].powers[i] > 0) f.powers.emplace_back(static_cast<int>(i), m.terms[t].powers[i]);
      }
      if (f.powers.empty()) {
        intercept += f.beta;
      } else {
        terms.push_back(std::move(f));
      }
    }
  }

  // y(x); adds scale * dy/dx into `grad` when it is not null.
  double Evaluate(const double* x, double* grad, double scale) const {
    double y = intercept;
    for (const Factorised& f : terms) {
      double value = 1.0;
      for (const auto& [i, p] : f.powers) value *= IntPow(x[i], p);
      y += f.beta * value;
      if (grad == nullptr) continue;
      for (size_t a = 0; a < f.powers.size(); ++a) {
        const auto [i, p] = f.powers[a];
        double d = p * IntPow(x[i], p - 1);
        for (size_t b = 0; b < f.powers.size(); ++b) {
          if (b != a) d *= IntPow(x[f.powers[b].first], f.powers[b].second);
        }
        grad[i] += scale * f.beta * d;
      }
    }
    return y;
  }

  static double IntPow(double x, int p) {
    double r = 1.0;
    for (int e = 0; e < p; ++e) r *= x;
    return r;
  }
};

// w * log t, continued linearly below kLogFloor, 0 above 1. Writes d/dt into *slope.
double LogScore(double t, double w, double* slope) {
  if (t >= 1.0) {
    *slope = 0.0;
    return 0.0;
  }
  if (t >= kLogFloor) {
    *slope = w / t;
    return w * std::log(t);
  }
  *slope = w / kLogFloor;
  return w * (std::log(kLogFloor) + (t - kLogFloor) / kLogFloor);
}

// The search score of one response (log-desirability with a linear floor) and its derivative in y.
double SearchScore(const DesirabilitySpec& s, double y, double* dscore_dy) {
  const double lo = s.lower.value_or(0.0), hi = s.upper.value_or(1.0);
  double slope = 0.0;
  double score = 0.0;
  switch (s.goal) {
    case Goal::kNone:
      *dscore_dy = 0.0;
      return 0.0;
    case Goal::kMaximize:
      score = LogScore((y - lo) / (hi - lo), s.weight, &slope);
      *dscore_dy = slope / (hi - lo);
      return score;
    case Goal::kMinimize:
      score = LogScore((hi - y) / (hi - lo), s.weight, &slope);
      *dscore_dy = -slope / (hi - lo);
      return score;
    case Goal::kTarget: {
      const double t = s.target.value();
      if (y <= t) {
        score = LogScore((y - lo) / (t - lo), s.weight, &slope);
        *dscore_dy = slope / (t - lo);
      } else {
        score = LogScore((hi - y) / (hi - t), s.weight_upper, &slope);
        *dscore_dy = -slope / (hi - t);
      }
      return score;
    }
    case Goal::kInRange: {
      const double range = hi - lo;
      if (y < lo) {
        *dscore_dy = 1.0 / (range * kLogFloor);
        return -(lo - y) / (range * kLogFloor);
      }
      if (y > hi) {
        *dscore_dy = -1.0 / (range * kLogFloor);
        return -(y - hi) / (range * kLogFloor);
      }
      *dscore_dy = 0.0;
      return 0.0;
    }
  }
  *dscore_dy = 0.0;
  return 0.0;
}

// What one local search maximises: one model (times sign) or the importance-weighted search score.
struct Objective {
  std::vector<CompiledModel> models;
  std::vector<DesirabilitySpec> goals;
  int single = -1;    // index of the model for a single-model search, -1 for desirability
  double sign = 1.0;  // +1 maximise, -1 minimise (single model)
  double importance_sum = 0.0;
  std::vector<double> scratch;

  double Value(const double* x, double* grad, int k) {
    if (grad != nullptr) std::fill(grad, grad + k, 0.0);
    if (single >= 0) return sign * models[single].Evaluate(x, grad, sign);
    double total = 0.0;
    for (size_t r = 0; r < models.size(); ++r) {
      if (goals[r].goal == Goal::kNone) continue;
      const double w = goals[r].importance / importance_sum;
      if (grad == nullptr) {
        double unused = 0.0;
        total += w * SearchScore(goals[r], models[r].Evaluate(x, nullptr, 0.0), &unused);
        continue;
      }
      scratch.assign(k, 0.0);
      const double y = models[r].Evaluate(x, scratch.data(), 1.0);
      double dscore = 0.0;
      total += w * SearchScore(goals[r], y, &dscore);
      for (int i = 0; i < k; ++i) grad[i] += w * dscore * scratch[i];
    }
    return total;
  }
};

double NloptObjective(unsigned n, const double* x, double* grad, void* data) {
  return static_cast<Objective*>(data)->Value(x, grad, static_cast<int>(n));
}

struct SphereData {
  double radius2 = 1.0;
};

double NloptSphere(unsigned n, const double* x, double* grad, void* data) {
  double s = 0.0;
  for (unsigned i = 0; i < n; ++i) {
    s += x[i] * x[i];
    if (grad != nullptr) grad[i] = 2.0 * x[i];
  }
  return s - static_cast<SphereData*>(data)->radius2;
}

double NloptLinear(unsigned n, const double* x, double* grad, void* data) {
  const CodedConstraint& c = *static_cast<const CodedConstraint*>(data);
  double s = -c.b;
  for (unsigned i = 0; i < n; ++i) {
    s += c.a[i] * x[i];
    if (grad != nullptr) grad[i] = c.a[i];
  }
  return s;
}

// Primes for the Halton bases.
std::vector<int> FirstPrimes(int count) {
  std::vector<int> primes;
  for (int n = 2; static_cast<int>(primes.size()) < count; ++n) {
    if (std::none_of(primes.begin(), primes.end(), [n](int p) { return n % p == 0; })) primes.push_back(n);
  }
  return primes;
}

double RadicalInverse(long index, int base) {
  double result = 0.0;
  double f = 1.0 / base;
  while (index > 0) {
    result += f * static_cast<double>(index % base);
    index /= base;
    f /= base;
  }
  return result;
}

double Distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

// The local search machinery shared by model and desirability optima.
class Searcher {
 public:
  Searcher(const std::vector<ResponseGoal>& responses, std::vector<DesirabilitySpec> goals,
           const OptimizeOptions& options)
      : responses_(responses),
        goals_(std::move(goals)),
        options_(options),
        k_(static_cast<int>(responses.front().model.factors.size())),
        constraints_(CodedConstraints(options.region, responses.front().model.factors)) {
    RegionBounds(options.region, k_, &lower_, &upper_);
    BuildStarts();
    // Leverages reach the classifier relative to each model's largest design leverage (see Describe), so its hull
    // threshold is 1.
    PointClassOptions flags;
    flags.boundary_tolerance = options.boundary_tolerance;
    flags.same_point_distance = options.merge_distance;
    classifier_.emplace(options.region, responses.front().model.factors, design_points_, 1.0, flags);
  }

  int starts() const { return starts_run_; }
  int failed() const { return failed_; }

  // Local optima of `objective` from every start, feasible ones only, with their objective values.
  std::vector<std::pair<std::vector<double>, double>> Run(Objective* objective) {
    std::vector<std::pair<std::vector<double>, double>> found;
    nlopt_opt opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(k_));
    if (opt == nullptr) {
      failed_ += static_cast<int>(starts_.size());
      return found;
    }
    nlopt_set_lower_bounds(opt, lower_.data());
    nlopt_set_upper_bounds(opt, upper_.data());
    nlopt_set_max_objective(opt, NloptObjective, objective);
    SphereData sphere{options_.region.radius * options_.region.radius};
    if (options_.region.shape == RegionShape::kSphere) {
      nlopt_add_inequality_constraint(opt, NloptSphere, &sphere, kConstraintTolerance);
    }
    for (const CodedConstraint& c : constraints_) {
      nlopt_add_inequality_constraint(opt, NloptLinear, const_cast<CodedConstraint*>(&c), kConstraintTolerance);
    }
    nlopt_set_xtol_rel(opt, 1e-8);
    nlopt_set_ftol_rel(opt, 1e-12);
    nlopt_set_maxeval(opt, options_.max_evaluations);
    for (const std::vector<double>& start : starts_) {
      std::vector<double> x = start;
      double f = 0.0;
      ++starts_run_;
      const nlopt_result r = nlopt_optimize(opt, x.data(), &f);
      // Roundoff-limited results are often usable: keep them when they are feasible.
      if (r < 0 && r != NLOPT_ROUNDOFF_LIMITED) {
        ++failed_;
        continue;
      }
      for (int i = 0; i < k_; ++i) {
        x[i] = std::clamp(x[i], lower_[i], upper_[i]);
        if (std::abs(x[i] - lower_[i]) < kSnap) x[i] = lower_[i];
        if (std::abs(x[i] - upper_[i]) < kSnap) x[i] = upper_[i];
      }
      if (!std::isfinite(f) || RegionViolation(options_.region, constraints_, x) > kFeasibilityTolerance) {
        ++failed_;
        continue;
      }
      const double value = objective->Value(x.data(), nullptr, k_);
      found.emplace_back(std::move(x), value);
    }
    nlopt_destroy(opt);
    return found;
  }

  // A solution at coded `x`: settings, predictions, desirability, flags.
  Solution Describe(const std::vector<double>& x, bool capped) const {
    Solution s;
    s.coded = x;
    s.actual = ToNatural(responses_.front().model.factors, x);
    std::vector<double> d;
    std::vector<int> importance;
    std::vector<Goal> goals;
    double hull_ratio = 0.0;
    for (size_t r = 0; r < responses_.size(); ++r) {
      SolutionResponse v;
      v.response = responses_[r].name;
      v.prediction = Predict(responses_[r].model, x, options_.m, options_.confidence);
      v.desirability = IndividualDesirability(goals_[r], v.prediction.mean);
      d.push_back(v.desirability);
      importance.push_back(goals_[r].importance);
      goals.push_back(goals_[r].goal);
      s.leverage = std::max(s.leverage, v.prediction.leverage);
      // Leverage relative to the model's own largest design leverage: outside the hull when above 1 for any model.
      hull_ratio = std::max(hull_ratio, v.prediction.leverage / responses_[r].model.max_design_leverage);
      s.responses.push_back(std::move(v));
    }
    s.desirability = OverallDesirability(d, importance, goals);
    const PointFlags flags = classifier_->Classify(x, hull_ratio);
    s.flags.on_boundary = flags.on_boundary;
    s.flags.outside_design_hull = flags.outside_design_hull;
    s.flags.unvisited_corner = flags.unvisited_corner;
    s.flags.extrapolated = flags.extrapolated;
    s.flags.desirability_capped = capped;
    return s;
  }

 private:
  void BuildStarts() {
    for (const ResponseGoal& r : responses_) {
      for (const std::vector<double>& p : r.model.design_points) {
        if (static_cast<int>(p.size()) != k_) continue;
        if (std::find(design_points_.begin(), design_points_.end(), p) == design_points_.end()) {
          design_points_.push_back(p);
        }
      }
    }
    starts_ = design_points_;
    for (const std::vector<double>& u :
         HaltonPoints(k_, options_.low_discrepancy_starts, options_.low_discrepancy_skip)) {
      std::vector<double> x(k_);
      for (int i = 0; i < k_; ++i) x[i] = lower_[i] + (upper_[i] - lower_[i]) * u[i];
      starts_.push_back(std::move(x));
    }
    for (std::vector<double>& x : starts_) {
      for (int i = 0; i < k_; ++i) x[i] = std::clamp(x[i], lower_[i], upper_[i]);
      if (options_.region.shape == RegionShape::kSphere) {
        double norm = 0.0;
        for (double c : x) norm += c * c;
        norm = std::sqrt(norm);
        if (norm > options_.region.radius) {
          for (double& c : x) c *= options_.region.radius / norm;
        }
      }
    }
  }

  const std::vector<ResponseGoal>& responses_;
  std::vector<DesirabilitySpec> goals_;
  const OptimizeOptions& options_;
  int k_;
  std::vector<CodedConstraint> constraints_;
  std::vector<double> lower_, upper_;
  std::vector<std::vector<double>> design_points_;
  std::vector<std::vector<double>> starts_;
  std::optional<PointClassifier> classifier_;
  int starts_run_ = 0;
  int failed_ = 0;
};

Status ValidateResponses(const std::vector<ResponseGoal>& responses, const OptimizeOptions& options) {
  if (responses.empty()) return InvalidArgumentError("optimize: no responses");
  const std::vector<Factor>& factors = responses.front().model.factors;
  if (factors.empty())
    return FailedPreconditionError("optimize: response '" + responses.front().name + "' has no model");
  for (const ResponseGoal& r : responses) {
    if (r.model.empty()) return FailedPreconditionError("optimize: response '" + r.name + "' has no model");
    if (r.model.factors.size() != factors.size()) {
      return InvalidArgumentError("optimize: response '" + r.name + "' has a different number of factors");
    }
    for (size_t i = 0; i < factors.size(); ++i) {
      if (r.model.factors[i].key != factors[i].key || r.model.factors[i].low != factors[i].low ||
          r.model.factors[i].high != factors[i].high) {
        return InvalidArgumentError("optimize: response '" + r.name + "' codes factor '" + r.model.factors[i].key +
                                    "' differently");
      }
    }
    if (r.model.beta.size() != r.model.terms.size() || r.model.xtx_inv.size() != r.model.terms.size()) {
      return InvalidArgumentError("optimize: response '" + r.name + "' has inconsistent model sizes");
    }
  }
  return options.Validate(factors);
}

StatusOr<std::vector<DesirabilitySpec>> ResolveGoals(const std::vector<ResponseGoal>& responses) {
  std::vector<DesirabilitySpec> goals;
  for (const ResponseGoal& r : responses) {
    StatusOr<DesirabilitySpec> g = ResolveDesirability(r.desirability, r.observed_min, r.observed_max);
    if (!g.ok()) return Status(g.status().code(), "response '" + r.name + "': " + g.status().message());
    goals.push_back(*g);
  }
  return goals;
}

Objective MakeObjective(const std::vector<ResponseGoal>& responses, const std::vector<DesirabilitySpec>& goals) {
  Objective o;
  for (const ResponseGoal& r : responses) o.models.emplace_back(r.model);
  o.goals = goals;
  for (const DesirabilitySpec& g : goals) {
    if (g.goal != Goal::kNone) o.importance_sum += g.importance;
  }
  return o;
}

// Ranks candidates (higher key first, then lower leverage, then start order) and keeps distinct ones.
std::vector<Solution> RankDistinct(std::vector<std::pair<Solution, double>> candidates, double merge_distance,
                                   int max_solutions) {
  std::stable_sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
    if (a.second != b.second) return a.second > b.second;
    return a.first.leverage < b.first.leverage;
  });
  std::vector<Solution> out;
  for (auto& [s, key] : candidates) {
    if (static_cast<int>(out.size()) >= max_solutions) break;
    const bool seen = std::any_of(out.begin(), out.end(),
                                  [&](const Solution& o) { return Distance(o.coded, s.coded) < merge_distance; });
    if (!seen) out.push_back(std::move(s));
  }
  return out;
}

// Rounds a ranking key so that optima equal up to the solver's noise tie (and fall back to leverage and start order).
double RankKey(double value) { return std::round(value * 1e9) / 1e9; }

StatusOr<std::vector<Solution>> ModelOptima(Searcher* searcher, const std::vector<ResponseGoal>& responses,
                                            const std::vector<DesirabilitySpec>& goals, int index, bool maximize,
                                            bool capped, int max_solutions, double merge_distance) {
  Objective o = MakeObjective(responses, goals);
  o.single = index;
  o.sign = maximize ? 1.0 : -1.0;
  std::vector<std::pair<Solution, double>> candidates;
  for (auto& [x, f] : searcher->Run(&o)) {
    const double value = o.sign * o.models[index].Evaluate(x.data(), nullptr, 0.0);
    candidates.emplace_back(searcher->Describe(x, capped), RankKey(value));
  }
  if (candidates.empty())
    return InternalError("optimize: every local search failed for '" + responses[index].name + "'");
  return RankDistinct(std::move(candidates), merge_distance, max_solutions);
}

}  // namespace

Status OptimizeOptions::Validate(const std::vector<Factor>& factors) const {
  if (low_discrepancy_starts < 0) return InvalidArgumentError("optimize: low_discrepancy_starts must be >= 0");
  if (low_discrepancy_skip < 0) return InvalidArgumentError("optimize: low_discrepancy_skip must be >= 0");
  if (max_solutions < 1) return InvalidArgumentError("optimize: max_solutions must be >= 1");
  if (!(merge_distance > 0.0)) return InvalidArgumentError("optimize: merge_distance must be > 0");
  if (!(boundary_tolerance >= 0.0)) return InvalidArgumentError("optimize: boundary_tolerance must be >= 0");
  if (max_evaluations < 1) return InvalidArgumentError("optimize: max_evaluations must be >= 1");
  if (m < 1) return InvalidArgumentError("optimize: m must be >= 1");
  if (!(confidence > 0.0 && confidence < 1.0)) return InvalidArgumentError("optimize: confidence must be in (0, 1)");
  return ValidateRegion(region, factors);
}

std::vector<std::vector<double>> HaltonPoints(int k, int count, int skip) {
  const std::vector<int> bases = FirstPrimes(k);
  std::vector<std::vector<double>> points;
  points.reserve(count);
  for (int n = 0; n < count; ++n) {
    std::vector<double> u(k);
    for (int i = 0; i < k; ++i) u[i] = RadicalInverse(static_cast<long>(skip) + n, bases[i]);
    points.push_back(std::move(u));
  }
  return points;
}

StatusOr<std::vector<Solution>> OptimizeModel(const std::vector<ResponseGoal>& responses, int index, bool maximize,
                                              const OptimizeOptions& options) {
  FIELDTUNE_RETURN_IF_ERROR(ValidateResponses(responses, options));
  if (index < 0 || index >= static_cast<int>(responses.size())) return InvalidArgumentError("optimize: bad response");
  StatusOr<std::vector<DesirabilitySpec>> goals = ResolveGoals(responses);
  if (!goals.ok()) return goals.status();
  Searcher searcher(responses, *goals, options);
  return ModelOptima(&searcher, responses, *goals, index, maximize, false, options.max_solutions,
                     options.merge_distance);
}

StatusOr<OptimizationResult> Optimize(const std::vector<ResponseGoal>& responses, const OptimizeOptions& options) {
  FIELDTUNE_RETURN_IF_ERROR(ValidateResponses(responses, options));
  StatusOr<std::vector<DesirabilitySpec>> goals = ResolveGoals(responses);
  if (!goals.ok()) return goals.status();
  OptimizationResult result;
  result.goals = *goals;
  Searcher searcher(responses, *goals, options);

  // 1. Each maximize/minimize response's own optimum, and whether its desirability limit caps it.
  for (size_t r = 0; r < responses.size(); ++r) {
    const Goal g = result.goals[r].goal;
    if (g != Goal::kMaximize && g != Goal::kMinimize) continue;
    const bool maximize = g == Goal::kMaximize;
    StatusOr<std::vector<Solution>> best = ModelOptima(&searcher, responses, result.goals, static_cast<int>(r),
                                                       maximize, false, 1, options.merge_distance);
    if (!best.ok()) return best.status();
    const double reached = best->front().responses[r].prediction.mean;
    const double slack = kCapTolerance * (*result.goals[r].upper - *result.goals[r].lower);
    const bool capped = maximize ? reached > *result.goals[r].upper + slack : reached < *result.goals[r].lower - slack;
    if (capped) result.capped_responses.push_back(responses[r].name);
    result.model_optima.push_back({responses[r].name, g, std::move(best->front())});
  }
  result.capped = !result.capped_responses.empty();
  for (ModelOptimum& m : result.model_optima) m.solution.flags.desirability_capped = result.capped;

  // 2. The overall desirability, when some goal asks for something.
  const bool any_goal = std::any_of(result.goals.begin(), result.goals.end(),
                                    [](const DesirabilitySpec& g) { return g.goal != Goal::kNone; });
  if (any_goal) {
    Objective o = MakeObjective(responses, result.goals);
    std::vector<std::pair<Solution, double>> candidates;
    for (auto& [x, f] : searcher.Run(&o)) {
      Solution s = searcher.Describe(x, result.capped);
      const double key = RankKey(s.desirability);
      candidates.emplace_back(std::move(s), key);
    }
    if (candidates.empty()) return InternalError("optimize: every local search failed for the desirability");
    result.solutions = RankDistinct(std::move(candidates), options.merge_distance, options.max_solutions);
  }
  result.starts = searcher.starts();
  result.failed_starts = searcher.failed();
  return result;
}

}  // namespace fieldtune
