// The field simulator: plays tea-picking seasons against the ground truths of core/ground_truth.h with binomial trials
// (100 attempts) plus run-to-run noise, for the strategies paper, paper_capped, fieldtune and random, and prints the
// median and 90th percentile of the simple regret after 17, 20, 25 and 30 trials as a Markdown table.
// Strategies (3 factors, the seed's coding; the region and the engineering limits are the coded cube):
//   paper        the 17-run Box–Behnken (5 centre runs), the full quadratic's own maximum over the cube
//                (core/optimize.h), then confirmation runs there; the answer stays the 17-run one at every budget.
//   paper_capped the same with Design-Expert's default desirability limits (the observed range), so the answer is
//                the best-ranked point predicting above the best observed run.
//   fieldtune    Suggest(state, 1) one trial at a time from the start (the design's runs come first as `planned`);
//                the answer at a budget is Suggest's recommended setting for the trials so far.
//   random       uniform settings in the cube; the answer is the setting of the best observed trial.
// Trial i of a season draws its noise from (seed, truth, i) only, so the strategies share it (common random numbers).
// Usage: field_sim [--seeds N] [--first-seed S] [--check] [--binomial]
//   --check exits 1 unless the criteria hold (fieldtune at 25 vs paper at 20, fieldtune vs random).
//   --binomial (issue 15) plays 25 trials per season instead (the Box–Behnken's 17 runs, then its first 8 runs in run
//   order again) and compares the least-squares quadratic's own maximum with the quasi-binomial (logit) surface's
//   rate maximum (core/binomial_glm.h) on the same trials: the regret of each, and how often each one's 95 % CI at
//   its recommendation covers the true rate there (the OLS CI clipped to 0..100 %).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "core/analysis.h"
#include "core/binomial_glm.h"
#include "core/design.h"
#include "core/designs/run_order.h"
#include "core/fitted_model.h"
#include "core/ground_truth.h"
#include "core/optimize.h"
#include "core/suggest.h"

namespace fieldtune::sim {
namespace {

constexpr int kAttempts = 100;          // pick attempts per trial
constexpr double kRunToRunSd = 0.03;    // SD of the per-trial random offset on the success probability
constexpr int kDesignRuns = 17;         // 3-factor Box–Behnken with 5 centre points
constexpr int kCentrePoints = 5;
constexpr int kConfirmRuns = 3;
constexpr int kBudgets[] = {17, 20, 25, 30};
constexpr int kMaxBudget = 30;
constexpr int kNumBudgets = sizeof(kBudgets) / sizeof(kBudgets[0]);

using Point = std::vector<double>;

// Uniform and normal variates from core's splitmix64 (the same numbers on every platform).
class Rng {
 public:
  explicit Rng(uint64_t seed) : bits_(seed) {}
  double Uniform() { return static_cast<double>(bits_.Next() >> 11) * 0x1.0p-53; }
  double Normal() {  // Box–Muller
    const double u1 = std::max(Uniform(), 1e-300), u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }

 private:
  SplitMix64 bits_;
};

const std::vector<Factor>& SeedFactors() {
  static const std::vector<Factor> f = {
      {"omega", "omega", "rad/s", 2.62, 3.39}, {"theta", "theta", "deg", 140, 170}, {"lM", "lM", "mm", 40, 58}};
  return f;
}

// One trial: successes out of 100 attempts at p_true + offset. The noise of trial `index` depends only on the seed,
// the truth and the index, so every strategy sees the same noise on the same trial (common random numbers).
double RunTrial(GroundTruthKind truth, const Point& x, uint64_t seed, int index) {
  Rng rng(seed * 1000003ULL + static_cast<uint64_t>(truth) * 7919ULL + static_cast<uint64_t>(index) * 104729ULL);
  const double p = std::clamp(TrueSuccessRate(truth, x) / 100.0 + kRunToRunSd * rng.Normal(), 0.0, 1.0);
  int successes = 0;
  for (int i = 0; i < kAttempts; ++i) successes += rng.Uniform() < p;
  return 100.0 * successes / kAttempts;
}

std::vector<DesignRun> BoxBehnken() {
  DesignSpec spec;
  spec.type = DesignType::kBoxBehnken;
  spec.k = 3;
  spec.centre_points = kCentrePoints;
  StatusOr<Design> d = GenerateDesign(spec);
  if (!d.ok() || d->runs.size() != kDesignRuns) {
    std::fprintf(stderr, "field_sim: cannot build the Box-Behnken design\n");
    std::exit(2);
  }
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
  std::fprintf(stderr, "field_sim: the optimiser failed\n");
  std::exit(2);
}

enum class Strategy { kPaper, kPaperCapped, kFieldtune, kRandom };
constexpr Strategy kStrategies[] = {Strategy::kPaper, Strategy::kPaperCapped, Strategy::kFieldtune, Strategy::kRandom};
const char* StrategyName(Strategy s) {
  switch (s) {
    case Strategy::kPaper: return "paper";
    case Strategy::kPaperCapped: return "paper_capped";
    case Strategy::kFieldtune: return "fieldtune";
    case Strategy::kRandom: return "random";
  }
  return "?";
}

// The recommended setting after each budget for one season.
using Recommendations = std::array<Point, kNumBudgets>;

Recommendations PlayPaper(GroundTruthKind truth, uint64_t seed, bool capped) {
  const std::vector<DesignRun> design = BoxBehnken();
  std::vector<Point> x;
  std::vector<double> y;
  for (int i = 0; i < kDesignRuns; ++i) {
    x.push_back(design[i].coded);
    y.push_back(RunTrial(truth, design[i].coded, seed, i));
  }
  Point rec = {0, 0, 0};
  StatusOr<Analysis> fit = FitQuadratic(x, y);
  if (fit.ok()) {
    rec = PaperOptimum(fit->fitted, y, capped);
  }
  // Trials 18.. are confirmation runs at the reported optimum: the report does not change.
  Recommendations out;
  out.fill(rec);
  return out;
}

Recommendations PlayRandom(GroundTruthKind truth, uint64_t seed) {
  Rng rng(seed * 31337ULL + 17);
  Recommendations out;
  Point best;
  double best_y = -1.0;
  for (int i = 0, b = 0; i < kMaxBudget; ++i) {
    const Point x = {2 * rng.Uniform() - 1, 2 * rng.Uniform() - 1, 2 * rng.Uniform() - 1};
    const double y = RunTrial(truth, x, seed, i);
    if (y > best_y) {
      best_y = y;
      best = x;
    }
    if (b < kNumBudgets && i + 1 == kBudgets[b]) out[b++] = best;
  }
  return out;
}

// `reasons` counts fieldtune's trials by reason; `local_after_design` counts seasons whose quadratic was judged
// inadequate (local model) once the design was done.
Recommendations PlayFieldtune(GroundTruthKind truth, uint64_t seed, std::map<std::string, int>* reasons,
                              int* local_after_design) {
  const std::vector<DesignRun> design = BoxBehnken();
  StudyState state;
  state.factors = SeedFactors();
  state.response = "success";
  state.goal = Goal::kMaximize;
  for (const DesignRun& r : design) state.design.push_back({r.run_order, r.coded, false});
  Recommendations out;
  int b = 0;
  for (int i = 0; i <= kMaxBudget; ++i) {
    StatusOr<SuggestResult> s = Suggest(state, 1);
    if (!s.ok()) {
      std::fprintf(stderr, "field_sim: Suggest failed: %s\n", s.status().ToString().c_str());
      std::exit(2);
    }
    if (i == kDesignRuns && s->model == SuggestModel::kLocal) ++*local_after_design;
    if (b < kNumBudgets && i == kBudgets[b]) {
      Point rec = s->recommended_coded;
      if (rec.empty()) {  // no model: the best observed setting
        double best = -1;
        for (const StudyTrial& t : state.trials) {
          if (t.y > best) {
            best = t.y;
            rec = t.coded;
          }
        }
      }
      out[b++] = rec;
    }
    if (i == kMaxBudget || s->suggestions.empty()) {
      if (i < kMaxBudget) {
        std::fprintf(stderr, "field_sim: no suggestion after %d trials\n", i);
        std::exit(2);
      }
      break;
    }
    const Suggestion& next = s->suggestions.front();
    if (std::getenv("FIELD_SIM_TRACE") != nullptr) {
      std::fprintf(stderr, "%s seed %llu trial %d: %s (%.2f %.2f %.2f) pred %.1f se %.1f ei %.2f | model %s rec (%.2f %.2f %.2f) "
                   "%.1f true %.1f | %s\n", GroundTruthName(truth), static_cast<unsigned long long>(seed), i + 1,
                   SuggestionReasonName(next.reason), next.coded[0], next.coded[1], next.coded[2], next.predicted,
                   next.se, next.expected_improvement, SuggestModelName(s->model),
                   s->recommended_coded.empty() ? 0 : s->recommended_coded[0],
                   s->recommended_coded.empty() ? 0 : s->recommended_coded[1],
                   s->recommended_coded.empty() ? 0 : s->recommended_coded[2], s->recommended_predicted,
                   s->recommended_coded.empty() ? 0 : TrueSuccessRate(truth, s->recommended_coded),
                   s->adequacy_note.c_str());
    }
    ++(*reasons)[SuggestionReasonName(next.reason)];
    for (StudyRun& r : state.design) {
      if (next.reason == SuggestionReason::kPlanned && r.run_order == next.run_order) r.done = true;
    }
    // Settings are clipped to the cube (relocation is not allowed here: the engineering limits are the design's).
    Point x = next.coded;
    for (double& c : x) c = std::clamp(c, -1.0, 1.0);
    state.trials.push_back({x, RunTrial(truth, x, seed, i), next.reason == SuggestionReason::kConfirm});
  }
  return out;
}

// Linear-interpolation quantile (R's type 7).
double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double h = (v.size() - 1) * q;
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - lo) * (v[hi] - v[lo]);
}

constexpr int kBinomialTrials = 25;

struct ModelAnswer {
  double regret = 0;
  bool covered = false;
};

// One --binomial season: the 17 design runs and 8 repeats, both models' maximum and CI at it.
void PlayBinomial(GroundTruthKind truth, uint64_t seed, double true_optimum, ModelAnswer* ols, ModelAnswer* binomial) {
  const std::vector<DesignRun> design = BoxBehnken();
  std::vector<Point> x;
  std::vector<double> y;
  for (int i = 0; i < kBinomialTrials; ++i) {
    x.push_back(design[i % kDesignRuns].coded);
    y.push_back(RunTrial(truth, x.back(), seed, i));
  }
  StatusOr<Analysis> fit = FitQuadratic(x, y);
  BinomialDataset data;
  data.factors = SeedFactors();
  data.response = "success";
  for (size_t i = 0; i < x.size(); ++i) {
    data.runs.push_back({x[i], y[i] * kAttempts / 100.0, static_cast<double>(kAttempts), static_cast<int>(i) + 1});
  }
  BinomialGlmOptions options;
  options.family = BinomialFamily::kQuasiBinomial;
  options.likelihood_ratio_tests = false;
  StatusOr<BinomialAnalysis> glm = FitBinomialGlm(data, options);
  if (!fit.ok() || !glm.ok() || !glm->optimum.available) {
    std::fprintf(stderr, "field_sim: a fit failed (%s / %s)\n", fit.status().ToString().c_str(),
                 glm.status().ToString().c_str());
    std::exit(2);
  }
  const Point ols_x = PaperOptimum(fit->fitted, y, false);
  const Prediction p = Predict(fit->fitted, ols_x);
  const double ols_true = TrueSuccessRate(truth, ols_x);
  ols->regret = true_optimum - ols_true;
  ols->covered = std::max(p.ci_low, 0.0) <= ols_true && ols_true <= std::min(p.ci_high, 100.0);
  const RateOptimum& o = glm->optimum;
  const double glm_true = TrueSuccessRate(truth, o.coded);
  binomial->regret = true_optimum - glm_true;
  binomial->covered = o.prediction.ci_low <= glm_true && glm_true <= o.prediction.ci_high;
}

// The --binomial table; with `check`, 1 unless the binomial median regret is no worse than the OLS one on every truth
// and its CI covers the true rate in at least 93 % of seasons.
int BinomialMain(int seeds, uint64_t first_seed, bool check) {
  constexpr double kMinCoverage = 0.93;
  std::printf("OLS quadratic vs quasi-binomial surface on the same %d trials (the Box-Behnken's 17 runs and its first 8 "
              "again), %d seeds (%llu..%llu), %d attempts per trial, run-to-run SD %.0f %%: simple regret (percentage "
              "points) median / 90th percentile, and the share of seasons whose 95 %% CI at the recommendation covers "
              "the true rate.\n\n",
              kBinomialTrials, seeds, static_cast<unsigned long long>(first_seed),
              static_cast<unsigned long long>(first_seed + seeds - 1), kAttempts, kRunToRunSd * 100);
  std::printf("| truth (optimum) | OLS regret | binomial regret | OLS CI coverage | binomial CI coverage |\n"
              "|---|---|---|---|---|\n");
  int failures = 0;
  for (GroundTruthKind truth : AllGroundTruths()) {
    const TrueOptimum opt = FindTrueOptimum(truth);
    std::vector<double> ols_regret, glm_regret;
    int ols_covered = 0, glm_covered = 0;
    for (int s = 0; s < seeds; ++s) {
      ModelAnswer ols, glm;
      PlayBinomial(truth, first_seed + s, opt.value, &ols, &glm);
      ols_regret.push_back(ols.regret);
      glm_regret.push_back(glm.regret);
      ols_covered += ols.covered;
      glm_covered += glm.covered;
    }
    const double ols_median = Quantile(ols_regret, 0.5), glm_median = Quantile(glm_regret, 0.5);
    const double glm_coverage = static_cast<double>(glm_covered) / seeds;
    std::printf("| %s (%.1f %%) | %.1f / %.1f | %.1f / %.1f | %.0f %% | %.0f %% |\n", GroundTruthName(truth), opt.value,
                ols_median, Quantile(ols_regret, 0.9), glm_median, Quantile(glm_regret, 0.9),
                100.0 * ols_covered / seeds, 100.0 * glm_coverage);
    std::fflush(stdout);
    if (check) failures += (glm_median > ols_median) + (glm_coverage < kMinCoverage);
  }
  if (check) std::printf("%d criteria failed (binomial median regret <= OLS, binomial coverage >= 93 %%)\n", failures);
  return failures == 0 ? 0 : 1;
}

struct Cell {
  double median = 0, p90 = 0;
};

int Main(int argc, char** argv) {
  int seeds = 100;
  uint64_t first_seed = 1;
  bool check = false, binomial = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--first-seed") && i + 1 < argc) {
      first_seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (!std::strcmp(argv[i], "--check")) {
      check = true;
    } else if (!std::strcmp(argv[i], "--binomial")) {
      binomial = true;
    } else {
      std::fprintf(stderr, "usage: field_sim [--seeds N] [--first-seed S] [--check] [--binomial]\n");
      return 2;
    }
  }
  if (seeds < 2) {
    std::fprintf(stderr, "field_sim: --seeds must be >= 2\n");
    return 2;
  }
  if (binomial) return BinomialMain(seeds, first_seed, check);

  std::printf("Simple regret (true optimum − true success rate at the recommended setting, percentage points), "
              "median / 90th percentile over %d seeds (%llu..%llu); trials of %d attempts with run-to-run SD %.0f %%.\n\n",
              seeds, static_cast<unsigned long long>(first_seed),
              static_cast<unsigned long long>(first_seed + seeds - 1), kAttempts, kRunToRunSd * 100);
  std::printf("| truth (optimum) | strategy |");
  for (int b : kBudgets) std::printf(" %d trials |", b);
  std::printf("\n|---|---|");
  for (int i = 0; i < kNumBudgets; ++i) std::printf("---|");
  std::printf("\n");

  std::map<std::pair<GroundTruthKind, Strategy>, std::array<Cell, kNumBudgets>> table;
  std::map<std::string, int> reasons;
  std::map<GroundTruthKind, int> local_after_design;
  for (GroundTruthKind truth : AllGroundTruths()) {
    const TrueOptimum opt = FindTrueOptimum(truth);
    for (Strategy strategy : kStrategies) {
      std::array<std::vector<double>, kNumBudgets> regrets;
      for (int s = 0; s < seeds; ++s) {
        const uint64_t seed = first_seed + s;
        Recommendations rec;
        switch (strategy) {
          case Strategy::kPaper: rec = PlayPaper(truth, seed, false); break;
          case Strategy::kPaperCapped: rec = PlayPaper(truth, seed, true); break;
          case Strategy::kFieldtune: rec = PlayFieldtune(truth, seed, &reasons, &local_after_design[truth]); break;
          case Strategy::kRandom: rec = PlayRandom(truth, seed); break;
        }
        for (int b = 0; b < kNumBudgets; ++b) regrets[b].push_back(opt.value - TrueSuccessRate(truth, rec[b]));
      }
      std::printf("| %s (%.1f %%) | %s |", GroundTruthName(truth), opt.value, StrategyName(strategy));
      for (int b = 0; b < kNumBudgets; ++b) {
        Cell& c = table[{truth, strategy}][b];
        c.median = Quantile(regrets[b], 0.5);
        c.p90 = Quantile(regrets[b], 0.9);
        std::printf(" %.1f / %.1f |", c.median, c.p90);
      }
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  std::printf("\nfieldtune's trials by reason:");
  for (const auto& [name, n] : reasons) std::printf(" %s %d", name.c_str(), n);
  std::printf("\nSeasons whose quadratic Suggest judged inadequate after the %d design runs (local model):", kDesignRuns);
  for (const auto& [truth, n] : local_after_design) std::printf(" %s %d/%d", GroundTruthName(truth), n, seeds);
  std::printf("\n");
  if (!check) return 0;

  // The criteria. Index 1 = 20 trials, 2 = 25 trials.
  int failures = 0;
  auto expect = [&](bool ok, const std::string& what, double expected, double actual) {
    std::printf("%s: %s (bound %.2f, fieldtune %.2f)\n", ok ? "ok  " : "FAIL", what.c_str(), expected, actual);
    failures += !ok;
  };
  for (GroundTruthKind truth : AllGroundTruths()) {
    const std::string name = GroundTruthName(truth);
    const Cell ft25 = table[{truth, Strategy::kFieldtune}][2];
    const Cell paper20 = table[{truth, Strategy::kPaper}][1];
    const bool quadratic = truth == GroundTruthKind::kSeedSurface;
    if (quadratic) {
      expect(ft25.median <= paper20.median, name + ": fieldtune@25 median <= paper@20 median", paper20.median,
             ft25.median);
    } else {
      expect(ft25.median < paper20.median, name + ": fieldtune@25 median < paper@20 median", paper20.median,
             ft25.median);
    }
    expect(ft25.p90 < paper20.p90, name + ": fieldtune@25 p90 < paper@20 p90", paper20.p90, ft25.p90);
    for (int b = 0; b < kNumBudgets; ++b) {
      const Cell ft = table[{truth, Strategy::kFieldtune}][b];
      const Cell rnd = table[{truth, Strategy::kRandom}][b];
      expect(ft.median < rnd.median, name + ": fieldtune median < random median at " + std::to_string(kBudgets[b]),
             rnd.median, ft.median);
    }
  }
  std::printf("%d criteria failed\n", failures);
  return failures == 0 ? 0 : 1;
}

}  // namespace
}  // namespace fieldtune::sim

int main(int argc, char** argv) { return fieldtune::sim::Main(argc, argv); }
