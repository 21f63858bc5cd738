// The field simulator: plays tea-picking seasons against the randomised ground-truth families of core/ground_truth.h
// (a fresh surface per seed) with binomial trials (100 attempts) plus run-to-run noise, for eight strategies, and
// prints the median and 90th percentile of the simple regret after 13, 17, 20, 25 and 30 trials as a Markdown table,
// then the count of each suggestion reason, then (with --check) the criteria with PASS/FAIL.
// Strategies (3 factors, the seed study's factors and coding; the region and the engineering limits are the coded cube):
//   paper              the 17-run Box–Behnken (5 centre runs, core's design registry), the full quadratic's own maximum
//                      over the cube (core/optimize.h), then confirmation runs there: the answer stays the 17-run one.
//   paper_capped       the same with Design-Expert's default desirability limits (the observed range), so the answer is
//                      the best-ranked point predicting above the best observed run.
//   random             uniform settings in the cube; the answer is the setting of the best observed trial.
//   paper_random       the same 17 runs as paper, then uniform random settings; the answer is fieldtune's rule,
//                      Suggest's recommended setting for the trials so far.
//   tpe                Optuna's TPE sampler (tests/sim/optuna_tpe.py, a child process that asks for settings and is
//                      told the results; seeded per season); the answer is the best observed trial.
//   fieldtune          Suggest(state, 1) one trial at a time from the start (the 17 design runs come first, planned);
//                      the answer at a budget is Suggest's recommended setting for the trials so far. Played as the
//                      server serves a study whose results arrive as successes out of 100 attempts by default (GET
//                      /suggestions and /optimum's recommended without ?family, for a declared proportion or an
//                      undeclared response whose trials are all counts, server/live/binomial_surface.h DefaultFamily):
//                      StudyState::binomial is the quasi-binomial GLM of the study's quadratic fitted to the trials so
//                      far (as server/live's TargetState), so Suggest and Recommend run on the logit surface
//                      (Surrogate::FromBinomial); while that GLM cannot be fitted or has no residual df the Gaussian
//                      surrogate serves, as the server's fallback.
//   fieldtune_adaptive the same from a 13-run start (a 12-run maximin Latin hypercube and a centre run, core's design
//                      registry; see kAdaptiveLatinPoints for why not the Box–Behnken), Suggest choosing the rest.
//   fieldtune_gaussian fieldtune on the Gaussian-process surrogate with each trial's binomial variance (what
//                      ?family=gaussian serves, and the default of a response with a plain number among its trials).
//                      Played and printed, not part of --check's criteria.
// Trial i of a season draws its noise from (seed, family, i) only, so the strategies share it (common random numbers).
// Usage: field_sim [--seeds N] [--first-seed S] [--jobs J] [--check] [--families a,b] [--strategies a,b]
//                  [--python PATH] [--tpe-script PATH] [--binomial]
//   --check exits 1 unless the criteria hold (every criterion is printed with PASS/FAIL and its numbers).
//   --binomial (issue 15) plays 25 trials per season instead (the Box–Behnken's 17 runs, then its first 8 runs in run
//   order again) and compares the least-squares quadratic's own maximum with the quasi-binomial (logit) surface's
//   recommendation on the same trials (Recommend on Surrogate::FromBinomial: the quadratic GLM's trend plus a Matérn
//   residual on the logit scale, the maximum of its rate): the regret of each, and how often each one's 95 % CI at
//   its recommendation covers the true rate there (the OLS CI clipped to 0..100 %); with --check, 1 unless the
//   binomial median regret is no worse on every family and its coverage is at least 93 %.
// FIELD_SIM_TRACE=1 prints to stderr every Suggest call that named no run; FIELD_SIM_TRACE=2 prints each season's true
// optimum and every fieldtune trial (reason, setting, true and observed value, gain, the recommendation then).
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/analysis.h"
#include "core/binomial_glm.h"
#include "core/design.h"
#include "core/designs/run_order.h"
#include "core/fitted_model.h"
#include "core/ground_truth.h"
#include "core/optimize.h"
#include "core/suggest.h"

#ifndef FIELD_SIM_PYTHON
#define FIELD_SIM_PYTHON "python3"
#endif
#ifndef FIELD_SIM_TPE_SCRIPT
#define FIELD_SIM_TPE_SCRIPT "optuna_tpe.py"
#endif

namespace fieldtune::sim {
namespace {

constexpr int kAttempts = 100;        // pick attempts per trial
constexpr double kRunToRunSd = 0.03;  // SD of the per-trial random offset on the success probability
constexpr int kDesignRuns = 17;       // 3-factor Box–Behnken with 5 centre points
constexpr int kCentrePoints = 5;
// The adaptive start, 13 runs: a maximin Latin hypercube of 12 runs and one centre run (core/designs/latin_hypercube.h).
// Why not the Box–Behnken with one centre point, also 13 runs: it sets every factor at only -1, 0 and +1 and visits
// only the 12 edge midpoints and the centre, so a feature narrower than half the cube (a peak between those points, a
// threshold in one factor) leaves no mark on the runs, and the surrogate, seeing a smooth quadratic, never looks there.
// The Latin hypercube puts each factor at 13 distinct settings (the 12 Latin levels, 2/11 apart, and the centre), so
// every one-factor feature is bracketed to within 2/11 of a coded unit from the start, and the maximin arrangement
// leaves no part of the cube far from a run (the interior, the octants, the faces); 12 distinct points plus the centre
// still estimate the full quadratic's 10 terms, so the surrogate's mean is the study's model from trial 13 on. The
// centre run is kept because a region is centred on the experimenter's best current guess, so it is the one setting
// most worth observing; the Latin runs are placed to keep off it too.
constexpr int kAdaptiveLatinPoints = 12;
constexpr int kAdaptiveCentrePoints = 1;
constexpr int kBudgets[] = {13, 17, 20, 25, 30};
constexpr int kNumBudgets = sizeof(kBudgets) / sizeof(kBudgets[0]);
constexpr int kMaxBudget = 30;

int BudgetIndex(int budget) {
  for (int b = 0; b < kNumBudgets; ++b) {
    if (kBudgets[b] == budget) return b;
  }
  std::fprintf(stderr, "field_sim: no budget %d\n", budget);
  std::exit(2);
}

using Point = std::vector<double>;

[[noreturn]] void Die(const std::string& message) {
  std::fprintf(stderr, "field_sim: %s\n", message.c_str());
  std::exit(2);
}

// Uniform and normal variates from core's splitmix64 (the same numbers on every platform).
class Rng {
 public:
  explicit Rng(uint64_t seed) : bits_(seed) {}
  double Uniform() { return static_cast<double>(bits_.Next() >> 11) * 0x1.0p-53; }
  double Normal() {  // Box–Muller
    const double u1 = std::max(Uniform(), 1e-300), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }
  Point InCube() { return {2 * Uniform() - 1, 2 * Uniform() - 1, 2 * Uniform() - 1}; }

 private:
  SplitMix64 bits_;
};

const std::vector<Factor>& SeedFactors() {
  static const std::vector<Factor> f = {
      {"omega", "omega", "rad/s", 2.62, 3.39}, {"theta", "theta", "deg", 140, 170}, {"lM", "lM", "mm", 40, 58}};
  return f;
}

// One season's field: a surface and the noise of its trials.
struct Season {
  GroundTruth truth;
  uint64_t seed = 0;
};

// One trial: successes out of 100 attempts at p_true + offset. The noise of trial `index` depends only on the seed,
// the family and the index, so every strategy sees the same noise on the same trial (common random numbers).
double RunTrial(const Season& season, const Point& x, int index) {
  Rng rng(season.seed * 1000003ULL + static_cast<uint64_t>(season.truth.family) * 7919ULL +
          static_cast<uint64_t>(index) * 104729ULL);
  const double p = std::clamp(TrueSuccessRate(season.truth, x) / 100.0 + kRunToRunSd * rng.Normal(), 0.0, 1.0);
  int successes = 0;
  for (int i = 0; i < kAttempts; ++i) successes += rng.Uniform() < p;
  return 100.0 * successes / kAttempts;
}

// A Box–Behnken design from core's design registry, in run order (not randomised: run order = standard order).
std::vector<DesignRun> BoxBehnken(int centre_points) {
  DesignSpec spec;
  spec.type = DesignType::kBoxBehnken;
  spec.k = kGroundTruthFactors;
  spec.centre_points = centre_points;
  StatusOr<Design> d = GenerateDesign(spec);
  if (!d.ok()) Die("cannot build the Box-Behnken design: " + d.status().ToString());
  std::vector<DesignRun> runs = d->runs;
  std::sort(runs.begin(), runs.end(), [](const DesignRun& a, const DesignRun& b) { return a.run_order < b.run_order; });
  return runs;
}

// The adaptive start from core's design registry: a maximin Latin hypercube of kAdaptiveLatinPoints runs that keeps
// off its kAdaptiveCentrePoints centre run(s), in standard order (not randomised).
std::vector<DesignRun> AdaptiveStart() {
  DesignSpec spec;
  spec.type = DesignType::kMaximinLatinHypercube;
  spec.k = kGroundTruthFactors;
  spec.points = kAdaptiveLatinPoints;
  spec.centre_points = kAdaptiveCentrePoints;
  StatusOr<Design> d = GenerateDesign(spec);
  if (!d.ok()) Die("cannot build the adaptive start: " + d.status().ToString());
  return d->runs;
}

StatusOr<Analysis> FitQuadratic(const std::vector<Point>& x, const std::vector<double>& y) {
  Dataset data;
  data.factors = SeedFactors();
  data.response = "success";
  for (size_t i = 0; i < x.size(); ++i) data.runs.push_back({x[i], 0, y[i], static_cast<int>(i) + 1});
  AnalysisOptions options;
  options.fit_summary = false;
  options.diagnostics = false;
  return Analyze(data, options);
}

// The paper's answer from its 17 runs, by core/optimize.h: the model's own maximum over the cube (paper), or the best
// overall desirability with Design-Expert's default limits, the observed range (paper_capped: every point predicting
// above the best observed run scores 1, and the least extrapolated of those wins).
Point PaperOptimum(const FittedModel& model, const std::vector<double>& y, bool capped) {
  ResponseGoal goal;
  goal.name = "success";
  goal.model = model;
  goal.desirability.goal = Goal::kMaximize;
  goal.observed_min = *std::min_element(y.begin(), y.end());
  goal.observed_max = *std::max_element(y.begin(), y.end());
  const OptimizeOptions options;
  if (capped) {
    StatusOr<OptimizationResult> r = Optimize({goal}, options);
    if (r.ok() && !r->solutions.empty()) return r->solutions.front().coded;
  } else {
    StatusOr<std::vector<Solution>> r = OptimizeModel({goal}, 0, true, options);
    if (r.ok() && !r->empty()) return r->front().coded;
  }
  Die("the optimiser failed");
}

enum class Strategy {
  kPaper, kPaperCapped, kRandom, kPaperRandom, kTpe, kFieldtune, kFieldtuneAdaptive, kFieldtuneGaussian
};
constexpr Strategy kStrategies[] = {Strategy::kPaper,       Strategy::kPaperCapped,        Strategy::kRandom,
                                    Strategy::kPaperRandom, Strategy::kTpe,                Strategy::kFieldtune,
                                    Strategy::kFieldtuneAdaptive, Strategy::kFieldtuneGaussian};
const char* StrategyName(Strategy s) {
  switch (s) {
    case Strategy::kPaper: return "paper";
    case Strategy::kPaperCapped: return "paper_capped";
    case Strategy::kRandom: return "random";
    case Strategy::kPaperRandom: return "paper_random";
    case Strategy::kTpe: return "tpe";
    case Strategy::kFieldtune: return "fieldtune";
    case Strategy::kFieldtuneAdaptive: return "fieldtune_adaptive";
    case Strategy::kFieldtuneGaussian: return "fieldtune_gaussian";
  }
  return "?";
}
bool UsesSuggestions(Strategy s) {
  return s == Strategy::kFieldtune || s == Strategy::kFieldtuneAdaptive || s == Strategy::kFieldtuneGaussian;
}

// The recommended setting after each budget for one season; empty where the strategy has no answer at that budget.
using Recommendations = std::array<std::optional<Point>, kNumBudgets>;
using ReasonCounts = std::map<std::string, int>;

// Records `rec` for every budget equal to `trials`.
void AtBudget(int trials, const Point& rec, Recommendations& out) {
  for (int b = 0; b < kNumBudgets; ++b) {
    if (kBudgets[b] == trials) out[b] = rec;
  }
}

// The setting of the best observed trial (the first of equals); x must not be empty.
Point BestObserved(const std::vector<Point>& x, const std::vector<double>& y) {
  size_t best = 0;
  for (size_t i = 1; i < y.size(); ++i) {
    if (y[i] > y[best]) best = i;
  }
  return x[best];
}

Recommendations PlayPaper(const Season& season, bool capped) {
  const std::vector<DesignRun> design = BoxBehnken(kCentrePoints);
  std::vector<Point> x;
  std::vector<double> y;
  for (int i = 0; i < kDesignRuns; ++i) {
    x.push_back(design[i].coded);
    y.push_back(RunTrial(season, design[i].coded, i));
  }
  Point rec = {0, 0, 0};
  StatusOr<Analysis> fit = FitQuadratic(x, y);
  if (fit.ok()) rec = PaperOptimum(fit->fitted, y, capped);
  // Trials 18.. are confirmation runs at the reported optimum: the report does not change.
  Recommendations out;
  for (int b = 0; b < kNumBudgets; ++b) {
    if (kBudgets[b] >= kDesignRuns) out[b] = rec;
  }
  return out;
}

Recommendations PlayRandom(const Season& season) {
  Rng rng(season.seed * 31337ULL + 17);
  Recommendations out;
  std::vector<Point> x;
  std::vector<double> y;
  for (int i = 0; i < kMaxBudget; ++i) {
    x.push_back(rng.InCube());
    y.push_back(RunTrial(season, x.back(), i));
    AtBudget(i + 1, BestObserved(x, y), out);
  }
  return out;
}

StudyState InitialState(const std::vector<DesignRun>& design) {
  StudyState state;
  state.factors = SeedFactors();
  state.response = "success";
  state.goal = Goal::kMaximize;
  // A success rate in percent: trials are successes out of kAttempts, and nothing is estimated outside [0, 100].
  state.min_value = 0.0;
  state.max_value = 100.0;
  state.proportion_scale = 100.0;
  for (const DesignRun& r : design) state.design.push_back({r.run_order, r.coded, false});
  return state;
}

// fieldtune's answer for `state`: Suggest's recommended setting, or the best observed trial when no model is
// estimable yet (Suggest recommends nothing then).
Point Answer(const SuggestResult& s, const StudyState& state) {
  if (!s.recommended_coded.empty()) return s.recommended_coded;
  std::vector<Point> x;
  std::vector<double> y;
  for (const StudyTrial& t : state.trials) {
    x.push_back(t.coded);
    y.push_back(t.y);
  }
  return BestObserved(x, y);
}

// Suggest(state, 1), warm-started from the surrogate hyperparameters of the previous call on the same study as the
// server does (`warm`, updated).
StatusOr<SuggestResult> SuggestOrDie(const StudyState& state, std::optional<SurrogateHyperparameters>* warm) {
  SuggestOptions options;
  // The logit surface cold, as the server fits it (GET /suggestions keeps no hyperparameters between versions).
  if (!state.binomial) options.warm_start = *warm;
  StatusOr<SuggestResult> s = Suggest(state, 1, options);
  if (!s.ok()) Die("Suggest failed: " + s.status().ToString());
  // Only the Gaussian surrogate's: a logit surface's would be on another scale.
  if (s->recommendation.hyperparameters && !state.binomial) *warm = s->recommendation.hyperparameters;
  return s;
}

// The Box–Behnken's 17 runs, then uniform random settings; the answer by Suggest's recommendation.
Recommendations PlayPaperRandom(const Season& season) {
  const std::vector<DesignRun> design = BoxBehnken(kCentrePoints);
  StudyState state = InitialState(design);
  Rng rng(season.seed * 7777ULL + 3);
  std::optional<SurrogateHyperparameters> warm;
  Recommendations out;
  for (int i = 0; i < kMaxBudget; ++i) {
    Point x;
    if (i < kDesignRuns) {
      x = design[i].coded;
      state.design[i].done = true;
    } else {
      x = rng.InCube();
    }
    state.trials.push_back({x, RunTrial(season, x, i), false, kAttempts});
    for (int b = 0; b < kNumBudgets; ++b) {
      if (kBudgets[b] == i + 1) out[b] = Answer(*SuggestOrDie(state, &warm), state);
    }
  }
  return out;
}

// The quasi-binomial GLM of the full quadratic on `state`'s trials (successes = y * attempts / 100), as the server
// fits a proportion response's default family (server/live/binomial_surface.cc FitStudyBinomial); nullopt while it
// cannot be fitted or has no residual degrees of freedom for its dispersion (server/live/study_state.cc TargetState's
// FailedPrecondition, on which GET /suggestions falls back to the Gaussian surrogate).
std::optional<BinomialModel> ProportionSurface(const StudyState& state) {
  BinomialDataset data;
  data.factors = state.factors;
  data.response = state.response;
  for (size_t i = 0; i < state.trials.size(); ++i) {
    const StudyTrial& t = state.trials[i];
    data.runs.push_back({t.coded, t.y * t.attempts / 100.0, static_cast<double>(t.attempts), static_cast<int>(i) + 1});
  }
  if (data.runs.empty()) return std::nullopt;
  BinomialGlmOptions options;
  options.family = BinomialFamily::kQuasiBinomial;
  options.likelihood_ratio_tests = false;  // the tests and the GLM's own optimum do not enter the surface
  options.optimum = false;
  StatusOr<BinomialAnalysis> glm = FitBinomialGlm(data, options);
  if (!glm.ok() || !std::isfinite(glm->model.dispersion)) return std::nullopt;
  return glm->model;
}

// Which surrogate PlaySuggest's suggestions and recommendation come from.
enum class SuggestSurface {
  kServerDefault,  // what the server serves trials of successes out of attempts by default: ProportionSurface
  kGaussian,       // the Gaussian-process surrogate (?family=gaussian)
};

// Suggest(state, 1) one trial at a time from `design` on `surface`; counts the trials by reason.
Recommendations PlaySuggest(const Season& season, const std::vector<DesignRun>& design, ReasonCounts* reasons,
                            SuggestSurface surface) {
  const bool proportion = surface == SuggestSurface::kServerDefault;
  StudyState state = InitialState(design);
  std::optional<SurrogateHyperparameters> warm;  // the Gaussian surrogate's (Recommend does not warm-start FromBinomial)
  Recommendations out;
  if (const char* trace = std::getenv("FIELD_SIM_TRACE"); trace != nullptr && std::strcmp(trace, "2") == 0) {
    const TrueOptimum opt = FindTrueOptimum(season.truth);
    std::fprintf(stderr, "%s seed %llu: %s, optimum %.1f at (%.2f %.2f %.2f)\n", GroundTruthFamilyName(season.truth.family),
                 static_cast<unsigned long long>(season.seed), season.truth.shape.c_str(), opt.value, opt.coded[0],
                 opt.coded[1], opt.coded[2]);
  }
  for (int i = 0; i <= kMaxBudget; ++i) {
    if (proportion) state.binomial = ProportionSurface(state);
    StatusOr<SuggestResult> s = SuggestOrDie(state, &warm);
    if (i > 0) AtBudget(i, Answer(*s, state), out);
    if (i == kMaxBudget) break;
    if (s->suggestions.empty()) {
      // Suggest's contract is "up to count"; a field team left without a suggestion runs the recommended setting
      // again. Counted as reason "none" (and a failed criterion under --check).
      ++(*reasons)["none"];
      if (std::getenv("FIELD_SIM_TRACE") != nullptr) {
        std::fprintf(stderr, "%s seed %llu trial %d: no suggestion\n", GroundTruthFamilyName(season.truth.family),
                     static_cast<unsigned long long>(season.seed), i + 1);
      }
      const Point x = Answer(*s, state);
      state.trials.push_back({x, RunTrial(season, x, i), true, kAttempts});
      continue;
    }
    const Suggestion& next = s->suggestions.front();
    ++(*reasons)[SuggestionReasonName(next.reason)];
    for (StudyRun& r : state.design) {
      if (next.reason == SuggestionReason::kPlanned && r.run_order == next.run_order) r.done = true;
    }
    // Settings are clipped to the cube (relocation is not allowed here: the engineering limits are the design's).
    Point x = next.coded;
    for (double& c : x) c = std::clamp(c, -1.0, 1.0);
    state.trials.push_back({x, RunTrial(season, x, i), next.reason == SuggestionReason::kConfirm, kAttempts});
    if (const char* trace = std::getenv("FIELD_SIM_TRACE"); trace != nullptr && std::strcmp(trace, "2") == 0) {
      const Point& r = s->recommended_coded;
      const std::optional<SurrogateHyperparameters>& h = s->recommendation.hyperparameters;
      std::fprintf(stderr, "%s seed %llu trial %d %-8s at (%.2f %.2f %.2f) true %.1f y %.0f ei %.3g | rec (%.2f %.2f %.2f) "
                   "pred %.1f true %.1f | l (%.2f %.2f %.2f) amp %.2f noise %.2f\n",
                   GroundTruthFamilyName(season.truth.family),
                   static_cast<unsigned long long>(season.seed), i + 1, SuggestionReasonName(next.reason), x[0], x[1],
                   x[2], TrueSuccessRate(season.truth, x), state.trials.back().y, next.expected_improvement,
                   r.empty() ? 0.0 : r[0], r.empty() ? 0.0 : r[1], r.empty() ? 0.0 : r[2],
                   s->recommended_predicted, r.empty() ? 0.0 : TrueSuccessRate(season.truth, r),
                   h ? h->length_scales[0] : 0.0, h ? h->length_scales[1] : 0.0, h ? h->length_scales[2] : 0.0,
                   h ? h->amplitude : 0.0, h ? h->noise : 0.0);
    }
  }
  return out;
}

// Optuna's TPE in a child process (tests/sim/optuna_tpe.py; the protocol is described there). One per worker thread.
class TpeProcess {
 public:
  TpeProcess(const std::string& python, const std::string& script) {
    int to_child[2], from_child[2];
    if (pipe2(to_child, O_CLOEXEC) != 0 || pipe2(from_child, O_CLOEXEC) != 0) Die("pipe failed");
    pid_ = fork();
    if (pid_ < 0) Die("fork failed");
    if (pid_ == 0) {  // the child: only async-signal-safe calls before exec
      dup2(to_child[0], 0);
      dup2(from_child[1], 1);
      execlp(python.c_str(), python.c_str(), script.c_str(), static_cast<char*>(nullptr));  // returns only on error
      _exit(127);
    }
    close(to_child[0]);
    close(from_child[1]);
    to_ = fdopen(to_child[1], "w");
    from_ = fdopen(from_child[0], "r");
    if (to_ == nullptr || from_ == nullptr) Die("fdopen failed");
  }
  ~TpeProcess() {
    std::fclose(to_);  // EOF ends the script
    std::fclose(from_);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  TpeProcess(const TpeProcess&) = delete;
  TpeProcess& operator=(const TpeProcess&) = delete;

  Recommendations Play(const Season& season) {
    std::fprintf(to_, "season %llu %d\n", static_cast<unsigned long long>(season.seed), kMaxBudget);
    std::fflush(to_);
    Recommendations out;
    std::vector<Point> x;
    std::vector<double> y;
    char line[512];
    for (int i = 0; i < kMaxBudget; ++i) {
      if (std::fgets(line, sizeof line, from_) == nullptr) {
        Die("the TPE script ended early (is python3-optuna installed? run scripts/install-deps.sh)");
      }
      Point p(kGroundTruthFactors);
      if (std::sscanf(line, "ask %lf %lf %lf", &p[0], &p[1], &p[2]) != 3) Die(std::string("TPE script said: ") + line);
      for (double& c : p) c = std::clamp(c, -1.0, 1.0);
      x.push_back(p);
      y.push_back(RunTrial(season, p, i));
      std::fprintf(to_, "tell %.17g\n", y.back());
      std::fflush(to_);
      AtBudget(i + 1, BestObserved(x, y), out);
    }
    return out;
  }

 private:
  pid_t pid_ = -1;
  FILE* to_ = nullptr;
  FILE* from_ = nullptr;
};

// Linear-interpolation quantile (R's type 7).
double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double h = (v.size() - 1) * q;
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - lo) * (v[hi] - v[lo]);
}

struct Cell {
  bool present = false;
  double median = 0, p90 = 0;
};

std::vector<std::string> SplitCommas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, ',');) {
    if (!part.empty()) out.push_back(part);
  }
  return out;
}

struct Options {
  int seeds = 100;
  uint64_t first_seed = 1;
  int jobs = 2;
  bool check = false, binomial = false;
  std::vector<GroundTruthFamily> families = AllGroundTruthFamilies();
  std::vector<Strategy> strategies = {std::begin(kStrategies), std::end(kStrategies)};
  std::string python = FIELD_SIM_PYTHON, tpe_script = FIELD_SIM_TPE_SCRIPT;
};

Options ParseArgs(int argc, char** argv) {
  Options o;
  auto usage = [] {
    std::fprintf(stderr, "usage: field_sim [--seeds N] [--first-seed S] [--jobs J] [--check] [--families a,b] "
                         "[--strategies a,b] [--python PATH] [--tpe-script PATH] [--binomial]\n");
    std::exit(2);
  };
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (!std::strcmp(argv[i], "--seeds") && has_value) {
      o.seeds = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--first-seed") && has_value) {
      o.first_seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (!std::strcmp(argv[i], "--jobs") && has_value) {
      o.jobs = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--check")) {
      o.check = true;
    } else if (!std::strcmp(argv[i], "--families") && has_value) {
      o.families.clear();
      for (const std::string& name : SplitCommas(argv[++i])) {
        StatusOr<GroundTruthFamily> f = ParseGroundTruthFamily(name);
        if (!f.ok()) Die(f.status().ToString());
        o.families.push_back(*f);
      }
    } else if (!std::strcmp(argv[i], "--strategies") && has_value) {
      o.strategies.clear();
      for (const std::string& name : SplitCommas(argv[++i])) {
        const Strategy* s = std::find_if(std::begin(kStrategies), std::end(kStrategies),
                                         [&](Strategy x) { return name == StrategyName(x); });
        if (s == std::end(kStrategies)) Die("unknown strategy '" + name + "'");
        o.strategies.push_back(*s);
      }
    } else if (!std::strcmp(argv[i], "--binomial")) {
      o.binomial = true;
    } else if (!std::strcmp(argv[i], "--python") && has_value) {
      o.python = argv[++i];
    } else if (!std::strcmp(argv[i], "--tpe-script") && has_value) {
      o.tpe_script = argv[++i];
    } else {
      usage();
    }
  }
  if (o.seeds < 2) Die("--seeds must be >= 2");
  if (o.jobs < 1) Die("--jobs must be >= 1");
  if (o.check && (o.families != AllGroundTruthFamilies() ||
                  o.strategies != std::vector<Strategy>(std::begin(kStrategies), std::end(kStrategies)))) {
    Die("--check plays every family and every strategy (no --families or --strategies)");
  }
  return o;
}

constexpr int kBinomialTrials = 25;

struct ModelAnswer {
  double regret = 0;
  bool covered = false;
};

// One --binomial season: the 17 design runs and their first 8 again, both models' maximum and the CI at it.
void PlayBinomial(const Season& season, double true_optimum, ModelAnswer* ols, ModelAnswer* binomial) {
  const std::vector<DesignRun> design = BoxBehnken(kCentrePoints);
  std::vector<Point> x;
  std::vector<double> y;
  for (int i = 0; i < kBinomialTrials; ++i) {
    x.push_back(design[i % kDesignRuns].coded);
    y.push_back(RunTrial(season, x.back(), i));
  }
  StatusOr<Analysis> fit = FitQuadratic(x, y);
  if (!fit.ok()) Die("the least-squares fit failed: " + fit.status().ToString());
  StudyState state = InitialState(design);
  for (StudyRun& r : state.design) r.done = true;
  for (size_t i = 0; i < x.size(); ++i) state.trials.push_back({x[i], y[i], false, kAttempts});
  state.binomial = ProportionSurface(state);
  if (!state.binomial) Die("the quasi-binomial GLM could not be fitted");
  const Point ols_x = PaperOptimum(fit->fitted, y, false);
  const Prediction p = Predict(fit->fitted, ols_x);
  const double ols_true = TrueSuccessRate(season.truth, ols_x);
  ols->regret = true_optimum - ols_true;
  ols->covered = std::max(p.ci_low, 0.0) <= ols_true && ols_true <= std::min(p.ci_high, 100.0);
  // The binomial surface's recommendation, as GET /optimum?family=quasibinomial gives it: Recommend on the logit
  // surface (Surrogate::FromBinomial) of the same quasi-binomial GLM as the server's (ProportionSurface), the maximum
  // of its expected rate with the CI there.
  StatusOr<Recommendation> rec = Recommend(state);
  if (!rec.ok() || rec->empty()) Die("the binomial recommendation failed: " + rec.status().ToString());
  const double glm_true = TrueSuccessRate(season.truth, rec->coded);
  binomial->regret = true_optimum - glm_true;
  binomial->covered = rec->ci_low <= glm_true && glm_true <= rec->ci_high;
}

// The --binomial table over o.families (a fresh surface per seed, as the main table); with o.check, 1 unless the
// binomial median regret is no worse than the OLS one on every family and its CI covers the true rate in at least
// 93 % of seasons. One thread: a season is two fits.
int BinomialMain(const Options& o) {
  constexpr double kMinCoverage = 0.93;
  std::printf("OLS quadratic vs quasi-binomial surface on the same %d trials (the Box-Behnken's 17 runs and its first 8 "
              "again), %d seeds (%llu..%llu), a fresh surface per seed, %d attempts per trial, run-to-run SD %.0f %%: "
              "simple regret (percentage points) median / 90th percentile, the seasons where the binomial surface's "
              "regret is more than 0.5 points below / above the OLS one's, and the share of seasons whose 95 %% CI at "
              "the recommendation covers the true rate.\n\n",
              kBinomialTrials, o.seeds, static_cast<unsigned long long>(o.first_seed),
              static_cast<unsigned long long>(o.first_seed + o.seeds - 1), kAttempts, kRunToRunSd * 100);
  // Seasons where one recommendation's regret is more than this below the other's (percentage points: less is the
  // true rates' rounding in the table, and both models often pick the same corner).
  constexpr double kPairedMargin = 0.5;
  std::printf("| family (mean optimum) | OLS regret | binomial regret | binomial better / worse | OLS CI coverage | "
              "binomial CI coverage |\n"
              "|---|---|---|---|---|---|\n");
  int failures = 0;
  for (GroundTruthFamily family : o.families) {
    std::vector<double> ols_regret, glm_regret;
    int ols_covered = 0, glm_covered = 0;
    double mean_optimum = 0;
    for (int s = 0; s < o.seeds; ++s) {
      Season season;
      season.seed = o.first_seed + static_cast<uint64_t>(s);
      season.truth = MakeGroundTruth(family, season.seed);
      const TrueOptimum opt = FindTrueOptimum(season.truth);
      mean_optimum += opt.value / o.seeds;
      ModelAnswer ols, glm;
      PlayBinomial(season, opt.value, &ols, &glm);
      ols_regret.push_back(ols.regret);
      glm_regret.push_back(glm.regret);
      ols_covered += ols.covered;
      glm_covered += glm.covered;
    }
    int better = 0, worse = 0;
    for (size_t i = 0; i < ols_regret.size(); ++i) {
      better += glm_regret[i] < ols_regret[i] - kPairedMargin;
      worse += glm_regret[i] > ols_regret[i] + kPairedMargin;
    }
    const double ols_median = Quantile(ols_regret, 0.5), glm_median = Quantile(glm_regret, 0.5);
    const double glm_coverage = static_cast<double>(glm_covered) / o.seeds;
    std::printf("| %s (%.1f %%) | %.2f / %.2f | %.2f / %.2f | %d / %d | %.0f %% | %.0f %% |\n",
                GroundTruthFamilyName(family), mean_optimum, ols_median, Quantile(ols_regret, 0.9), glm_median,
                Quantile(glm_regret, 0.9), better, worse, 100.0 * ols_covered / o.seeds, 100.0 * glm_coverage);
    std::fflush(stdout);
    if (o.check) failures += (glm_median > ols_median) + (glm_coverage < kMinCoverage);
  }
  if (o.check) std::printf("%d criteria failed (binomial median regret <= OLS, binomial coverage >= 93 %%)\n", failures);
  return failures == 0 ? 0 : 1;
}

// Regrets [family][strategy][budget][seed] (NaN where the strategy has no answer) and reason counts per family and
// strategy, filled by the worker threads.
struct Results {
  std::vector<std::vector<std::array<std::vector<double>, kNumBudgets>>> regret;
  std::vector<std::vector<ReasonCounts>> reasons;
  std::vector<std::vector<double>> optimum;  // [family][seed]
};

void PlaySeason(const Options& o, size_t family_index, int seed_index, TpeProcess* tpe, Results& results,
                std::mutex& mu) {
  Season season;
  season.seed = o.first_seed + static_cast<uint64_t>(seed_index);
  season.truth = MakeGroundTruth(o.families[family_index], season.seed);
  const TrueOptimum opt = FindTrueOptimum(season.truth);
  std::vector<Recommendations> recs(o.strategies.size());
  std::vector<ReasonCounts> reasons(o.strategies.size());
  for (size_t s = 0; s < o.strategies.size(); ++s) {
    switch (o.strategies[s]) {
      case Strategy::kPaper: recs[s] = PlayPaper(season, false); break;
      case Strategy::kPaperCapped: recs[s] = PlayPaper(season, true); break;
      case Strategy::kRandom: recs[s] = PlayRandom(season); break;
      case Strategy::kPaperRandom: recs[s] = PlayPaperRandom(season); break;
      case Strategy::kTpe: recs[s] = tpe->Play(season); break;
      case Strategy::kFieldtune:
        recs[s] = PlaySuggest(season, BoxBehnken(kCentrePoints), &reasons[s], SuggestSurface::kServerDefault);
        break;
      case Strategy::kFieldtuneAdaptive:
        recs[s] = PlaySuggest(season, AdaptiveStart(), &reasons[s], SuggestSurface::kServerDefault);
        break;
      case Strategy::kFieldtuneGaussian:
        recs[s] = PlaySuggest(season, BoxBehnken(kCentrePoints), &reasons[s], SuggestSurface::kGaussian);
        break;
    }
  }
  std::lock_guard<std::mutex> lock(mu);
  results.optimum[family_index][seed_index] = opt.value;
  for (size_t s = 0; s < o.strategies.size(); ++s) {
    for (int b = 0; b < kNumBudgets; ++b) {
      results.regret[family_index][s][b][seed_index] =
          recs[s][b] ? opt.value - TrueSuccessRate(season.truth, *recs[s][b]) : std::nan("");
    }
    for (const auto& [name, n] : reasons[s]) results.reasons[family_index][s][name] += n;
  }
}

int Main(int argc, char** argv) {
  signal(SIGPIPE, SIG_IGN);  // a dead TPE child shows as a failed read, not a killed simulator
  const Options o = ParseArgs(argc, argv);
  if (o.binomial) return BinomialMain(o);
  const size_t nf = o.families.size(), ns = o.strategies.size();
  const bool tpe = std::find(o.strategies.begin(), o.strategies.end(), Strategy::kTpe) != o.strategies.end();

  Results results;
  results.regret.assign(nf, std::vector<std::array<std::vector<double>, kNumBudgets>>(ns));
  for (auto& per_family : results.regret) {
    for (auto& per_strategy : per_family) {
      for (auto& per_budget : per_strategy) per_budget.assign(o.seeds, std::nan(""));
    }
  }
  results.reasons.assign(nf, std::vector<ReasonCounts>(ns));
  results.optimum.assign(nf, std::vector<double>(o.seeds, 0.0));

  // Seasons are shared out to `jobs` threads (Suggest is pure); each thread owns its TPE child process.
  std::atomic<int> next{0};
  std::mutex mu;
  const int total = static_cast<int>(nf) * o.seeds;
  // The children are started here, before any worker thread, so fork never copies a running thread's state.
  std::vector<std::unique_ptr<TpeProcess>> processes;
  for (int j = 0; tpe && j < o.jobs; ++j) processes.push_back(std::make_unique<TpeProcess>(o.python, o.tpe_script));
  std::vector<std::thread> workers;
  for (int j = 0; j < o.jobs; ++j) {
    TpeProcess* process = tpe ? processes[j].get() : nullptr;
    workers.emplace_back([&, process] {
      for (int w = next++; w < total; w = next++) {
        PlaySeason(o, static_cast<size_t>(w / o.seeds), w % o.seeds, process, results, mu);
      }
    });
  }
  for (std::thread& t : workers) t.join();

  std::printf("Simple regret (true optimum − true success rate at the recommended setting, percentage points), "
              "median / 90th percentile over %d seeds (%llu..%llu), a fresh surface per seed; trials of %d attempts "
              "with run-to-run SD %.0f %%; – where a strategy has no answer yet.\n\n",
              o.seeds, static_cast<unsigned long long>(o.first_seed),
              static_cast<unsigned long long>(o.first_seed + o.seeds - 1), kAttempts, kRunToRunSd * 100);
  std::printf("| family (mean optimum) | strategy |");
  for (int b : kBudgets) std::printf(" %d trials |", b);
  std::printf("\n|---|---|");
  for (int i = 0; i < kNumBudgets; ++i) std::printf("---|");
  std::printf("\n");
  std::vector<std::vector<std::array<Cell, kNumBudgets>>> table(nf, std::vector<std::array<Cell, kNumBudgets>>(ns));
  for (size_t f = 0; f < nf; ++f) {
    double mean_opt = 0;
    for (double v : results.optimum[f]) mean_opt += v / o.seeds;
    for (size_t s = 0; s < ns; ++s) {
      std::printf("| %s (%.1f %%) | %s |", GroundTruthFamilyName(o.families[f]), mean_opt, StrategyName(o.strategies[s]));
      for (int b = 0; b < kNumBudgets; ++b) {
        const std::vector<double>& r = results.regret[f][s][b];
        Cell& c = table[f][s][b];
        c.present = std::none_of(r.begin(), r.end(), [](double v) { return std::isnan(v); });
        if (c.present) {
          c.median = Quantile(r, 0.5);
          c.p90 = Quantile(r, 0.9);
          std::printf(" %.2f / %.2f |", c.median, c.p90);
        } else {
          std::printf(" – |");
        }
      }
      std::printf("\n");
    }
  }

  static const char* const kReasons[] = {"planned", "augment", "explore", "confirm", "relocate", "none"};
  std::printf("\nTrials by suggestion reason (sum over the seeds, %d trials per season; none = Suggest returned no "
              "suggestion and the trial repeated the recommended setting):\n\n| family | strategy |", kMaxBudget);
  for (const char* r : kReasons) std::printf(" %s |", r);
  std::printf("\n|---|---|---|---|---|---|---|---|\n");
  for (size_t f = 0; f < nf; ++f) {
    for (size_t s = 0; s < ns; ++s) {
      if (!UsesSuggestions(o.strategies[s])) continue;
      std::printf("| %s | %s |", GroundTruthFamilyName(o.families[f]), StrategyName(o.strategies[s]));
      const ReasonCounts& counts = results.reasons[f][s];
      for (const char* r : kReasons) {
        auto it = counts.find(r);
        std::printf(" %d |", it == counts.end() ? 0 : it->second);
      }
      std::printf("\n");
    }
  }
  std::fflush(stdout);
  if (!o.check) return 0;

  // The criteria (no worse = <=), median and p90 separately. With --check every family and strategy is played,
  // in the order of AllGroundTruthFamilies() and kStrategies.
  auto cell = [&](GroundTruthFamily f, Strategy s, int budget) {
    return table[static_cast<size_t>(f)][static_cast<size_t>(s)][BudgetIndex(budget)];
  };
  int failures = 0, criteria = 0;
  std::printf("\nCriteria (regret at the budget, median and p90; no worse = <=):\n");
  auto expect = [&](GroundTruthFamily f, Strategy who, int who_budget, Strategy than, int than_budget) {
    const Cell a = cell(f, who, who_budget), b = cell(f, than, than_budget);
    for (int q = 0; q < 2; ++q) {
      const double av = q == 0 ? a.median : a.p90, bv = q == 0 ? b.median : b.p90;
      const bool ok = a.present && b.present && av <= bv;
      std::printf("%s %-9s %-6s %s@%d %.2f <= %s@%d %.2f\n", ok ? "PASS" : "FAIL", GroundTruthFamilyName(f),
                  q == 0 ? "median" : "p90", StrategyName(who), who_budget, av, StrategyName(than), than_budget, bv);
      failures += !ok;
      ++criteria;
    }
  };
  for (GroundTruthFamily f : AllGroundTruthFamilies()) {
    expect(f, Strategy::kFieldtune, 25, Strategy::kPaper, 20);
    expect(f, Strategy::kFieldtune, 25, Strategy::kPaperRandom, 25);
    if (f != GroundTruthFamily::kPeaks) expect(f, Strategy::kFieldtune, 25, Strategy::kTpe, 25);
    expect(f, Strategy::kFieldtuneAdaptive, 25, Strategy::kTpe, 25);
    expect(f, Strategy::kFieldtuneAdaptive, 25, Strategy::kRandom, 25);
  }
  // Not one of the regret criteria but Suggest's purpose: every call with count = 1 names a next run.
  for (GroundTruthFamily f : AllGroundTruthFamilies()) {
    for (Strategy s : {Strategy::kFieldtune, Strategy::kFieldtuneAdaptive}) {
      const ReasonCounts& counts = results.reasons[static_cast<size_t>(f)][static_cast<size_t>(s)];
      const int none = counts.count("none") ? counts.at("none") : 0;
      std::printf("%s %-9s %s: Suggest returned no suggestion %d times\n", none == 0 ? "PASS" : "FAIL",
                  GroundTruthFamilyName(f), StrategyName(s), none);
      failures += none != 0;
      ++criteria;
    }
  }
  std::printf("%d of %d criteria failed\n", failures, criteria);
  return failures == 0 ? 0 : 1;
}

}  // namespace
}  // namespace fieldtune::sim

int main(int argc, char** argv) { return fieldtune::sim::Main(argc, argv); }
