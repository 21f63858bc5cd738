// The statistics that need a pass over the runs: per-run diagnostics (leverage, studentized residuals, Cook's
// distance, DFFITS), PRESS and predicted R², adequate precision, and the design points with their largest leverage.
// Cost O(d p^2) for d distinct settings plus O(n). Pure functions; thread-safe for concurrent reads of the state.
#pragma once

#include <vector>

#include "core/analysis.h"
#include "core/anova.h"
#include "core/fit_state.h"
#include "core/least_squares.h"

namespace fieldtune {

// Fitted value and leverage of one fit at every setting of a state (0 for settings with no runs left).
struct SettingValues {
  std::vector<double> predicted;
  std::vector<double> leverage;
};

// Evaluates each of `fits` at every setting, from one model matrix of the distinct settings (O(d p r) each).
std::vector<SettingValues> EvaluateAtSettings(const FitState& state, const std::vector<const LeastSquaresFit*>& fits);

// Fitted values and leverages of nested fits at every setting from one product with `top`'s R^-1: the fit of the
// leading `ranks[i]` estimable columns of `top` uses the first ranks[i] entries of R^-T x and qty.
std::vector<SettingValues> EvaluateLeadingFitsAtSettings(const FitState& state, const LeastSquaresFit& top,
                                                         const std::vector<int>& ranks);

// PRESS = sum over runs of (e_i / (1 - h_i))^2; NaN when some leverage is 1 (to round-off).
double Press(const FitState& state, const SettingValues& values);

// Fills out->fit.press, pred_r2, adeq_precision, out->fitted.max_design_leverage and design_points, and
// out->diagnostics when `per_run`; adds the warnings these raise. `eval` must come from EvaluateModel(state, ...).
// `values`, when given, are eval.full's fitted values and leverages at the settings (e.g. from FitSummary's pass).
void FillRunStatistics(const FitState& state, const ModelEvaluation& eval, bool per_run, Analysis* out,
                       const SettingValues* values = nullptr);

}  // namespace fieldtune
