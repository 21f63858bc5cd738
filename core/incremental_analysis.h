// The analysis of one response kept current as trials arrive, leave (exclusion) and change (correction): a FitState
// updated in O(p^2) per new trial, and the analysis of its model in O(p^3) whatever the number of trials. What needs
// a pass over the runs (AnalysisOptions::run_statistics: PRESS, predicted R², adequate precision, the design points
// and their largest leverage, the fit summary's PRESS, the per-run diagnostics) is left to Analyze() on the same data.
// Thread-compatible: const methods may run concurrently; mutation needs external synchronisation.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/analysis.h"
#include "core/status.h"

namespace fieldtune {

class FitState;

class IncrementalAnalysis {
 public:
  // The analysis of `response` over `factors` with `options` (options.run_statistics is ignored: always off here).
  // `num_blocks` <= 1: no block term. InvalidArgument on bad factors, options or model terms, as Analyze.
  static StatusOr<IncrementalAnalysis> Create(std::vector<Factor> factors, std::string response,
                                              const AnalysisOptions& options, int num_blocks = 1);

  IncrementalAnalysis(IncrementalAnalysis&&) noexcept;
  IncrementalAnalysis& operator=(IncrementalAnalysis&&) noexcept;
  ~IncrementalAnalysis();

  // Adds one trial; obs.run is the caller's run number and must be unique among the trials held. O(p^2).
  // InvalidArgument (nothing changed) on a wrong number of settings, a bad block or a non-finite value.
  Status Add(const Observation& obs);
  // Removes the trial with run number `run` (an exclusion): O(n) to find it plus O(d p^2) to refactor the d
  // distinct settings. NotFound when absent.
  Status Remove(int run);
  // A correction: the trial with run number obs.run is replaced by `obs` (NotFound when absent, InvalidArgument
  // with nothing changed on a bad `obs`). O(n + d p^2) as Remove.
  Status Replace(const Observation& obs);

  int n() const;

  // The analysis of the trials held, equal (to round-off) to Analyze() of the same trials with the same options
  // except for the run statistics: fit.press, pred_r2 and adeq_precision and fit_summary[].press and pred_r2 are NaN,
  // diagnostics and fitted.design_points are empty, fitted.max_design_leverage is 0, and the warnings those raise are
  // absent. Errors as Analyze's for valid runs (too few runs, nothing estimable). O(p^3).
  StatusOr<Analysis> Current() const;
  // OK exactly when Current() succeeds, else its error: one model fit (O(p^3)), a fraction of Current()'s cost.
  Status Check() const;

 private:
  IncrementalAnalysis() = default;

  std::vector<Factor> factors_;
  std::string response_;
  AnalysisOptions options_;
  int num_parameters_ = 0;  // model terms plus block effects, for the "too few runs" check
  int num_blocks_ = 1;
  std::unique_ptr<FitState> state_;
};

}  // namespace fieldtune
