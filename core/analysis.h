// The RSM analysis of one response: inputs (Dataset, AnalysisOptions) and the result (Analysis). Value types; thread-compatible.
// Conventions follow Design-Expert (Type III SS, block SS removed before the model, R² without blocks) and are checked
// against R `rsm`. A quantity that is undefined (e.g. PRESS when a leverage is 1, F for the residual row) is NaN.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/factor.h"
#include "core/fitted_model.h"
#include "core/status.h"
#include "core/terms.h"

namespace fieldtune {

// One observed run in coded units.
struct Observation {
  std::vector<double> coded;  // one value per factor
  int block = 0;              // index into Dataset::block_names (0 when there are no blocks)
  double y = 0.0;
  int run = 0;                // the caller's run number (1-based, for diagnostics and error messages)
  // A response given as successes out of attempts keeps its counts (y is then 100 * successes / attempts, percent):
  // the binomial model and the surrogate's binomial noise read them. attempts 0: a plain value.
  double successes = 0.0, attempts = 0.0;
};

struct Dataset {
  std::vector<Factor> factors;
  std::vector<std::string> block_names;  // empty or one name: no block term
  std::string response;                  // response name, e.g. "success"
  std::vector<Observation> runs;
};

struct ModelSpec {
  ModelOrder order = ModelOrder::kQuadratic;
  std::vector<Term> terms;  // when non-empty, a user term list used instead of `order`
};

struct AnalysisOptions {
  ModelSpec model;
  bool reduce = false;        // backward elimination keeping hierarchy
  double alpha_out = 0.10;    // p-value above which a term is removed
  double confidence = 0.95;   // for coefficient CIs
  bool diagnostics = true;    // per-run diagnostics (O(n p^2))
  bool fit_summary = true;    // sequential model comparison per order
  // The pass over the distinct settings (O(d p^2)): PRESS, predicted R², adequate precision, the design points and
  // their largest leverage, the fit summary's PRESS and predicted R², and the diagnostics. Off (IncrementalAnalysis),
  // those are NaN / empty and the analysis costs the same whatever the number of runs.
  bool run_statistics = true;
};

struct CoefficientRow {
  std::string term;  // "Intercept", "A", "AB", "A^2", "Block 2" ...
  double estimate = 0, std_error = 0, t = 0, p = 0, ci_low = 0, ci_high = 0;
  double vif = 0;    // NaN for the intercept
};

// One ANOVA row. source is "block", "model", a term name, "residual", "lack_of_fit", "pure_error" or "total".
struct AnovaRow {
  std::string source;
  double ss = 0;
  int df = 0;
  double ms = 0;  // NaN for "total"
  double f = 0;   // NaN where not tested
  double p = 0;   // NaN where not tested
};

struct FitStatistics {
  double std_dev = 0, mean = 0, cv_pct = 0, r2 = 0, adj_r2 = 0, pred_r2 = 0, press = 0, adeq_precision = 0;
};

struct Equation {
  std::string coded;   // "success = +40.80 +6.63*A ..."
  std::string actual;  // in natural units with factor keys
  std::vector<double> actual_coefficients;  // intercept and one per term of the expanded natural polynomial
  std::vector<std::string> actual_terms;    // names of those, e.g. "omega", "omega*theta", "omega^2"
};

struct Contribution {
  std::string factor;  // factor key
  double k = 0;        // contribution rate K_j
  int rank = 0;        // 1 = largest
};

struct CanonicalAnalysis {
  bool available = false;            // false when the model has no full quadratic part
  std::vector<double> stationary_coded;
  std::vector<double> stationary_actual;
  double predicted = 0;
  std::vector<double> eigenvalues;                 // descending, as R's eigen()
  std::vector<std::vector<double>> eigenvectors;   // eigenvectors[j] is the column for eigenvalues[j]
  std::string nature;                              // "maximum", "minimum", "saddle", "stationary_ridge"
  bool inside_region = false;                      // within the coded cube [-1, 1]^k
};

struct RunDiagnostic {
  int run = 0;
  double actual = 0, predicted = 0, residual = 0, leverage = 0;
  double student_internal = 0, student_external = 0, cooks_distance = 0, dffits = 0;
};

// One row of the fit summary: the model order added on top of the previous one.
struct FitSummaryRow {
  std::string model;    // "mean", "linear", "2fi", "quadratic", "cubic"
  double seq_ss = 0;    // sequential (Type I) SS of the terms this order adds
  int seq_df = 0;
  double seq_f = 0, seq_p = 0;
  double lof_ss = 0;  int lof_df = 0; double lof_f = 0, lof_p = 0;  // lack of fit of this order
  double r2 = 0, adj_r2 = 0, pred_r2 = 0, press = 0;
  bool aliased = false;
  bool suggested = false;
};

struct Analysis {
  std::string response;
  std::string model;                  // order name, or "custom" / "reduced quadratic"
  int n = 0;
  std::vector<std::string> terms;     // fitted (estimable) terms, intercept first
  std::vector<Term> term_list;        // the same as Term values
  std::vector<CoefficientRow> coefficients;  // coded units, one per estimable term (blocks not included)
  std::vector<AnovaRow> anova;
  FitStatistics fit;
  Equation equation;
  std::vector<Contribution> contribution;
  CanonicalAnalysis canonical;
  std::vector<RunDiagnostic> diagnostics;
  std::vector<FitSummaryRow> fit_summary;
  std::vector<std::string> aliased;   // terms that could not be estimated (named, never silently dropped)
  std::vector<std::string> removed;   // terms removed by backward reduction, in removal order
  FittedModel fitted;                 // for prediction, optimisation and suggestions
  std::vector<std::string> warnings;  // plain-language warnings (negative predicted R², LOF, adeq. precision < 4, ...)
};

// Full analysis of `data`. Fails with InvalidArgument when there are fewer runs than terms, a factor is bad,
// or a run has the wrong number of settings; FailedPrecondition when nothing is estimable.
StatusOr<Analysis> Analyze(const Dataset& data, const AnalysisOptions& options);

}  // namespace fieldtune
