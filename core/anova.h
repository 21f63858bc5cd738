// One model fitted on a FitState: coefficients, Type III ANOVA (blocks removed first, lack of fit against pure error
// within blocks) and the fit statistics that need no per-run pass. Cost O(p^3), independent of the number of trials.
// Pure functions; thread-safe for concurrent reads of the state.
#pragma once

#include <vector>

#include "core/analysis.h"
#include "core/fit_state.h"
#include "core/least_squares.h"

namespace fieldtune {

// A model (a subset of the state's terms) and the nested fits its ANOVA needs.
struct ModelEvaluation {
  std::vector<int> estimable_terms;  // indices into state.terms(), intercept first
  std::vector<int> aliased_terms;    // requested terms that are not estimable
  LeastSquaresFit full;              // intercept + blocks + estimable terms
  LeadingFit base;                   // intercept + blocks (the leading columns of full's pass)
  LeadingFit mean;                   // intercept only
  int df_residual = 0;
  double mse = 0;                    // NaN when df_residual == 0
  // Position of state column `column` in full.columns, or -1.
  int Position(int column) const;
};

// Fits the terms `term_indices` (indices into state.terms(); the intercept, index 0, is always included).
// FailedPrecondition when there are no trials or the intercept is not estimable. One pass of FitColumns: the base
// and mean fits are its leading parts.
StatusOr<ModelEvaluation> EvaluateModel(const FitState& state, const std::vector<int>& term_indices);

// Fills out->terms, term_list, coefficients (with VIF), anova, fit (std_dev, mean, cv_pct, r2, adj_r2; pred_r2,
// press and adeq_precision are NaN here), aliased, fitted (except max_design_leverage and design_points) and the
// warnings these quantities raise.
void FillModelResults(const FitState& state, const ModelEvaluation& eval, double confidence, Analysis* out);

// EvaluateModel + FillModelResults: the O(p^3) refit after a new trial.
StatusOr<Analysis> RefitModel(const FitState& state, const std::vector<int>& term_indices, double confidence = 0.95);

// Lack of fit of a model with residual `sse` on `df_residual` df against the state's pure error.
struct LackOfFit {
  bool available = false;  // pure-error df > 0 and lack-of-fit df > 0
  double ss = 0, f = 0, p = 0;
  int df = 0;
  double pe_ss = 0;
  int pe_df = 0;
};
LackOfFit ComputeLackOfFit(const FitState& state, double sse, int df_residual);

}  // namespace fieldtune
